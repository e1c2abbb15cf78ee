"""Grey-level erosion and dilation by flat footprints on the emulated machine equal
scipy.ndimage.grey_erosion / grey_dilation with its default 'reflect' border."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host import morphology, reference
from host.morphology import generator as morphgen
from host.morphology.footprints import as_footprint
from tests.strategies import grey_footprints, grey_images, machine_sizes


@pytest.mark.parametrize("op", ["grey_erode", "grey_dilate"])
@given(pes=machine_sizes(max_pes=128), data=st.data(), footprint=grey_footprints())
def test_grey_operation_equals_scipy_with_reflect_borders(op, pes, data, footprint):
    image = data.draw(grey_images(max_rows=10, max_cols=pes - 2))
    out, stats = getattr(morphology, op)(image, footprint, pes=pes, return_stats=True)
    assert out.dtype == np.uint8
    np.testing.assert_array_equal(out, getattr(reference, op)(image, footprint))
    constant, per_row = stats["cycles_formula"]
    fp = as_footprint(footprint)
    # footprints whose reflected border changes nothing run unpadded, the others on the
    # image extended by the footprint's radius, which the program does first
    padded = not morphgen.ignores_reflected_border(fp)
    rows = image.shape[0] + (2 * fp.radius[0] if padded else 0)
    assert stats["cycles"] == (stats["runs"] * (constant + 1 + per_row * rows)
                               + stats.get("extension_cycles", 0))
    assert padded == ("extension_cycles" in stats)


@pytest.mark.parametrize("op", ["grey_erode", "grey_dilate"])
@pytest.mark.parametrize("footprint", ["disk:3", "line:7,30", "cross:5", "square:5"])
def test_larger_flat_footprints_equal_scipy(op, footprint):
    image = np.random.default_rng(5).integers(0, 256, (9, 40), dtype=np.uint8)
    np.testing.assert_array_equal(getattr(morphology, op)(image, footprint, pes=64),
                                  getattr(reference, op)(image, footprint))


def test_one_3x3_square_step_is_four_compare_and_select_passes_of_43_cycles_a_row():
    image = np.zeros((20, 30), np.uint8)
    _, stats = morphology.grey_erode(image, "square:3", pes=32, return_stats=True)
    assert stats["cycles_formula"][1] == 4 * 43


def test_a_512_wide_image_fits_512_pes_for_symmetric_footprints():
    image = np.random.default_rng(9).integers(0, 256, (4, 512), dtype=np.uint8)
    for fp in ("square:3", "diamond:2"):
        out, stats = morphology.grey_erode(image, fp, pes=512, return_stats=True)
        np.testing.assert_array_equal(out, reference.grey_erode(image, fp))
        assert stats["strips"] == 1


def test_grey_images_wider_than_the_machine_run_in_strips():
    image = np.random.default_rng(2).integers(0, 256, (6, 100), dtype=np.uint8)
    out, stats = morphology.grey_dilate(image, "square:3", pes=32, return_stats=True)
    np.testing.assert_array_equal(out, reference.grey_dilate(image, "square:3"))
    assert stats["strips"] > 1


def test_grey_erosion_and_dilation_are_dual_under_negation():
    image = np.random.default_rng(3).integers(0, 256, (8, 20), dtype=np.uint8)
    fp = np.array([[0, 1, 1], [1, 1, 0], [0, 0, 0]], bool)
    ero = morphology.grey_erode(image, fp, pes=32)
    dil = morphology.grey_dilate(255 - image, fp[::-1, ::-1], pes=32)
    np.testing.assert_array_equal(ero, 255 - dil)
