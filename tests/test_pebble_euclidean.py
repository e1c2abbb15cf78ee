"""The Delaunay-candidate Euclidean GG(k) against the every-pair brute force."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from host.pebble_pond.euclidean import euclidean_gabriel_graphs
from host.pebble_pond.products import euclidean_inside_counts
from tests.strategies import pond_point_sets


def _brute(points, shape, k_max):
    c = euclidean_inside_counts(points, shape)
    return {k: {p for p, v in c.items() if v <= k} for k in range(k_max + 1)}


@given(pond_point_sets(max_rows=40, max_cols=40, max_points=40), st.integers(0, 3))
def test_delaunay_candidates_give_the_brute_force_gabriel_graphs(case, k_max):
    points, shape = case
    assert euclidean_gabriel_graphs(points, shape, k_max=k_max) == _brute(points, shape, k_max)


@given(st.integers(2, 6), st.integers(2, 6), st.integers(1, 5), st.integers(0, 2))
def test_lattices_full_of_co_circular_sources_too(nx, ny, d, k_max):
    pts = np.array([(d * x, d * y) for x in range(nx) for y in range(ny)])
    shape = (d * ny, d * nx)
    assert euclidean_gabriel_graphs(pts, shape, k_max=k_max) == _brute(pts, shape, k_max)
