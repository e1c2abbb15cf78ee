"""The brute-force Pebble_Pond reference against an explicit wave simulation and the 1989 report."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage
from skimage.morphology import octagon

from host.errors import UserError
from host.pebble_pond import (
    Message,
    as_points,
    meeting_step,
    reference_messages,
    schedule,
    tau,
    theta_degrees,
)
from host.pebble_pond import report_examples as seed_examples
from host.pebble_pond.waves import arrival_steps, footprint, simulate_waves
from tests.strategies import POND_METRICS, pond_metrics, pond_point_sets


def simulated_messages(points, shape, metric):
    """Messages read off an explicit SciPy wave simulation (no closed forms)."""
    xy, (rows, cols) = as_points(points, shape)
    n = len(xy)
    met: dict[tuple[int, int], int] = {}
    before = None
    out = []
    steps = rows + cols  # every pair meets within max(rows, cols) steps
    for t, waves in simulate_waves(xy, shape, metric=metric, steps=steps):
        if t > 0:
            for i, j in itertools.combinations(range(n), 2):
                if (i, j) not in met and (waves[i] & waves[j]).any():
                    met[(i, j)] = t
                    mx = (xy[i, 0] + xy[j, 0]) // 2
                    my = (xy[i, 1] + xy[j, 1]) // 2
                    covered = before[:, my, mx].copy()
                    covered[[i, j]] = False
                    dx, dy = xy[j] - xy[i]
                    out.append(Message(t, i, j, int(mx), int(my), int(covered.sum()),
                                       theta_degrees(int(dx), int(dy))))
        before = waves.copy()
        if len(met) == n * (n - 1) // 2:
            break
    return sorted(out, key=lambda m: (m.t, m.i, m.j))


@given(pond_point_sets(max_rows=24, max_cols=30, max_points=7), pond_metrics())
def test_reference_messages_equal_an_explicit_wave_simulation(case, metric):
    points, shape = case
    assert reference_messages(points, shape, metric=metric) == \
        simulated_messages(points, shape, metric)


@given(pond_point_sets(max_rows=20, max_cols=20, min_points=1, max_points=4), pond_metrics(),
       st.integers(0, 25))
def test_tau_is_the_step_a_clipped_dilated_wave_first_covers_a_pixel(case, metric, steps):
    points, shape = case
    reach = arrival_steps(points, shape, metric=metric)
    for t, waves in simulate_waves(points, shape, metric=metric, steps=steps):
        assert np.array_equal(waves, reach <= t)


@pytest.mark.parametrize("squares,crosses", [(1, 0), (0, 1), (1, 1), (2, 1), (2, 3), (4, 4)])
def test_squares_and_crosses_in_any_order_give_the_skimage_octagon(squares, crosses):
    r = squares + crosses
    for order in set(itertools.permutations(["square"] * squares + ["cross"] * crosses)):
        img = np.zeros((2 * r + 3, 2 * r + 3), dtype=bool)
        img[r + 1, r + 1] = True
        for kind in order:
            img = ndimage.binary_dilation(img, structure=footprint(kind))
        expected = octagon(2 * squares + 1, crosses) if crosses else np.ones((2 * r + 1,) * 2)
        assert np.array_equal(img[1:-1, 1:-1], expected.astype(bool)), order


def test_schedules_alternate_as_named():
    assert schedule("octagonal", 3) == ["square", "cross", "square"]
    assert schedule("octagonal-cross-first", 3) == ["cross", "square", "cross"]
    assert set(schedule("chessboard", 5)) == {"square"}
    assert set(schedule("city-block", 5)) == {"cross"}


@pytest.mark.parametrize("metric", POND_METRICS)
def test_meeting_step_is_the_least_max_of_the_two_reach_steps(metric):
    # min over all pixels q of max(tau(q - p_i), tau(q - p_j)), searched on a wide grid
    yy, xx = np.mgrid[-30:31, -30:31]
    for dx, dy in itertools.product(range(-12, 13), range(0, 13)):
        best = np.maximum(tau(xx, yy, metric), tau(xx - dx, yy - dy, metric)).min()
        if (dx, dy) != (0, 0):
            assert meeting_step(dx, dy, metric) == best, (dx, dy)


# --- the 1989 report's worked examples ---------------------------------------------------
SEED_VERTICAL = seed_examples.VERTICAL
SEED_HORIZONTAL = seed_examples.HORIZONTAL


def fields(messages, *names):
    return [tuple(getattr(m, n) for n in names) for m in messages]


def test_seed_vertical_set_gives_the_printed_midpoints_theta_and_waves():
    msgs = reference_messages(SEED_VERTICAL, (32, 32))
    # seed: t:3 0-1 (14,4) #0 0 ; t:5 1-2 (14,13) #0 0 ; t:9 0-2 (14,10) #1 0
    assert fields(msgs, "i", "j", "x", "y", "waves", "theta") == [
        (0, 1, 14, 4, 0, 0), (1, 2, 14, 13, 0, 0), (0, 2, 14, 10, 1, 0)]
    assert [m.t for m in msgs if (m.i, m.j) in ((0, 1), (0, 2))] == [3, 9]


def test_seed_horizontal_set_gives_the_printed_midpoints_theta_and_waves():
    msgs = reference_messages(SEED_HORIZONTAL, (32, 32))
    by_pair = {(m.i, m.j): m for m in msgs}
    assert (by_pair[0, 1].x, by_pair[0, 1].y, by_pair[0, 1].waves, by_pair[0, 1].theta) == \
        (4, 9, 0, 90)
    assert (by_pair[1, 2].x, by_pair[1, 2].y, by_pair[1, 2].waves, by_pair[1, 2].theta) == \
        (13, 9, 0, 90)
    assert (by_pair[0, 2].x, by_pair[0, 2].y, by_pair[0, 2].waves, by_pair[0, 2].theta) == \
        (9, 9, 1, 90)
    assert (by_pair[0, 1].t, by_pair[0, 2].t) == (4, 9)


@pytest.mark.parametrize("metric", POND_METRICS)
def test_no_collinear_triple_reproduces_the_seeds_printed_meeting_steps(metric):
    found = set()
    for d1 in range(1, 40):
        for d2 in range(1, 40):
            found.add((int(meeting_step(0, d1, metric)), int(meeting_step(0, d2, metric)),
                       int(meeting_step(0, d1 + d2, metric))))
    assert (3, 5, 9) not in found and (4, 4, 9) not in found


CLASS1 = seed_examples.CLASS1
CLASS0 = seed_examples.CLASS0


@pytest.mark.parametrize("points", CLASS1)
def test_seed_triangle_class_1_gives_the_printed_theta_and_waves_in_arrival_order(points):
    msgs = reference_messages(points, (16, 16))
    assert fields(msgs, "theta", "waves") == [(45, 0), (108, 0), (90, 1)]


@pytest.mark.parametrize("points", CLASS0)
def test_seed_triangle_class_0_gives_the_printed_theta_and_waves_in_arrival_order(points):
    msgs = reference_messages(points, (16, 16))
    assert fields(msgs, "theta", "waves") == [(135, 0), (72, 0), (90, 1)]


def test_the_seeds_printed_class1_2_and_class1_3_points_are_class_0_shapes():
    for points in seed_examples.CLASS1_AS_PRINTED[1:]:
        msgs = reference_messages(points, (16, 16))
        assert fields(msgs, "theta", "waves") == [(135, 0), (72, 0), (90, 1)]


def test_the_seeds_example_edge_from_8_4_to_5_5_has_theta_108():
    assert theta_degrees(5 - 8, 5 - 4) == 108


def test_theta_is_zero_for_vertical_and_ninety_for_horizontal_edges():
    assert theta_degrees(0, 7) == 0 and theta_degrees(7, 0) == 90
    assert theta_degrees(-1, 1) == 135 and theta_degrees(1, 1) == 45


# --- properties of the definitions ------------------------------------------------------
@given(pond_point_sets(), pond_metrics())
def test_every_pair_meets_exactly_once_with_i_less_than_j(case, metric):
    points, shape = case
    msgs = reference_messages(points, shape, metric=metric)
    n = len(points)
    assert sorted((m.i, m.j) for m in msgs) == list(itertools.combinations(range(n), 2))
    assert msgs == sorted(msgs, key=lambda m: (m.t, m.i, m.j))


@given(pond_point_sets(), pond_metrics(), st.integers(0, 20))
def test_a_horizon_keeps_exactly_the_messages_up_to_that_step(case, metric, horizon):
    points, shape = case
    full = reference_messages(points, shape, metric=metric)
    assert reference_messages(points, shape, metric=metric, horizon=horizon) == \
        [m for m in full if m.t <= horizon]


@given(pond_point_sets(max_points=8))
def test_a_binary_image_and_its_point_list_give_the_same_messages(case):
    points, shape = case
    img = np.zeros(shape, dtype=bool)
    if len(points):
        img[points[:, 1], points[:, 0]] = True
    assert reference_messages(img, None) == reference_messages(points, shape)


def test_duplicate_points_are_a_user_error():
    with pytest.raises(UserError, match="duplicate point"):
        reference_messages([(1, 2), (3, 4), (1, 2)], (8, 8))


def test_a_point_outside_the_shape_is_a_user_error_that_names_it():
    with pytest.raises(UserError, match=r"point 1 \(x=8, y=0\) is outside the 8x8 image"):
        reference_messages([(0, 0), (8, 0)], (8, 8))


def test_an_unknown_metric_is_a_user_error():
    with pytest.raises(UserError, match="unknown metric"):
        reference_messages([(0, 0)], (8, 8), metric="euclidean")
