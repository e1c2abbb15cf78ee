"""Pebble_Pond straight from the definitions: brute force.

Everything here is host arithmetic on the source coordinates, with no wave simulation: the
reach step ``tau`` of each digital metric, the closed forms of the meeting step, the
midpoint, the waves count and theta.  The array program is checked against it field by
field.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from host.errors import UserError

#: The wave schedules: name -> one-line description.
METRICS = {
    "octagonal": "octagonal, square first: square, cross, square, cross, ...",
    "octagonal-cross-first": "octagonal, cross first: cross, square, cross, square, ...",
    "chessboard": "a 3x3 square every step",
    "city-block": "a 3x3 cross every step",
    "octagonal-2of5": "octagonal, 2 squares in 5 steps: cross, square, cross, square, cross, "
                      "... (closer to the Euclidean disc: square share 0.4, the regular "
                      "octagon's is 0.414)",
    "octagonal-5of12": "octagonal, 5 squares in 12 steps: cross, square, cross, square, cross, "
                       "square, cross, cross, square, cross, square, cross, ...",
    "hexadecagonal-x2": "16-gon waves (segments h, v, d, a and the knight moves) on a lattice "
                        "2 times finer than the image's: a step grows a wave by about half a "
                        "pixel; #-wave counted at the exact midpoint",
    "hexadecagonal-x4": "16-gon waves on a lattice 4 times finer than the image's: a step "
                        "grows a wave by about a quarter of a pixel (closest to the Euclidean "
                        "disc; 4 PEs a column on the array)",
}


#: The schedules with the closed forms below; the others go through
#: ``host.pebble_pond.schedules`` (the same formulas from the elements' support values).
_CLOSED_FORMS = ("octagonal", "octagonal-cross-first", "chessboard", "city-block")


@dataclass(frozen=True, order=True)
class Message:
    """One Pebble_Pond message: the waves of sources ``i < j`` first overlap at step ``t``.

    Attributes
    ----------
    t : int
        The first dilation step (counted from 1) at which the two waves overlap.
    i, j : int
        Source ids in line-scan order (sorted by (y, x)), ``i < j``.
    x, y : int
        The edge midpoint pixel, ``floor((x_i + x_j) / 2)``, ``floor((y_i + y_j) / 2)``.
    waves : int
        The 1989 report's #-wave: how many other sources' waves covered the midpoint before step t.
    theta : int
        The edge's angle to the vertical axis in whole degrees, 0..179.
    """

    t: int
    i: int
    j: int
    x: int
    y: int
    waves: int
    theta: int

    def as_dict(self) -> dict:
        """The fields as a plain dict (for JSON).

        >>> Message(2, 0, 1, 2, 0, 0, 90).as_dict()["theta"]
        90
        """
        return asdict(self)

    def __str__(self) -> str:
        return (f"t:{self.t} i:{self.i} j:{self.j} x:{self.x} y:{self.y} "
                f"#-wave:{self.waves} theta:{self.theta}")


def check_metric(metric: str) -> str:
    """Return ``metric`` if it names a schedule, else raise UserError listing them.

    >>> check_metric("octagonal")
    'octagonal'
    """
    if metric not in METRICS:
        raise UserError(f"unknown metric {metric!r}; choose one of {', '.join(METRICS)}")
    return metric


def schedule(metric: str, steps: int) -> list[str]:
    """The structuring element of steps 1..steps: a list of ``"square"`` / ``"cross"``
    (or of the segment elements of ``host.pebble_pond.schedules.ELEMENTS``; a fine-lattice
    metric's steps are those of its schedule on the fine lattice).

    >>> schedule("octagonal", 4)
    ['square', 'cross', 'square', 'cross']
    """
    check_metric(metric)
    if metric not in _CLOSED_FORMS:
        from host.pebble_pond.schedules import element_of_step, lattice_of

        return [element_of_step(lattice_of(metric)[0], t) for t in range(1, steps + 1)]
    out = []
    for t in range(1, steps + 1):
        if metric == "chessboard":
            out.append("square")
        elif metric == "city-block":
            out.append("cross")
        elif metric == "octagonal":
            out.append("square" if t % 2 == 1 else "cross")
        else:
            out.append("cross" if t % 2 == 1 else "square")
    return out


def tau(dx, dy, metric: str = "octagonal"):
    """The step at which a wave first covers the offset (dx, dy) from its source.

    Works elementwise on NumPy integer arrays.  Chessboard ``M``, city-block ``S``,
    octagonal square-first ``max(M, floor((2S+1)/3))``, cross-first ``max(M, ceil(2S/3))``
    with ``M = max(|dx|, |dy|)`` and ``S = |dx| + |dy|``.

    >>> int(tau(3, 1)), int(tau(3, 1, "city-block"))
    (3, 4)
    """
    check_metric(metric)
    if metric not in _CLOSED_FORMS:
        from host.pebble_pond.schedules import lattice_of, schedule_tau

        base, scale = lattice_of(metric)
        return schedule_tau(scale * np.asarray(dx), scale * np.asarray(dy), base)
    adx, ady = np.abs(dx), np.abs(dy)
    m = np.maximum(adx, ady)
    s = adx + ady
    if metric == "chessboard":
        return m
    if metric == "city-block":
        return s
    if metric == "octagonal":
        return np.maximum(m, (2 * s + 1) // 3)
    return np.maximum(m, -((-2 * s) // 3))


def meeting_step(dx, dy, metric: str = "octagonal"):
    """The first step at which the waves of two sources (dx, dy) apart overlap.

    Closed forms of the design note: chessboard ``ceil(M/2)``; city-block ``ceil(S/2)``;
    octagonal square-first ``max(ceil(M/2), floor((2*ceil(S/2)+1)/3))``; cross-first
    ``max(ceil(M/2), floor((2*ceil(S/2)+2)/3))``.  Elementwise on arrays.

    >>> int(meeting_step(0, 17)), int(meeting_step(4, 0))
    (9, 2)
    """
    check_metric(metric)
    if metric not in _CLOSED_FORMS:
        from host.pebble_pond.schedules import lattice_of, schedule_meeting_step

        base, scale = lattice_of(metric)
        return schedule_meeting_step(scale * np.asarray(dx), scale * np.asarray(dy), base)
    adx, ady = np.abs(dx), np.abs(dy)
    hm = -(-np.maximum(adx, ady) // 2)
    hs = -(-(adx + ady) // 2)
    if metric == "chessboard":
        return hm
    if metric == "city-block":
        return hs
    if metric == "octagonal":
        return np.maximum(hm, (2 * hs + 1) // 3)
    return np.maximum(hm, (2 * hs + 2) // 3)


def _corners(shape):
    rows, cols = int(shape[0]), int(shape[1])
    return np.array([cols - 1, cols - 1, 0]), np.array([rows - 1, 0, rows - 1])


def cover_step(shape, metric: str = "octagonal") -> int:
    """The step by which every wave covers the whole ``shape`` image, wherever its source.

    The reach step grows with a gauge of the offset, so its largest value over the image is
    at a corner of the rectangle of offsets.

    >>> cover_step((16, 24)), cover_step((16, 24), "city-block")
    (25, 38)
    """
    dx, dy = _corners(shape)
    return int(np.max(tau(dx, dy, metric)))


def last_meeting_step(shape, metric: str = "octagonal") -> int:
    """The largest meeting step any two sources in a ``shape`` image can have.

    >>> last_meeting_step((16, 24), "city-block")
    19
    """
    dx, dy = _corners(shape)
    return int(np.max(meeting_step(dx, dy, metric)))


def theta_degrees(dx: int, dy: int) -> int:
    """The angle of the edge (dx, dy) to the vertical axis, whole degrees in 0..179.

    ``degrees(atan2(dx, dy)) mod 180`` rounded to the nearest integer, 180 becoming 0.

    >>> theta_degrees(0, 5), theta_degrees(4, 0), theta_degrees(-3, 1)
    (0, 90, 108)
    """
    a = math.degrees(math.atan2(dx, dy)) % 180.0
    return math.floor(a + 0.5) % 180


def as_points(points, shape=None) -> tuple[np.ndarray, tuple[int, int]]:
    """Validate the sources and put them in line-scan order.

    Parameters
    ----------
    points : array_like
        An (n, 2) integer array of (x, y), or a 2-D boolean image whose set pixels are the
        sources.
    shape : (rows, cols), optional
        The image shape; taken from the image when ``points`` is one.

    Returns
    -------
    xy : (n, 2) int64 array
        The sources sorted by (y, x): row k is source id k.
    shape : (rows, cols)

    Raises
    ------
    UserError
        For a malformed array, a point outside the shape, or a duplicate point.

    Examples
    --------
    >>> as_points([(3, 1), (0, 2), (1, 0)], (4, 4))[0].tolist()
    [[1, 0], [3, 1], [0, 2]]
    """
    arr = np.asarray(points)
    if arr.dtype == bool:
        if arr.ndim != 2:
            raise UserError(f"a source image must be 2-D, not {arr.ndim}-D")
        if shape is not None and tuple(shape) != arr.shape:
            raise UserError(f"the source image is {arr.shape[0]}x{arr.shape[1]} but the "
                            f"shape given is {shape[0]}x{shape[1]}")
        ys, xs = np.nonzero(arr)
        xy = np.stack([xs, ys], axis=1).astype(np.int64)
        shape = arr.shape
    else:
        if shape is None:
            raise UserError("a shape (rows, cols) is needed with a list of points")
        if arr.size == 0:
            arr = arr.reshape(0, 2)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise UserError(f"points must be an (n, 2) array of (x, y), not shape {arr.shape}")
        if not np.issubdtype(arr.dtype, np.integer) and (
                not np.issubdtype(arr.dtype, np.floating) or not np.all(arr == np.round(arr))):
            raise UserError("point coordinates must be integers (pixel column x, row y)")
        xy = arr.astype(np.int64)
    rows, cols = (int(shape[0]), int(shape[1]))
    if rows < 1 or cols < 1:
        raise UserError(f"the image shape {rows}x{cols} is empty")
    for k, (x, y) in enumerate(xy):
        if not (0 <= x < cols and 0 <= y < rows):
            raise UserError(f"point {k} (x={x}, y={y}) is outside the {rows}x{cols} image "
                            f"(x in 0..{cols - 1}, y in 0..{rows - 1})")
    order = np.lexsort((xy[:, 0], xy[:, 1]))
    xy = xy[order]
    if len(xy) > 1:
        same = np.all(xy[1:] == xy[:-1], axis=1)
        if same.any():
            k = int(np.argmax(same))
            raise UserError(f"duplicate point (x={xy[k, 0]}, y={xy[k, 1]})")
    return xy, (rows, cols)


def arrival_order(messages) -> list[Message]:
    """Messages in order of arrival: by t, then by (i, j).

    >>> ms = reference_messages([(0, 0), (4, 0), (8, 0)], (1, 9))
    >>> [(m.t, m.i, m.j) for m in arrival_order(ms[::-1])]
    [(2, 0, 1), (2, 1, 2), (4, 0, 2)]
    """
    return sorted(messages, key=lambda m: (m.t, m.i, m.j))


def reference_messages(points, shape=None, *, metric: str = "octagonal",
                       horizon: int | None = None) -> list[Message]:
    """All Pebble_Pond messages, by brute force over pairs and sources.

    Parameters
    ----------
    points : array_like
        (n, 2) integer (x, y) points, or a binary image.
    shape : (rows, cols)
        The image shape (optional for an image).
    metric : str
        One of :data:`METRICS`: ``"octagonal"`` (square first, default),
        ``"octagonal-cross-first"``, ``"chessboard"``, ``"city-block"``, ... (a fine-lattice
        metric's t counts the steps on its fine lattice).
    horizon : int, optional
        Keep only the messages with ``t <= horizon`` (default: every pair).

    Returns
    -------
    list of Message
        In arrival order (by t, then (i, j)).

    Examples
    --------
    >>> for m in reference_messages([(5, 5), (9, 5), (8, 4)], (16, 16)):
    ...     print(m)
    t:1 i:0 j:2 x:8 y:4 #-wave:0 theta:45
    t:2 i:0 j:1 x:6 y:4 #-wave:0 theta:108
    t:2 i:1 j:2 x:7 y:5 #-wave:1 theta:90
    """
    check_metric(metric)
    xy, _ = as_points(points, shape)
    n = len(xy)
    ii, jj = np.triu_indices(n, k=1)
    dx = xy[jj, 0] - xy[ii, 0]
    dy = xy[jj, 1] - xy[ii, 1]
    t = meeting_step(dx, dy, metric)
    keep = np.ones(len(ii), dtype=bool) if horizon is None else t <= horizon
    ii, jj, dx, dy, t = ii[keep], jj[keep], dx[keep], dy[keep], t[keep]
    mx = (xy[ii, 0] + xy[jj, 0]) // 2
    my = (xy[ii, 1] + xy[jj, 1]) // 2
    out = []
    from host.pebble_pond.schedules import lattice_of, schedule_tau

    base, scale = lattice_of(metric)
    # waves: for every pair, the other sources r with tau(midpoint - p_r) <= t - 1; on a
    # fine lattice (even scale) the midpoint is exact: scale/2 * (p_i + p_j - 2 p_r)
    chunk = max(1, 4_000_000 // max(n, 1))
    for lo in range(0, len(ii), chunk):
        sl = slice(lo, lo + chunk)
        if scale > 1:
            h = scale // 2
            reach = schedule_tau(
                h * (xy[ii[sl], 0, None] + xy[jj[sl], 0, None] - 2 * xy[None, :, 0]),
                h * (xy[ii[sl], 1, None] + xy[jj[sl], 1, None] - 2 * xy[None, :, 1]), base)
        else:
            reach = tau(mx[sl, None] - xy[None, :, 0], my[sl, None] - xy[None, :, 1], metric)
        covered = reach <= (t[sl, None] - 1)
        rows = np.arange(len(covered))
        covered[rows, ii[sl]] = False
        covered[rows, jj[sl]] = False
        waves = covered.sum(axis=1)
        for k in range(len(covered)):
            q = lo + k
            out.append(Message(int(t[q]), int(ii[q]), int(jj[q]), int(mx[q]), int(my[q]),
                               int(waves[k]), theta_degrees(int(dx[q]), int(dy[q]))))
    return arrival_order(out)
