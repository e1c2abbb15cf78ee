"""VT(k), crossing clusters and co-convex sets against brute-force definitions, and read
off the array's own wave planes."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings

from host.pebble_pond import as_points, run, tau
from host.pebble_pond.structures import (
    arrival_closed_form,
    arrival_from_frames,
    coconvex_sets,
    crossing_clusters,
    higher_order_voronoi,
    voronoi_regions,
)
from host.pebble_pond.waves import simulate_waves
from tests.strategies import pond_metrics, pond_point_sets


def _tau_table(points, shape, metric):
    xy, (rows, cols) = as_points(points, shape)
    return xy, {(k, y, x): int(tau(x - xy[k, 0], y - xy[k, 1], metric))
                for k in range(len(xy)) for y in range(rows) for x in range(cols)}


@given(pond_point_sets(max_rows=12, max_cols=14, min_points=1, max_points=7), pond_metrics())
def test_vt_k_holds_the_k_first_waves_with_ties_to_the_lowest_ids(case, metric):
    points, shape = case
    xy, tt = _tau_table(points, shape, metric)
    arrival = arrival_closed_form(points, shape, metric=metric)
    for k in (1, 2, 3):
        got = higher_order_voronoi(arrival, k)
        for y in range(shape[0]):
            for x in range(shape[1]):
                ranked = sorted(range(len(xy)), key=lambda s: (tt[(s, y, x)], s))[:k]
                want = sorted(ranked) + [-1] * (k - len(ranked))
                assert got[y, x].tolist() == want


def test_vt_regions_name_each_set_once():
    arrival = arrival_closed_form([(1, 1), (8, 2), (4, 7)], (10, 10))
    idx, names = voronoi_regions(higher_order_voronoi(arrival, 2))
    assert sorted(names) == [(0, 1), (0, 2), (1, 2)] and idx.max() == 2


def _crossings_brute(points, shape, metric, gap, first_only, min_sources):
    xy, tt = _tau_table(points, shape, metric)
    rows, cols = shape
    out = set()
    steps = sorted({v for v in tt.values()})
    for t in steps:
        px = {}
        for y in range(rows):
            for x in range(cols):
                srcs = [s for s in range(len(xy)) if tt[(s, y, x)] == t]
                first = min(tt[(s, y, x)] for s in range(len(xy)))
                if len(srcs) >= 2 and (not first_only or first == t):
                    px[(y, x)] = srcs
        seen = set()
        for start in px:
            if start in seen:
                continue
            comp, stack = [], [start]
            seen.add(start)
            while stack:
                p = stack.pop()
                comp.append(p)
                for q in px:
                    if q not in seen and max(abs(q[0] - p[0]), abs(q[1] - p[1])) <= gap:
                        seen.add(q)
                        stack.append(q)
            srcs = sorted({s for p in comp for s in px[p]})
            if len(srcs) >= min_sources:
                ys = [p[0] for p in comp]
                xs = [p[1] for p in comp]
                out.add((t, sum(xs) // len(xs), sum(ys) // len(ys), len(comp), tuple(srcs)))
    return out


@settings(max_examples=30)
@given(pond_point_sets(max_rows=10, max_cols=12, min_points=2, max_points=6), pond_metrics())
def test_crossing_clusters_are_chains_of_crossings_within_the_gap(case, metric):
    points, shape = case
    arrival = arrival_closed_form(points, shape, metric=metric)
    for gap, first_only, ms in ((1, True, 3), (2, False, 2)):
        got = {(c.t, c.x, c.y, c.pixels, c.sources)
               for c in crossing_clusters(arrival, gap=gap, first_only=first_only,
                                          min_sources=ms)}
        assert got == _crossings_brute(points, shape, metric, gap, first_only, ms)


def _free_regions(free):
    rows, cols = free.shape
    seen, regions = set(), []
    for y, x in zip(*np.nonzero(free)):
        if (y, x) in seen:
            continue
        comp, stack = set(), [(int(y), int(x))]
        seen.add((int(y), int(x)))
        while stack:
            p = stack.pop()
            comp.add(p)
            for dy, dx in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                q = (p[0] + dy, p[1] + dx)
                if 0 <= q[0] < rows and 0 <= q[1] < cols and free[q] and q not in seen:
                    seen.add(q)
                    stack.append(q)
        regions.append(comp)
    return regions


def _coconvex_brute(points, shape, metric):
    xy, tt = _tau_table(points, shape, metric)
    rows, cols = shape
    first = np.array([[min(tt[(s, y, x)] for s in range(len(xy))) for x in range(cols)]
                      for y in range(rows)])
    out, prev = set(), None
    for t in range(int(first.max()) + 1):
        regions = _free_regions(first > t)
        for reg in regions:
            touches = any(p[0] in (0, rows - 1) or p[1] in (0, cols - 1) for p in reg)
            if touches or prev is None:
                continue
            parent = next(r for r in prev if reg <= r)
            p_touch = any(p[0] in (0, rows - 1) or p[1] in (0, cols - 1) for p in parent)
            split = sum(1 for r in regions if r <= parent) >= 2
            if not (p_touch or split):
                continue
            rim = {(p[0] + dy, p[1] + dx) for p in reg
                   for dy, dx in ((1, 0), (-1, 0), (0, 1), (0, -1))} - reg
            rim = {q for q in rim if 0 <= q[0] < rows and 0 <= q[1] < cols}
            srcs = tuple(s for s in range(len(xy)) if any(tt[(s, *q)] <= t for q in rim))
            if len(srcs) >= 3:
                ys = [p[0] for p in reg]
                xs = [p[1] for p in reg]
                out.add((t, sum(xs) // len(xs), sum(ys) // len(ys), len(reg), srcs))
        prev = regions
    return out


@settings(max_examples=30)
@given(pond_point_sets(max_rows=12, max_cols=12, min_points=3, max_points=7), pond_metrics())
def test_coconvex_sets_are_the_rings_round_newly_enclosed_regions(case, metric):
    points, shape = case
    got = {(e.t, e.x, e.y, e.pixels, e.sources)
           for e in coconvex_sets(arrival_closed_form(points, shape, metric=metric))}
    assert got == _coconvex_brute(points, shape, metric)


def test_a_ring_of_sources_encloses_its_centre():
    ring = [(10 + round(8 * np.cos(a)), 10 + round(8 * np.sin(a)))
            for a in np.linspace(0, 2 * np.pi, 9)[:-1]]
    enc = coconvex_sets(arrival_closed_form(ring, (21, 21)))
    assert any(len(e.sources) == 8 and abs(e.x - 10) <= 1 and abs(e.y - 10) <= 1 for e in enc)


@settings(max_examples=15)
@given(pond_point_sets(max_rows=10, max_cols=16, min_points=1, max_points=5), pond_metrics())
def test_the_arrival_array_read_off_the_arrays_wave_planes_is_the_closed_form(case, metric):
    points, shape = case
    r = run(points, shape, metric=metric, pes=16, frames=True, horizon=sum(shape))
    got = arrival_from_frames(r.frames)
    want = arrival_closed_form(points, shape, metric=metric, steps=len(r.frames))
    assert np.array_equal(got, want)
    # and so every wave-plane product is the closed form's
    assert np.array_equal(higher_order_voronoi(got, 2, cut=len(r.frames)),
                          higher_order_voronoi(want, 2, cut=len(r.frames)))
    assert crossing_clusters(got, cut=len(r.frames)) == crossing_clusters(want,
                                                                          cut=len(r.frames))
    assert coconvex_sets(got, cut=len(r.frames)) == coconvex_sets(want, cut=len(r.frames))
    # run(arrival=True) keeps only the arrival array, read off the same planes
    a = run(points, shape, metric=metric, pes=16, arrival=True, horizon=sum(shape))
    assert np.array_equal(a.arrival, got) and a.stats["frames"] == len(r.frames)
    assert a.frames is None and a.messages == r.messages


def test_the_simulated_waves_give_the_same_arrival_array():
    pts, shape = [(2, 3), (9, 1), (5, 8)], (11, 12)
    frames = np.stack([w.copy() for _, w in simulate_waves(pts, shape, steps=12)])
    assert np.array_equal(arrival_from_frames(frames),
                          arrival_closed_form(pts, shape, steps=len(frames)))
