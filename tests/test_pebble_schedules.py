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
    FINE_METRICS,
    MARGIN,
    PATTERNS,
    fine_shape,
    schedule_meeting_step,
    schedule_tau,
)
from host.pebble_pond.waves import simulate_waves
from tests.strategies import pond_machines, pond_point_sets

NEW = ("octagonal-2of5", "octagonal-5of12")


def test_every_metric_runs_on_the_array_and_has_a_pattern():
    assert set(METRICS) == set(ARRAY_METRICS) | set(FINE_METRICS)
    assert set(ARRAY_METRICS) <= set(PATTERNS)
    assert all(base in PATTERNS and scale % 2 == 0 for base, scale in FINE_METRICS.values())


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
       st.sampled_from(ARRAY_METRICS), st.sampled_from([1, 2, 3, 4]))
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


# --- the fine-lattice metrics on the array ------------------------------------------------

FINE = sorted(FINE_METRICS)


def _clipped_waves(x, y, shape, base, margin, steps):
    """Iterated dilation of one source by ``base``'s elements, clipped to the image plus a
    margin, read inside the image after every step."""
    from host.pebble_pond.waves import footprint

    rows, cols = shape
    w = np.zeros((rows + 2 * margin, cols + 2 * margin), bool)
    w[y + margin, x + margin] = True
    for t in range(1, steps + 1):
        from scipy import ndimage

        fp = footprint(PATTERNS[base][(t - 1) % len(PATTERNS[base])])
        w = ndimage.binary_dilation(w, structure=fp, border_value=0)
        yield t, w[margin:margin + rows, margin:margin + cols]


@pytest.mark.parametrize("base", ["hexadecagonal", "segments-octagonal"])
def test_the_margin_makes_clipped_segment_waves_the_closed_form(base):
    # the array spreads the segment schedules on a rectangle with MARGIN pixels all round:
    # with it every source of every small shape (one row, one column, both parities) gives
    # the closed-form ball inside the image; the 16-gon needs all of it
    worst = {m: 0 for m in range(MARGIN + 1)}
    for shape in [(1, 9), (9, 1), (2, 11), (7, 9), (12, 5)]:
        yy, xx = np.mgrid[0:shape[0], 0:shape[1]]
        for y in range(shape[0]):
            for x in range(shape[1]):
                ball = [schedule_tau(xx - x, yy - y, base) <= t for t in range(41)]
                for m in worst:
                    for t, w in _clipped_waves(x, y, shape, base, m, 40):
                        if not np.array_equal(w, ball[t]):
                            worst[m] += 1
                            break
    assert worst[MARGIN] == 0
    if base == "hexadecagonal":
        assert worst[MARGIN - 1] > 0, "a smaller margin would do: say so in the docs"


@given(pond_point_sets(max_rows=9, max_cols=11, min_points=0, max_points=6),
       st.sampled_from(FINE), st.one_of(st.none(), st.integers(1, 30)), st.data())
def test_the_array_gives_the_reference_messages_on_a_fine_lattice(case, metric, horizon, data):
    points, shape = case
    scale = FINE_METRICS[metric][1]
    pes = data.draw(pond_machines(fine_shape(shape, scale, MARGIN)[1]), label="pes")
    got = run(points, shape, metric=metric, pes=pes, horizon=horizon)
    assert got.messages == reference_messages(points, shape, metric=metric, horizon=horizon)
    assert got.stats["lattice"] == {"scale": scale, "margin": MARGIN,
                                    "shape": list(fine_shape(shape, scale, MARGIN))}


@given(pond_point_sets(max_rows=7, max_cols=8, min_points=1, max_points=4),
       st.sampled_from(FINE))
def test_fine_lattice_frames_are_the_closed_form_and_the_simulation(case, metric):
    points, shape = case
    got = run(points, shape, metric=metric, pes=64, frames=True, horizon=12)
    yy, xx = np.mgrid[0:shape[0], 0:shape[1]]
    assert got.frames.shape[2:] == shape
    sim = [w.copy() for _, w in simulate_waves(points, shape, metric=metric,
                                               steps=len(got.frames) - 1)]
    for t, frame in enumerate(got.frames):
        assert np.array_equal(frame, sim[t])
        for k, (x, y) in enumerate(got.points):
            assert np.array_equal(frame[k], tau(xx - x, yy - y, metric) <= t)


@given(pond_point_sets(max_rows=6, max_cols=8, min_points=3, max_points=7),
       st.sampled_from(FINE))
def test_a_fine_lattice_multipass_run_gives_the_reference(case, metric):
    from host.pebble_pond import memory_needed

    points, shape = case
    got = run(points, shape, metric=metric, pes=64, multipass=True,
              mem_bits=memory_needed(4, shape, metric=metric))   # 4 waves fit at once
    assert got.messages == reference_messages(points, shape, metric=metric)
    assert (got.stats["passes"] > 1) == (len(points) > 4)


@given(pond_point_sets(max_rows=9, max_cols=11, max_points=7), st.sampled_from(FINE))
def test_the_fine_metrics_give_the_fine_lattice_graphs(case, metric):
    from host.pebble_pond import gabriel_graph
    from host.pebble_pond.schedules import fine_lattice_gabriel_graphs

    points, shape = case
    base, scale = FINE_METRICS[metric]
    ref = reference_messages(points, shape, metric=metric)
    assert fine_lattice_gabriel_graphs(points, shape, metric=base, scale=scale) == \
        {k: gabriel_graph(ref, k) for k in range(3)}


def test_a_fine_lattice_too_wide_for_the_array_says_how_many_pes():
    from host.errors import UserError

    with pytest.raises(UserError, match=r"takes 1027 PEs .*array has 1024"):
        run([(0, 0), (255, 0)], (1, 256), metric="hexadecagonal-x4")
    assert len(run([(0, 0), (255, 0)], (1, 256), metric="hexadecagonal-x4",
                   pes=1032).messages) == 1


def test_the_report_metrics_keep_their_program():
    # the segment kernels are assembled only for segment schedules: the report's programs
    # keep their words and cycles
    from host.pebble_pond import program_for

    assert program_for(3, (16, 16)).params["SEG"] == 0
    assert program_for(3, (16, 16), metric="hexadecagonal-x2").params["SEG"] == 1
    assert len(program_for(3, (16, 16), metric="hexadecagonal-x2")) > \
        len(program_for(3, (16, 16)))


@pytest.mark.parametrize("metric", sorted(METRICS))
def test_memory_needed_is_what_the_assembled_program_takes(metric):
    from host.pebble_pond import memory_needed, program_for

    for n in (1, 2, 5, 17):
        for shape in ((1, 1), (7, 9), (30, 20)):
            assert memory_needed(n, shape, metric=metric) == \
                program_for(n, shape, metric=metric).mem_required
