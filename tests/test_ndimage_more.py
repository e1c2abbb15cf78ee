"""binary_fill_holes and morphological_laplace on the array equal SciPy's, at the borders
too (holes touching the edge are not holes; widths around the PE count; one row)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage as ndi

from host import morphology as hm
from host.errors import UserError

PES = 8


@st.composite
def _binary(draw):
    rows = draw(st.integers(1, 9))
    cols = draw(st.sampled_from([1, 2, PES - 1, PES, PES + 1, 2 * PES + 1]))
    seed = draw(st.integers(0, 2**32 - 1))
    density = draw(st.sampled_from([0.3, 0.6, 0.85]))
    return np.random.default_rng(seed).random((rows, cols)) < density


@st.composite
def _structures(draw):
    kind = draw(st.sampled_from(["default", "square", "random"]))
    if kind == "default":
        return None
    if kind == "square":
        return np.ones((3, 3), bool)
    seed = draw(st.integers(0, 2**32 - 1))
    s = np.random.default_rng(seed).random((3, 3)) < 0.5
    s[1, 1] = True
    return s


@given(_binary(), _structures())
def test_fill_holes_equals_scipy(img, structure):
    want = ndi.binary_fill_holes(img, structure)
    got, stats = hm.binary_fill_holes(img, structure, pes=PES, return_stats=True)
    assert np.array_equal(got, want)
    assert stats["cycles"] > 0


def test_fill_holes_a_hole_touching_the_edge_is_not_filled_and_output_is_written():
    img = np.ones((4, 5), bool)
    img[1, 1] = False          # a hole
    img[0, 3] = False          # open to the outside
    out = np.zeros_like(img)
    hm.binary_fill_holes(img, output=out, pes=PES)
    assert out[1, 1] and not out[0, 3]
    assert np.array_equal(out, ndi.binary_fill_holes(img))


@st.composite
def _grey(draw):
    rows = draw(st.integers(1, 7))
    cols = draw(st.sampled_from([1, 3, PES - 1, PES, PES + 1, 2 * PES + 1]))
    seed = draw(st.integers(0, 2**32 - 1))
    dtype = draw(st.sampled_from([np.uint8, np.int16, np.float64]))
    return np.random.default_rng(seed).integers(0, 200, (rows, cols)).astype(dtype)


@given(_grey(), st.sampled_from([(1, 3), (3, 3), (3, 1), (2, 2)]),
       st.sampled_from(["reflect", "nearest", "mirror", "wrap", "constant"]),
       st.integers(0, 255))
def test_laplace_equals_scipy(img, size, mode, cval):
    want = ndi.morphological_laplace(img, size=size, mode=mode, cval=cval)
    got = hm.morphological_laplace(img, size=size, mode=mode, cval=cval, pes=PES)
    assert got.dtype == want.dtype
    assert np.array_equal(got, want)


def test_laplace_into_an_output_of_another_type():
    img = np.random.default_rng(5).integers(0, 256, (5, 9)).astype(np.uint8)
    want = np.empty(img.shape, np.float64)
    ndi.morphological_laplace(img, size=3, output=want)
    got = np.empty(img.shape, np.float64)
    hm.morphological_laplace(img, size=3, output=got, pes=PES)
    assert np.array_equal(got, want)


def test_a_volume_is_refused_by_name():
    with pytest.raises(UserError, match="binary_fill_holes"):
        hm.binary_fill_holes(np.ones((2, 3, 3), bool), pes=PES)
