"""Hypothesis strategies for grey morphology with non-flat structures (host.morphology.nonflat)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

#: SciPy's grey modes the drop-in takes
MODES = ("reflect", "mirror", "nearest", "wrap", "constant", "grid-constant", "grid-mirror",
         "grid-wrap")
#: image types and the value ranges drawn for them (small spans, so the sums fit)
DTYPES = {"bool": (0, 1), "uint8": (0, 255), "int8": (-128, 127), "int16": (-300, 300),
          "uint16": (0, 600), "int32": (-1000, 1000), "int64": (-50, 50),
          "float32": (-40, 40), "float64": (-200, 200)}


@st.composite
def widths(draw, pes: int) -> int:
    """An image width: 1, or around ``pes`` (one strip, its edge, two or three strips)."""
    return draw(st.sampled_from([1, 2, pes - 1, pes, pes + 1, 2 * pes + 3]))


@st.composite
def nonflat_images(draw, pes: int, max_rows: int = 6) -> np.ndarray:
    """An image of one of :data:`DTYPES`: random values, or single pixels on a constant
    background (at a corner or an edge), one row or one column tall/wide at times."""
    name = draw(st.sampled_from(sorted(DTYPES)))
    lo, hi = DTYPES[name]
    if name in ("uint8", "int8", "uint16") and draw(st.booleans()):
        # values near the type's ends, so SciPy's sums wrap around
        lo, hi = (lo, lo + 3) if draw(st.booleans()) else (hi - 3, hi)
    rows = draw(st.sampled_from([1, 2, 3, max_rows]))
    cols = draw(widths(pes))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if draw(st.booleans()):
        img = rng.integers(lo, hi + 1, (rows, cols))
    else:
        img = np.full((rows, cols), lo)
        y = draw(st.sampled_from([0, rows - 1]))
        x = draw(st.sampled_from([0, cols - 1, cols // 2]))
        img[y, x] = hi
    if name.startswith("float") and draw(st.booleans()):
        return (img / 2).astype(name)          # halves: exact after scaling by 2
    return img.astype(name)


@st.composite
def structures(draw, max_cols: int = 5) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
    """(footprint, structure, origin): shapes up to 4 x ``max_cols`` (even sides too),
    footprints with holes or one-sided, integer or half-integer or bool structures, any
    valid origin."""
    shape = (draw(st.integers(1, 4)), draw(st.integers(1, max_cols)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["full", "holes", "one-sided"]))
    fp = np.ones(shape, bool) if kind == "full" else rng.random(shape) < 0.6
    if kind == "one-sided":
        fp[:, : shape[1] // 2 + 1] = False
    if not fp.any():
        fp[-1, -1] = True
    skind = draw(st.sampled_from(["int", "half", "bool"]))
    if skind == "bool":
        s = rng.random(shape) < 0.5
    else:
        s = rng.integers(-4, 5, shape).astype(np.float64)
        if skind == "half":
            s = s / 2
    if not np.asarray(s).any():
        s = np.ones(shape, s.dtype)
    origin = tuple(draw(st.integers(-(n // 2), (n - 1) // 2)) for n in shape)
    return fp, s, origin
