"""Hypothesis strategies for the byte-mode grey programs (host.grey)."""

from __future__ import annotations

from hypothesis import strategies as st

from tests.strategies import grey_images

#: PE counts the grey properties draw (small machines, so images take several slices)
GREY_PES = (24, 32, 64, 128)


@st.composite
def grey_cases(draw, max_rows: int = 9, max_cols: int = 70):
    """An 8-bit image and a PE count for it (narrow enough for 16 slices with halos)."""
    pes = draw(st.sampled_from(GREY_PES))
    cols = min(max_cols, 16 * (pes // 8 - 2))
    image = draw(grey_images(max_rows=max_rows, max_cols=cols))
    return image, pes


@st.composite
def lookup_tables(draw):
    """A 256-entry table of bytes: random, or a simple monotone or constant one."""
    import numpy as np

    kind = draw(st.sampled_from(["random", "invert", "constant", "identity"]))
    if kind == "invert":
        return 255 - np.arange(256, dtype=np.uint8)
    if kind == "constant":
        return np.full(256, draw(st.integers(0, 255)), np.uint8)
    if kind == "identity":
        return np.arange(256, dtype=np.uint8)
    seed = draw(st.integers(0, 2**32 - 1))
    return np.random.default_rng(seed).integers(0, 256, 256, dtype=np.uint8)
