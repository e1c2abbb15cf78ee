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


# --- mrm ----------------------------------------------------------------------------------


# --- classifier ---------------------------------------------------------------------------
