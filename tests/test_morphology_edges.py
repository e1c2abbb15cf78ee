"""Exactness at the image's and the machine's ends: the reproducers of the lost-edge-pixel
bug as regression tests, hostile footprint sizes, and property tests with the strategies
of tests/strategies_morphology.py (borders, widths around the machine's, hard footprints,
every named footprint)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from scipy import ndimage as ndi

from host import morphology, reference
from host.errors import UserError
from host.morphology.footprints import as_footprint
from tests.strategies_morphology import (
    footprints_hard,
    hard_footprints,
    machine_and_edge_image,
    named_specs,
)


def test_a_one_pixel_image_dilated_by_a_left_run_keeps_its_pixel():
    img = np.array([[1]], bool)
    out = morphology.dilate(img, [[1, 1, 1, 0, 0]])
    np.testing.assert_array_equal(out, ndi.binary_dilation(img, [[1, 1, 1, 0, 0]]))
    assert out[0, 0]


def test_a_pixel_in_column_0_dilated_by_a_right_run_on_8_pes():
    img = np.zeros((1, 6), bool)
    img[0, 0] = True
    out = morphology.dilate(img, [[0, 0, 1, 1, 1]], pes=8)
    assert out.astype(int).tolist() == [[1, 1, 1, 0, 0, 0]]
    np.testing.assert_array_equal(out, ndi.binary_dilation(img, [[0, 0, 1, 1, 1]]))


def test_line_15_10_dilating_a_pixel_in_column_0_sets_what_scipy_sets():
    img = np.zeros((9, 40), bool)
    img[4, 0] = True
    out = morphology.dilate(img, "line:15,10")
    expected = ndi.binary_dilation(img, as_footprint("line:15,10").array)
    np.testing.assert_array_equal(out, expected)


@pytest.mark.parametrize("length", [9, 11, 13, 15])
@pytest.mark.parametrize("angle", [10, 15, 20, 160, 165, 170])
def test_lines_at_shallow_angles_dilate_edge_pixels_exactly(length, angle):
    img = np.zeros((9, 20), bool)
    img[4, 0] = img[2, 19] = True
    spec = f"line:{length},{angle}"
    np.testing.assert_array_equal(morphology.dilate(img, spec, pes=24),
                                  reference.dilate(img, spec))


def test_hit_or_miss_with_a_one_sided_miss_at_the_right_edge():
    img = np.zeros((3, 8), bool)
    img[1, 6:8] = True
    out = morphology.hit_or_miss(img, [[1]], [[0, 0, 0, 0, 1, 1, 1]])
    assert out[1].astype(int).tolist() == [0, 0, 0, 0, 0, 0, 0, 1]
    np.testing.assert_array_equal(out, ndi.binary_hit_or_miss(img, [[1]],
                                                              [[0, 0, 0, 0, 1, 1, 1]]))


@pytest.mark.parametrize("x", [0, 7])
def test_a_comb_footprint_dilates_a_pixel_at_either_end_of_8_pes(x):
    img = np.zeros((3, 8), bool)
    img[1, x] = True
    out = morphology.dilate(img, [[1, 0, 1, 0, 1]], pes=8)
    np.testing.assert_array_equal(out, ndi.binary_dilation(img, [[1, 0, 1, 0, 1]]))


def test_closing_by_a_one_sided_run_at_the_edge():
    img = np.zeros((3, 8), bool)
    img[1, 0] = img[1, 7] = True
    for fp in ([[1, 1, 1, 0, 0]], [[0, 0, 1, 1, 1]]):
        np.testing.assert_array_equal(morphology.closing(img, fp, pes=8),
                                      ndi.binary_closing(img, fp))


def test_hit_or_miss_with_an_all_zero_miss_is_the_erosion_by_hit():
    img = np.random.default_rng(3).random((6, 9)) < 0.6
    out = morphology.hit_or_miss(img, [[1, 1, 1]], np.zeros((3, 3)), pes=16)
    np.testing.assert_array_equal(out, ndi.binary_hit_or_miss(img, [[1, 1, 1]],
                                                              np.zeros((3, 3))))
    np.testing.assert_array_equal(out, ndi.binary_erosion(img, [[1, 1, 1]]))


@pytest.mark.parametrize("spec, words", [
    ("square:99999", "99999 pixels across"), ("disk:30000", "60001 pixels across"),
    ("line:9,nan", "finite"), ("line:9,inf", "finite"), ("line:9,-inf", "finite"),
    ("octagon:100,100", "larger than the supported"),
])
def test_hostile_sizes_are_refused_before_allocating(spec, words):
    with pytest.raises(UserError, match=words):
        as_footprint(spec)


@pytest.mark.parametrize("op", ("erode", "dilate", "opening", "closing"))
@given(case=machine_and_edge_image(machines=(16, 24, 32, 64)), fp=footprints_hard(max_size=7))
def test_every_operation_equals_scipy_at_the_edges(op, case, fp):
    pes, image = case
    out = getattr(morphology, op)(image, fp, pes=pes)
    np.testing.assert_array_equal(out, getattr(reference, op)(image, fp))


@given(case=machine_and_edge_image(machines=(16, 24, 32, 64)), hit=hard_footprints(max_size=7),
       miss=hard_footprints(max_size=7))
def test_hit_or_miss_equals_scipy_at_the_edges(case, hit, miss):
    pes, image = case
    miss = miss & ~hit if miss.shape == hit.shape else miss
    if not miss.any():
        miss = None
    out = morphology.hit_or_miss(image, hit, miss, pes=pes)
    np.testing.assert_array_equal(out, reference.hit_or_miss(image, hit, miss))


@given(spec=named_specs(max_size=15), case=machine_and_edge_image(max_rows=5,
                                                                  machines=(16, 32)))
def test_every_named_footprint_dilates_and_erodes_like_scipy(spec, case):
    pes, image = case
    for op in ("erode", "dilate"):
        np.testing.assert_array_equal(getattr(morphology, op)(image, spec, pes=pes),
                                      getattr(reference, op)(image, spec))
