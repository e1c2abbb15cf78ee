"""What the messages give: Gabriel graphs of every order, nearest neighbours, the meeting
histogram, Voronoi labels, near co-circularity events, and the Euclidean comparison."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from host.pebble_pond.reference import Message, as_points, check_metric, tau
from host.pebble_pond.waves import arrival_steps


def gabriel_graph(messages, k: int = 0) -> set[tuple[int, int]]:
    """The digital k-th order Gabriel graph GG(k): the edges (i, j) with ``waves <= k``.

    GG(0) is the Gabriel graph.  With a horizon, only the pairs that met are candidates.

    >>> from host.pebble_pond import reference_messages
    >>> sorted(gabriel_graph(reference_messages([(0, 0), (4, 0), (8, 0)], (1, 9))))
    [(0, 1), (1, 2)]
    """
    return {(m.i, m.j) for m in messages if m.waves <= k}


def nearest_neighbours(messages, n: int) -> np.ndarray:
    """Each source's nearest neighbour: the other source of its first message.

    Returns an int array of length ``n``; -1 for a source that no message names.

    >>> from host.pebble_pond import reference_messages
    >>> nearest_neighbours(reference_messages([(0, 0), (3, 0), (9, 0)], (1, 10)), 3).tolist()
    [1, 0, 1]
    """
    nn = np.full(n, -1, dtype=np.int64)
    for m in sorted(messages, key=lambda m: (m.t, m.i, m.j)):
        if nn[m.i] < 0:
            nn[m.i] = m.j
        if nn[m.j] < 0:
            nn[m.j] = m.i
    return nn


def meeting_histogram(messages, horizon: int | None = None) -> np.ndarray:
    """How many pairs meet at each step: ``h[t]`` for t = 0..horizon (h[0] is 0).

    The 1989 report's orientation-free estimate of the pairwise co-variance in r.

    >>> from host.pebble_pond import reference_messages
    >>> meeting_histogram(reference_messages([(0, 0), (4, 0), (8, 0)], (1, 9))).tolist()
    [0, 0, 2, 0, 1]
    """
    top = max((m.t for m in messages), default=0) if horizon is None else horizon
    h = np.zeros(top + 1, dtype=np.int64)
    for m in messages:
        if m.t <= top:
            h[m.t] += 1
    return h


def voronoi_labels(points, shape=None, *, metric: str = "octagonal") -> np.ndarray:
    """The digital Voronoi cells: the id of the first wave to reach each pixel.

    Ties (several waves reaching a pixel in the same step) go to the lowest id, i.e. the
    first source in line-scan order.  An image without sources gives all -1.

    >>> voronoi_labels([(0, 0), (4, 0)], (1, 5)).tolist()
    [[0, 0, 0, 1, 1]]
    """
    reach = arrival_steps(points, shape, metric=metric)
    if len(reach) == 0:
        _, (rows, cols) = as_points(points, shape)
        return np.full((rows, cols), -1, dtype=np.int64)
    return np.argmin(reach, axis=0).astype(np.int64)  # argmin keeps the first minimum


@dataclass(frozen=True)
class CocircularityEvent:
    """Three or more waves reach pixel (x, y) in the same step t (their sources lie near a
    circle of radius about t around the pixel)."""

    t: int
    x: int
    y: int
    sources: tuple[int, ...]


def cocircularity_events(points, shape=None, *, metric: str = "octagonal",
                         min_waves: int = 3, first_only: bool = True,
                         horizon: int | None = None) -> list[CocircularityEvent]:
    """Near co-circularities: pixels that ``min_waves`` or more waves reach in one step.

    Parameters
    ----------
    first_only : bool
        Keep only events where these are the first waves to reach the pixel (no wave came
        earlier): the digital analogue of an empty circle through three or more sources,
        i.e. near Voronoi vertices.  With False, every such coincidence is reported.
    horizon : int, optional
        Keep only events with ``t <= horizon``.

    Returns
    -------
    list of CocircularityEvent, by (t, y, x).

    Examples
    --------
    >>> cocircularity_events([(0, 4), (8, 4), (4, 0)], (9, 9))[:1]
    [CocircularityEvent(t=4, x=4, y=4, sources=(0, 1, 2))]
    """
    reach = arrival_steps(points, shape, metric=metric)
    out: list[CocircularityEvent] = []
    if len(reach) < min_waves:
        return out
    first = reach.min(axis=0)
    srt = np.sort(reach, axis=0)
    # a pixel where some step is shared by >= min_waves waves
    if first_only:
        hit = srt[min_waves - 1] == first
        steps = np.where(hit, first, -1)
        ys, xs = np.nonzero(hit)
        for y, x in zip(ys, xs):
            t = int(first[y, x])
            if horizon is None or t <= horizon:
                ids = tuple(int(k) for k in np.nonzero(reach[:, y, x] == t)[0])
                out.append(CocircularityEvent(t, int(x), int(y), ids))
        del steps
    else:
        n = len(reach)
        for y, x in zip(*np.nonzero((srt[min_waves - 1:] == srt[:n - min_waves + 1]).any(0))):
            col = reach[:, y, x]
            for t in np.unique(col):
                ids = tuple(int(k) for k in np.nonzero(col == t)[0])
                if len(ids) >= min_waves and (horizon is None or t <= horizon):
                    out.append(CocircularityEvent(int(t), int(x), int(y), ids))
    return sorted(out, key=lambda e: (e.t, e.y, e.x))


def euclidean_gabriel_graph(points, k: int = 0, shape=None) -> set[tuple[int, int]]:
    """The Euclidean k-th order Gabriel graph on the same ids (line-scan order).

    Edge (i, j) is in GG(k) when at most k other sources r lie strictly inside the circle on
    diameter ij: ``|2 p_r - p_i - p_j|^2 < |p_i - p_j|^2``.

    >>> sorted(euclidean_gabriel_graph([(0, 0), (4, 0), (2, 1)], 0, (5, 5)))
    [(0, 2), (1, 2)]
    """
    if shape is None:
        arr = np.asarray(points)
        if arr.dtype == bool:
            shape = arr.shape
        else:
            shape = (int(arr[:, 1].max()) + 1, int(arr[:, 0].max()) + 1) if len(arr) else (1, 1)
    counts = euclidean_inside_counts(points, shape)
    return {pair for pair, c in counts.items() if c <= k}


def euclidean_inside_counts(points, shape) -> dict[tuple[int, int], int]:
    """For every pair (i, j), how many other sources lie strictly inside the circle on
    diameter ij (integer arithmetic, exact).

    >>> euclidean_inside_counts([(0, 0), (4, 0), (2, 1)], (5, 5))[(0, 1)]
    1
    """
    xy, _ = as_points(points, shape)
    n = len(xy)
    ii, jj = np.triu_indices(n, k=1)
    out = {}
    chunk = max(1, 4_000_000 // max(n, 1))
    for lo in range(0, len(ii), chunk):
        i, j = ii[lo:lo + chunk], jj[lo:lo + chunk]
        d2 = ((xy[i] - xy[j]) ** 2).sum(axis=1)
        v = 2 * xy[None, :, :] - xy[i][:, None, :] - xy[j][:, None, :]
        inside = (v ** 2).sum(axis=2) < d2[:, None]
        rows = np.arange(len(i))
        inside[rows, i] = False
        inside[rows, j] = False
        for a, b, c in zip(i.tolist(), j.tolist(), inside.sum(axis=1).tolist()):
            out[(a, b)] = c
    return out


def graph_agreement(digital: set, euclidean: set) -> dict[str, float]:
    """Jaccard index ``|D & E| / |D | E|`` and recall ``|D & E| / |E|`` of two edge sets.

    >>> graph_agreement({(0, 1)}, {(0, 1), (1, 2)})["jaccard"]
    0.5
    """
    union = digital | euclidean
    both = digital & euclidean
    return {"jaccard": len(both) / len(union) if union else 1.0,
            "recall": len(both) / len(euclidean) if euclidean else 1.0,
            "digital_edges": len(digital), "euclidean_edges": len(euclidean)}


def compare_with_euclidean(*, metrics=("octagonal", "octagonal-cross-first", "chessboard",
                                       "city-block"), orders=(0, 1, 2, 3), sets: int = 10,
                           min_points: int = 50, max_points: int = 100,
                           shape=(256, 256), seed: int = 0) -> dict:
    """Mean Jaccard and recall of the digital GG(k) against the Euclidean GG(k).

    Random sets of ``min_points..max_points`` distinct points on a ``shape`` lattice, the
    same sets for every metric.  Returns ``{metric: {k: {"jaccard": ..., "recall": ...}}}``.

    >>> r = compare_with_euclidean(metrics=("octagonal",), orders=(0,), sets=1, min_points=5,
    ...                            max_points=5, shape=(16, 16))
    >>> sorted(r["octagonal"][0])
    ['jaccard', 'recall']
    """
    from host.pebble_pond.reference import reference_messages

    rng = np.random.default_rng(seed)
    rows, cols = shape
    cases = []
    for _ in range(sets):
        n = int(rng.integers(min_points, max_points + 1))
        flat = rng.choice(rows * cols, size=n, replace=False)
        cases.append(np.stack([flat % cols, flat // cols], axis=1))
    eu = []
    for c in cases:
        counts = euclidean_inside_counts(c, shape)
        eu.append({k: {p for p, v in counts.items() if v <= k} for k in orders})
    out = {}
    for metric in metrics:
        check_metric(metric)
        acc: dict[int, dict[str, list[float]]] = {k: {"jaccard": [], "recall": []}
                                                   for k in orders}
        for c, e in zip(cases, eu):
            msgs = reference_messages(c, shape, metric=metric)
            for k in orders:
                a = graph_agreement(gabriel_graph(msgs, k), e[k])
                acc[k]["jaccard"].append(a["jaccard"])
                acc[k]["recall"].append(a["recall"])
        out[metric] = {k: {q: float(np.mean(v)) for q, v in d.items()} for k, d in acc.items()}
    return out


__all__ = [
    "CocircularityEvent",
    "Message",
    "cocircularity_events",
    "compare_with_euclidean",
    "euclidean_gabriel_graph",
    "gabriel_graph",
    "graph_agreement",
    "meeting_histogram",
    "nearest_neighbours",
    "tau",
    "voronoi_labels",
]


def voronoi_from_waves(frames) -> np.ndarray:
    """Voronoi labels read off wave planes over time (e.g. ``run(..., frames=True).frames``).

    ``frames`` is (steps + 1, n, rows, cols) bool, step 0 the sources.  The label of a pixel
    is the lowest id among the waves that cover it first; -1 where no wave arrived.

    >>> from host.pebble_pond.waves import simulate_waves
    >>> f = np.stack([w.copy() for _, w in simulate_waves([(0, 0), (4, 0)], (1, 5), steps=3)])
    >>> voronoi_from_waves(f).tolist()
    [[0, 0, 0, 1, 1]]
    """
    frames = np.asarray(frames, dtype=bool)
    steps, n, rows, cols = frames.shape
    labels = np.full((rows, cols), -1, dtype=np.int64)
    for t in range(steps):
        for k in range(n):
            labels[(labels < 0) & frames[t, k]] = k
    return labels


def cocircularity_from_waves(frames, *, min_waves: int = 3,
                             first_only: bool = True) -> list[CocircularityEvent]:
    """Co-circularity events read off wave planes over time (see :func:`cocircularity_events`).

    >>> from host.pebble_pond.waves import simulate_waves
    >>> pts = [(0, 4), (8, 4), (4, 0)]
    >>> f = np.stack([w.copy() for _, w in simulate_waves(pts, (9, 9), steps=6)])
    >>> cocircularity_from_waves(f)[:1]
    [CocircularityEvent(t=4, x=4, y=4, sources=(0, 1, 2))]
    """
    frames = np.asarray(frames, dtype=bool)
    out = []
    for t in range(len(frames)):
        fronts = frames[t] if t == 0 else frames[t] & ~frames[t - 1]
        covered_before = np.zeros(frames.shape[2:], bool) if t == 0 else frames[t - 1].any(0)
        count = fronts.sum(0)
        for y, x in zip(*np.nonzero(count >= min_waves)):
            if first_only and covered_before[y, x]:
                continue
            ids = tuple(int(k) for k in np.nonzero(fronts[:, y, x])[0])
            out.append(CocircularityEvent(t, int(x), int(y), ids))
    return sorted(out, key=lambda e: (e.t, e.y, e.x))
