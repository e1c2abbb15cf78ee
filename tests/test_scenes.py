"""host.scenes: the library, poses, and the scene generator (deterministic, truthful)."""

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.errors import UserError
from host.scenes import (
    DIFFICULTIES,
    Pose,
    generate,
    load_library,
    load_model,
    model_coverage,
    model_from_image,
)
from tests.strategies_scenes import poses, seeds


def test_default_library_has_the_promised_models():
    lib = load_library("default")
    cats = {m.category for m in lib.values()}
    assert len(lib) >= 8
    assert {"aircraft", "vehicle", "building", "storage"} <= cats
    assert sum(m.category == "aircraft" for m in lib.values()) >= 5


@given(poses, st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=1,
                       max_size=5))
def test_pose_matrix_round_trip(pose, pts):
    back = Pose.from_matrix(pose.matrix())
    assert np.allclose(back.apply(pts), pose.apply(pts), atol=1e-6)


@given(seeds)
def test_generate_is_deterministic(seed):
    a, ta = generate(seed, size=(96, 96))
    b, tb = generate(seed, size=(96, 96))
    assert np.array_equal(a, b)
    assert ta.to_json() == tb.to_json()
    assert ta.difficulty in DIFFICULTIES


def test_truth_matches_the_rendering():
    """Where the truth puts an unoccluded object, the image is bright (objects are painted
    brighter than any ground); just outside it, it is not all bright."""
    lib = load_library()
    for seed in range(5):
        img, truth = generate(seed, size=(256, 256), objects=2, clutter=0, difficulty="easy",
                              noise=0.0, blur=0.0)
        for obj in truth.objects:
            cov = model_coverage(lib[obj.model], obj.pose, img.shape)
            inside = img[cov > 0.99]
            big = Pose(obj.pose.x, obj.pose.y, obj.pose.theta, obj.pose.scale * 1.3)
            ring = (model_coverage(lib[obj.model], big, img.shape) > 0.5) & (cov == 0)
            assert inside.size > 50
            assert np.median(inside) > np.median(img[ring]) + 30


def test_empty_scene_has_no_objects():
    _, truth = generate(11, size=(128, 128), difficulty="empty")
    assert truth.objects == []


def test_occlusion_scene_records_partial_visibility():
    fractions = []
    for seed in range(6):
        _, truth = generate(seed, size=(256, 256), difficulty="occlusion", objects=2)
        fractions += [o.visible for o in truth.objects if o.occluded or o.border]
    assert fractions and min(fractions) < 0.95


def test_model_from_image_and_folder(tmp_path):
    img = np.zeros((40, 60), bool)
    img[10:30, 10:50] = True
    img[5:35, 25:30] = True
    m = model_from_image("cross", img)
    assert abs(m.area() - img.sum()) < 0.15 * img.sum()
    m.save(tmp_path / "cross.json")
    (tmp_path / "tri.txt").write_text("0 0\n30 0\n0 20\n")
    lib = load_library(tmp_path)
    assert set(lib) == {"cross", "tri"}
    assert load_model(tmp_path / "tri.txt").area() > 250


def test_bad_inputs():
    with pytest.raises(UserError, match="difficulty"):
        generate(1, difficulty="hard")
    with pytest.raises(UserError, match="size"):
        generate(1, size=(8, 8))
    with pytest.raises(UserError, match="no such folder"):
        load_library("/nonexistent/folder")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "host.cli", *args], capture_output=True,
                          text=True)


def test_cli_scene_writes_files(tmp_path):
    r = _cli("scene", "--seed", "3", "--size", "128", "128", "-o", str(tmp_path / "s.png"),
             "--truth", str(tmp_path / "t.json"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "s.png").stat().st_size > 0
    assert json.loads((tmp_path / "t.json").read_text())["seed"] == 3


def test_cli_scene_bad_input_is_one_line(tmp_path):
    r = _cli("scene", "--seed", "3", "--difficulty", "hard", "-o", str(tmp_path / "s.png"))
    assert r.returncode == 2
    assert r.stderr.startswith("ais5000: error:") and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "s.png").exists()
