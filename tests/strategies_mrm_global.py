"""Strategies for the global search of minimum representation matching: boxes of
transform space and points inside them."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st


@st.composite
def boxes_and_points(draw, space):
    """(lo, hi, points): a box inside ``space``'s window (anything from the whole window
    to a tiny box, often near a random point) and 8 points inside it, corners included."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    lo0, hi0 = space.lo, space.hi
    centre = rng.uniform(lo0, hi0)
    frac = 10.0 ** draw(st.floats(-6, 0))
    half = (hi0 - lo0) * frac * rng.uniform(0.05, 0.5, 4)
    lo = np.maximum(centre - half, lo0)
    hi = np.minimum(centre + half, hi0)
    corners = np.array([np.where(rng.random(4) < 0.5, lo, hi) for _ in range(3)])
    inner = rng.uniform(lo, hi, (5, 4))
    return lo, hi, np.vstack([corners, inner])
