"""Hostile input: feature counts over the limit, memory estimates over what is available,
time limits (best so far, marked incomplete), and the command line's flags for them."""

import json
import math

import numpy as np
import pytest

import host.matching.mrm as mrm
from host.cli import main
from host.errors import UserError
from host.matching.mrm import FeatureSet, Transform, match, match_all, recognize


def scene_with_model(seed, m=12, clutter=30):
    rng = np.random.default_rng(seed)
    model = rng.uniform(0, 100, (m, 2))
    T = Transform(5.0, -3.0, 0.4, 1.3)
    scene = np.vstack([T.inverse().apply(model) + rng.normal(0, 0.3, (m, 2)),
                       rng.uniform(-60, 160, (clutter, 2))])
    return FeatureSet(model), FeatureSet(scene)


def test_a_scene_over_max_features_is_refused_naming_the_count_and_the_limit():
    model, scene = scene_with_model(1)
    with pytest.raises(UserError, match=r"the data has 42 features, more than the limit "
                                        r"of 40; raise it with max_features="):
        match(model, scene, max_features=40)
    assert match(model, scene, max_features=42).complete


def test_the_default_limit_is_the_named_constant():
    rng = np.random.default_rng(0)
    big = FeatureSet(rng.uniform(0, 1e4, (mrm.MAX_FEATURES + 1, 2)))
    small = FeatureSet([[0, 0], [1, 0]])
    with pytest.raises(UserError, match=f"{mrm.MAX_FEATURES + 1} features.*limit of "
                                        f"{mrm.MAX_FEATURES}"):
        match(small, big)
    with pytest.raises(UserError, match="the model has"):
        match_all(big, small, 2)
    with pytest.raises(UserError, match="limit"):
        recognize([big], small)


@pytest.mark.parametrize("bad", [1, 2.5, "many"])
def test_max_features_must_be_a_whole_number_of_at_least_two(bad):
    model, scene = scene_with_model(2)
    with pytest.raises(UserError, match="max_features"):
        match(model, scene, max_features=bad)


def test_a_match_whose_memory_estimate_exceeds_what_is_available_is_refused(monkeypatch):
    model, scene = scene_with_model(3)
    need = mrm.memory_needed(model, scene)
    monkeypatch.setattr(mrm, "_available_memory", lambda: int(need / mrm.MAX_MEMORY_FRACTION) - 1)
    with pytest.raises(UserError, match=r"needs about .* GiB of memory, more than 50% of"):
        match(model, scene)
    monkeypatch.setattr(mrm, "_available_memory", lambda: int(need / mrm.MAX_MEMORY_FRACTION) + 1)
    assert match(model, scene).complete


def test_the_memory_estimate_grows_as_the_square_of_the_data():
    model, scene = scene_with_model(4, clutter=30)
    _, bigger = scene_with_model(4, clutter=72)            # 84 = 2 x 42 data features
    ratio = mrm.memory_needed(model, bigger) / mrm.memory_needed(model, scene)
    assert 3.0 < ratio <= 4.0


def test_a_34930_feature_scene_is_refused_before_anything_is_allocated():
    rng = np.random.default_rng(5)
    scene = FeatureSet(rng.uniform(0, 1e5, (34930, 2)))
    model = FeatureSet(rng.uniform(0, 100, (10, 2)))
    with pytest.raises(UserError, match="34930 features"):
        match(model, scene)
    # past the count limit, the memory check still refuses it (about 125 GiB here)
    with pytest.raises(UserError, match="GiB of memory"):
        match(model, scene, max_features=40000)


def test_a_timeout_returns_the_best_so_far_marked_incomplete(monkeypatch):
    model, scene = scene_with_model(6, m=20, clutter=60)
    full = match(model, scene)
    assert full.complete and full.gap_bits == 0
    # a deadline that has passed once the search starts: the seeds only
    monkeypatch.setattr(mrm._Deadline, "expired", lambda self: self.end != math.inf)
    cut = match(model, scene, timeout=1.0)
    assert not cut.complete
    assert cut.gap_bits == math.inf
    assert cut.bits >= full.bits - 1e-9                      # an upper bound on the optimum
    assert cut.bits == pytest.approx(
        mrm.representation_size(model, scene, cut.transform).bits)
    assert cut.as_dict()["gap_bits"] is None and cut.as_dict()["complete"] is False


@pytest.mark.parametrize("method", ["exact", "naive", "approximate"])
def test_every_method_honours_the_timeout(method, monkeypatch):
    model, scene = scene_with_model(7, m=8, clutter=10)
    monkeypatch.setattr(mrm._Deadline, "expired", lambda self: self.end != math.inf)
    m = match(model, scene, method=method, timeout=5.0)
    assert not m.complete
    assert m.bits <= m.no_match_bits + 1e-9


def test_match_all_and_recognize_stop_at_the_timeout(monkeypatch):
    model, scene = scene_with_model(8, m=8, clutter=10)
    monkeypatch.setattr(mrm._Deadline, "expired", lambda self: self.end != math.inf)
    found = match_all(model, scene, 3, timeout=5.0)
    assert len(found) == 1 and not found[0].complete
    rec = recognize({"a": model, "b": model}, scene, timeout=5.0)
    assert not rec.complete


@pytest.mark.parametrize("bad", [0, -1, math.inf, math.nan, "soon"])
def test_a_bad_timeout_is_a_user_error(bad):
    model, scene = scene_with_model(9, m=4, clutter=2)
    with pytest.raises(UserError, match="timeout"):
        match(model, scene, timeout=bad)


def test_a_generous_timeout_changes_nothing():
    model, scene = scene_with_model(10, m=10, clutter=20)
    a, b = match(model, scene), match(model, scene, timeout=600)
    assert b.complete and a.bits == b.bits and a.pairs == b.pairs


@pytest.fixture
def files(tmp_path):
    model, scene = scene_with_model(11)
    mp, sp = tmp_path / "model.json", tmp_path / "scene.json"
    model.save(mp)
    scene.save(sp)
    return mp, sp


@pytest.mark.parametrize("argv, text", [
    (["--max-features", "40"], "the data has 42 features, more than the limit of 40"),
    (["--max-features", "1"], "--max-features must be >= 2"),
    (["--timeout", "-1"], "--timeout must be"),
    (["--pes", "12"], "--pes must be a multiple of 8"),
    (["--instances", "0"], "--instances must be >= 1"),
])
def test_the_cli_limit_flags_give_one_line_and_exit_2(files, capsys, tmp_path, argv, text):
    mp, sp = files
    out = tmp_path / "never.png"
    assert main(["match", str(mp), str(sp), "--plot", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert text in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_the_cli_reports_an_incomplete_search_on_stderr_and_in_json(files, capsys,
                                                                   monkeypatch):
    mp, sp = files
    monkeypatch.setattr(mrm._Deadline, "expired", lambda self: self.end != math.inf)
    assert main(["match", str(mp), str(sp), "--json", "--timeout", "5"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["instances"][0]["complete"] is False
    assert "--timeout of 5 s" in cap.err


def test_the_cli_default_timeout_is_finite(files, capsys):
    from host.cli.match import DEFAULT_TIMEOUT_S

    assert math.isfinite(DEFAULT_TIMEOUT_S) and DEFAULT_TIMEOUT_S > 0
    mp, sp = files
    assert main(["match", str(mp), str(sp), "--json", "--timeout", "0"]) == 0
    assert json.loads(capsys.readouterr().out)["instances"][0]["complete"] is True


def test_an_image_wider_than_the_array_is_matched_in_strips_not_refused(tmp_path, capsys):
    from host.images import save_array

    img = np.full((16, 8200), 255, np.uint8)
    for x0 in (100, 3000, 8000):
        img[4:12, x0:x0 + 150] = 0
        img[2:14, x0 + 60:x0 + 66] = 0
    path = tmp_path / "wide.png"
    save_array(path, img)
    assert main(["match", str(path), str(path), "--json", "--positions-only"]) == 0
    inst = json.loads(capsys.readouterr().out)["instances"][0]
    assert inst["bits"] == pytest.approx(0.0)
