"""The 1989 report's next steps: temporal rules (order vs step of generation), a second
level over the per-order outputs, triggering classifiers, and the monitor of derived
message forms."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.classifiers import ga as clf
from host.classifiers import point_classes as pc
from host.classifiers.hierarchy import SecondLevel, order_outputs
from host.classifiers.messages import fields_of_message, message_from_fields
from host.classifiers.monitor import Monitor, derived_message
from host.classifiers.next_tasks import lattice_or_random, order_before
from host.classifiers.temporal import (
    TemporalClassifier,
    TemporalCondition,
    condition_bank,
    condition_bits,
    field_form,
)
from host.classifiers.triggering import TriggeredSystem, triggered_messages
from host.errors import UserError
from host.pebble_pond import decode, encode, reference_messages, triggers
from tests.strategies_classifier_next import message_streams, thetas


def _theta(m: str) -> int:
    return fields_of_message(m)["theta"]


def _t(m: str) -> int:
    return fields_of_message(m)["t"]


# --- temporal conditions ----------------------------------------------------------------
@given(message_streams, thetas, thetas)
def test_before_holds_iff_some_a_arrives_before_some_b(stream, a, b):
    cond = TemporalCondition("before", field_form(theta=a), field_form(theta=b))
    ks_a = [k for k, m in enumerate(stream) if _theta(m) == a]
    ks_b = [k for k, m in enumerate(stream) if _theta(m) == b]
    expected = bool(ks_a and ks_b and min(ks_a) < max(ks_b))
    assert cond.holds(stream) == expected


@given(message_streams, thetas, st.integers(1, 4), st.integers(0, 20))
def test_window_compares_arrival_order_with_the_step_of_generation(stream, a, k, t0):
    cond = TemporalCondition("window", field_form(theta=a), orders=(k, k), steps=(t0, t0 + 3))
    expected = (len(stream) >= k and _theta(stream[k - 1]) == a
                and t0 <= _t(stream[k - 1]) <= t0 + 3)
    assert cond.holds(stream) == expected


def test_the_bank_names_its_conditions_and_refuses_too_many():
    forms = {str(t): field_form(theta=t) for t in (0, 45, 90, 135)}
    bank = condition_bank(forms, orders=4, steps=[(1, 2)])
    assert len(bank) == 12 + 4 * 5 and bank[0].name == "0 before 45"
    assert condition_bits([[]], bank).shape == (1, len(bank))
    with pytest.raises(UserError, match="at most 41"):
        condition_bank(forms, orders=8)


@pytest.mark.parametrize("make, text", [
    (lambda: TemporalCondition("after", "#" * 41), "kind"),
    (lambda: TemporalCondition("window", "#" * 40), "form"),
    (lambda: TemporalCondition("before", "#" * 41, "2" * 41), "other form"),
    (lambda: TemporalCondition("window", "#" * 41, steps=(5, 1)), "steps"),
    (lambda: field_form(colour=1), "colour"),
    (lambda: field_form(theta=300), "theta"),
])
def test_bad_temporal_conditions_are_user_errors(make, text):
    with pytest.raises(UserError, match=text):
        make()


def test_temporal_rules_learn_which_form_arrived_first():
    # measured in docs/classifier.md: 1.000 held out in 9 of 10 seeds drawn, 0.990 in the
    # other; here one fixed, small slice (50 images a class), with the bound at 0.95
    tr_c, te_c = order_before(50, seed=11), order_before(50, seed=12)
    tr = pc.messages_for_images(tr_c, source="reference")
    te = pc.messages_for_images(te_c, source="reference")
    forms = {"V": field_form(theta=0), "H": field_form(theta=90)}
    tc = TemporalClassifier(condition_bank(forms, orders=2), seed=3).fit(tr, instances=3000)
    assert tc.accuracy(te, te_c.labels) >= 0.95


# --- the second level ------------------------------------------------------------------
def test_the_second_level_reads_each_orders_output():
    imgs = pc.messages_for_images(pc.conjunction_of_orders(20, kind="and", seed=4),
                                  source="reference")
    first = clf.evolve_orders(imgs, population=60, generations=30)
    X = order_outputs(first, [*imgs, imgs[0][:1]])
    assert X.shape == (41, 4)
    assert (X[:40, 0] == 1).all() and X[40].tolist()[2:] == [0, 0]   # no 2nd message
    assert (X[:40, 1] == first.orders[0].classify([m[0] for m in imgs])).all()


def test_the_second_level_learns_an_and_that_the_weighted_vote_cannot_express():
    # A first level whose order-k population says "vertical" (class 1) or not, exactly:
    # on the conjunction "and" a weighted vote of two such orders says +w1 - w2 on VH and
    # -w1 + w2 on HV, so it is wrong on one of them unless the weights tie exactly (then
    # the tie's default class, 0, happens to be right); the second level learns AND.
    tr_c = pc.conjunction_of_orders(60, kind="and", seed=21)
    tr = pc.messages_for_images(tr_c, source="reference")
    first = clf.evolve_orders(tr, population=200, generations=300, dont_care_rate=0.6, seed=2)
    X = order_outputs(first, tr)
    vertical = np.array([[c[k] == "V" for k in range(2)] for c in tr_c.criteria])
    assert (X[:, [1, 3]] == vertical).all()       # (seeded: the GA's result is fixed)
    sl = SecondLevel(seed=5).fit(tr, first=first, labels=tr_c.labels, instances=3000)
    assert sl.accuracy(tr, tr_c.labels) == 1.0
    for w in ([0.6, 0.7], [0.7, 0.6]):
        first.weights = w
        assert sl.accuracy(tr, tr_c.labels) == 1.0
        assert sl.vote_accuracy(tr, tr_c.labels) < 0.95


def test_an_untrained_second_level_is_a_user_error():
    with pytest.raises(UserError, match="not trained"):
        SecondLevel().vote_accuracy([["0" * 42]])


# --- triggering classifiers -------------------------------------------------------------
def test_a_lattice_trigger_activates_the_messages_of_its_period_step():
    grid = [(x, y) for x in range(2, 26, 6) for y in range(2, 26, 6)]
    msgs = [encode(m, 1) for m in reference_messages(grid, (30, 30))]
    trig = triggers([decode(m)[0] for m in msgs])
    rows = triggered_messages(msgs, about=100)
    lattice = [g for g in trig if g.kind == "lattice"]
    assert lattice and (rows[:, 0] == 1).sum() == sum(
        decode(m)[0].t == lattice[0].period for m in msgs)
    t_of_rows = [int("".join(map(str, r[2:9])), 2) for r in rows]
    steps = {g.t if g.kind == "meetings" else g.period for g in trig}
    assert set(t_of_rows) == steps


def test_triggering_classifiers_tell_a_lattice_from_random_points():
    # measured in docs/classifier.md: 1.000 held out in every seed drawn (100 a class);
    # here 40 a class, fixed seeds, the bound at 0.9
    tr_c, te_c = lattice_or_random(40, seed=31), lattice_or_random(40, seed=32)
    tr = pc.messages_for_images(tr_c, source="reference")
    te = pc.messages_for_images(te_c, source="reference")
    ts = TriggeredSystem(seed=2).fit(tr, instances=3000)
    assert ts.accuracy(te, te_c.labels) >= 0.9
    assert ts.xcs.macro_size() > 0


# --- the monitor ------------------------------------------------------------------------
@given(message_streams)
def test_the_monitor_derives_one_message_per_consecutive_pair(stream):
    derived = Monitor("consecutive").derive(stream)
    assert len(derived) == min(max(len(stream) - 1, 0), 16)
    for k, d in enumerate(derived):
        f = fields_of_message(d)
        assert f["theta"] == (_theta(stream[k + 1]) - _theta(stream[k])) % 180
        assert f["t"] == _t(stream[k + 1]) and (f["i"], f["j"]) == (k + 1, k + 2)


@given(message_streams)
def test_shared_combines_only_messages_with_a_common_source_a_step_apart(stream):
    derived = Monitor("shared", limit=100).derive(stream)
    f = [fields_of_message(m) for m in stream]
    expected = sum(1 for b in range(len(f)) for a in range(b)
                   if {f[a]["i"], f[a]["j"]} & {f[b]["i"], f[b]["j"]}
                   and f[b]["t"] - f[a]["t"] <= 1)
    assert len(derived) == expected
    assert all(fields_of_message(d)["waves"] == 1 for d in derived)


def test_the_ga_on_derived_messages_learns_the_conjunction_of_two_orders():
    # one population on derived message 1 (messages 1 and 2 combined) against the per-
    # order GA on the messages: measured 1.000 against about 0.5 (docs/classifier.md)
    tr_c, te_c = pc.conjunction_of_orders(60, seed=41), pc.conjunction_of_orders(60, seed=42)
    tr = pc.messages_for_images(tr_c, source="reference")
    te = pc.messages_for_images(te_c, source="reference")
    mon = Monitor()
    evo = clf.evolve_orders(mon.derive_images(tr), population=200, generations=300,
                            dont_care_rate=0.9)
    assert evo.accuracy(mon.derive_images(te), te_c.labels) >= 0.95
    a = message_from_fields(1, 0, 1, 4, 4, 0, 170, 1)
    b = message_from_fields(4, 2, 3, 40, 9, 0, 10, 1)
    assert fields_of_message(derived_message(a, b, 1, 2))["theta"] == 20


@pytest.mark.parametrize("make, text", [
    (lambda: Monitor("pairs"), "combination"),
    (lambda: Monitor(limit=0), "limit"),
    (lambda: TriggeredSystem(about=0), "about"),
])
def test_bad_next_step_settings_are_user_errors(make, text):
    with pytest.raises(UserError, match=text):
        make()
