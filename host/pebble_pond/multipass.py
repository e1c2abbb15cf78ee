"""Pebble_Pond with more sources than PE memory holds: ``run(..., multipass=True)``.

The sources are split into groups compact in the image; meeting passes load two groups at
a time, count passes one group, and every t and every count still comes from the array
(docs/pebble_pond.md, "More sources than memory").
"""

from __future__ import annotations

import numpy as np

from host.errors import UserError
from host.pebble_pond.array import (
    PondResult,
    _message,
    _pairs,
    _Pass,
    memory_needed,
)
from host.pebble_pond.reference import arrival_order


def run_multipass(xy, shape, metric, horizon, pes, mem_bits, max_cycles, fit,
               progress) -> PondResult:
    """More sources than one pass holds: groups of g sources.  A meeting pass loads two
    groups and finds the meetings of the pairs not found yet (a wave is frozen once its
    pairs have all met); a count pass loads one group and probes the midpoints of all pairs
    at the step before their meeting (the pair's own sources taken off through the port).
    Every t and every count comes from the array."""
    n = len(xy)
    g = fit // 2
    if g < 1:
        raise UserError(f"not even two sources fit in PE memory on a {shape[0]}x{shape[1]} "
                        f"image")
    groups = _spatial_groups(xy, g)
    found: dict[tuple[int, int], list] = {}   # (i, j) -> [t, waves, set of groups counted]
    done: set[int] = set()                    # groups whose own pairs have been tested
    total = _Pass(xy[:0], shape, metric, pes, mem_bits, max_cycles)
    passes = 0
    ng = len(groups)
    for a in range(ng):
        for b in range(a + 1, ng):
            ids = np.concatenate([groups[a], groups[b]])
            sub = xy[ids]
            # once both groups' own pairs are done, test only the pairs across them
            cross = len(groups[a]) if (a in done and b in done) else 0
            ii, jj = _pairs(len(ids), cross)
            active = np.array([_pair(ids[p], ids[q]) not in found
                               for p, q in zip(ii, jj)], dtype=np.int64)
            done.update((a, b))
            if not active.any():
                continue
            progress(f"meeting pass: groups {a} and {b} of {ng} ({int(active.sum())} pairs)")
            ps = _Pass(sub, shape, metric, pes, mem_bits, max_cycles)
            for t, p, q, _ in ps.meetings(horizon=horizon, active=active, cross=cross,
                                          count=False):
                found[_pair(ids[p], ids[q])] = [t, 0, set()]
            _accumulate(total, ps)
            passes += 1
    # count passes: every group not yet counted for a pair
    for c in range(ng):
        todo = sorted(((v[0], pair) for pair, v in found.items() if c not in v[2]))
        if not todo:
            continue
        sub = xy[groups[c]]
        local = {int(g_): k for k, g_ in enumerate(groups[c])}
        t = np.array([e[0] for e in todo], dtype=np.int64)
        pairs = [e[1] for e in todo]
        exclude = [[local[s_] for s_ in pair if s_ in local] for pair in pairs]
        my = np.array([(xy[i, 1] + xy[j, 1]) // 2 for i, j in pairs], dtype=np.int64)
        mx = np.array([(xy[i, 0] + xy[j, 0]) // 2 for i, j in pairs], dtype=np.int64)
        room = _max_entries(len(sub), shape, mem_bits, metric)
        if room < 1:
            raise UserError(f"a count pass of {len(sub)} sources does not fit in {mem_bits} "
                            f"bits of PE memory")
        for lo in range(0, len(t), room):  # as many midpoints per pass as the tables hold
            sl = slice(lo, lo + room)
            progress(f"count pass: group {c} of {ng} ({len(t[sl])} midpoints)")
            ps = _Pass(sub, shape, metric, pes, mem_bits, max_cycles)
            for pair, w in zip(pairs[sl], ps.counts(t[sl], my[sl], mx[sl], exclude[sl])):
                found[pair][1] += w
                found[pair][2].add(c)
            _accumulate(total, ps)
            passes += 1
    messages = [_message(xy, v[0], i, j, v[1]) for (i, j), v in found.items()]
    stats = total.stats(passes=passes, groups=ng, group_size=g, sources=n,
                        pairs=n * (n - 1) // 2, pes=pes,
                        mem_bits_used=memory_needed(min(2 * g, n), shape, metric=metric))
    return PondResult(arrival_order(messages), xy, shape, metric, stats)


def _pair(a, b) -> tuple[int, int]:
    return (int(a), int(b)) if a < b else (int(b), int(a))


def _spatial_groups(xy, g: int) -> list[np.ndarray]:
    """Split the ids into groups of at most g that are compact in the image (Z order), so
    that a meeting pass of two nearby groups ends early: its last pair meets sooner."""
    x = xy[:, 0].astype(np.int64)
    y = xy[:, 1].astype(np.int64)
    key = np.zeros(len(xy), dtype=np.int64)
    for b in range(16):
        key |= ((x >> b) & 1) << (2 * b) | ((y >> b) & 1) << (2 * b + 1)
    order = np.argsort(key, kind="stable")
    return [np.sort(order[k:k + g]) for k in range(0, len(xy), g)]


def _max_entries(n: int, shape, mem_bits: int, metric: str = "octagonal") -> int:
    lo, hi = 0, 1 << 22
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if memory_needed(n, shape, entries=mid, metric=metric) <= mem_bits:
            lo = mid
        else:
            hi = mid - 1
    return lo


def _accumulate(total: _Pass, ps: _Pass) -> None:
    total.cycles += ps.cycles
    total.io_cycles += ps.io_cycles
    total.instructions += ps.instructions
    total.syncs += ps.syncs
    total.wall += ps.wall
    total.steps = max(total.steps, ps.steps)
    total.prog = ps.prog
