"""Products of the Pebble_Pond messages against the wave simulation and Euclidean geometry."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from scipy.spatial import Delaunay

from host.pebble_pond import as_points, meeting_step, reference_messages
from host.pebble_pond.products import (
    cocircularity_events,
    compare_with_euclidean,
    euclidean_gabriel_graph,
    gabriel_graph,
    graph_agreement,
    meeting_histogram,
    nearest_neighbours,
    voronoi_labels,
)
from host.pebble_pond.waves import simulate_waves
from tests.strategies import pond_metrics, pond_point_sets


@given(pond_point_sets(), pond_metrics())
def test_gabriel_graphs_grow_with_k_and_end_at_the_complete_graph(case, metric):
    points, shape = case
    msgs = reference_messages(points, shape, metric=metric)
    n = len(points)
    graphs = [gabriel_graph(msgs, k) for k in range(max(n - 1, 1))]
    for a, b in itertools.pairwise(graphs):
        assert a <= b
    assert graphs[-1] == set(itertools.combinations(range(n), 2))


@given(pond_point_sets(min_points=2), pond_metrics())
def test_a_nearest_neighbour_meets_its_source_no_later_than_any_other(case, metric):
    points, shape = case
    xy, _ = as_points(points, shape)
    nn = nearest_neighbours(reference_messages(points, shape, metric=metric), len(xy))
    for k in range(len(xy)):
        steps = [int(meeting_step(*(xy[o] - xy[k]), metric)) for o in range(len(xy)) if o != k]
        assert int(meeting_step(*(xy[nn[k]] - xy[k]), metric)) == min(steps)


@given(pond_point_sets(), pond_metrics())
def test_the_meeting_histogram_counts_every_pair_once_at_its_meeting_step(case, metric):
    points, shape = case
    xy, _ = as_points(points, shape)
    h = meeting_histogram(reference_messages(points, shape, metric=metric))
    steps = [int(meeting_step(*(xy[j] - xy[i]), metric))
             for i, j in itertools.combinations(range(len(xy)), 2)]
    assert h.sum() == len(steps)
    assert all(h[t] == steps.count(t) for t in range(len(h)))


@given(pond_point_sets(max_rows=20, max_cols=24, min_points=1, max_points=6), pond_metrics())
def test_voronoi_labels_are_the_first_simulated_wave_with_the_lowest_id_on_ties(case, metric):
    points, shape = case
    labels = voronoi_labels(points, shape, metric=metric)
    expected = np.full(shape, -1)
    for _, waves in simulate_waves(points, shape, metric=metric, steps=sum(shape)):
        for k in range(len(waves)):  # lowest id first
            expected[(expected < 0) & waves[k]] = k
        if (expected >= 0).all():
            break
    assert np.array_equal(labels, expected)


@given(pond_point_sets(max_rows=16, max_cols=20, min_points=3, max_points=6), pond_metrics())
def test_cocircularity_events_are_pixels_three_simulated_fronts_reach_in_one_step(case, metric):
    points, shape = case
    for first_only in (True, False):
        got = {(e.t, e.x, e.y, e.sources)
               for e in cocircularity_events(points, shape, metric=metric,
                                             first_only=first_only)}
        expected = set()
        before = None
        for t, waves in simulate_waves(points, shape, metric=metric, steps=sum(shape)):
            fronts = waves if before is None else waves & ~before
            covered_before = np.zeros(shape, bool) if before is None else before.any(0)
            count = fronts.sum(0)
            for y, x in zip(*np.nonzero(count >= 3)):
                if first_only and covered_before[y, x]:
                    continue
                expected.add((t, int(x), int(y), tuple(np.nonzero(fronts[:, y, x])[0].tolist())))
            before = waves.copy()
        assert got == expected


def test_euclidean_gabriel_graph_of_a_square_with_its_centre():
    # corners (0,0) (4,0) (0,4) (4,4) and centre (2,2): the diagonals' circles hold the
    # centre; the sides' circles hold nothing (the centre is on none of them strictly)
    pts = [(0, 0), (4, 0), (2, 2), (0, 4), (4, 4)]
    gg0 = euclidean_gabriel_graph(pts, 0, (5, 5))
    # ids in line-scan order: (0,0)=0 (4,0)=1 (2,2)=2 (0,4)=3 (4,4)=4
    assert (0, 4) not in gg0 and (1, 3) not in gg0
    assert {(0, 2), (1, 2), (2, 3), (2, 4)} <= gg0
    assert (0, 4) in euclidean_gabriel_graph(pts, 1, (5, 5))


def test_the_euclidean_gabriel_graph_is_a_subgraph_of_the_delaunay_triangulation():
    rng = np.random.default_rng(5)
    xy = rng.random((60, 2)) * 1000
    pts = np.round(xy).astype(int)
    pts = np.unique(pts, axis=0)
    ordered, _ = as_points(pts, (1001, 1001))
    tri = Delaunay(ordered)
    dl = set()
    for s in tri.simplices:
        for a, b in itertools.combinations(sorted(s.tolist()), 2):
            dl.add((a, b))
    assert euclidean_gabriel_graph(pts, 0, (1001, 1001)) <= dl


def test_graph_agreement_is_jaccard_and_recall():
    a = graph_agreement({(0, 1), (1, 2)}, {(1, 2), (2, 3), (0, 3)})
    assert a["jaccard"] == pytest.approx(1 / 4) and a["recall"] == pytest.approx(1 / 3)


def test_octagonal_gabriel_graphs_reach_a_mean_jaccard_of_0_9_against_euclidean_ones():
    # the design note's quality claim, on four fixed random sets of 50-100 points, 256x256
    r = compare_with_euclidean(metrics=("octagonal",), sets=4, seed=1)
    assert np.mean([v["jaccard"] for v in r["octagonal"].values()]) >= 0.9
    assert min(v["recall"] for v in r["octagonal"].values()) >= 0.95
