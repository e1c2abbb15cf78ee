"""The co-variance histogram, collinear sets, triggers and message formats against
brute-force definitions from the source coordinates."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.errors import UserError
from host.pebble_pond import (
    METRICS,
    as_points,
    decode,
    encode,
    meeting_step,
    reference_messages,
    run,
    tau,
    theta_degrees,
)
from host.pebble_pond.formats import MessageFormat
from host.pebble_pond.statistics import (
    collinear_sets,
    covariance_histogram,
    default_threshold,
    spikes,
    triggers,
)
from tests.strategies import pond_metrics, pond_point_sets
from tests.strategies_pond import lattices, message_formats, messages_for


@given(pond_point_sets(min_points=2, max_points=8), pond_metrics(), st.integers(1, 36))
def test_the_covariance_histogram_counts_pairs_by_meeting_step_and_direction(case, metric,
                                                                             bins):
    points, shape = case
    xy, _ = as_points(points, shape)
    h2, h1 = covariance_histogram(reference_messages(points, shape, metric=metric),
                                  theta_bins=bins)
    want = np.zeros_like(h2)
    for i, j in itertools.combinations(range(len(xy)), 2):
        dx, dy = xy[j] - xy[i]
        want[int(meeting_step(dx, dy, metric)), theta_degrees(int(dx), int(dy)) * bins // 180] += 1
    assert np.array_equal(h2, want) and np.array_equal(h1, want.sum(axis=1))


def test_the_covariance_histogram_of_the_array_messages_is_the_references():
    pts, shape = [(1, 1), (6, 2), (3, 7), (9, 9), (12, 4)], (14, 14)
    a = covariance_histogram(run(pts, shape, pes=16).messages)
    b = covariance_histogram(reference_messages(pts, shape))
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def _collinear_brute(points, shape, metric, k, slack, angle):
    xy, _ = as_points(points, shape)
    n = len(xy)

    def t(a, b):
        return int(meeting_step(*(xy[b] - xy[a]), metric))

    def th(a, b):
        a, b = min(a, b), max(a, b)
        return theta_degrees(*(int(v) for v in xy[b] - xy[a]))

    def waves(a, b):
        m = (xy[a] + xy[b]) // 2
        return sum(1 for r in range(n) if r not in (a, b)
                   and int(tau(*(m - xy[r]), metric)) <= t(a, b) - 1)

    triples = []
    for b in range(n):
        for a, c in itertools.combinations([q for q in range(n) if q != b], 2):
            if waves(a, b) > k or waves(b, c) > k:
                continue
            gap = abs(th(a, b) - th(b, c)) % 180
            if t(a, b) + t(b, c) - t(a, c) <= slack and min(gap, 180 - gap) <= angle:
                triples.append({a, b, c})
    groups, seen = [], set()
    for start in range(len(triples)):  # components of "shares two sources", by search
        if start in seen:
            continue
        seen.add(start)
        stack, group = [start], set()
        while stack:
            q = stack.pop()
            group |= triples[q]
            for o in range(len(triples)):
                if o not in seen and len(triples[o] & triples[q]) >= 2:
                    seen.add(o)
                    stack.append(o)
        groups.append(group)
    return sorted(tuple(sorted(g)) for g in groups)


@given(pond_point_sets(min_points=3, max_points=8), pond_metrics(), st.integers(0, 2),
       st.integers(0, 2), st.integers(0, 30))
def test_collinear_sets_are_the_merged_triples_of_the_definition(case, metric, k, slack,
                                                                 angle):
    points, shape = case
    got = collinear_sets(reference_messages(points, shape, metric=metric), k=k,
                         t_slack=slack, angle=angle)
    assert got == _collinear_brute(points, shape, metric, k, slack, angle)


def test_evenly_spaced_points_on_a_line_are_one_collinear_set():
    pts = [(2 + 6 * s, 3 + 2 * s) for s in range(5)] + [(4, 20)]
    assert collinear_sets(reference_messages(pts, (24, 32))) == [(0, 1, 2, 3, 4)]


@given(lattices(), pond_metrics())
def test_a_regular_lattice_triggers_the_period_of_its_nearest_neighbours(case, metric):
    points, shape, d = case
    trig = triggers(reference_messages(points, shape, metric=metric))
    lattice = [g for g in trig if g.kind == "lattice"]
    assert lattice and lattice[0].period == int(meeting_step(d, 0, metric))
    assert str(lattice[0]).startswith(f"trigger lattice period={lattice[0].period} steps=")


@given(pond_point_sets(min_points=2, max_points=10), st.integers(0, 5))
def test_meeting_triggers_are_exactly_the_local_maxima_at_or_above_the_threshold(case, th):
    points, shape = case
    msgs = reference_messages(points, shape)
    h = np.bincount([m.t for m in msgs])
    got = [g.t for g in triggers(msgs, threshold=th) if g.kind == "meetings"]
    padded = np.concatenate([h, [0]])
    assert got == [t for t in range(1, len(h)) if h[t] >= th and h[t] >= h[t - 1]
                   and h[t] > padded[t + 1]]
    assert spikes(h, th) == got and default_threshold(h) >= 2


def test_a_trigger_condition_matches_only_messages_of_its_step():
    g = triggers(reference_messages([(0, 0), (4, 0), (8, 0), (12, 0)], (1, 13)),
                 threshold=2)[0]
    cond = g.condition()
    assert len(cond) == 42 and str(g) == "trigger meetings t=2 count=3 threshold=2"
    for m in reference_messages([(0, 0), (4, 0), (8, 0), (12, 0)], (1, 13)):
        bits = encode(m, 0)
        assert all(c in ("#", b) for c, b in zip(cond, bits)) == (m.t == 2)


@given(message_formats().flatmap(lambda f: st.tuples(st.just(f), messages_for(f))),
       st.integers(0, 1))
def test_any_format_decodes_what_it_encodes_and_exposes_its_slices(fm, cls):
    fmt, msg = fm
    bits = encode(msg, cls, fmt=fmt)
    assert len(bits) == fmt.width == sum(w for _, w in fmt.fields)
    assert decode(bits, fmt) == (msg, cls)
    assert int(bits[fmt.slices()["i"]], 2) == msg.i and bits[fmt.slices()["class"]] == str(cls)
    assert MessageFormat.parse(fmt.spec()) == fmt


@given(pond_point_sets(min_points=2, max_points=6, max_rows=40, max_cols=40),
       st.sampled_from(sorted(METRICS)))
def test_the_format_fitted_for_a_metric_holds_every_message_of_it(case, metric):
    from host.pebble_pond import encode, reference_messages

    points, shape = case
    fmt = MessageFormat.fit(len(points), shape, metric=metric)
    for m in reference_messages(points, shape, metric=metric):
        encode(m, 0, fmt=fmt)            # raises UserError when a field overflows
    # and the pair of opposite corners, whose meeting step is the largest on the image
    far = [(0, 0), (shape[1] - 1, shape[0] - 1)]
    top = max(m.t for m in reference_messages(far, shape, metric=metric))
    assert top < 2 ** fmt.t


def test_the_fitted_format_holds_1000_points_on_1024x1024():
    fmt = MessageFormat.fit(1000, (1024, 1024))
    assert fmt.widths()["i"] == 10 and fmt.widths()["x"] == 10 and fmt.width > 42
    assert MessageFormat.fit(16, (128, 128)) == MessageFormat()


@pytest.mark.parametrize("text,message", [("i0", "1..64 bits"), ("q3", "not a field"),
                                          ("i4,i5", "given twice"), ("theta7", "8 bits")])
def test_bad_formats_are_refused_with_the_reason(text, message):
    with pytest.raises(UserError, match=message):
        MessageFormat.parse(text)


def test_max_order_keeps_the_messages_of_pairs_of_that_order_and_octagonal_labels_is_refused():
    pts, shape = [(1, 1), (6, 2), (3, 7), (9, 9), (12, 4), (4, 4)], (14, 14)
    ref = reference_messages(pts, shape)
    for k in (0, 1, 2):
        r = run(pts, shape, pes=16, max_order=k)
        assert r.messages == [m for m in ref if m.waves <= k] and r.stats["max_order"] == k
    with pytest.raises(UserError, match="algorithm 'labels' runs the fixed"):
        run(pts, shape, pes=16, algorithm="labels")
    with pytest.raises(UserError, match="unknown algorithm"):
        run(pts, shape, pes=16, algorithm="fast")
