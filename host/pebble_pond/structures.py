"""Products of the 1989 report read off the wave planes: arrival steps, VT(k), wave
crossings clustered into near co-circular groups, and the enclosures (co-convex sets).

Every product here is a function of the *arrival array*: ``arrival[k, y, x]`` is the step at
which the wave of source k first covers pixel (x, y).  The array gives it through
:func:`arrival_from_frames` (the wave planes read after every step of ``run(...,
frames=True)``); the closed form gives it through :func:`arrival_closed_form`.  Both are cut
at the same last step ``steps``: a pixel a wave has not reached by then holds ``steps + 1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from host.errors import UserError
from host.pebble_pond.waves import arrival_steps


def arrival_from_frames(frames) -> np.ndarray:
    """The arrival array read off wave planes over time.

    Parameters
    ----------
    frames : (T, n, rows, cols) bool array
        Frame t holds the waves of step t (frame 0 the sources), as ``run(...,
        frames=True).frames``.

    Returns
    -------
    (n, rows, cols) int64 array
        The first t whose frame covers the pixel, ``T`` where none does (the cut: the
        waves are known up to step ``T - 1`` only).

    Examples
    --------
    >>> f = np.zeros((3, 1, 1, 3), bool); f[0, 0, 0, 1] = True; f[1:, 0, 0, :] = True
    >>> arrival_from_frames(f)[0].tolist()
    [[1, 0, 1]]
    """
    frames = np.asarray(frames, dtype=bool)
    if frames.ndim != 4:
        raise UserError(f"frames must be (steps, n, rows, cols), not shape {frames.shape}")
    steps = len(frames)
    covered = frames.any(axis=0)
    first = np.argmax(frames, axis=0).astype(np.int64)
    return np.where(covered, first, steps)


def arrival_closed_form(points, shape=None, *, metric: str = "octagonal",
                        steps: int | None = None) -> np.ndarray:
    """The arrival array from the closed form ``tau``, cut like :func:`arrival_from_frames`.

    Parameters
    ----------
    points, shape, metric
        As :func:`host.pebble_pond.reference_messages`.
    steps : int, optional
        The number of frames T: arrivals after step T - 1 become T.  Default: no cut.

    Returns
    -------
    (n, rows, cols) int64 array

    Examples
    --------
    >>> arrival_closed_form([(1, 0)], (1, 4), steps=2)[0].tolist()
    [[1, 0, 1, 2]]
    """
    reach = arrival_steps(points, shape, metric=metric).astype(np.int64)
    return reach if steps is None else np.minimum(reach, int(steps))


def _cut(arrival: np.ndarray) -> int:
    return int(arrival.max()) + 1 if arrival.size else 0


def higher_order_voronoi(arrival, k: int, *, cut: int | None = None) -> np.ndarray:
    """VT(k), the order-k Voronoi tessellation: the set of the k first waves at each pixel.

    The k first waves to reach a pixel, ties going to the lower ids (line-scan order),
    listed in increasing id.  Pixels with the same set form one region of VT(k); VT(1) is
    :func:`host.pebble_pond.voronoi_labels`.

    Parameters
    ----------
    arrival : (n, rows, cols) int array
        See the module docstring.
    k : int
        The order, 1 <= k.
    cut : int, optional
        Arrival values >= cut mean "not reached": such waves are left out (entries -1).
        Default: none are cut.

    Returns
    -------
    (rows, cols, k) int64 array of source ids (ascending), -1 padded.

    Raises
    ------
    UserError
        For k < 1.

    Examples
    --------
    >>> a = arrival_closed_form([(0, 0), (3, 0), (5, 0)], (1, 6))
    >>> higher_order_voronoi(a, 2)[0].tolist()
    [[0, 1], [0, 1], [0, 1], [1, 2], [1, 2], [1, 2]]
    """
    if k < 1:
        raise UserError(f"the order k of VT(k) must be at least 1, not {k}")
    arrival = np.asarray(arrival, dtype=np.int64)
    n, rows, cols = arrival.shape
    out = np.full((rows, cols, k), -1, dtype=np.int64)
    if n == 0:
        return out
    m = min(k, n)
    order = np.argsort(arrival, axis=0, kind="stable")[:m]          # (m, rows, cols)
    steps = np.take_along_axis(arrival, order, axis=0)
    ids = np.where(steps < cut, order, -1) if cut is not None else order
    ids = np.moveaxis(ids, 0, -1)
    ids = np.sort(np.where(ids < 0, np.iinfo(np.int64).max, ids), axis=-1)
    ids[ids == np.iinfo(np.int64).max] = -1
    out[:, :, :m] = ids
    return out


def voronoi_regions(sets: np.ndarray) -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """Number the regions of a VT(k) array: (region index per pixel, the set of each).

    Examples
    --------
    >>> idx, names = voronoi_regions(np.array([[[0, 1], [0, 1], [1, 2]]]))
    >>> idx.tolist(), names
    ([[0, 0, 1]], [(0, 1), (1, 2)])
    """
    rows, cols, k = sets.shape
    flat = sets.reshape(-1, k)
    uniq, inv = np.unique(flat, axis=0, return_inverse=True)
    names = [tuple(int(v) for v in row if v >= 0) for row in uniq]
    return inv.reshape(rows, cols).astype(np.int64), names


@dataclass(frozen=True)
class CrossingCluster:
    """Wave crossings of one step clustered into a near co-circular group.

    Attributes
    ----------
    t : int
        The step: every source's front arrives at the cluster's pixels at step t, so the
        sources lie about t steps from the cluster, near one circle around it.
    x, y : int
        The centroid of the cluster's pixels (floor of the mean).
    pixels : int
        How many crossing pixels the cluster has.
    sources : tuple of int
        The sources whose fronts cross there, ascending.
    """

    t: int
    x: int
    y: int
    pixels: int
    sources: tuple[int, ...]

    def as_dict(self) -> dict:
        """The fields as a plain dict (for JSON).

        >>> CrossingCluster(3, 4, 5, 2, (0, 1, 2)).as_dict()["sources"]
        [0, 1, 2]
        """
        return {"t": self.t, "x": self.x, "y": self.y, "pixels": self.pixels,
                "sources": list(self.sources)}


def crossing_clusters(arrival, *, min_sources: int = 3, gap: int = 1,
                      first_only: bool = True, cut: int | None = None) -> list[CrossingCluster]:
    """Cluster the pairwise wave crossings of each step into near co-circular groups.

    A *crossing* at step t is a pixel that the fronts of two or more waves reach at step t
    (``arrival == t`` for two or more sources); with ``first_only`` only pixels no wave
    reached before t count (the crossings of the first fronts, near Voronoi edges and
    vertices).  The crossings of step t are clustered: two crossings belong to one
    cluster when a chain of crossings joins them, consecutive ones at most ``gap`` pixels
    apart in both x and y (Chebyshev distance).  A cluster whose crossing fronts come from
    ``min_sources`` or more sources is a near co-circularity: those sources lie near a
    circle of radius about t around it (the 1989 report's Figure 2).

    Parameters
    ----------
    arrival : (n, rows, cols) int array
    min_sources : int
        Report clusters of at least this many sources (default 3).
    gap : int
        The clustering distance (default 1: touching crossings, 8-connected).
    first_only : bool
        Only crossings no wave reached before (default True).
    cut : int, optional
        Steps >= cut are not looked at (the frames end there).

    Returns
    -------
    list of CrossingCluster, by (t, y, x, sources).

    Raises
    ------
    UserError
        For gap < 1 or min_sources < 2.

    Examples
    --------
    >>> a = arrival_closed_form([(0, 4), (8, 4), (4, 0)], (9, 9))
    >>> [(c.t, c.sources) for c in crossing_clusters(a)][:1]
    [(4, (0, 1, 2))]
    """
    if gap < 1 or min_sources < 2:
        raise UserError(f"crossing clusters need gap >= 1 and min_sources >= 2, not gap={gap}, "
                        f"min_sources={min_sources}")
    arrival = np.asarray(arrival, dtype=np.int64)
    out: list[CrossingCluster] = []
    if len(arrival) < 2:
        return out
    first = arrival.min(axis=0)
    top = _cut(arrival) if cut is None else cut
    for t in np.unique(arrival):
        if t >= top:
            continue
        fronts = arrival == t
        crossing = fronts.sum(axis=0) >= 2
        if first_only:
            crossing &= first == t
        if not crossing.any():
            continue
        out += _clusters_of(int(t), crossing, fronts, gap, min_sources)
    return sorted(out, key=lambda c: (c.t, c.y, c.x, c.sources))


def _clusters_of(t, crossing, fronts, gap, min_sources) -> list[CrossingCluster]:
    labels, count = _chebyshev_components(crossing, gap)
    out = []
    for lab in range(1, count + 1):
        ys, xs = np.nonzero(labels == lab)
        srcs = np.nonzero(fronts[:, ys, xs].any(axis=1))[0]
        if len(srcs) >= min_sources:
            out.append(CrossingCluster(t, int(xs.sum() // len(xs)), int(ys.sum() // len(ys)),
                                       len(xs), tuple(int(s) for s in srcs)))
    return out


def _chebyshev_components(mask: np.ndarray, gap: int) -> tuple[np.ndarray, int]:
    """Components of the set pixels, two joined when at most ``gap`` apart in x and y."""
    if gap == 1:
        return ndimage.label(mask, structure=np.ones((3, 3), bool))
    ys, xs = np.nonzero(mask)
    parent = list(range(len(ys)))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    index = {(int(y), int(x)): k for k, (y, x) in enumerate(zip(ys, xs))}
    for k, (y, x) in enumerate(zip(ys.tolist(), xs.tolist())):
        for dy in range(-gap, gap + 1):
            for dx in range(-gap, gap + 1):
                o = index.get((y + dy, x + dx))
                if o is not None:
                    parent[find(o)] = find(k)
    labels = np.zeros(mask.shape, dtype=np.int64)
    roots: dict[int, int] = {}
    for k, (y, x) in enumerate(zip(ys.tolist(), xs.tolist())):
        labels[y, x] = roots.setdefault(find(k), len(roots) + 1)
    return labels, len(roots)


@dataclass(frozen=True)
class Enclosure:
    """A co-convex set: sources whose waves close a ring around an empty region.

    Attributes
    ----------
    t : int
        The step at which the waves first enclose the region (it no longer reaches the
        image border, nor is it part of a bigger enclosed region).
    x, y : int
        The centroid of the region at step t (floor of the mean).
    pixels : int
        The region's size at step t.
    sources : tuple of int
        The sources whose waves cover a pixel 4-adjacent to the region at step t: the
        ring, ascending.
    """

    t: int
    x: int
    y: int
    pixels: int
    sources: tuple[int, ...]

    def as_dict(self) -> dict:
        """The fields as a plain dict (for JSON).

        >>> Enclosure(4, 4, 4, 1, (0, 1, 2, 3)).as_dict()["t"]
        4
        """
        return {"t": self.t, "x": self.x, "y": self.y, "pixels": self.pixels,
                "sources": list(self.sources)}


_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


def coconvex_sets(arrival, *, min_sources: int = 3,
                  cut: int | None = None) -> list[Enclosure]:
    """The co-convex sets: rings of sources whose waves enclose an empty region.

    At step t the uncovered pixels (no wave has reached them) fall into 4-connected
    regions.  A region that does not touch the image border is *enclosed*.  An enclosure
    is reported at the step it is born: its region at step t lies in a region of step
    t - 1 that touched the border, or that holds two or more regions at step t (a split).
    Its sources are the waves covering a pixel 4-adjacent to it: they surround an empty
    region, a convex (or non-convex) configuration in the 1989 report's words; the region
    closes last at a point far from all of them (an empty circle's centre).

    Parameters
    ----------
    arrival : (n, rows, cols) int array
    min_sources : int
        Report rings of at least this many sources (default 3).
    cut : int, optional
        Steps >= cut are not looked at.

    Returns
    -------
    list of Enclosure, by (t, y, x).

    Examples
    --------
    >>> a = arrival_closed_form([(0, 0), (8, 0), (0, 8), (8, 8)], (9, 9))
    >>> [(e.t, e.x, e.y, e.sources) for e in coconvex_sets(a)]
    [(4, 4, 4, (0, 1, 2, 3))]
    """
    arrival = np.asarray(arrival, dtype=np.int64)
    out: list[Enclosure] = []
    if len(arrival) == 0:
        return out
    first = arrival.min(axis=0)
    top = _cut(arrival) if cut is None else cut
    prev_labels: np.ndarray | None = None
    prev_open: set[int] = set()
    for t in range(0, int(min(first.max(), top - 1)) + 1):
        free = first > t
        labels, count = ndimage.label(free, structure=_FOUR)
        border = set(np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0],
                                               labels[:, -1]])).tolist()) - {0}
        if prev_labels is not None and count:
            parent = ndimage.maximum(prev_labels, labels, index=np.arange(1, count + 1))
            children: dict[int, int] = {}
            for p in parent:
                children[int(p)] = children.get(int(p), 0) + 1
            for lab in range(1, count + 1):
                p = int(parent[lab - 1])
                if lab in border or not (p in prev_open or children[p] >= 2):
                    continue
                region = labels == lab
                rim = ndimage.binary_dilation(region, structure=_FOUR) & ~region
                srcs = np.nonzero((arrival[:, rim] <= t).any(axis=1))[0]
                if len(srcs) >= min_sources:
                    ys, xs = np.nonzero(region)
                    out.append(Enclosure(t, int(xs.sum() // len(xs)), int(ys.sum() // len(ys)),
                                         len(xs), tuple(int(s) for s in srcs)))
        prev_labels, prev_open = labels, border
    return sorted(out, key=lambda e: (e.t, e.y, e.x))
