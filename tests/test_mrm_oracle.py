"""The fast searches against the naive oracle (every two-on-two transform, an assignment
each) on small sets that stress them: two features, ties on an integer grid, collinear
points, the model present twice, two kinds, attributes of every role at the edges of
their ranges and NaN; and one feature, which neither search accepts."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.errors import UserError
from host.matching.mrm import FeatureSet, match
from tests.strategies_matching import oracle_instances


@given(oracle_instances(), st.sampled_from([None, True, False]))
def test_exact_gives_the_naive_optimum(instance, split):
    model, data = instance
    naive = match(model, data, method="naive")
    exact = match(model, data, class_bound=split)
    assert exact.bits == pytest.approx(naive.bits, abs=1e-9)
    assert exact.assignments <= naive.assignments


@given(oracle_instances(max_model=2, max_data=2))
def test_two_features_on_each_side_give_the_naive_optimum(instance):
    model, data = instance
    assert match(model, data).bits == pytest.approx(
        match(model, data, method="naive").bits, abs=1e-9)


@given(oracle_instances(), st.sampled_from(["mse", "mrm"]), st.booleans())
def test_exact_gives_the_naive_optimum_for_either_criterion_and_the_model_term(
        instance, criterion, term):
    model, data = instance
    kw = dict(criterion=criterion, model_term=term, s_a=4.0)
    assert match(model, data, **kw).bits == pytest.approx(
        match(model, data, method="naive", **kw).bits, abs=1e-9)


@pytest.mark.parametrize("method", ["exact", "naive", "approximate"])
@pytest.mark.parametrize("model, data", [([[0, 0]], [[0, 0], [3, 1]]),
                                         ([[0, 0], [3, 1]], [[5, 5]])])
def test_one_feature_is_a_user_error_for_every_method(method, model, data):
    with pytest.raises(UserError, match="at least two"):
        match(FeatureSet(model), FeatureSet(data), method=method)


@given(oracle_instances(max_model=6, max_data=8))
def test_the_trial_of_both_lookups_keeps_the_naive_optimum(instance):
    import host.matching.search as search

    model, data = instance
    naive = match(model, data, method="naive")
    old = search.CLASS_SPLIT_MIN_PAIRS
    search.CLASS_SPLIT_MIN_PAIRS = 1        # every problem tries both lookups
    try:
        exact = match(model, data)
    finally:
        search.CLASS_SPLIT_MIN_PAIRS = old
    assert exact.bits == pytest.approx(naive.bits, abs=1e-9)


def test_the_strategy_draws_what_it_promises():
    """Attributes, kinds and each layout occur (the properties above see them)."""
    import numpy as np
    from hypothesis import find

    find(oracle_instances(), lambda i: i[0].attributes.shape[1] == 4)
    find(oracle_instances(), lambda i: len(set(i[1].kinds)) == 2)
    find(oracle_instances(), lambda i: len(i[1]) >= 3
         and abs(float(np.linalg.det(np.cov(i[1].xy.T)))) < 1e-9)
