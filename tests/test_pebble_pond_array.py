"""programs/pebble_pond.asm on the emulated machine against the brute-force reference."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.errors import UserError
from host.pebble_pond import (
    max_sources,
    meeting_step,
    memory_needed,
    reference_messages,
    report_examples,
    run,
    tau,
)
from tests.strategies import (
    POND_METRICS,
    pond_horizons,
    pond_machines,
    pond_metrics,
    pond_point_sets,
)


@given(pond_point_sets(max_rows=24, max_cols=40, max_points=8), pond_metrics(),
       pond_horizons(), st.data())
def test_the_arrays_messages_equal_the_reference_in_every_field(case, metric, horizon, data):
    points, shape = case
    pes = data.draw(pond_machines(shape[1]))
    r = run(points, shape, metric=metric, horizon=horizon, pes=pes)
    assert r.messages == reference_messages(points, shape, metric=metric, horizon=horizon)


@given(pond_point_sets(max_rows=20, max_cols=30, min_points=2, max_points=6), pond_metrics())
def test_a_binary_image_gives_the_same_messages_as_its_points(case, metric):
    points, shape = case
    img = np.zeros(shape, dtype=bool)
    img[points[:, 1], points[:, 0]] = True
    assert run(img, metric=metric, pes=64).messages == \
        run(points, shape, metric=metric, pes=64).messages


@pytest.mark.parametrize("metric", POND_METRICS)
def test_the_first_overlap_of_two_waves_always_has_a_pixel_in_row_my(metric):
    # the program's pair test rests on this: for every offset (dx, dy) the pixels of the
    # first overlap include one in row floor((y_i + y_j) / 2)
    yy, xx = np.mgrid[-40:41, -40:41]
    for dx, dy in itertools.product(range(-30, 31), range(0, 31)):
        if (dx, dy) == (0, 0):
            continue
        t = int(meeting_step(dx, dy, metric))
        overlap = np.maximum(tau(xx, yy, metric), tau(xx - dx, yy - dy, metric)) <= t
        assert overlap[yy == dy // 2].any(), (dx, dy)


# --- metamorphic properties ---------------------------------------------------------------
def by_pair(messages):
    return {(m.i, m.j): m for m in messages}


@given(pond_point_sets(max_rows=20, max_cols=24, min_points=2, max_points=6), pond_metrics(),
       st.integers(0, 6), st.integers(0, 6))
def test_translation_changes_only_the_midpoint_coordinates(case, metric, ox, oy):
    points, (rows, cols) = case
    a = run(points, (rows, cols), metric=metric, pes=64).messages
    b = run(points + np.array([ox, oy]), (rows + oy, cols + ox), metric=metric, pes=64).messages
    assert [(m.t, m.i, m.j, m.waves, m.theta) for m in a] == \
        [(m.t, m.i, m.j, m.waves, m.theta) for m in b]
    assert [(m.x + ox, m.y + oy) for m in a] == [(m.x, m.y) for m in b]


@given(pond_point_sets(max_rows=20, max_cols=24, min_points=2, max_points=7), pond_metrics(),
       st.randoms(use_true_random=False))
def test_shuffling_the_input_points_changes_nothing(case, metric, rnd):
    points, shape = case
    order = list(range(len(points)))
    rnd.shuffle(order)
    assert run(points[order], shape, metric=metric, pes=32).messages == \
        run(points, shape, metric=metric, pes=32).messages


def _ids(points):
    order = np.lexsort((points[:, 0], points[:, 1]))
    ids = np.empty(len(points), dtype=int)
    ids[order] = np.arange(len(points))
    return ids


@given(pond_point_sets(max_rows=20, max_cols=20, min_points=2, max_points=6), pond_metrics())
def test_a_quarter_turn_permutes_ids_and_adds_90_degrees_to_theta(case, metric):
    # (x, y) -> (rows - 1 - y, x) on a cols x rows image; every schedule's ball is symmetric
    # under it (tau depends on max(|dx|, |dy|) and |dx| + |dy| only)
    points, (rows, cols) = case
    turned = np.stack([rows - 1 - points[:, 1], points[:, 0]], axis=1)
    a = by_pair(run(points, (rows, cols), metric=metric, pes=32).messages)
    b = by_pair(run(turned, (cols, rows), metric=metric, pes=32).messages)
    ia, ib = _ids(points), _ids(turned)
    for k, l in itertools.combinations(range(len(points)), 2):
        ma = a[tuple(sorted((ia[k], ia[l])))]
        mb = b[tuple(sorted((ib[k], ib[l])))]
        assert mb.t == ma.t
        assert mb.theta == (ma.theta + 90) % 180
        d = points[l] - points[k]
        if d[0] % 2 == 0 and d[1] % 2 == 0:  # the midpoint is exact: it turns with the set
            assert (mb.x, mb.y) == (rows - 1 - ma.y, ma.x)
            assert mb.waves == ma.waves


@given(pond_point_sets(max_rows=20, max_cols=20, min_points=2, max_points=6), pond_metrics())
def test_a_mirror_permutes_ids_and_maps_theta_to_180_minus_theta(case, metric):
    points, (rows, cols) = case
    mirrored = np.stack([cols - 1 - points[:, 0], points[:, 1]], axis=1)
    a = by_pair(run(points, (rows, cols), metric=metric, pes=32).messages)
    b = by_pair(run(mirrored, (rows, cols), metric=metric, pes=32).messages)
    ia, ib = _ids(points), _ids(mirrored)
    for k, l in itertools.combinations(range(len(points)), 2):
        ma = a[tuple(sorted((ia[k], ia[l])))]
        mb = b[tuple(sorted((ib[k], ib[l])))]
        assert mb.t == ma.t and mb.theta == (180 - ma.theta) % 180
        if (points[l, 0] - points[k, 0]) % 2 == 0:
            assert mb.waves == ma.waves and mb.x == cols - 1 - ma.x


# --- the 1989 report's examples on the array -----------------------------------------------------
def test_the_seeds_vertical_and_horizontal_sets_on_the_array():
    v = run(report_examples.VERTICAL, report_examples.SHAPE, pes=32).messages
    assert [(m.i, m.j, m.x, m.y, m.waves, m.theta) for m in v] == [
        (0, 1, 14, 4, 0, 0), (1, 2, 14, 13, 0, 0), (0, 2, 14, 10, 1, 0)]
    h = by_pair(run(report_examples.HORIZONTAL, report_examples.SHAPE, pes=32).messages)
    assert [(h[p].x, h[p].y, h[p].waves, h[p].theta) for p in [(0, 1), (1, 2), (0, 2)]] == \
        [(4, 9, 0, 90), (13, 9, 0, 90), (9, 9, 1, 90)]


@pytest.mark.parametrize("cls,images,expected", [
    (1, report_examples.CLASS1, [(45, 0), (108, 0), (90, 1)]),
    (0, report_examples.CLASS0, [(135, 0), (72, 0), (90, 1)])])
def test_the_seeds_triangle_classes_on_the_array(cls, images, expected):
    for points in images:
        msgs = run(points, (16, 16), pes=16).messages
        assert [(m.theta, m.waves) for m in msgs] == expected


# --- cycles -------------------------------------------------------------------------------
@pytest.mark.parametrize("cols", [8, 40, 128])
def test_one_source_costs_the_one_hot_rows_and_nothing_else(cols):
    # start: 6 cycles; one-hot rows: st, ld, addi, loop = 4 per column; li r12, li r7; li,
    # bne (not the count mode); li, bne (no run-out); beq (no meeting to wait for); halt
    r = run([(0, 0)], (4, cols), pes=max(cols, 8))
    assert r.messages == [] and r.stats["cycles"] == 6 + 4 * cols + 2 + 2 + 2 + 2


def test_cycles_are_the_same_on_every_run_and_every_machine_width():
    pts = [(3, 1), (10, 7), (0, 12), (15, 15)]
    a = run(pts, (16, 16), pes=16).stats["cycles"]
    assert run(pts, (16, 16), pes=16).stats["cycles"] == a
    assert run(pts, (16, 16), pes=1024).stats["cycles"] == a


def test_io_cycles_are_one_per_source_and_one_per_table_row():
    pts = [(3, 1), (10, 7), (0, 12), (15, 15)]
    r = run(pts, (16, 16), pes=16)
    # 4 source pixels; tables: ACTIVE 1 row, PMY 4 bits, PMX 4 bits, SRCY 4 bits (16 rows,
    # 16 columns: one packed row each)
    assert r.stats["io_cycles"] == 4 + 1 + 4 + 4 + 4


def test_a_horizon_stops_the_run_at_that_step():
    pts = [(0, 0), (20, 0)]
    r = run(pts, (4, 24), pes=24, horizon=5)
    assert r.messages == [] and r.stats["steps"] == 5
    assert run(pts, (4, 24), pes=24).stats["steps"] == 10


# --- bad input ----------------------------------------------------------------------------
def test_an_image_wider_than_the_array_is_a_user_error():
    with pytest.raises(UserError, match="64 columns wide but the array has 32 PEs"):
        run([(0, 0), (63, 0)], (8, 64), pes=32)


def test_more_sources_than_memory_holds_is_a_user_error_that_says_how_many_fit():
    shape = (60, 60)
    fit = max_sources(shape, mem_bits=2048)
    assert memory_needed(fit, shape) <= 2048 < memory_needed(fit + 1, shape)
    pts = [(x, 0) for x in range(fit + 1)]
    with pytest.raises(UserError, match=rf"at most {fit} sources fit"):
        run(pts, shape, pes=64, mem_bits=2048)
    assert len(run(pts[:fit], shape, pes=64, mem_bits=2048).messages) == fit * (fit - 1) // 2


def test_duplicate_points_on_the_array_are_a_user_error():
    with pytest.raises(UserError, match="duplicate point"):
        run([(1, 1), (1, 1)], (4, 4), pes=8)


def test_a_horizon_below_one_is_a_user_error():
    with pytest.raises(UserError, match="horizon"):
        run([(1, 1), (2, 2)], (4, 4), pes=8, horizon=0)


# --- products from the array's own wave planes ---------------------------------------------
@given(pond_point_sets(max_rows=16, max_cols=20, min_points=1, max_points=6), pond_metrics())
def test_voronoi_labels_and_cocircularities_from_the_arrays_waves_match_the_closed_forms(
        case, metric):
    from host.pebble_pond.products import (
        cocircularity_events,
        cocircularity_from_waves,
        voronoi_from_waves,
        voronoi_labels,
    )

    points, shape = case
    # with frames and a horizon the waves spread to the horizon: long enough to fill it
    r = run(points, shape, metric=metric, pes=32, frames=True, horizon=sum(shape))
    frames = r.frames
    # frames of steps 0 .. horizon-1 (the last step only tests pairs); tau <= rows+cols-2
    assert r.stats["steps"] == sum(shape) and len(frames) == sum(shape)
    assert r.messages == reference_messages(points, shape, metric=metric)
    assert np.array_equal(voronoi_from_waves(frames), voronoi_labels(points, shape,
                                                                     metric=metric))
    got = cocircularity_from_waves(frames)
    assert got == cocircularity_events(points, shape, metric=metric)


# --- more sources than one pass holds -------------------------------------------------------
@given(pond_point_sets(max_rows=12, max_cols=16, min_points=5, max_points=10), pond_metrics(),
       pond_horizons(), st.integers(4, 7))
def test_a_multipass_run_gives_exactly_the_reference_messages(case, metric, horizon, fit):
    # squeeze PE memory so that only `fit` sources fit: groups of fit // 2 sources
    points, shape = case
    if len(points) <= fit:
        fit = len(points) - 1
    mem = memory_needed(fit, shape)
    r = run(points, shape, metric=metric, horizon=horizon, pes=32, mem_bits=mem,
            multipass=True)
    assert r.messages == reference_messages(points, shape, metric=metric, horizon=horizon)
    assert r.stats["passes"] > 1 and r.stats["group_size"] == max_sources(shape, mem) // 2


def test_without_multipass_too_many_sources_names_the_option():
    pts = [(x, 0) for x in range(12)]
    with pytest.raises(UserError, match="multipass=True"):
        run(pts, (8, 16), pes=16, mem_bits=memory_needed(6, (8, 16)))


def test_a_machine_width_that_is_not_a_multiple_of_8_is_a_user_error():
    with pytest.raises(UserError, match="multiple of 8"):
        run([(1, 1), (3, 3)], (8, 8), pes=20)


@pytest.mark.parametrize("metric,per_three,per_tail", [("chessboard", 14, 8),
                                                       ("city-block", 17, 8)])
def test_a_dilation_costs_the_documented_cycles_per_row_of_the_band(metric, per_three,
                                                                    per_tail):
    # one source in the middle of a 101-row image, run out to horizon h: steps 1..h, waves
    # dilated at steps 1..h-1 over the band of 2t + 1 rows.  Second differences of the
    # cycle count leave exactly the change in the dilation's row loop: 3 rows in a group
    # (square: 4 cycles a row, cross: 5, plus addi and blt), the 0-2 rows left one by one.
    def cycles(h):
        return run([(20, 50)], (101, 40), metric=metric, pes=40, frames=True,
                   horizon=h).stats["cycles"]

    def loop(rows):
        return per_three * (rows // 3) + per_tail * (rows % 3)

    c = {h: cycles(h) for h in range(2, 9)}
    for h in range(2, 7):
        second = (c[h + 2] - c[h + 1]) - (c[h + 1] - c[h])
        assert second == loop(2 * (h + 1) + 1) - loop(2 * h + 1), h
