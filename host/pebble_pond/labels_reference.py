"""Brute force for the label program: the first K waves of every pixel and the messages of
the pairs of low order, from the definitions, without the array.

:func:`reference_lists` evaluates the closed form of every wave at every pixel (rows in
blocks); :func:`reference_lists_kdtree` and :func:`reference_low_order` give the same for
point sets too large for that (10,000 sources on 2048x2048), with k-d trees in the metric's
norm (the chessboard and city-block arrival steps are the L-infinity and L1 distances).
Both are tested equal to the plain definitions (:func:`host.pebble_pond.reference_messages`)
on small sets.
"""

from __future__ import annotations

import numpy as np

from host.pebble_pond.reference import Message, arrival_order, as_points, meeting_step, tau
from host.pebble_pond.reference import theta_degrees as _theta

_NORM = {"chessboard": np.inf, "city-block": 1}


def reference_lists(points, shape=None, *, metric: str = "chessboard", k: int = 5,
                    last: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The lists by brute force from the closed form: at every pixel the first ``k`` waves
    by (tau, id) that arrive by step ``last`` (default: all), and their steps; -1 padded.
    Rows are taken in blocks, so memory stays near 16 M entries."""
    xy, (rows, cols) = as_points(points, shape)
    n = len(xy)
    ids = np.full((rows, cols, k), -1, dtype=np.int64)
    steps = np.full((rows, cols, k), -1, dtype=np.int64)
    if n == 0:
        return ids, steps
    m = min(k, n)
    xs = np.arange(cols)
    block = max(1, (1 << 24) // max(1, n * cols))
    for y0 in range(0, rows, block):
        ys = np.arange(y0, min(rows, y0 + block))
        a = np.asarray(tau(xs[None, None, :] - xy[:, 0, None, None],
                           ys[None, :, None] - xy[:, 1, None, None], metric), dtype=np.int64)
        key = a * n + np.arange(n)[:, None, None]
        part = np.argpartition(key, m - 1, axis=0)[:m] if m < n else \
            np.broadcast_to(np.arange(n)[:, None, None], key.shape)
        order = np.take_along_axis(part, np.argsort(np.take_along_axis(key, part, 0), 0), 0)
        got = np.take_along_axis(a, order, axis=0)
        keep = np.ones_like(got, bool) if last is None else got <= last
        ids[ys, :, :m] = np.moveaxis(np.where(keep, order, -1), 0, -1)
        steps[ys, :, :m] = np.moveaxis(np.where(keep, got, -1), 0, -1)
    return ids, steps


def reference_lists_kdtree(points, shape=None, *, metric: str = "chessboard",
                           k: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """:func:`reference_lists` (no cut) by k-d tree queries: the ``k + 8`` nearest sources
    of every pixel, sorted by (distance, id); where the last of them ties with the k-th,
    every source within that distance is taken instead."""
    from scipy.spatial import cKDTree

    xy, (rows, cols) = as_points(points, shape)
    n = len(xy)
    ids = np.full((rows * cols, k), -1, dtype=np.int64)
    steps = np.full((rows * cols, k), -1, dtype=np.int64)
    if n == 0:
        return ids.reshape(rows, cols, k), steps.reshape(rows, cols, k)
    tree, p = cKDTree(xy), _NORM[metric]
    q = min(n, k + 8)
    m = min(k, n)
    yy, xx = np.divmod(np.arange(rows * cols), cols)
    pix = np.stack([xx, yy], axis=1)
    for lo in range(0, len(pix), 1 << 20):
        sl = slice(lo, lo + (1 << 20))
        d, j = tree.query(pix[sl], k=q, p=p)
        d, j = d.reshape(len(d), q).astype(np.int64), j.reshape(len(j), q).astype(np.int64)
        order = _sort_rows(d, j)
        d, j = np.take_along_axis(d, order, 1), np.take_along_axis(j, order, 1)
        ids[sl][:, :m], steps[sl][:, :m] = j[:, :m], d[:, :m]
        if q < n:       # the k-th may tie with sources past the q returned
            for r in np.flatnonzero(d[:, q - 1] == d[:, m - 1]):
                near = np.array(tree.query_ball_point(pix[lo + r], d[r, m - 1], p=p))
                dist = np.asarray(tau(xy[near, 0] - pix[lo + r, 0],
                                      xy[near, 1] - pix[lo + r, 1], metric), dtype=np.int64)
                o = np.lexsort((near, dist))[:m]
                ids[lo + r, :m], steps[lo + r, :m] = near[o], dist[o]
    return ids.reshape(rows, cols, k), steps.reshape(rows, cols, k)


def _sort_rows(d: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Per row, the order by (d, j)."""
    key = d * (int(j.max()) + 1 if j.size else 1) + j
    return np.argsort(key, axis=1, kind="stable")


def reference_low_order(points, shape=None, *, metric: str = "chessboard",
                        max_order: int = 2) -> list[Message]:
    """The messages of every pair of order <= ``max_order``, from the definitions: a pair's
    #-wave counts the other sources within t - 1 of its floor midpoint (k-d tree ball
    queries).  Only pairs meeting by the largest distance from a pixel to its
    (max_order + 3)-th nearest source can have that order (the ball of such a pair holds at
    most max_order others and the pair), so only those are tested."""
    from scipy.spatial import cKDTree

    xy, (rows, cols) = as_points(points, shape)
    n = len(xy)
    if n < 2:
        return []
    tree, p = cKDTree(xy), _NORM[metric]
    kk = max_order + 3
    if n >= kk:
        _, st = reference_lists_kdtree(xy, (rows, cols), metric=metric, k=kk)
        reach = int(st[:, :, -1].max())
        pairs = tree.query_pairs(r=2 * reach, p=p, output_type="ndarray")
        ii, jj = np.sort(pairs, axis=1).T.astype(np.int64) if len(pairs) else \
            (np.zeros(0, np.int64), np.zeros(0, np.int64))
    else:
        ii, jj = np.triu_indices(n, k=1)
    dx, dy = xy[jj, 0] - xy[ii, 0], xy[jj, 1] - xy[ii, 1]
    t = np.asarray(meeting_step(dx, dy, metric), dtype=np.int64)
    mid = np.stack([(xy[ii, 0] + xy[jj, 0]) // 2, (xy[ii, 1] + xy[jj, 1]) // 2], axis=1)
    inside = tree.query_ball_point(mid, t - 1, p=p, return_length=True)
    own = sum((np.asarray(tau(xy[s, 0] - mid[:, 0], xy[s, 1] - mid[:, 1], metric)) <= t - 1)
              .astype(np.int64) for s in (ii, jj))
    waves = np.asarray(inside, dtype=np.int64) - own
    out = [Message(int(t[q]), int(ii[q]), int(jj[q]), int(mid[q, 0]), int(mid[q, 1]),
                   int(waves[q]), _theta(int(dx[q]), int(dy[q])))
           for q in np.flatnonzero(waves <= max_order)]
    return arrival_order(out)
