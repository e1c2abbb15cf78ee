"""Hypothesis strategies for the blocked-layout grey programs (host.grey_blocked)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

#: PE counts the blocked properties draw: 1 group (both neighbours are the edge), 2, 3, 8.
BLOCKED_PES = (8, 16, 24, 64)


def border_widths(groups: int, slices: int) -> list[int]:
    """The widths where the blocked layout changes: 1, 7, 8, 9 and groups * S - 1, groups * S,
    groups * S + 1 for the given slice count (those that fit 16 slices)."""
    g_s = groups * slices
    return [w for w in (1, 7, 8, 9, g_s - 1, g_s, g_s + 1) if 1 <= w <= 16 * groups]


@st.composite
def blocked_cases(draw, max_rows: int = 12):
    """An 8-bit image, a PE count and an ``unroll`` for the blocked programs: a width at a
    border of the layout (or any width up to 16 slices), rows from 1 up (sometimes enough
    for several passes of the block loop with a small ``unroll``), random bytes or bytes
    pushed to 0 and 255, or one constant."""
    pes = draw(st.sampled_from(BLOCKED_PES))
    groups = pes // 8
    slices = draw(st.integers(1, 16))
    cols = draw(st.one_of(st.sampled_from(border_widths(groups, slices)),
                          st.integers(1, 16 * groups)))
    rows = draw(st.one_of(st.integers(1, max_rows), st.integers(1, 60)))
    unroll = draw(st.one_of(st.just(16), st.integers(1, 18)))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    kind = draw(st.sampled_from(["random", "extremes", "constant"]))
    if kind == "constant":
        image = np.full((rows, cols), draw(st.sampled_from([0, 1, 254, 255])), np.uint8)
    else:
        image = rng.integers(0, 256, (rows, cols), dtype=np.uint8)
        if kind == "extremes":
            image[rng.random((rows, cols)) < 0.3] = 255
            image[rng.random((rows, cols)) < 0.3] = 0
    return image, pes, unroll
