"""Binary erosion, dilation, opening, closing and hit-or-miss on the emulated machine equal
scipy.ndimage's, for random images, footprints and machine sizes, and cost what the
generated programs' cycle formulas say."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host import morphology, reference
from host.morphology.footprints import as_footprint
from tests.strategies import (
    binary_images,
    footprints,
    hit_or_miss_footprints,
    machine_and_binary_image,
    machine_sizes,
)

OPS = ("erode", "dilate", "opening", "closing")


def expected_cycles(stats, rows):
    constant, per_row = stats["cycles_formula"]
    return stats["runs"] * (constant + 1 + per_row * rows)


@pytest.mark.parametrize("op", OPS)
@given(case=machine_and_binary_image(), footprint=footprints())
def test_operation_equals_scipy_for_random_images_and_footprints(op, case, footprint):
    pes, image = case
    out, stats = getattr(morphology, op)(image, footprint, pes=pes, return_stats=True)
    np.testing.assert_array_equal(out, getattr(reference, op)(image, footprint))
    assert out.dtype == bool and out.shape == image.shape
    assert stats["cycles"] == expected_cycles(stats, image.shape[0])


@given(case=machine_and_binary_image(), footprints_pair=hit_or_miss_footprints())
def test_hit_or_miss_equals_scipy(case, footprints_pair):
    pes, image = case
    hit, miss = footprints_pair
    out, stats = morphology.hit_or_miss(image, hit, miss, pes=pes, return_stats=True)
    np.testing.assert_array_equal(out, reference.hit_or_miss(image, hit, miss))
    assert stats["cycles"] == expected_cycles(stats, image.shape[0])


@pytest.mark.parametrize("op", ("erode", "dilate", "opening"))
@given(pes=st.sampled_from([8, 16, 64]), image=binary_images(max_rows=10, min_cols=65,
                                                             max_cols=200),
       footprint=st.sampled_from(["square:3", "disk:2", "line:7,30", "cross:5"]))
def test_images_wider_than_the_machine_run_in_strips_with_the_one_pass_result(
        op, pes, image, footprint):
    out, stats = getattr(morphology, op)(image, footprint, pes=pes, return_stats=True)
    np.testing.assert_array_equal(out, getattr(reference, op)(image, footprint))
    assert stats["strips"] > 1


def test_a_4000_column_image_on_1024_pes_equals_the_single_pass_result():
    rng = np.random.default_rng(4000)
    image = rng.random((12, 4000)) < 0.7
    out, stats = morphology.erode(image, "disk:3", pes=1024, return_stats=True)
    np.testing.assert_array_equal(out, reference.erode(image, "disk:3"))
    assert stats["strips"] == 4


@pytest.mark.parametrize("spec, per_row", [
    ("square:3", 5), ("square:7", 15), ("cross:3", 5), ("diamond:3", 15),
    ("octagon:2,1", 15), ("line:9,0", 16), ("line:9,90", 16), ("line:5,45", 12),
])
def test_decomposed_footprints_cost_k_times_one_3x3_step_per_row(spec, per_row):
    # square3 and cross3 steps: 5 cycles a row; hline3 and vline3: 4; diag3: 6
    image = np.random.default_rng(1).random((40, 60)) < 0.8
    out, stats = morphology.erode(image, spec, pes=64, return_stats=True)
    np.testing.assert_array_equal(out, reference.erode(image, spec))
    assert stats["cycles_formula"][1] == per_row
    assert stats["cycles"] == stats["cycles_formula"][0] + 1 + per_row * 40


def test_3x3_square_erosion_costs_5_cycles_a_row_plus_7():
    # ld e (VALID), prologue 3, li, 5 a row (ld, lut, lut, st, loop), exit branch, halt
    image = np.ones((100, 30), bool)
    _, stats = morphology.erode(image, "square:3", pes=32, return_stats=True)
    assert stats["cycles"] == 5 * 100 + 7


# --- laws, on the emulator's own output -----------------------------------------------------
@given(case=machine_and_binary_image(max_pes=64), footprint=footprints(max_size=5))
def test_erosion_and_dilation_are_dual_away_from_the_border(case, footprint):
    pes, image = case
    fp = as_footprint(footprint)
    ry, rx = fp.radius
    dil = morphology.dilate(image, fp, pes=pes)
    ero_of_complement = morphology.erode(~image, fp.reflected(), pes=pes)
    inner = (slice(ry, image.shape[0] - ry), slice(rx, image.shape[1] - rx))
    np.testing.assert_array_equal(dil[inner], ~ero_of_complement[inner])


@given(case=machine_and_binary_image(max_pes=64), footprint=footprints(max_size=5))
def test_opening_is_anti_extensive_and_idempotent(case, footprint):
    pes, image = case
    opened = morphology.opening(image, footprint, pes=pes)
    assert not (opened & ~image).any()
    np.testing.assert_array_equal(morphology.opening(opened, footprint, pes=pes), opened)


@given(data=st.data(), footprint=footprints(max_size=5))
def test_closing_is_extensive_and_idempotent_on_images_with_a_clear_margin(data, footprint):
    from tests.strategies import margined_binary_images

    fp = as_footprint(footprint)
    image = data.draw(margined_binary_images(margin=2 * max(fp.radius), max_cols=48))
    pes = data.draw(machine_sizes(min_pes=64, max_pes=128))
    closed = morphology.closing(image, fp, pes=pes)
    assert not (image & ~closed).any()
    np.testing.assert_array_equal(morphology.closing(closed, fp, pes=pes), closed)


@pytest.mark.parametrize("spec", ["square:5", "diamond:2", "octagon:1,1", "cross:5",
                                  "line:7,45", "rectangle:3,7"])
@given(case=machine_and_binary_image(max_pes=64))
def test_a_decomposed_footprint_gives_the_same_result_as_the_whole_one(spec, case):
    pes, image = case
    fp = as_footprint(spec)
    assert fp.decomposition is not None
    whole = as_footprint(fp.array)  # as an array it runs as a union of translates
    whole.decomposition = None
    for op in ("erode", "dilate"):
        np.testing.assert_array_equal(getattr(morphology, op)(image, fp, pes=pes),
                                      getattr(morphology, op)(image, whole, pes=pes))
