"""Transform search: exact against naive, restrictions, prescreening, refinement,
successive instances, recognition and degenerate input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from host.errors import UserError
from host.matching.mrm import (
    FeatureSet,
    Transform,
    match,
    match_all,
    recognize,
    representation_size,
    two_on_two,
)
from tests.strategies import mrm_instances


def polygon_scene(seed, m=8, clutter=10, sigma=0.5):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, m))
    model = np.column_stack([np.cos(angles), np.sin(angles)]) * rng.uniform(40, 80, (m, 1))
    T = Transform(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-np.pi, np.pi),
                  rng.uniform(0.5, 2.0))
    real = T.inverse().apply(model) + rng.normal(0, sigma, (m, 2))
    lo, hi = real.min(axis=0), real.max(axis=0)
    data = np.vstack([real, rng.uniform(lo, hi, (clutter, 2))])
    return FeatureSet(model), FeatureSet(data), T


def test_two_on_two_maps_the_data_pair_exactly_onto_the_model_pair():
    T = two_on_two([[3, 4], [10, -2]], [[1, 1], [-5, 7]])
    np.testing.assert_allclose(T.apply([[1, 1], [-5, 7]]), [[3, 4], [10, -2]], atol=1e-12)


@given(mrm_instances())
def test_exact_returns_the_same_bits_as_naive_on_positions(instance):
    model, data = instance
    exact, naive = match(model, data), match(model, data, method="naive")
    assert exact.bits == pytest.approx(naive.bits, abs=1e-9)
    assert exact.assignments <= naive.assignments


@given(mrm_instances(attributes=True, kinds=True), st.sampled_from([None, True, False]))
def test_exact_returns_the_same_bits_as_naive_with_attributes_and_kinds(instance, split):
    model, data = instance
    exact = match(model, data, class_bound=split)
    naive = match(model, data, method="naive")
    assert exact.bits == pytest.approx(naive.bits, abs=1e-9)


@given(mrm_instances(), st.sampled_from(["mse", "mrm"]), st.booleans())
def test_exact_equals_naive_for_either_criterion_and_the_model_term(instance, criterion, term):
    model, data = instance
    kw = dict(criterion=criterion, model_term=term, s_a=4.0)
    assert match(model, data, **kw).bits == pytest.approx(
        match(model, data, method="naive", **kw).bits, abs=1e-9)


@given(mrm_instances())
def test_the_reported_bits_are_the_size_at_the_reported_transform(instance):
    model, data = instance
    m = match(model, data)
    assert representation_size(model, data, m.transform).bits == pytest.approx(m.bits)
    assert m.bits <= m.no_match_bits + 1e-9


def test_a_clean_instance_in_clutter_is_found_with_its_transform():
    model, data, T = polygon_scene(3)
    m = match(model, data)
    assert sorted(m.pairs)[:8] == [(i, i) for i in range(8)]
    assert m.transform.s == pytest.approx(T.s, rel=0.02)
    assert math.remainder(m.transform.theta - T.theta, 2 * math.pi) == pytest.approx(0, abs=0.02)


def test_a_restricted_transform_space_matches_naive_restricted_the_same_way():
    model, data, T = polygon_scene(5, m=5, clutter=5)
    bounds = dict(scale=(T.s * 0.9, T.s * 1.1), rotation=(T.theta - 0.2, T.theta + 0.2))
    exact = match(model, data, **bounds)
    naive = match(model, data, method="naive", **bounds)
    assert exact.bits == pytest.approx(naive.bits)
    assert exact.candidates < match(model, data).candidates
    assert T.s * 0.9 <= exact.transform.s <= T.s * 1.1


def test_a_wrong_scale_prior_keeps_the_true_instance_out():
    model, data, T = polygon_scene(5, m=5, clutter=5)
    free = match(model, data)
    wrong = match(model, data, scale=(T.s * 3, T.s * 4))
    assert wrong.bits > free.bits
    assert wrong.transform.s >= T.s * 3 - 1e-9


def test_bounds_that_exclude_every_transform_are_a_user_error():
    model, data, _ = polygon_scene(5, m=4, clutter=2)
    with pytest.raises(UserError, match="no two-on-two transform"):
        match(model, data, translation=((1e6, 1e6 + 1), (1e6, 1e6 + 1)))


@given(mrm_instances(attributes=True), st.integers(1, 30), st.booleans())
def test_the_approximate_gap_bounds_the_distance_to_the_optimum(instance, prescreen, split):
    model, data = instance
    approx = match(model, data, method="approximate", prescreen=prescreen, prescreen_features=2,
                   class_bound=split)
    best = match(model, data).bits
    assert approx.bits >= best - 1e-9
    assert approx.bits - approx.gap_bits <= best + 1e-9


@settings(max_examples=10)  # Nelder-Mead runs an assignment per step: slow
@given(mrm_instances())
def test_refinement_never_increases_the_size(instance):
    model, data = instance
    plain = match(model, data)
    refined = match(model, data, refine=True)
    assert refined.bits <= plain.bits + 1e-9
    assert refined.two_on_two_bits == pytest.approx(plain.bits)
    assert representation_size(model, data, refined.transform).bits == pytest.approx(
        refined.bits)


def test_match_all_finds_successive_instances_at_increasing_size():
    model, data, _ = polygon_scene(7, m=6, clutter=0, sigma=0.0)
    shift = np.array([500.0, 0.0])
    second = data.xy + shift + np.random.default_rng(0).normal(0, 1.0, data.xy.shape)
    scene = FeatureSet(np.vstack([data.xy, second, [[900.0, 900.0]]]))
    found = match_all(model, scene, 3)
    assert len(found) == 2
    assert sorted(d for _, d in found[0].pairs) == list(range(6))
    assert sorted(d for _, d in found[1].pairs) == list(range(6, 12))
    assert found[0].bits < found[1].bits


def test_recognize_names_the_model_present_and_says_no_model_for_clutter():
    square, data, _ = polygon_scene(11)
    rng = np.random.default_rng(1)
    other = FeatureSet(rng.uniform(-60, 60, (8, 2)))
    rec = recognize({"polygon": square, "other": other}, data)
    assert rec.name == "polygon"
    assert rec.bits < rec.no_model_bits
    clutter = FeatureSet(rng.uniform(-500, 500, (12, 2)))
    none = recognize({"polygon": square, "other": other}, clutter, model_term=True)
    assert none.name is None
    assert none.bits == none.no_model_bits == 12 * 5.5


@pytest.mark.parametrize("model, data, text", [
    ([[0, 0]], [[0, 0], [1, 1]], "at least two"),
    ([[0, 0], [1, 1]], [[2, 2]], "at least two"),
    ([[0, 0], [0, 0]], [[0, 0], [1, 1]], "coincident"),
    ([[0, 0], [1, 1]], [[3, 3], [5, 1], [3, 3]], "coincident"),
])
def test_degenerate_input_is_a_user_error(model, data, text):
    with pytest.raises(UserError, match=text):
        match(FeatureSet(model), FeatureSet(data))


@pytest.mark.parametrize("kw, text", [
    (dict(scale=(0, 2)), "zero scale"),
    (dict(scale=(2, 1)), "low <= high"),
    (dict(s_a=0), "S_a"),
    (dict(s_a=math.nan), "S_a"),
    (dict(method="magic"), "method"),
    (dict(weights=[1, 2]), "weights"),
    (dict(method="approximate", prescreen=0), "prescreen"),
])
def test_bad_options_are_user_errors(kw, text):
    model, data, _ = polygon_scene(1, m=3, clutter=1)
    with pytest.raises(UserError, match=text):
        match(model, data, **kw)


def test_mismatched_attribute_schemas_are_a_user_error():
    a = FeatureSet([[0, 0], [1, 0]], attributes=[[1.0], [2.0]])
    b = FeatureSet([[0, 0], [1, 0]])
    with pytest.raises(UserError, match="attributes"):
        match(a, b)


def test_a_weighted_column_without_values_in_the_data_is_a_user_error():
    a = FeatureSet([[0, 0], [1, 0]], attributes=[[1.0], [2.0]])
    b = FeatureSet([[0, 0], [1, 0], [5, 5]], attributes=[[1.0], [2.0], [3.0]]).subset([0, 1])
    b2 = FeatureSet(b.xy, attributes=[[np.nan], [np.nan]], _check_columns=False)
    with pytest.raises(UserError, match="no values in the data"):
        match(a, b2)
    assert match(a, b2, weights=[0.0]).n_matched == 2
