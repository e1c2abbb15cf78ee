"""Explicit wave simulation with SciPy dilations: the second oracle, and the frames.

Each source's wave is its own boolean plane; step t dilates every plane by the t-th
structuring element of the schedule (3x3 square or 3x3 cross), clipped to the image
(``scipy.ndimage.binary_dilation`` with ``border_value=0``), exactly as the array does.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from scipy import ndimage

from host.pebble_pond.reference import as_points, check_metric, schedule, tau

SQUARE = np.ones((3, 3), dtype=bool)
CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


def footprint(kind: str) -> np.ndarray:
    """The 3x3 structuring element ``"square"`` or ``"cross"``.

    >>> footprint("cross").astype(int).tolist()
    [[0, 1, 0], [1, 1, 1], [0, 1, 0]]
    """
    return {"square": SQUARE, "cross": CROSS}[kind]


def simulate_waves(points, shape=None, *, metric: str = "octagonal",
                   steps: int = 1) -> Iterator[tuple[int, np.ndarray]]:
    """Spread one wave per source by dilation and yield ``(t, waves)`` for t = 0..steps.

    ``waves`` is an (n, rows, cols) boolean array, plane k the wave of source k (line-scan
    order); at t = 0 each plane holds only its source.  The array is reused between steps:
    copy it to keep it.

    >>> [int(w.sum()) for _, w in simulate_waves([(1, 1)], (3, 3), steps=2)]
    [1, 9, 9]
    """
    check_metric(metric)
    xy, (rows, cols) = as_points(points, shape)
    waves = np.zeros((len(xy), rows, cols), dtype=bool)
    waves[np.arange(len(xy)), xy[:, 1], xy[:, 0]] = True
    yield 0, waves
    for t, kind in enumerate(schedule(metric, steps), start=1):
        fp = footprint(kind)
        for k in range(len(xy)):
            waves[k] = ndimage.binary_dilation(waves[k], structure=fp, border_value=0)
        yield t, waves


def arrival_steps(points, shape=None, *, metric: str = "octagonal") -> np.ndarray:
    """(n, rows, cols) int array: the step at which each source's wave reaches each pixel.

    From the closed form ``tau`` (no simulation); the simulation agrees (tested).

    >>> arrival_steps([(1, 0)], (1, 3)).tolist()
    [[[1, 0, 1]]]
    """
    xy, (rows, cols) = as_points(points, shape)
    yy, xx = np.mgrid[0:rows, 0:cols]
    return np.stack([tau(xx - x, yy - y, metric) for x, y in xy]) if len(xy) else \
        np.zeros((0, rows, cols), dtype=np.int64)
