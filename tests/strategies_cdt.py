"""Hypothesis strategies for the chamfer distance transform (tests/test_cdt_exact.py)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

#: small machines, so that widths around the PE count stay cheap
CDT_PES = (8, 16)


@st.composite
def cdt_cases(draw, max_rows: int = 7):
    """(image, pes): a boolean image whose width is 1, pes - 1, pes, pes + 1 or any up to
    2 pes + 3; its pixels are random (any density), all foreground, all background, or
    foreground with one background pixel on the border (a corner or an edge)."""
    pes = draw(st.sampled_from(CDT_PES))
    h = draw(st.integers(1, max_rows))
    w = draw(st.sampled_from([1, pes - 1, pes, pes + 1]) | st.integers(1, 2 * pes + 3))
    kind = draw(st.sampled_from(["random", "random", "all_fg", "all_bg", "border"]))
    if kind == "all_fg":
        img = np.ones((h, w), bool)
    elif kind == "all_bg":
        img = np.zeros((h, w), bool)
    elif kind == "border":
        img = np.ones((h, w), bool)
        side = draw(st.sampled_from(["top", "bottom", "left", "right"]))
        if side in ("top", "bottom"):
            r, c = (0 if side == "top" else h - 1), draw(st.integers(0, w - 1))
        else:
            r, c = draw(st.integers(0, h - 1)), (0 if side == "left" else w - 1)
        img[r, c] = False
    else:
        density = draw(st.floats(0.0, 1.0))
        seed = draw(st.integers(0, 2**32 - 1))
        img = np.random.default_rng(seed).random((h, w)) < density
    return img, pes


def boolean_metrics():
    """Any 3x3 boolean metric."""
    return st.integers(0, 511).map(
        lambda k: np.array([(k >> i) & 1 for i in range(9)], bool).reshape(3, 3))


def number_metrics():
    """A 3x3 metric of a wider type, which SciPy reads byte by byte: ones or random small
    values of float64, float32, int16, int32, int64, big-endian float64 or complex."""
    dtype = st.sampled_from([np.float64, np.float32, np.int16, np.int32, np.int64, ">f8",
                             np.complex128, np.uint16])

    @st.composite
    def one(draw):
        t = draw(dtype)
        if draw(st.booleans()):
            return np.ones((3, 3), t)
        vals = draw(st.lists(st.integers(0, 300), min_size=9, max_size=9))
        return np.array(vals).reshape(3, 3).astype(t)

    return one()
