"""Wave schedules: which structuring element each step dilates by, and the closed forms.

A schedule is a periodic sequence of 3x3-or-larger lattice elements, each symmetric about
its centre.  After t steps a wave is the digital Minkowski sum E_1 + ... + E_t; in the plane
the lattice points of a Minkowski sum of lattice polygons are the sums of their lattice
points, so the wave is the set of lattice points v with ``|<u, v>| <= H_t(u)`` for the
normals u of all the elements' edges, where ``H_t(u)`` adds up the elements' support
values ``max_e <u, e>``.  That gives the reach step ``tau`` and the meeting step (the waves
of sources v apart overlap once v lies in the doubled wave) in closed form, for any
schedule.  The simulation (``host.pebble_pond.waves``) and the array agree (tested); the
array runs the squares and crosses on the image's lattice and the 16-gon on lattices 2 and 4
times finer (:data:`FINE_METRICS`).

Elements: ``square`` (3x3), ``cross`` (3x3 plus-shape), and the segments ``h`` (x +- 1),
``v`` (y +- 1), ``d`` (+-(1, 1)), ``a`` (+-(1, -1)) and the knight segments ``k1`` +-(2, 1),
``k2`` +-(1, 2), ``k3`` +-(2, -1), ``k4`` +-(1, -2) (5 x 3 and 3 x 5 neighbourhoods).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from host.errors import UserError

#: Element name -> its offsets (dx, dy), the centre first.
ELEMENTS: dict[str, tuple[tuple[int, int], ...]] = {
    "square": tuple((x, y) for y in (-1, 0, 1) for x in (-1, 0, 1)),
    "cross": ((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)),
    "h": ((0, 0), (-1, 0), (1, 0)),
    "v": ((0, 0), (0, -1), (0, 1)),
    "d": ((0, 0), (-1, -1), (1, 1)),
    "a": ((0, 0), (1, -1), (-1, 1)),
    "k1": ((0, 0), (2, 1), (-2, -1)),
    "k2": ((0, 0), (1, 2), (-1, -2)),
    "k3": ((0, 0), (2, -1), (-2, 1)),
    "k4": ((0, 0), (1, -2), (-1, 2)),
}
#: The edge normals of every element and of their sums (one of each +- pair).
NORMALS = np.array([(1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)],
                   dtype=np.int64)

#: Metric name -> the period of its schedule (the element of step t is period[(t-1) % P]).
PATTERNS: dict[str, tuple[str, ...]] = {
    "octagonal": ("square", "cross"),
    "octagonal-cross-first": ("cross", "square"),
    "chessboard": ("square",),
    "city-block": ("cross",),
    "octagonal-2of5": ("cross", "square", "cross", "square", "cross"),
    "octagonal-5of12": ("cross", "square", "cross", "square", "cross", "square", "cross",
                        "cross", "square", "cross", "square", "cross"),
    "hexadecagonal": ("h", "v", "h", "v", "h", "v", "d", "a", "d", "a", "k1", "k2", "k3", "k4"),
    "segments-octagonal": ("h", "v", "d", "a", "h", "v"),
}


#: The schedules of squares and crosses: the array runs them on the image's own lattice.
ARRAY_METRICS = ("octagonal", "octagonal-cross-first", "chessboard", "city-block",
                 "octagonal-2of5", "octagonal-5of12")

#: Metrics whose waves spread on a lattice finer than the image's: name -> (schedule,
#: scale).  Source (x, y) sits at ``scale * (x, y)``; for an even scale the midpoint of two
#: sources is a lattice point, where the #-wave count is taken.  The array runs them with
#: segment elements (a wave plane of the fine lattice plus a margin of :data:`MARGIN`).
FINE_METRICS: dict[str, tuple[str, int]] = {
    "hexadecagonal-x2": ("hexadecagonal", 2),
    "hexadecagonal-x4": ("hexadecagonal", 4),
}

#: Pixels of margin around a fine lattice on the array: a wave of segment elements clipped
#: to a rectangle with this margin equals the closed-form ball inside the image (tested;
#: the 16-gon's knight moves need 3, the segment octagon 1).
MARGIN = 3

#: The code of each element in the array program's pattern table (PAT).
ELEMENT_CODES = {"cross": 0, "square": 1, "h": 2, "v": 3, "d": 4, "a": 5,
                 "k1": 6, "k2": 7, "k3": 8, "k4": 9}


def lattice_of(metric: str) -> tuple[str, int]:
    """The schedule a metric's waves follow and the lattice scale they spread on.

    >>> lattice_of("octagonal"), lattice_of("hexadecagonal-x4")
    (('octagonal', 1), ('hexadecagonal', 4))
    """
    return FINE_METRICS.get(metric, (metric, 1))


def fine_shape(shape, scale: int, margin: int = 0) -> tuple[int, int]:
    """The shape of the fine lattice holding every ``scale * (x, y)`` of a ``shape`` image,
    with ``margin`` pixels all round.

    >>> fine_shape((3, 5), 4, 3)
    (15, 23)
    """
    rows, cols = shape
    return (scale * (rows - 1) + 1 + 2 * margin, scale * (cols - 1) + 1 + 2 * margin)


def support(element: str) -> np.ndarray:
    """``max_e <u, e>`` over the element's offsets, for each u of :data:`NORMALS`.

    >>> support("square").tolist()
    [1, 1, 2, 2, 3, 3, 3, 3]
    """
    off = np.array(ELEMENTS[element], dtype=np.int64)
    return (off @ NORMALS.T).max(axis=0)


@lru_cache(maxsize=32)
def _cumulative(metric: str, steps: int) -> np.ndarray:
    pat = PATTERNS[metric]
    h = np.stack([support(e) for e in pat])
    reps = -(-steps // len(pat))
    per = np.tile(h, (reps, 1))[:steps]
    return np.vstack([np.zeros((1, len(NORMALS)), dtype=np.int64), np.cumsum(per, axis=0)])


def element_of_step(metric: str, t: int) -> str:
    """The element step t (from 1) dilates by.

    >>> [element_of_step("octagonal", t) for t in (1, 2, 3)]
    ['square', 'cross', 'square']
    """
    pat = PATTERNS[metric]
    return pat[(t - 1) % len(pat)]


def _steps_for(dx, dy, metric: str, scale: int):
    dx = np.asarray(dx, dtype=np.int64)
    dy = np.asarray(dy, dtype=np.int64)
    top = int(np.max(np.abs(dx)) + np.max(np.abs(dy))) if dx.size else 0
    # the slowest direction grows by at least 1 per period
    steps = (top // scale + 2) * len(PATTERNS[metric]) + 2
    cum = _cumulative(metric, steps)
    out = np.zeros(np.broadcast(dx, dy).shape, dtype=np.int64)
    for k, (ux, uy) in enumerate(NORMALS):
        out = np.maximum(out, np.searchsorted(scale * cum[:, k], np.abs(ux * dx + uy * dy)))
    return out


def schedule_tau(dx, dy, metric: str):
    """The step at which a wave of ``metric`` first covers offset (dx, dy) (elementwise).

    >>> int(schedule_tau(3, 1, "octagonal")), int(schedule_tau(3, 1, "hexadecagonal"))
    (3, 5)
    """
    return _steps_for(dx, dy, metric, 1)


def schedule_meeting_step(dx, dy, metric: str):
    """The first step at which the waves of two sources (dx, dy) apart overlap.

    >>> int(schedule_meeting_step(0, 17, "octagonal"))
    9
    """
    return _steps_for(dx, dy, metric, 2)


def fine_lattice_gabriel_graphs(points, shape=None, *, metric: str = "hexadecagonal",
                                scale: int = 4, k_max: int = 2) -> dict[int, set]:
    """GG(0..k_max) of waves spreading on a lattice ``scale`` times finer than the image's.

    The sources sit at ``scale * (x, y)``; a step of ``metric`` then grows a wave by about
    1 / scale of an image pixel, and for an even scale the midpoint of two sources is a
    lattice point, so the #-wave count is taken at the exact midpoint.  The same as
    :func:`host.pebble_pond.gabriel_graph` of
    ``reference_messages(scale * points, (scale * rows, scale * cols), metric=metric)``
    for the array's schedules, and of the messages of the fine-lattice metrics
    (:data:`FINE_METRICS`, which the array runs) for the 16-gon (tested); any other
    schedule and scale from host closed forms.

    >>> sorted(fine_lattice_gabriel_graphs([(0, 0), (4, 0), (2, 1)], (3, 5))[0])
    [(0, 2), (1, 2)]
    """
    from host.pebble_pond.reference import as_points

    if int(scale) < 1:
        raise UserError(f"the lattice scale must be 1 or more, not {scale}")
    xy, _ = as_points(points, shape)
    big = xy * int(scale)
    ii, jj = np.triu_indices(len(xy), 1)
    t = schedule_meeting_step(big[jj, 0] - big[ii, 0], big[jj, 1] - big[ii, 1], metric)
    mid = (big[ii] + big[jj]) // 2
    waves = np.zeros(len(ii), dtype=np.int64)
    chunk = max(1, 2_000_000 // max(len(xy), 1))
    for lo in range(0, len(ii), chunk):
        sl = slice(lo, lo + chunk)
        reach = schedule_tau(mid[sl, None, 0] - big[None, :, 0],
                             mid[sl, None, 1] - big[None, :, 1], metric)
        cov = reach <= (t[sl, None] - 1)
        rows = np.arange(len(cov))
        cov[rows, ii[sl]] = False
        cov[rows, jj[sl]] = False
        waves[sl] = cov.sum(axis=1)
    return {k: {(int(a), int(b)) for a, b, w in zip(ii, jj, waves) if w <= k}
            for k in range(k_max + 1)}
