"""The Euclidean GG(k) the fast way: Delaunay candidates, then exact emptiness tests.

An edge (i, j) of the Euclidean GG(k) has at most k sources strictly inside the circle on
diameter ij.  If r is strictly inside that circle, the circles on ir and rj lie inside it,
so by induction i and j are joined by a path of Gabriel edges through the sources strictly
inside: at most k + 1 hops of GG(0).  A Gabriel edge is a Delaunay edge unless sources lie
on its circle (co-circular lattice points), where a Delaunay triangulation keeps one of the
crossing diagonals; each such crossing adds one hop through a source on the circle.  The
candidates are therefore the pairs within ``k + 1 + slack`` hops of the Delaunay graph
(``slack`` = 2 by default) and every candidate is tested exactly in integers
(``|2 p_r - p_i - p_j|^2 < |p_i - p_j|^2``).  :func:`host.pebble_pond.euclidean_gabriel_graph`
(every pair against every source) is the brute force it is tested against.
"""

from __future__ import annotations

import itertools

import numpy as np

from host.pebble_pond.reference import as_points


def _delaunay_neighbours(xy: np.ndarray) -> list[set[int]]:
    n = len(xy)
    nbrs: list[set[int]] = [set() for _ in range(n)]
    if n < 2:
        return nbrs
    if n < 3 or np.linalg.matrix_rank(xy[1:] - xy[0]) < 2:  # collinear: a path
        order = np.lexsort((xy[:, 1], xy[:, 0]))
        for a, b in itertools.pairwise(order):
            nbrs[int(a)].add(int(b))
            nbrs[int(b)].add(int(a))
        return nbrs
    from scipy.spatial import Delaunay

    tri = Delaunay(xy.astype(float))
    for s in tri.simplices:
        a, b, c = (int(v) for v in s)
        nbrs[a] |= {b, c}
        nbrs[b] |= {a, c}
        nbrs[c] |= {a, b}
    return nbrs


def euclidean_gabriel_graphs(points, shape=None, *, k_max: int = 2,
                             slack: int = 2) -> dict[int, set[tuple[int, int]]]:
    """The Euclidean GG(0..k_max) of the sources (ids in line-scan order).

    Parameters
    ----------
    points, shape
        As :func:`host.pebble_pond.reference_messages`.
    k_max : int
        The highest order (default 2).
    slack : int
        Extra Delaunay hops for co-circular sources (default 2).

    Returns
    -------
    dict k -> set of (i, j), i < j

    Examples
    --------
    >>> g = euclidean_gabriel_graphs([(0, 0), (4, 0), (2, 2), (0, 4), (4, 4)], (5, 5))
    >>> sorted(g[0])
    [(0, 1), (0, 2), (0, 3), (1, 2), (1, 4), (2, 3), (2, 4), (3, 4)]
    """
    xy, _ = as_points(points, shape)
    n = len(xy)
    nbrs = _delaunay_neighbours(xy)
    hops = k_max + 1 + slack
    cand_i, cand_j = [], []
    for i in range(n):
        seen = {i}
        frontier = {i}
        for _ in range(hops):
            frontier = {b for a in frontier for b in nbrs[a]} - seen
            seen |= frontier
        js = [j for j in seen if j > i]
        cand_i += [i] * len(js)
        cand_j += js
    out: dict[int, set[tuple[int, int]]] = {k: set() for k in range(k_max + 1)}
    if not cand_i:
        return out
    ii = np.array(cand_i, dtype=np.int64)
    jj = np.array(cand_j, dtype=np.int64)
    from scipy.spatial import cKDTree

    d2 = ((xy[ii] - xy[jj]) ** 2).sum(axis=1)
    centre = (xy[ii] + xy[jj]) / 2.0
    tree = cKDTree(xy.astype(float))
    # a pair with more than k_max sources well inside (by a quarter pixel) is out for sure
    sure = tree.query_ball_point(centre, np.maximum(np.sqrt(d2) / 2.0 - 0.25, 0.0),
                                 return_length=True)
    keep = np.nonzero(sure <= k_max)[0]
    ii, jj, d2, centre = ii[keep], jj[keep], d2[keep], centre[keep]
    # every source strictly inside lies within the radius (+ a margin for rounding) ...
    near = tree.query_ball_point(centre, np.sqrt(d2) / 2.0 + 0.5)
    lengths = np.array([len(q) for q in near], dtype=np.int64)
    pair = np.repeat(np.arange(len(ii)), lengths)
    r = np.concatenate([np.asarray(q, dtype=np.int64) for q in near]) if len(pair) else \
        np.zeros(0, dtype=np.int64)
    # ... and the test itself is exact, in integers
    vx = 2 * xy[r, 0] - xy[ii[pair], 0] - xy[jj[pair], 0]
    vy = 2 * xy[r, 1] - xy[ii[pair], 1] - xy[jj[pair], 1]
    counts = np.bincount(pair[vx * vx + vy * vy < d2[pair]], minlength=len(ii))
    # i and j lie on their own circle, never strictly inside
    for k in range(k_max + 1):
        sel = counts <= k
        out[k] = set(zip(ii[sel].tolist(), jj[sel].tolist()))
    return out
