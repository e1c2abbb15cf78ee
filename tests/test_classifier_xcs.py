"""XCS (host.classifiers.xcs), the configuration object of the GA, crowding among accurate
members and the conjunctions of three and four orders."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.classifiers import ga as clf
from host.classifiers import point_classes as pc
from host.classifiers.xcs import XCS, XCSConfig, pack_rows
from host.errors import UserError
from tests.strategies_classifier import classifiers, messages, not_integers


@pytest.mark.slow
def test_xcs_learns_exclusive_or_on_two_of_41_bits():
    seed = int(np.random.default_rng().integers(0, 2**31 - 1))
    print("seed", seed)
    X = np.array([[a, b] for a in (0, 1) for b in (0, 1)] * 50)
    y = X[:, 0] ^ X[:, 1]
    xcs = XCS(XCSConfig(population=200), seed=seed).fit(X, y, instances=8000)
    assert xcs.score(X, y) == 1.0
    assert 0 < xcs.macro_size() <= xcs.size() <= 200


def test_xcs_is_deterministic_for_a_seed():
    X = np.random.default_rng(0).integers(0, 2, (50, 6))
    y = X[:, 0]
    a = XCS(XCSConfig(population=100), seed=4).fit(X, y, instances=500)
    b = XCS(XCSConfig(population=100), seed=4).fit(X, y, instances=500)
    assert (a.pop.p == b.pop.p).all() and (a.pop.env == b.pop.env).all()


@pytest.mark.parametrize("call, text", [
    (lambda: XCS(XCSConfig(population=2.5)), "population 2.5 is not an integer"),
    (lambda: XCS(XCSConfig(beta=float("nan"))), "beta nan"),
    (lambda: pack_rows(np.zeros((1, 42), int)), "at most 41 bits"),
    (lambda: pack_rows(np.full((1, 3), 2)), "other than 0 and 1"),
    (lambda: XCS(XCSConfig(population=10)).fit(np.zeros((2, 2), int), [0, 2], instances=1),
     "labels"),
    (lambda: XCS(XCSConfig(population=10)).fit(np.zeros((2, 2), int), [0, 1], instances=1.5),
     "instances 1.5 is not an integer"),
])
def test_xcs_bad_input_is_a_user_error(call, text):
    with pytest.raises(UserError, match=text):
        call()


@given(not_integers)
def test_evolve_config_refuses_every_non_integer_population(value):
    with pytest.raises(UserError, match="population"):
        clf.EvolveConfig(population=value).checked()


@given(st.lists(messages, min_size=1, max_size=5), classifiers)
def test_fitness_of_the_split_modules_is_the_reexported_one(msgs, c):
    from host.classifiers import fitness as fit_mod

    assert fit_mod.fitness(c, msgs) == clf.fitness(c, msgs)


def test_crowding_among_accurate_members_replaces_only_accurate_members_for_accurate_children():
    from host.classifiers.fitness import _MessageSet
    from host.classifiers.ga import EvolveConfig, _State, _victims_accurate

    m = clf.SEED_ORDER1_MESSAGES
    ms = _MessageSet(m)
    rng = np.random.default_rng(1)
    cfg = EvolveConfig(population=40, crowding=True, crowding_pool="accurate",
                       offspring=4).checked()
    u = rng.random((40, 42))
    codes = np.where(u < 0.5, 2, rng.random((40, 42)) < 0.5).astype(np.int8)
    codes[:10] = clf.classifier_matrix(["#" * 14 + "1" + "#" * 26 + "1"] * 10)
    fit, matched, _, inc = ms.score(codes)
    st_ = _State(codes, fit, matched, inc)
    accurate = (inc == 0) & (fit > 42)
    assert accurate.sum() >= 10
    children = codes[:4].copy()
    v = _victims_accurate(cfg, st_, rng, 1.0 / np.maximum(fit, 1.0), children,
                          np.ones(4, bool))
    assert len(set(v.tolist())) == 4 and accurate[v].all()
    v = _victims_accurate(cfg, st_, rng, 1.0 / np.maximum(fit, 1.0), children,
                          np.zeros(4, bool))
    assert len(set(v.tolist())) == 4


@pytest.mark.parametrize("orders", [3, 4])
def test_conjunctions_of_more_orders_have_one_message_per_pair_in_order_and_parity_classes(
        orders):
    c = pc.conjunction_of_orders(12, seed=int(np.random.default_rng().integers(1000)),
                                 orders=orders)
    msgs = pc.messages_for_images(c, source="reference")
    assert c.horizon == 2 * orders and sorted(set(c.labels.tolist())) == [0, 1]
    for m, crit, label in zip(msgs, c.criteria, c.labels):
        assert len(m) == orders
        # theta bit 34 is 1 for a horizontal pair (90 degrees), 0 for a vertical one
        assert [x[34] == "1" for x in m] == [ch == "H" for ch in crit]
        assert label == (crit.count("H") % 2 == 0)
        ts = [int(x[:7], 2) for x in m]
        assert ts == sorted(ts) and len(set(ts)) == orders


def test_conjunction_orders_is_checked():
    with pytest.raises(UserError, match="orders 5"):
        pc.conjunction_of_orders(2, orders=5)
