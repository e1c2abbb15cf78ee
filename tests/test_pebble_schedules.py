"""The periodic schedules: closed forms from the elements' support values, against the
simulated waves, the four closed forms of the report's schedules, and the array."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.pebble_pond import METRICS, meeting_step, reference_messages, run, tau
from host.pebble_pond.schedules import (
    ARRAY_METRICS,
    PATTERNS,
    schedule_meeting_step,
    schedule_tau,
)
from host.pebble_pond.waves import simulate_waves
from tests.strategies import pond_point_sets

NEW = ("octagonal-2of5", "octagonal-5of12")


def test_every_metric_runs_on_the_array_and_has_a_pattern():
    assert set(METRICS) == set(ARRAY_METRICS) and set(METRICS) <= set(PATTERNS)


@pytest.mark.parametrize("metric", ["octagonal", "octagonal-cross-first", "chessboard",
                                    "city-block"])
def test_the_support_value_forms_equal_the_reports_closed_forms(metric):
    dx, dy = np.meshgrid(np.arange(-50, 51), np.arange(-50, 51))
    assert np.array_equal(schedule_tau(dx, dy, metric), tau(dx, dy, metric))
    assert np.array_equal(schedule_meeting_step(dx, dy, metric), meeting_step(dx, dy, metric))


@pytest.mark.parametrize("metric", [*NEW, "hexadecagonal", "segments-octagonal"])
def test_the_closed_forms_are_the_unclipped_simulated_waves(metric):
    from scipy import ndimage

    from host.pebble_pond.schedules import ELEMENTS, element_of_step

    r = 45
    w = np.zeros((2 * r + 1, 2 * r + 1), bool)
    w[r, r] = True
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    for t in range(1, 40):
        fp = np.zeros((5, 5), bool)
        for dx, dy in ELEMENTS[element_of_step(metric, t)]:
            fp[2 + dy, 2 + dx] = True
        w = ndimage.binary_dilation(w, structure=fp)
        assert np.array_equal(w, schedule_tau(xx, yy, metric) <= t), t
        # the meeting step: the first t at which two waves v apart overlap, i.e. v in w + w
        both = ndimage.binary_dilation(w, structure=w[r - 20:r + 21, r - 20:r + 21]) \
            if t <= 10 else None
        if both is not None:
            near = (np.abs(xx) <= 20) & (np.abs(yy) <= 20)
            assert np.array_equal(both[near], (schedule_meeting_step(xx, yy, metric) <= t)[near])


@given(pond_point_sets(max_rows=18, max_cols=20, min_points=1, max_points=4),
       st.sampled_from(NEW))
def test_the_clipped_simulation_of_the_new_schedules_is_the_closed_form(case, metric):
    points, shape = case
    from host.pebble_pond import as_points

    xy, (rows, cols) = as_points(points, shape)
    yy, xx = np.mgrid[0:rows, 0:cols]
    for t, waves in simulate_waves(points, shape, metric=metric, steps=rows + cols):
        for k, (x, y) in enumerate(xy):
            assert np.array_equal(waves[k], tau(xx - x, yy - y, metric) <= t)


@pytest.mark.parametrize("metric", NEW)
def test_the_first_overlap_of_two_waves_always_reaches_row_my(metric):
    # the array's pair test reads row my only (docs/pebble_pond.md): every offset up to 30
    for dx in range(-30, 31):
        for dy in range(0, 31):
            if dy == 0 and dx <= 0:
                continue
            t = int(meeting_step(dx, dy, metric))
            xs = np.arange(min(0, dx), max(0, dx) + 1)
            my = dy // 2
            assert ((tau(xs, my, metric) <= t) & (tau(xs - dx, my - dy, metric) <= t)).any()


@given(pond_point_sets(max_rows=20, max_cols=24, min_points=0, max_points=7),
       st.sampled_from(NEW), st.one_of(st.none(), st.integers(1, 12)))
def test_the_array_gives_the_reference_messages_for_the_new_schedules(case, metric, horizon):
    points, shape = case
    assert run(points, shape, metric=metric, pes=32, horizon=horizon).messages == \
        reference_messages(points, shape, metric=metric, horizon=horizon)


@given(pond_point_sets(max_rows=9, max_cols=11, max_points=7),
       st.sampled_from(list(METRICS)), st.sampled_from([1, 2, 3, 4]))
def test_a_fine_lattice_is_the_reference_on_the_scaled_image(case, metric, scale):
    from host.pebble_pond import gabriel_graph
    from host.pebble_pond.reference import as_points
    from host.pebble_pond.schedules import fine_lattice_gabriel_graphs

    points, (rows, cols) = case
    xy, _ = as_points(points, (rows, cols))
    got = fine_lattice_gabriel_graphs(xy, (rows, cols), metric=metric, scale=scale)
    ref = reference_messages(xy * scale, (rows * scale, cols * scale), metric=metric)
    assert got == {k: gabriel_graph(ref, k) for k in range(3)}


def test_a_fine_lattice_needs_a_positive_scale():
    from host.errors import UserError
    from host.pebble_pond.schedules import fine_lattice_gabriel_graphs

    with pytest.raises(UserError, match="scale"):
        fine_lattice_gabriel_graphs([(0, 0), (1, 1)], (2, 2), scale=0)
