"""Explicit wave simulation with SciPy dilations: the second oracle, and the frames.

Each source's wave is its own boolean plane; step t dilates every plane by the t-th
structuring element of the schedule (3x3 square or 3x3 cross, or a segment), clipped to the
image (``scipy.ndimage.binary_dilation`` with ``border_value=0``), exactly as the array does
(a fine-lattice metric on its lattice with the margin, read at the image's pixels).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from scipy import ndimage

from host.pebble_pond.reference import as_points, check_metric, schedule, tau

SQUARE = np.ones((3, 3), dtype=bool)
CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


def footprint(kind: str) -> np.ndarray:
    """The structuring element ``"square"`` or ``"cross"`` (3x3), or a segment element of
    ``host.pebble_pond.schedules.ELEMENTS`` (5x5, centred).

    >>> footprint("cross").astype(int).tolist()
    [[0, 1, 0], [1, 1, 1], [0, 1, 0]]
    >>> np.argwhere(footprint("k1")).tolist()
    [[1, 0], [2, 2], [3, 4]]
    """
    if kind in ("square", "cross"):
        return {"square": SQUARE, "cross": CROSS}[kind]
    from host.pebble_pond.schedules import ELEMENTS

    fp = np.zeros((5, 5), dtype=bool)
    for dx, dy in ELEMENTS[kind]:
        fp[2 + dy, 2 + dx] = True
    return fp


def simulate_waves(points, shape=None, *, metric: str = "octagonal",
                   steps: int = 1) -> Iterator[tuple[int, np.ndarray]]:
    """Spread one wave per source by dilation and yield ``(t, waves)`` for t = 0..steps.

    ``waves`` is an (n, rows, cols) boolean array, plane k the wave of source k (line-scan
    order); at t = 0 each plane holds only its source.  The array is reused between steps:
    copy it to keep it.

    >>> [int(w.sum()) for _, w in simulate_waves([(1, 1)], (3, 3), steps=2)]
    [1, 9, 9]
    """
    from host.pebble_pond.schedules import MARGIN, fine_shape, lattice_of

    check_metric(metric)
    xy, (rows, cols) = as_points(points, shape)
    scale = lattice_of(metric)[1]
    if scale > 1:  # on the fine lattice with its margin, read at the image's pixels
        fine = np.zeros((len(xy), *fine_shape((rows, cols), scale, MARGIN)), dtype=bool)
        fine[np.arange(len(xy)), scale * xy[:, 1] + MARGIN, scale * xy[:, 0] + MARGIN] = True
        cut = (slice(None), slice(MARGIN, None, scale), slice(MARGIN, None, scale))
        yield 0, fine[cut][:, :rows, :cols].copy()
        for t, kind in enumerate(schedule(metric, steps), start=1):
            fp = footprint(kind)
            for k in range(len(xy)):
                fine[k] = ndimage.binary_dilation(fine[k], structure=fp, border_value=0)
            yield t, fine[cut][:, :rows, :cols].copy()
        return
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
