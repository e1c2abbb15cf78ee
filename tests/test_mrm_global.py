"""``match(method="global")``: the 1989 report's global optimisation of s(p) over every
similarity (branch and bound plus random adaptive search)."""

import doctest
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import host.matching.global_search as gs
from host.cli import main
from host.errors import UserError
from host.matching.cost import _Problem
from host.matching.global_search import MAX_BOXES
from host.matching.mrm import (
    FeatureSet,
    GlobalMatch,
    Transform,
    match,
    match_all,
    recognize,
    representation_size,
)
from tests.strategies import mrm_instances
from tests.strategies_mrm_global import boxes_and_points

#: Boxes for the property tests: the properties hold for any budget.
SMALL_BUDGET = 300


def _problem(model, data, criterion="mrm", model_term=False):
    return _Problem(model, data, s_a=5.5, weights=None, length=0.0, model_term=model_term,
                    criterion=criterion)


def _size(p, space, x):
    z, t = space.zt(x)
    return p.assignment(p.cost_matrix(z, t))[0]


@given(mrm_instances(attributes=True, kinds=True), st.sampled_from(["mrm", "mse"]),
       st.booleans(), st.data())
def test_the_box_bound_is_below_the_size_at_every_point_of_the_box(inst, criterion,
                                                                   model_term, data):
    model, scene = inst
    p = _problem(model, scene, criterion, model_term)
    space = gs._Space(p, None, None, None)
    lo, hi, points = data.draw(boxes_and_points(space))
    bound = gs.box_bound(p, space, lo, hi, math.inf)
    costs = space.box_costs(lo, hi)
    for x in points:
        z, t = space.zt(x)
        exact = p.cost_matrix(z, t)
        assert (costs <= exact + 1e-9).all()
        assert bound <= p.assignment(exact)[0] + 1e-9


@given(mrm_instances(attributes=True), st.booleans())
def test_global_is_at_most_exact_and_refine_and_equals_the_size_at_its_transform(inst, attrs):
    model, scene = inst
    if not attrs:
        model, scene = model.without_attributes(), scene.without_attributes()
    exact = match(model, scene)
    refined = match(model, scene, refine=True)
    g = match(model, scene, method="global", max_boxes=SMALL_BUDGET)
    assert isinstance(g, GlobalMatch) and g.method == "global"
    assert g.bits <= exact.bits + 1e-12
    assert g.bits <= refined.bits + 1e-12
    assert g.two_on_two_bits == pytest.approx(exact.bits, abs=1e-12)
    again = representation_size(model, scene, g.transform)
    assert g.bits == pytest.approx(again.bits, abs=1e-9)
    assert sorted(g.pairs) == sorted(again.pairs) or g.bits == pytest.approx(again.bits)
    assert g.lower_bound_bits <= g.bits + 1e-12
    assert g.gap_bits == pytest.approx(g.bits - g.lower_bound_bits)
    assert g.boxes <= SMALL_BUDGET + 1 and g.evaluations > 0


def _multi_start(model, scene, starts):
    """The least size Nelder-Mead reaches from every start (the brute-force reference)."""
    p = _problem(model, scene)
    space = gs._Space(p, None, None, None)
    f = gs._Objective(p, space, gs.NO_DEADLINE, space.x_of(starts[0]), math.inf)
    for T in starts:
        gs._polish(f, space.x_of(T))
    return f.best_bits


@given(mrm_instances(max_model=4, max_data=4))
def test_global_reaches_the_multi_start_minimum_on_small_instances(inst):
    """Nelder-Mead from every two-on-two transform and from a grid of rotations and
    scales at the centroid alignment: the global search is within 0.05 bits of (or below)
    the least of them, and its proven lower bound is not above it."""
    model, scene = inst
    starts = [Transform.from_complex(z, t) for z, t in _two_on_two(model, scene)]
    mc, dc = model.xy.mean(0), scene.xy.mean(0)
    for th in np.linspace(-np.pi, np.pi, 8, endpoint=False):
        for s in (0.5, 1.0, 2.0):
            z = s * complex(math.cos(th), math.sin(th))
            starts.append(Transform.from_complex(z, complex(*mc) - z * complex(*dc)))
    brute = _multi_start(model, scene, starts)
    g = match(model, scene, method="global", max_boxes=2000)
    assert g.bits <= brute + 0.05
    assert g.lower_bound_bits <= brute + 1e-9


def _two_on_two(model, scene):
    mz = model.xy[:, 0] + 1j * model.xy[:, 1]
    dz = scene.xy[:, 0] + 1j * scene.xy[:, 1]
    for i in range(len(mz)):
        for j in range(i + 1, len(mz)):
            for a in range(len(dz)):
                for b in range(len(dz)):
                    if a != b:
                        z = (mz[j] - mz[i]) / (dz[b] - dz[a])
                        yield z, mz[i] - z * dz[a]


@given(mrm_instances(), st.integers(0, 2**31 - 1))
def test_a_seed_repeats_the_result(inst, seed):
    model, scene = inst
    a = match(model, scene, method="global", seed=seed, max_boxes=SMALL_BUDGET)
    b = match(model, scene, method="global", seed=seed, max_boxes=SMALL_BUDGET)
    assert a.transform == b.transform and a.bits == b.bits and a.pairs == b.pairs
    assert (a.boxes, a.evaluations, a.pruned, a.local_searches) == (
        b.boxes, b.evaluations, b.pruned, b.local_searches)


def test_a_noise_free_instance_is_proved_optimal():
    rng = np.random.default_rng(3)
    model = FeatureSet(rng.uniform(0, 60, (6, 2)))
    T = Transform(4.0, -3.0, 0.7, 1.4)
    scene = FeatureSet(np.vstack([T.inverse().apply(model.xy), rng.uniform(-40, 90, (3, 2))]))
    g = match(model, scene, method="global", max_boxes=100_000)
    assert g.proved and g.open_boxes == 0
    assert g.bits == pytest.approx(3 * 5.5, abs=1e-6)
    assert g.bits - g.lower_bound_bits <= g.tolerance


def test_bounds_on_scale_and_rotation_hold_for_the_result():
    rng = np.random.default_rng(5)
    model = FeatureSet(rng.uniform(0, 60, (6, 2)))
    T = Transform(4.0, -3.0, 0.7, 1.4)
    scene = FeatureSet(T.inverse().apply(model.xy) + rng.normal(0, 1.0, (6, 2)))
    g = match(model, scene, method="global", scale=(1.3, 1.5), rotation=(0.6, 0.8),
              max_boxes=2000)
    assert 1.3 <= g.transform.s <= 1.5 and 0.6 <= g.transform.theta <= 0.8
    assert g.bits <= match(model, scene, scale=(1.3, 1.5), rotation=(0.6, 0.8)).bits


def test_a_timeout_stops_the_search_with_a_consistent_best_so_far():
    rng = np.random.default_rng(8)
    model = FeatureSet(rng.uniform(0, 60, (10, 2)))
    T = Transform(4.0, -3.0, 0.7, 1.4)
    scene = FeatureSet(np.vstack([T.inverse().apply(model.xy) + rng.normal(0, 1.0, (10, 2)),
                                  rng.uniform(-40, 90, (4, 2))]))
    g = match(model, scene, method="global", max_boxes=MAX_BOXES, tolerance=0.0, timeout=0.5)
    assert not g.complete and g.gap_bits == math.inf and g.wall_s < 5
    assert g.bits == pytest.approx(representation_size(model, scene, g.transform).bits)


def test_match_all_and_recognize_take_the_global_method():
    model = FeatureSet([[0, 0], [10, 0], [10, 5], [0, 5]])
    scene = FeatureSet(np.vstack([model.xy, model.xy + 100]))
    found = match_all(model, scene, 2, method="global", max_boxes=200)
    assert [m.method for m in found] == ["global", "global"]
    assert [sorted(d for _, d in m.pairs) for m in found] == [[0, 1, 2, 3], [4, 5, 6, 7]]
    ring = FeatureSet([[50 * np.cos(a), 50 * np.sin(a)] for a in np.arange(8) * 0.8])
    rec = recognize({"ring": ring, "box": model}, FeatureSet(ring.xy * 2 + 7),
                    method="global", max_boxes=200)
    assert rec.name == "ring" and rec.match.method == "global"


@pytest.mark.parametrize("kwargs, text", [
    ({"seed": -1}, "seed must be a whole number >= 0"),
    ({"seed": 1.5}, "seed must be a whole number >= 0"),
    ({"max_boxes": 0}, "max_boxes must be a whole number from 1 to 5000000"),
    ({"max_boxes": 5_000_001}, "max_boxes must be a whole number from 1 to 5000000"),
    ({"tolerance": math.nan}, "tolerance must be a finite number"),
    ({"tolerance": -0.1}, "tolerance must be a finite number"),
    ({"method": "globl"}, "method must be 'exact', 'naive', 'approximate' or 'global'"),
])
def test_bad_arguments_raise_one_line(kwargs, text):
    model = FeatureSet([[0, 0], [10, 0], [10, 5]])
    with pytest.raises(UserError) as err:
        match(model, model, **({"method": "global"} | kwargs))
    assert text in str(err.value) and "\n" not in str(err.value)


def test_the_command_line_runs_the_global_search(tmp_path, capsys):
    rng = np.random.default_rng(4)
    model = rng.uniform(0, 100, (7, 2))
    T = Transform(10.0, -5.0, 0.7, 1.5)
    scene = np.vstack([T.inverse().apply(model) + rng.normal(0, 0.5, (7, 2)),
                       rng.uniform(-50, 150, (6, 2))])
    mp, sp = tmp_path / "model.json", tmp_path / "scene.json"
    FeatureSet(model).save(mp)
    FeatureSet(scene).save(sp)
    assert main(["match", str(mp), str(sp), "--method", "global", "--seed", "3",
                 "--json"]) == 0
    inst = json.loads(capsys.readouterr().out)["instances"][0]
    assert inst["method"] == "global" and inst["seed"] == 3 and inst["boxes"] > 0
    exact = match(FeatureSet(model), FeatureSet(scene))
    assert inst["bits"] <= exact.bits + 1e-12
    assert inst["transform"]["s"] == pytest.approx(T.s, rel=0.05)
    assert main(["match", str(mp), str(sp), "--method", "global"]) == 0
    text = capsys.readouterr().out
    assert "method global" in text and "global search:" in text and "boxes" in text


def test_a_bad_seed_on_the_command_line_exits_2(tmp_path, capsys):
    mp = tmp_path / "model.json"
    FeatureSet([[0, 0], [10, 0], [10, 5]]).save(mp)
    assert main(["match", str(mp), str(mp), "--method", "global", "--seed", "-2"]) == 2
    err = capsys.readouterr().err
    assert "seed must be a whole number >= 0" in err and len(err.strip().splitlines()) == 1


def test_the_docstring_examples_hold():
    result = doctest.testmod(gs, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0
