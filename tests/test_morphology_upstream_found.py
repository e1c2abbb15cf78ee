"""Regression tests for what SciPy's own test_morphology.py found when routed to the array
(``ais5000 verify --upstream``): top-hats in the input's dtype, grey images of any real
dtype, the metric SciPy reads byte by byte, non-integer iterations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage as ndi

from host import morphology
from host.errors import UserError

IMAGE = np.array([[3, 2, 5, 1, 4], [7, 6, 9, 3, 5], [5, 8, 3, 7, 1]], dtype=np.int64)
FOOT = np.array([[1, 0, 1], [1, 1, 0]])


@pytest.mark.parametrize("name", ["white_tophat", "black_tophat", "morphological_gradient"])
def test_differences_are_taken_in_the_input_dtype_like_scipy(name):
    # the opening exceeds the image here (an even footprint without its origin): SciPy's
    # int64 difference is negative, a uint8 one wrapped to 254
    got = getattr(morphology, name)(IMAGE, footprint=FOOT, pes=8)
    want = getattr(ndi, name)(IMAGE, footprint=FOOT)
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)


def test_white_tophat_into_an_output_array():
    out1, out2 = np.zeros_like(IMAGE), np.zeros_like(IMAGE)
    morphology.white_tophat(IMAGE, footprint=FOOT, output=out1, pes=8)
    ndi.white_tophat(IMAGE, footprint=FOOT, output=out2)
    np.testing.assert_array_equal(out1, out2)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.int16, np.int64, bool])
@pytest.mark.parametrize("mode", ["reflect", "constant"])
def test_grey_operations_on_other_dtypes_equal_scipy(dtype, mode):
    rng = np.random.default_rng()
    img = (rng.normal(size=(5, 11)) * 100).astype(dtype)
    for name in ("grey_erosion", "grey_dilation", "grey_opening", "grey_closing"):
        got = getattr(morphology, name)(img, size=(2, 3), mode=mode, cval=-3, pes=8) \
            if dtype is not bool else getattr(morphology, name)(img, size=3, mode=mode, pes=8)
        want = getattr(ndi, name)(img, size=(2, 3), mode=mode, cval=-3) \
            if dtype is not bool else getattr(ndi, name)(img, size=3, mode=mode)
        assert got.dtype == want.dtype
        np.testing.assert_array_equal(got, want)


def test_more_than_256_grey_values_are_refused():
    img = np.arange(300, dtype=np.int32).reshape(10, 30)
    with pytest.raises(UserError, match="256"):
        morphology.grey_erosion(img, size=3, pes=8)


def test_a_float_metric_is_read_as_scipy_reads_it():
    img = np.ones((5, 5), bool)
    img[2, 2] = False
    # SciPy reads the metric's raw bytes: a float 1.0 has four zero bytes first
    np.testing.assert_array_equal(
        morphology.distance_transform_cdt(img, metric=np.ones((3, 3)), pes=8),
        ndi.distance_transform_cdt(img, metric=np.ones((3, 3))))
    # a byte-wide metric means what it says
    np.testing.assert_array_equal(
        morphology.distance_transform_cdt(img, metric=np.ones((3, 3), np.uint8), pes=8),
        ndi.distance_transform_cdt(img, metric=np.ones((3, 3), np.uint8)))


@pytest.mark.parametrize("iterations", [2.0, True, "2"])
def test_non_integer_iterations_are_refused(iterations):
    with pytest.raises(UserError, match="iterations"):
        morphology.binary_erosion(np.ones((3, 3), bool), iterations=iterations, pes=8)


def test_a_strip_without_background_is_refused_not_run_for_ever():
    # found by batching verify's distance cases: a 64-PE strip of ones never emptied
    img = np.ones((3, 200), bool)
    img[1, 0] = False
    # 200 columns on 64 PEs now run in one session of 4 subsections: exact, no strips
    np.testing.assert_array_equal(morphology.distance_transform_cdt(img, "chessboard", pes=64),
                                  ndi.distance_transform_cdt(img, "chessboard"))
    wide = np.ones((3, 600), bool)  # 75 subsections of 8 PEs: too many, so host strips
    wide[1, 0] = False
    with pytest.raises(UserError, match="too wide for exact strips"):
        morphology.distance_transform_cdt(wide, "chessboard", pes=8)
    np.testing.assert_array_equal(morphology.distance_transform_cdt(img, pes=256),
                                  ndi.distance_transform_cdt(img))


def test_an_oscillating_until_stable_erosion_is_refused_by_cycle_detection():
    # found by verify --cases 10000: the old cap (as many iterations as pixels) refused a
    # case that still settles; now only a return to an earlier image is refused
    img = np.zeros((1, 8), bool)
    img[0, ::2] = True
    with pytest.raises(UserError, match="oscillates"):
        morphology.binary_erosion(img, [[1, 0, 1]], iterations=-1, border_value=1, pes=8)
    np.testing.assert_array_equal(
        morphology.binary_dilation(img, [[1, 0, 1]], iterations=-1, border_value=1, pes=8),
        ndi.binary_dilation(img, [[1, 0, 1]], iterations=-1, border_value=1,
                            brute_force=True))
