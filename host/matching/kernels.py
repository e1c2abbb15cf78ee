"""The numba kernels of the lower bounds (:mod:`host.matching.bounds`): the distance
grid, the bound of one candidate, of the candidates of one model pair, of a list of
candidates (with a max-heap of the best), and the scan over model pairs of the exact
search.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def _nearest_kernel(px, py, gx, gy, out):
    """out[r, c]: the distance from (gx[c], gy[r]) to the nearest point (px, py)."""
    for r in range(len(gy)):
        for c in range(len(gx)):
            best = np.inf
            for q in range(len(px)):
                d = (px[q] - gx[c]) ** 2 + (py[q] - gy[r]) ** 2
                if d < best:
                    best = d
            out[r, c] = math.sqrt(best)


@numba.njit(cache=True, nogil=True)
def _attribute_bound(en, theta, e_lo, e_hi, e_period, e_w, e_ang):
    """A lower bound on the turning-key attribute cost of entry ``en`` at rotation theta:
    the turned model angles' distance to the class's bin (the set error wraps at half the
    period, as in the exact cost)."""
    per = e_period[en]
    lo_, hi_ = e_lo[en], e_hi[en]
    dmin = per
    for z in range(4):
        a = e_ang[en, z]
        if a != a:          # NaN: no more model angles
            break
        x = a - theta
        x -= per * math.floor(x / per)     # in [0, per] (per only by rounding: wraps)
        if lo_ <= x <= hi_:
            dist = 0.0
        else:
            d1 = abs(x - lo_)
            d1 = min(d1, per - d1)
            d2 = abs(x - hi_)
            d2 = min(d2, per - d2)
            dist = min(d1, d2)
        if dist < dmin:
            dmin = dist
    if dmin > per / 2:
        dmin = per - dmin
    return math.log2(e_w[en] * dmin * (1.0 - 1e-12) + 1.0)


@numba.njit(cache=True, nogil=True)
def _candidate_bound(ax, ay, ex_, ey_, s, theta, rr, ri, order, maxsav, total_max, mkind,
                     prefilter, kgrid, ptr, e_class, e_fixed, e_lo, e_hi, e_period, e_w,
                     e_ang, grid, x0, y0, x1, y1, h, nx, ny, table, inv_step, s_a,
                     pair_constant, base, budget):
    """The lower bound of one candidate (see :func:`_bound_kernel`), with early exit."""
    ntab = len(table)
    sav = 0.0
    remaining = total_max
    lb = base - remaining
    for k in range(len(order)):
        m = order[k]
        ms = maxsav[m]
        if ms <= 0.0:
            continue
        remaining -= ms
        px = ax + ex_ * rr[m] - ey_ * ri[m]
        py = ay + ex_ * ri[m] + ey_ * rr[m]
        ox = max(x0 - px, 0.0, px - x1)
        oy = max(y0 - py, 0.0, py - y1)
        e = math.sqrt(ox * ox + oy * oy)
        ix = min(int((min(max(px, x0), x1) - x0) / h), nx - 1)
        iy = min(int((min(max(py, y0), y1) - y0) / h), ny - 1)
        best = s_a
        # every class of the kind is at least as far as the kind's nearest feature
        if not prefilter or int(max(e, kgrid[mkind[m], iy, ix] - e) * s * inv_step) < ntab:
            for en in range(ptr[m], ptr[m + 1]):
                t = int(max(e, grid[e_class[en], iy, ix] - e) * s * inv_step)
                if t >= ntab:
                    continue
                cost = table[t] + e_fixed[en]
                if cost >= best:
                    continue
                if e_w[en] > 0.0:
                    cost += _attribute_bound(en, theta, e_lo, e_hi, e_period, e_w, e_ang)
                if cost < best:
                    best = cost
        sv = min(s_a - best - pair_constant, ms)
        if sv > 0.0:
            sav += sv
        lb = base - sav - remaining
        if lb > budget:
            break
    return lb


@numba.njit(cache=True, nogil=True)
def _bound_kernel(a_idx, b_idx, dx, dy, rr, ri, model_len, model_angle, order, maxsav,
                  mkind, prefilter, kgrid, ptr, e_class, e_fixed, e_lo, e_hi, e_period, e_w,
                  e_ang, grid, x0, y0, x1, y1, h, nx, ny, table, inv_step, s_a,
                  pair_constant, base, budget, out):
    """Lower bounds on the representation size of the candidates of one model pair (i, j).

    Candidate q maps data pair (a, b) onto (i, j); model feature m then sits in the data
    frame at u_a + (u_b - u_a) r_m with r_m = (x_m - x_i) / (x_j - x_i), the scale is
    s = |x_j - x_i| / |u_b - u_a| and the rotation theta = arg(x_j - x_i) - arg(u_b - u_a).
    The bound is base - sum over model features of min(max saving, S_a - the least, over
    the data classes the feature may pair with, of cost(s * lower bound on the distance to
    the class's nearest feature) + lower bound on the attribute cost), each feature's
    saving taken at most once (the one-to-one constraint is relaxed, so the bound never
    exceeds the assignment's size).  Features are visited in ``order``; the loop stops
    once the bound exceeds ``budget`` (the partial bound is still valid).  ``table[k]`` is
    the position cost at distance k / inv_step (monotone, so flooring gives a lower bound).
    With ``prefilter`` the kind's own grid (``kgrid``, nearest feature of the kind) is read
    first: when even it is beyond the cap, no class of the kind can save anything.
    """
    total_max = 0.0
    for k in range(len(order)):
        total_max += maxsav[order[k]]
    for q in range(len(a_idx)):
        ax, ay = dx[a_idx[q]], dy[a_idx[q]]
        ex_, ey_ = dx[b_idx[q]] - ax, dy[b_idx[q]] - ay
        s = model_len / math.sqrt(ex_ * ex_ + ey_ * ey_)
        theta = model_angle - math.atan2(ey_, ex_)
        out[q] = _candidate_bound(ax, ay, ex_, ey_, s, theta, rr, ri, order, maxsav,
                                  total_max, mkind, prefilter, kgrid, ptr, e_class, e_fixed,
                                  e_lo, e_hi, e_period, e_w, e_ang, grid, x0, y0, x1, y1, h,
                                  nx, ny, table, inv_step, s_a, pair_constant, base, budget)


@numba.njit(cache=True, nogil=True)
def _list_kernel(ks, a_idx, b_idx, ii, jj, mzx, mzy, dx, dy, order, maxsav, mkind, prefilter,
                 kgrid, ptr, e_class, e_fixed, e_lo, e_hi, e_period, e_w, e_ang, grid, x0, y0,
                 x1, y1, h, nx, ny, table, inv_step, s_a, pair_constant, base, budget, out,
                 best_k=0):
    """:func:`_bound_kernel` over a list of candidates (model pair ks[q], data pair
    (a_idx[q], b_idx[q])), the model pair's ratios r_m recomputed when it changes (only
    for the features in ``order``).

    With ``best_k`` > 0 only the ``best_k`` smallest bounds need be exact: the budget of
    the early exit is the largest of the ``best_k`` smallest so far (a max-heap), so a
    candidate that stops early has a partial bound above the final ``best_k``-th
    smallest, and every candidate among the ``best_k`` smallest (ties by position) has
    its full bound.
    """
    heap = np.empty(max(best_k, 1))
    n_heap = 0
    total_max = 0.0
    for k in range(len(order)):
        total_max += maxsav[order[k]]
    M = len(mzx)
    rr = np.zeros(M)
    ri = np.zeros(M)
    last = -1
    model_len = model_angle = 0.0
    for q in range(len(ks)):
        if ks[q] != last:
            last = ks[q]
            i, j = ii[last], jj[last]
            bx, by = mzx[j] - mzx[i], mzy[j] - mzy[i]
            bb = bx * bx + by * by
            for k in range(len(order)):
                m = order[k]
                cx, cy = mzx[m] - mzx[i], mzy[m] - mzy[i]
                rr[m] = (cx * bx + cy * by) / bb
                ri[m] = (cy * bx - cx * by) / bb
            model_len = math.sqrt(bb)
            model_angle = math.atan2(by, bx)
        ax, ay = dx[a_idx[q]], dy[a_idx[q]]
        ex_, ey_ = dx[b_idx[q]] - ax, dy[b_idx[q]] - ay
        s = model_len / math.sqrt(ex_ * ex_ + ey_ * ey_)
        theta = model_angle - math.atan2(ey_, ex_)
        cut = budget
        if best_k > 0 and n_heap == best_k:
            cut = min(budget, heap[0])
        v = _candidate_bound(ax, ay, ex_, ey_, s, theta, rr, ri, order, maxsav, total_max,
                             mkind, prefilter, kgrid, ptr, e_class, e_fixed, e_lo, e_hi,
                             e_period, e_w, e_ang, grid, x0, y0, x1, y1, h, nx, ny, table,
                             inv_step, s_a, pair_constant, base, cut)
        out[q] = v
        if best_k > 0:
            n_heap = _heap_offer(heap, n_heap, best_k, v)


@numba.njit(cache=True, nogil=True)
def _heap_offer(heap, n, cap, v):
    """Keep the ``cap`` smallest values offered in the max-heap ``heap[:n]``; returns n."""
    if n < cap:
        q = n
        heap[q] = v
        while q > 0 and heap[(q - 1) // 2] < heap[q]:
            par = (q - 1) // 2
            heap[q], heap[par] = heap[par], heap[q]
            q = par
        return n + 1
    if v >= heap[0]:
        return n
    heap[0] = v
    q = 0
    while True:
        big = q
        for c in (2 * q + 1, 2 * q + 2):
            if c < n and heap[c] > heap[big]:
                big = c
        if big == q:
            return n
        heap[q], heap[big] = heap[big], heap[q]
        q = big


@numba.njit(cache=True, nogil=True)
def _scan_kernel(start, stop, pair_i, pair_j, mzx, mzy, mkind, n_kinds, dp_ptr, dp_a, dp_b,
                 dx, dy, order, pair_order, maxsav, prefilter, kgrid, ptr, e_class, e_fixed,
                 e_lo, e_hi, e_period, e_w, e_ang, grid, x0, y0, x1, y1, h, nx, ny, table, inv_step,
                 s_a, pair_constant, base, budget, out_k, out_a, out_b, out_lb):
    """Bound every candidate of the model pairs ``start:stop`` (in search order) and keep
    those whose bound does not exceed ``budget``; stops early when the output is full.
    Returns (next model pair, survivors kept, candidates met).

    The bound is :func:`_candidate_bound`'s, written out for speed: per model pair the
    features that can save anything are gathered in visiting order (contiguous), per
    candidate the losses (max saving - bound on the saving) are summed until they exceed
    the slack ``budget - (base - total max saving)``; the rotation is computed only when
    an attribute bound needs it, the square root of the distance outside the box only for
    points outside it.
    """
    total_max = 0.0
    for k in range(len(order)):
        total_max += maxsav[order[k]]
    slack = budget - base + total_max
    M = len(mzx)
    rr = np.empty(M)
    ri = np.empty(M)
    orr = np.empty(M)
    ori = np.empty(M)
    oms = np.empty(M)
    om = np.empty(M, dtype=np.int64)
    need_theta = False
    for en in range(len(e_w)):
        need_theta |= e_w[en] > 0.0
    ntab = len(table)
    ih = 1.0 / h
    kept = 0
    met = 0
    cap = len(out_k)
    for pos in range(start, stop):
        i, j = pair_i[pos], pair_j[pos]
        key = mkind[i] * n_kinds + mkind[j]
        q0, q1 = dp_ptr[key], dp_ptr[key + 1]
        if kept + (q1 - q0) > cap:
            return pos, kept, met
        bx, by = mzx[j] - mzx[i], mzy[j] - mzy[i]
        bb = bx * bx + by * by
        for m in range(M):          # r_m = (x_m - x_i) / (x_j - x_i), complex division
            cx, cy = mzx[m] - mzx[i], mzy[m] - mzy[i]
            rr[m] = (cx * bx + cy * by) / bb
            ri[m] = (cy * bx - cx * by) / bb
        model_len = math.sqrt(bb)
        model_angle = math.atan2(by, bx)
        if pair_order:
            # features far from the pair (in baseline units) first: they move most
            reach = np.empty(M)
            for m in range(M):
                reach[m] = -((rr[m] - 0.5) ** 2 + ri[m] ** 2)
            order = np.argsort(reach)
        nv = 0
        for k in range(len(order)):
            m = order[k]
            if maxsav[m] > 0.0:
                orr[nv], ori[nv], oms[nv], om[nv] = rr[m], ri[m], maxsav[m], m
                nv += 1
        met += q1 - q0
        for q in range(q0, q1):
            a, b = dp_a[q], dp_b[q]
            ax, ay = dx[a], dy[a]
            ex_, ey_ = dx[b] - ax, dy[b] - ay
            sf = model_len / math.sqrt(ex_ * ex_ + ey_ * ey_) * inv_step
            theta = model_angle - math.atan2(ey_, ex_) if need_theta else 0.0
            loss = 0.0
            for k in range(nv):
                px = ax + ex_ * orr[k] - ey_ * ori[k]
                py = ay + ex_ * ori[k] + ey_ * orr[k]
                cx = min(max(px, x0), x1)
                cy = min(max(py, y0), y1)
                e = 0.0
                if cx != px or cy != py:
                    e = math.sqrt((px - cx) ** 2 + (py - cy) ** 2)
                ix = min(int((cx - x0) * ih), nx - 1)
                iy = min(int((cy - y0) * ih), ny - 1)
                m = om[k]
                best = s_a
                if not prefilter or int(max(e, kgrid[mkind[m], iy, ix] - e) * sf) < ntab:
                    for en in range(ptr[m], ptr[m + 1]):
                        t = int(max(e, grid[e_class[en], iy, ix] - e) * sf)
                        if t >= ntab:
                            continue
                        cost = table[t] + e_fixed[en]
                        if cost >= best:
                            continue
                        if e_w[en] > 0.0:
                            cost += _attribute_bound(en, theta, e_lo, e_hi, e_period, e_w,
                                                     e_ang)
                        if cost < best:
                            best = cost
                ms = oms[k]
                sv = min(s_a - best - pair_constant, ms)
                loss += ms - max(sv, 0.0)
                if loss > slack:
                    break
            lb = base - total_max + loss
            if loss <= slack and lb <= budget:
                out_k[kept], out_a[kept], out_b[kept], out_lb[kept] = pos, a, b, lb
                kept += 1
    return stop, kept, met
