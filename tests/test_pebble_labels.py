"""The order-K label program on the emulated machine against brute force from the closed
forms: the lists (ids and steps), VT(k), the messages of every pair of order <= K - 3."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.errors import UserError
from host.pebble_pond import higher_order_voronoi, reference_messages, run
from host.pebble_pond.labels import (
    NEIGHBOURS,
    memory_needed,
    program_text,
    propagate,
)
from host.pebble_pond.labels_reference import (
    reference_lists,
    reference_lists_kdtree,
    reference_low_order,
)
from host.pebble_pond.reference import as_points
from host.pebble_pond.structures import arrival_closed_form
from tests.strategies import pond_horizons, pond_machines, pond_point_sets

LABEL_METRICS = sorted(NEIGHBOURS)


@st.composite
def lattice_sets(draw, max_rows: int = 18, max_cols: int = 26):
    """Sources on a coarse lattice (spacing 2-4, an offset, some dropped): many waves tie,
    at the same step and at equal distances, where a first-K list is easiest to get wrong."""
    rows, cols = draw(st.integers(1, max_rows)), draw(st.integers(1, max_cols))
    gap = draw(st.integers(2, 4))
    oy, ox = draw(st.integers(0, gap - 1)), draw(st.integers(0, gap - 1))
    pts = [(x, y) for y in range(oy, rows, gap) for x in range(ox, cols, gap)]
    keep = draw(st.lists(st.booleans(), min_size=len(pts), max_size=len(pts)))
    pts = [p for p, k in zip(pts, keep) if k][:14]
    return np.array(pts, dtype=np.int64).reshape(-1, 2), (rows, cols)


def _check_against_brute_force(points, shape, metric, max_order, horizon, pes):
    r = run(points, shape, metric=metric, max_order=max_order, horizon=horizon, pes=pes,
            algorithm="labels")
    lists = r.labels
    ids, steps = reference_lists(r.points, shape, metric=metric, k=max_order + 3,
                                 last=lists.last)
    assert np.array_equal(lists.ids, ids) and np.array_equal(lists.steps, steps)
    ref = reference_messages(points, shape, metric=metric, horizon=horizon)
    assert r.messages == [m for m in ref if m.waves <= max_order]
    assert r.stats["algorithm"] == "labels" and r.stats["cycles"] > 0
    return r


@given(pond_point_sets(max_rows=16, max_cols=24, max_points=10),
       st.sampled_from(LABEL_METRICS), st.integers(0, 2), pond_horizons(), st.data())
def test_the_lists_and_messages_equal_brute_force(case, metric, max_order, horizon, data):
    points, shape = case
    pes = data.draw(pond_machines(shape[1]))
    _check_against_brute_force(points, shape, metric, max_order, horizon, pes)


@given(lattice_sets(), st.sampled_from(LABEL_METRICS), st.integers(0, 2))
def test_ties_on_a_lattice_are_exact(case, metric, max_order):
    points, shape = case
    _check_against_brute_force(points, shape, metric, max_order, None,
                               max(8, -(-shape[1] // 8) * 8))


@given(pond_point_sets(max_rows=14, max_cols=20, min_points=1, max_points=9),
       st.sampled_from(LABEL_METRICS), st.integers(1, 5))
def test_vt_k_from_the_lists_equals_the_wave_definition(case, metric, k):
    points, shape = case
    r = run(points, shape, metric=metric, max_order=2, pes=max(8, -(-shape[1] // 8) * 8),
            algorithm="labels")
    expected = higher_order_voronoi(arrival_closed_form(r.points, shape, metric=metric), k)
    assert np.array_equal(r.labels.voronoi(k), expected)


@pytest.mark.parametrize("metric", LABEL_METRICS)
def test_single_pixels_at_every_edge_and_one_row_images(metric):
    for shape in [(1, 1), (1, 9), (9, 1), (1, 16), (5, 16), (7, 17)]:
        rows, cols = shape
        corners = {(0, 0), (cols - 1, 0), (0, rows - 1), (cols - 1, rows - 1)}
        for pts in [[p] for p in sorted(corners)] + [sorted(corners)]:
            pes = max(8, -(-cols // 8) * 8)
            _check_against_brute_force(np.array(pts), shape, metric, 2, None, pes)


@pytest.mark.parametrize("metric", LABEL_METRICS)
def test_cycles_do_not_depend_on_the_machine_width(metric):
    pts, shape = np.array([(0, 0), (6, 2), (3, 7), (15, 9), (12, 4)]), (11, 16)
    a = run(pts, shape, metric=metric, max_order=1, pes=16, algorithm="labels")
    b = run(pts, shape, metric=metric, max_order=1, pes=64, algorithm="labels")
    assert a.messages == b.messages and a.stats["cycles"] == b.stats["cycles"]


def test_auto_takes_labels_only_where_it_runs_them():
    pts, shape = [(1, 1), (6, 2), (3, 7), (9, 9)], (12, 12)
    assert run(pts, shape, pes=16, metric="chessboard", max_order=1).stats["algorithm"] == \
        "labels"
    assert run(pts, shape, pes=16, metric="octagonal", max_order=1).stats["algorithm"] == \
        "planes"
    assert run(pts, shape, pes=16, metric="chessboard").stats["algorithm"] == "planes"
    small = memory_needed(4, shape, max_order=1, metric="chessboard") - 1
    r = run(pts, shape, pes=16, metric="chessboard", max_order=1, mem_bits=small)
    assert r.stats["algorithm"] == "planes"


def test_what_labels_cannot_do_is_refused_with_the_reason():
    pts, shape = [(1, 1), (6, 2), (3, 7)], (10, 10)
    with pytest.raises(UserError, match="fixed neighbourhoods"):
        run(pts, shape, pes=16, algorithm="labels")          # octagonal, the default
    with pytest.raises(UserError, match="not frames"):
        run(pts, shape, pes=16, metric="chessboard", algorithm="labels", frames=True)
    need = memory_needed(3, shape, metric="chessboard")
    with pytest.raises(UserError, match=f"mem_bits={need}"):
        run(pts, shape, pes=16, metric="chessboard", algorithm="labels", mem_bits=need - 1)
    r = run(pts, shape, pes=16, metric="chessboard", algorithm="labels", max_order=0)
    with pytest.raises(UserError, match="VT"):
        r.labels.voronoi(4)


def test_memory_grows_with_log_n_not_n():
    shape = (1024, 1024)
    assert memory_needed(1000, shape) < 4 * 32768
    assert memory_needed(1024, shape) == memory_needed(600, shape)
    assert memory_needed(1025, shape) > memory_needed(1024, shape)


def test_the_program_text_is_generated_whole():
    text = program_text(3, 4, 5, 9, "city-block")
    assert text.splitlines()[-1].strip() == "halt" and "gather_0:" in text


def test_propagate_reads_every_list_of_a_larger_run():
    rng = np.random.default_rng(2024)
    flat = rng.choice(64 * 64, 60, replace=False)
    xy, shape = as_points(np.stack([flat % 64, flat // 64], 1), (64, 64))
    lists, stats = propagate(xy, shape, metric="chessboard", pes=64,
                             mem_bits=memory_needed(60, shape))
    ids, steps = reference_lists(xy, shape, metric="chessboard", k=5, last=lists.last)
    assert np.array_equal(lists.ids, ids) and np.array_equal(lists.steps, steps)
    assert stats["steps"] == lists.last and stats["hw_s"] == stats["cycles"] / 10_000_000


@given(st.one_of(pond_point_sets(max_rows=20, max_cols=28, max_points=14), lattice_sets()),
       st.sampled_from(LABEL_METRICS), st.integers(0, 2))
def test_the_kdtree_references_equal_the_plain_definitions(case, metric, max_order):
    points, shape = case
    xy, _ = as_points(points, shape)
    k = max_order + 3
    a = reference_lists(xy, shape, metric=metric, k=k)
    b = reference_lists_kdtree(xy, shape, metric=metric, k=k)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    ref = reference_messages(xy, shape, metric=metric)
    assert reference_low_order(xy, shape, metric=metric, max_order=max_order) == \
        [m for m in ref if m.waves <= max_order]
