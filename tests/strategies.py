"""All Hypothesis strategies of the suite, with their size limits named in one place.

Each area keeps its strategies in its own section below.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

# --- size limits ----------------------------------------------------------------------
MIN_PES = 8
MAX_PES = 1024
MAX_ROWS = 48


# --- machine and images (foundation) ---------------------------------------------------
@st.composite
def machine_sizes(draw, min_pes: int = MIN_PES, max_pes: int = MAX_PES) -> int:
    """A PE count: a multiple of 8 from min_pes to max_pes, biased to small machines."""
    return draw(st.sampled_from([p for p in (8, 16, 24, 64, 72, 128, 200, 256, 512, 1024)
                                 if min_pes <= p <= max_pes]))


@st.composite
def binary_images(draw, max_rows: int = MAX_ROWS, max_cols: int = 1024, min_rows: int = 1,
                  min_cols: int = 1):
    rows = draw(st.integers(min_rows, max_rows))
    cols = draw(st.integers(min_cols, max_cols))
    density = draw(st.sampled_from([0.1, 0.5, 0.9]))
    seed = draw(st.integers(0, 2**32 - 1))
    return np.random.default_rng(seed).random((rows, cols)) < density


@st.composite
def grey_images(draw, max_rows: int = MAX_ROWS, max_cols: int = 1024, min_rows: int = 1,
                min_cols: int = 1):
    rows = draw(st.integers(min_rows, max_rows))
    cols = draw(st.integers(min_cols, max_cols))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 256, (rows, cols), dtype=np.uint8)
    # sometimes push values to the extremes, where saturation bugs live
    if draw(st.booleans()):
        img[rng.random((rows, cols)) < 0.2] = 255
        img[rng.random((rows, cols)) < 0.2] = 0
    return img


# --- morphology -------------------------------------------------------------------------


# --- pebble_pond ------------------------------------------------------------------------
#: Size limits of the Pebble_Pond strategies.
POND_MAX_ROWS = 40
POND_MAX_COLS = 72
POND_MAX_POINTS = 12
POND_METRICS = ("octagonal", "octagonal-cross-first", "chessboard", "city-block")


def pond_metrics():
    """One of the four wave schedules."""
    return st.sampled_from(POND_METRICS)


@st.composite
def pond_point_sets(draw, max_rows: int = POND_MAX_ROWS, max_cols: int = POND_MAX_COLS,
                    min_points: int = 0, max_points: int = POND_MAX_POINTS):
    """(points, shape): distinct (x, y) sources in a random image shape, often on the border.

    Returns an (n, 2) int64 array in random (not line-scan) order and (rows, cols).
    """
    rows = draw(st.integers(1, max_rows))
    cols = draw(st.integers(1, max_cols))
    n = draw(st.integers(min_points, min(max_points, rows * cols)))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    flat = rng.choice(rows * cols, size=n, replace=False)
    xy = np.stack([flat % cols, flat // cols], axis=1).astype(np.int64)
    if n and draw(st.booleans()):
        # push some sources onto the border, where clipping bugs live
        k = rng.integers(0, n, size=max(1, n // 3))
        side = rng.integers(0, 4, size=len(k))
        for idx, s_ in zip(k, side):
            if s_ == 0:
                xy[idx, 0] = 0
            elif s_ == 1:
                xy[idx, 0] = cols - 1
            elif s_ == 2:
                xy[idx, 1] = 0
            else:
                xy[idx, 1] = rows - 1
        _, first = np.unique(xy[:, 1] * cols + xy[:, 0], return_index=True)
        xy = xy[np.sort(first)]
    return xy, (rows, cols)


# --- mrm ----------------------------------------------------------------------------------


# --- classifier ---------------------------------------------------------------------------
