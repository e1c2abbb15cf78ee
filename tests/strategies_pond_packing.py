"""Hypothesis strategies for Pebble_Pond on many images at once (host.pebble_pond.packing)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from host.pebble_pond.array import METRIC_CODES
from host.pebble_pond.packing import pack_width

#: Every schedule the array program runs.
ARRAY_METRICS = tuple(METRIC_CODES)


def array_metrics():
    """One of the schedules the array runs (the periodic ones included)."""
    return st.sampled_from(ARRAY_METRICS)


@st.composite
def image_points(draw, shape, max_points: int = 7) -> np.ndarray:
    """Distinct (x, y) sources in ``shape``: empty, one point, on the borders (first and
    last rows and columns, where a wave touches a neighbour image's border), or random."""
    rows, cols = shape
    kind = draw(st.sampled_from(["empty", "one", "border", "random", "random"]))
    if kind == "empty":
        return np.zeros((0, 2), dtype=np.int64)
    n = 1 if kind == "one" else draw(st.integers(2, max(2, min(max_points, rows * cols))))
    n = min(n, rows * cols)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "border":
        edge = [(x, y) for y in range(rows) for x in range(cols)
                if x in (0, cols - 1) or y in (0, rows - 1)]
        pick = rng.choice(len(edge), size=min(n, len(edge)), replace=False)
        pts = [edge[k] for k in pick]
        inner = n - len(pts)
        if inner > 0:   # the rest anywhere else
            rest = [(x, y) for y in range(rows) for x in range(cols) if (x, y) not in pts]
            pts += [rest[k] for k in rng.choice(len(rest), size=inner, replace=False)]
        return np.array(pts, dtype=np.int64).reshape(-1, 2)
    flat = rng.choice(rows * cols, size=n, replace=False)
    return np.stack([flat % cols, flat // cols], axis=1).astype(np.int64)


@st.composite
def image_batches(draw, max_rows: int = 14, max_cols: int = 14, max_images: int = 6,
                  max_points: int = 7):
    """(point_sets, shape, pes): images of one shape and a machine whose width is around
    ``k * cols`` for some k (so a batch may need several packs, or just fit one)."""
    rows = draw(st.integers(1, max_rows))
    cols = draw(st.integers(1, max_cols))
    images = draw(st.integers(1, max_images))
    sets = [draw(image_points((rows, cols), max_points)) for _ in range(images)]
    k = draw(st.integers(1, images + 1))
    width = pack_width(k, (rows, cols)) + draw(st.integers(-2, 2))
    pes = max(8, -(-max(width, cols) // 8) * 8)
    return sets, (rows, cols), pes
