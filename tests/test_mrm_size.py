"""The representation size and the paper's padded assignment."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.matching.mrm import (
    Attribute,
    FeatureSet,
    Transform,
    padded_assignment,
    pair_costs,
    representation_size,
)
from tests.strategies import mrm_instances

IDENTITY = Transform(0.0, 0.0, 0.0, 1.0)


def brute_force_size(costs, s_a):
    """Every one-to-one partial correspondence: sum of pair costs + unmatched data * S_a."""
    m, n = costs.shape
    best = n * s_a
    for k in range(1, min(m, n) + 1):
        for rows in itertools.combinations(range(m), k):
            for cols in itertools.permutations(range(n), k):
                best = min(best, sum(costs[r, c] for r, c in zip(rows, cols)) + (n - k) * s_a)
    return best


def test_the_size_of_a_hand_worked_match():
    # model (0,0), (10,0); data at (0,0), (10,3), (50,50): pair costs log2(1)=0 and
    # log2(3+1)=2, the third data feature is unmodelled: 0 + 2 + 5.5
    model = FeatureSet([[0, 0], [10, 0]])
    data = FeatureSet([[0, 0], [10, 3], [50, 50]])
    m = representation_size(model, data, IDENTITY)
    assert m.bits == pytest.approx(7.5)
    assert sorted(m.pairs) == [(0, 0), (1, 1)]
    assert m.no_match_bits == pytest.approx(16.5)


def test_pair_costs_are_capped_at_s_a():
    model = FeatureSet([[0, 0], [1000, 0]])
    data = FeatureSet([[0, 0], [500, 500]])
    c = pair_costs(model, data, IDENTITY, s_a=5.5)
    assert c.max() == 5.5
    assert c[0, 0] == 0.0


def test_the_optional_model_term_adds_log2_m_per_matched_pair():
    model = FeatureSet([[0, 0], [10, 0], [0, 10], [10, 10]])
    data = FeatureSet([[0, 0], [10, 0]])
    plain = representation_size(model, data, IDENTITY)
    with_term = representation_size(model, data, IDENTITY, model_term=True)
    assert with_term.bits - plain.bits == pytest.approx(2 * math.log2(4))
    assert representation_size(model, data, IDENTITY, length=7).bits == plain.bits + 7


def test_features_of_different_kinds_never_match():
    # each data feature sits on a model feature of the other kind; same kinds are 100 apart
    model = FeatureSet([[0, 0], [100, 0]], kinds=["vertex", "segment"])
    data = FeatureSet([[0, 0], [100, 0]], kinds=["segment", "vertex"])
    m = representation_size(model, data, IDENTITY)
    assert m.pairs == []
    assert m.bits == pytest.approx(11.0)


def test_a_length_attribute_is_compared_after_scaling_by_s():
    info = [Attribute("length", "length", 1.0)]
    model = FeatureSet([[0, 0], [20, 0]], attributes=[[8.0], [8.0]], attribute_info=info)
    data = FeatureSet([[0, 0], [10, 0]], attributes=[[4.0], [4.0]], attribute_info=info)
    c = pair_costs(model, data, Transform(0, 0, 0, 2.0))
    assert c[0, 0] == pytest.approx(0.0)      # 2 * 4 = 8: no length error
    c1 = pair_costs(model, data, Transform(0, 0, 0, 1.0))
    assert c1[0, 0] == pytest.approx(math.log2(4 + 1))


def test_an_angle_error_wraps_around_the_circle():
    info = [Attribute("angle", "angle", 10.0)]
    model = FeatureSet([[0, 0], [5, 0]], attributes=[[0.05], [1.0]], attribute_info=info)
    data = FeatureSet([[0, 0], [5, 0]], attributes=[[2 * math.pi - 0.05], [1.0]],
                      attribute_info=info)
    c = pair_costs(model, data, IDENTITY)
    assert c[0, 0] == pytest.approx(math.log2(10 * 0.1 + 1))


def test_slopes_turn_with_theta_and_wrap_at_pi():
    info = [Attribute("slope", "slope", 10.0)]
    model = FeatureSet([[0, 0], [5, 0]], attributes=[[0.02], [1.0]], attribute_info=info)
    data = FeatureSet([[0, 0], [0, 5]], attributes=[[math.pi / 2 - 0.02 + math.pi], [1.0]],
                      attribute_info=info)
    # theta = -pi/2 turns data slope (pi/2 - 0.02 + pi) to pi - 0.02 == -0.02 (mod pi)
    c = pair_costs(model, data, Transform(0, 0, -math.pi / 2, 1.0))
    assert c[0, 0] == pytest.approx(math.log2(10 * 0.04 + 1))


def test_a_lacking_attribute_adds_nothing():
    info = [Attribute("length", "length", 1.0)]
    model = FeatureSet([[0, 0], [5, 0]], attributes=[[np.nan], [1.0]], attribute_info=info)
    data = FeatureSet([[0, 0], [5, 0]], attributes=[[100.0], [1.0]], attribute_info=info)
    assert pair_costs(model, data, IDENTITY)[0, 0] == 0.0


def test_entering_angles_are_compared_as_a_set():
    info = [Attribute("e0", "angle", 10.0, "entering"), Attribute("e1", "angle", 10.0,
                                                                    "entering")]
    model = FeatureSet([[0, 0], [5, 0]], attributes=[[0.5, 2.0], [1.0, np.nan]],
                       attribute_info=info)
    data = FeatureSet([[0, 0], [5, 0]], attributes=[[2.0, 0.5], [1.0, 3.0]],
                      attribute_info=info)
    c = pair_costs(model, data, IDENTITY)
    assert c[0, 0] == pytest.approx(0.0)              # same set in another order
    # {1} against {1, 3}: 0 one way, |3 - 1| = 2 the other way; half the sum is 1
    assert c[1, 1] == pytest.approx(math.log2(10 * 1.0 + 1))


@given(st.integers(1, 4), st.integers(1, 4), st.integers(0, 2**32 - 1))
def test_the_padded_assignment_equals_brute_force(m, n, seed):
    rng = np.random.default_rng(seed)
    costs = rng.uniform(0, 8, (m, n))
    total, pairs = padded_assignment(costs, 5.5)
    assert total == pytest.approx(brute_force_size(np.minimum(costs, 5.5), 5.5))
    assert len({r for r, _ in pairs}) == len(pairs) == len({c for _, c in pairs})
    assert all(costs[r, c] < 5.5 for r, c in pairs)
    assert total == pytest.approx(sum(costs[r, c] for r, c in pairs) + (n - len(pairs)) * 5.5)


@given(mrm_instances(attributes=True, kinds=True), st.floats(-3, 3), st.floats(0.5, 2))
def test_the_match_at_a_transform_agrees_with_the_padded_assignment(instance, theta, s):
    model, data = instance
    T = Transform(1.0, -2.0, theta, s)
    costs = pair_costs(model, data, T)
    total, _ = padded_assignment(costs, 5.5)
    assert representation_size(model, data, T).bits == pytest.approx(total, abs=1e-9)
