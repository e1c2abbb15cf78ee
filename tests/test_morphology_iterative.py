"""Reconstruction, distance transforms and thinning on the emulated machine equal
scikit-image's / SciPy's; they iterate until the global OR reports no change."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage as ndi

from host import morphology, reference
from tests.strategies import machine_and_binary_image


@pytest.mark.parametrize("connectivity", ["square:3", "cross:3"])
@given(case=machine_and_binary_image(), seed=st.integers(0, 2**32 - 1))
def test_reconstruction_equals_skimage(connectivity, case, seed):
    pes, mask = case
    marker = mask & (np.random.default_rng(seed).random(mask.shape) < 0.05)
    out, stats = morphology.reconstruct(marker, mask, connectivity, pes=pes,
                                        return_stats=True)
    np.testing.assert_array_equal(out, reference.reconstruct(marker, mask, connectivity))
    assert stats["cycles"] > 0


def test_reconstruction_of_a_wide_image_sweeps_strips_until_stable():
    # a snake crossing strip boundaries several times needs more than one sweep
    mask = np.zeros((9, 100), bool)
    mask[1, 1:99] = mask[1:8, 98] = mask[7, 1:99] = mask[3:8, 1] = mask[3, 1:90] = True
    marker = np.zeros_like(mask)
    marker[3, 80] = True
    out, stats = morphology.reconstruct(marker, mask, pes=32, return_stats=True)
    np.testing.assert_array_equal(out, reference.reconstruct(marker, mask))
    assert stats["sweeps"] >= 2


def test_one_reconstruction_pass_costs_9_cycles_a_row():
    # a marker that already fills its components: one pass adds nothing and stops it.
    # cycles: li r1 ... first pass 2 + 9 * rows + 1 (exit) + 3 (test) + halt 1
    mask = np.zeros((30, 16), bool)
    mask[5:10, 2:6] = True
    out, stats = morphology.reconstruct(mask, mask, pes=16, return_stats=True)
    np.testing.assert_array_equal(out, mask)
    assert stats["cycles"] == 9 * 30 + 2 + 1 + 3 + 1


@pytest.mark.parametrize("metric", ["chessboard", "taxicab", "octagonal"])
@given(case=machine_and_binary_image(max_rows=16),
       density=st.sampled_from([0.7, 0.9, 0.97]), seed=st.integers(0, 2**32 - 1))
def test_distance_transform_equals_scipy_cdt(metric, case, density, seed):
    pes, _ = case
    shape = case[1].shape
    image = np.random.default_rng(seed).random(shape) < density
    out = morphology.distance(image, metric, pes=pes)
    assert out.dtype == np.int32
    np.testing.assert_array_equal(out, reference.distance(image, metric))


def test_distance_of_an_image_without_background_is_minus_one_as_in_scipy():
    out = morphology.distance(np.ones((4, 5), bool), "chessboard", pes=8)
    np.testing.assert_array_equal(out, ndi.distance_transform_cdt(np.ones((4, 5), bool)))


@pytest.mark.parametrize("metric", ["chessboard", "taxicab"])
def test_distance_of_an_image_wider_than_the_machine_is_exact(metric):
    image = np.random.default_rng(7).random((12, 150)) < 0.97
    out, stats = morphology.distance(image, metric, pes=64, return_stats=True)
    np.testing.assert_array_equal(out, reference.distance(image, metric))
    assert stats["strips"] > 1


@given(case=machine_and_binary_image(max_rows=16, max_pes=128))
def test_thinning_equals_skimage_thin(case):
    pes, image = case
    out, stats = morphology.thin(image, pes=pes, return_stats=True)
    np.testing.assert_array_equal(out, reference.thin(image))
    # copy pass (li, 3 a row, exit), then per iteration: clear the changed row, two
    # sub-iterations (li, their row bodies, exit each), the test (ld, gor, bf); halt
    rows = image.shape[0]
    per_iteration_row = stats["cycles_formula"][1] - 3
    iterations, rest = divmod(stats["cycles"] - (3 * rows + 2) - 1,
                              per_iteration_row * rows + 8)
    assert rest == 0 and iterations >= 1
    assert per_iteration_row <= 2 * 41  # two BDD sub-iterations of at most 40 + loop


@given(case=machine_and_binary_image(max_rows=16, max_pes=128))
def test_thinning_preserves_the_number_of_8_connected_components(case):
    pes, image = case
    out = morphology.thin(image, pes=pes)
    eight = np.ones((3, 3), bool)
    assert ndi.label(out, eight)[1] == ndi.label(image, eight)[1]
    assert not (out & ~image).any()


def test_thinning_an_image_wider_than_the_smallest_machine_runs_in_strips():
    from skimage.morphology import thin as sk_thin
    image = np.ones((3, 20), bool)
    out, stats = morphology.thin(image, pes=8, return_stats=True)
    assert stats["strips"] == 3 and (out == sk_thin(image)).all()  # 3 subsections of 8


def test_distance_of_an_all_background_image_costs_one_count_pass():
    # edge 1, 6 guard-row stores, li r5; count pass: ld d, ld b, li, (2 + 2*1 + loop) a
    # row, exit; ld a, gor, bnf; halt
    rows = 10
    out, stats = morphology.distance(np.zeros((rows, 12), bool), "taxicab", pes=16,
                                     return_stats=True)
    np.testing.assert_array_equal(out, 0)
    assert stats["cycles"] == 1 + 6 + 1 + 3 + 5 * rows + 1 + 3 + 1


def test_distance_of_a_one_step_image_costs_two_counts_and_one_erosion():
    # set-up 8 (edge, 6 guard stores, li r5); count SRC with 1 bit (3 + 5 a row + exit)
    # and its test (ld a, gor, bnf, addi r5); one square3 erosion (3 + li + 5 a row + exit);
    # count WORK with 2 bits (3 + 7 a row + exit), whose test finds nothing left (3); halt
    image = np.zeros((3, 12), bool)
    image[1, 2:9] = True
    out, stats = morphology.distance(image, "chessboard", pes=16, return_stats=True)
    np.testing.assert_array_equal(out, image.astype(np.int32))
    rows = 3
    assert stats["cycles"] == 8 + (4 + 5 * rows) + 4 + (5 + 5 * rows) + (4 + 7 * rows) + 3 + 1
