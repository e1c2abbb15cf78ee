"""host.photointerp: detection on easy and empty scenes, poses, the CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

from host.errors import UserError
from host.photointerp import detect, outline_error, similarity_lsq
from host.scenes import Pose, generate, load_library

SMALL = ("airliner", "fighter", "fuel-tanks")


def _small_library():
    lib = load_library()
    return {n: lib[n] for n in SMALL}


def test_similarity_lsq_recovers_a_pose():
    rng = np.random.default_rng(0)
    p = Pose(*rng.uniform(-20, 20, 2), rng.uniform(-3, 3), rng.uniform(0.5, 2))
    src = rng.uniform(-30, 30, (6, 2))
    q = similarity_lsq(src, p.apply(src))
    assert np.allclose(q.apply(src), p.apply(src), atol=1e-6)


@pytest.mark.slow
def test_detect_single_unoccluded_object():
    lib = _small_library()
    hits = 0
    for seed in (21, 22, 23):
        img, truth = generate(seed, size=(256, 256), objects=1, clutter=0,
                              difficulty="easy", library=lib)
        found = detect(img, lib)
        obj = truth.objects[0]
        right = [d for d in found if d.model == obj.model
                 and outline_error(lib[obj.model], d.pose, obj.pose) < 3.0]
        hits += bool(right)
        assert found.stats["cycles"] > 0
    assert hits >= 2


@pytest.mark.slow      # the global search, tens of seconds on one small scene
def test_detect_with_the_global_search_finds_the_object():
    lib = {n: m for n, m in _small_library().items() if n != "fuel-tanks"}
    img, truth = generate(22, size=(160, 160), objects=1, clutter=0, difficulty="easy",
                          library=lib)
    obj = truth.objects[0]
    # the object fills much of this small scene, so the threshold breaks it up (its region
    # has 60 % of its area): the outline check rightly drops it, and the test is about the
    # search, so it runs without the outline fit and check
    found = detect(img, lib, method="global", max_instances=1, refine=False, max_misfit=None)
    assert [d.model for d in found] == [obj.model]
    assert outline_error(lib[obj.model], found[0].pose, obj.pose) < 3.0


def test_detect_refuses_an_unknown_method_or_fit():
    with pytest.raises(UserError, match="'exact', 'approximate' or 'global'"):
        detect(np.zeros((32, 32), np.uint8), method="anneal")
    with pytest.raises(UserError, match="min_fit"):
        detect(np.zeros((32, 32), np.uint8), min_fit=1.5)


@pytest.mark.slow
def test_the_silhouette_check_keeps_only_fitting_detections():
    lib = _small_library()
    seeds = np.random.default_rng().integers(10**6, 2**31, 4)
    found = 0
    for seed in seeds:
        img, _ = generate(int(seed), size=(256, 256), objects=2, clutter=1,
                              difficulty="easy", library=lib)
        checked = detect(img, lib)
        assert all(d.fit >= 0.7 for d in checked), seed
        plain = detect(img, lib, min_fit=None)
        assert all(np.isnan(d.fit) for d in plain), seed
        strict = detect(img, lib, min_fit=0.85)
        assert all(d.fit >= 0.85 for d in strict), seed
        found += len(checked)
        # both take the best fitting hypothesis, so in every region the stricter check
        # finds what the looser one finds there first, and stops where it stops or sooner
        for region in {d.region for d in strict}:
            a = [(d.model, d.bits) for d in strict if d.region == region]
            b = [(d.model, d.bits) for d in checked if d.region == region]
            assert a == b[:len(a)], seed
    assert found > 0, seeds          # eight objects on four easy scenes: some are found


def test_empty_scene_gives_no_detection():
    lib = _small_library()
    img, truth = generate(5, size=(192, 192), difficulty="empty", clutter=0, library=lib)
    assert truth.objects == []
    assert [d for d in detect(img, lib)] == [] or truth.distractors
    flat = np.full((192, 192), 110, np.uint8) + np.random.default_rng(1).integers(
        0, 6, (192, 192)).astype(np.uint8)
    assert list(detect(flat, lib)) == []


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "host.cli", *args], capture_output=True,
                          text=True)


@pytest.mark.slow
def test_cli_detect_writes_files(tmp_path):
    s, t = tmp_path / "s.png", tmp_path / "t.json"
    lib = tmp_path / "lib"
    lib.mkdir()
    for n, m in _small_library().items():
        m.save(lib / f"{n}.json")
    assert _cli("scene", "--seed", "21", "--size", "192", "192", "--objects", "1",
                "--clutter", "0", "--difficulty", "easy", "--library", str(lib), "-o", str(s),
                "--truth", str(t)).returncode == 0
    out, png = tmp_path / "d.json", tmp_path / "d.png"
    r = _cli("detect", str(s), "--library", str(lib), "--truth", str(t), "--plot", str(png),
             "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 0
    assert "detections" in json.loads(out.read_text())


@pytest.mark.slow      # two subprocesses, each importing the emulator (~15 s here)
@pytest.mark.parametrize("args", [["detect", "/nonexistent.png"],
                                  ["detect", "IMG", "--features", "corners"],
                                  ["detect", "IMG", "--edges", "sobel"],
                                  ["detect", "IMG", "--library", "/nonexistent"],
                                  ["detect", "IMG", "--truth", "/nonexistent.json"],
                                  ["detect", "IMG", "--min-fit", "2"],
                                  ["detect", "IMG", "--max-misfit", "1.5"],
                                  ["detect", "IMG", "--max-misfit", "some"]])
def test_cli_detect_bad_input_is_one_line(tmp_path, args):
    img = tmp_path / "s.png"
    _cli("scene", "--seed", "1", "--size", "64", "64", "-o", str(img))
    args = [str(img) if a == "IMG" else a for a in args]
    plot = tmp_path / "p.png"
    r = _cli(*args, "--plot", str(plot))
    assert r.returncode == 2
    assert r.stderr.startswith("ais5000: error:") and len(r.stderr.strip().splitlines()) == 1
    assert not plot.exists()


def test_cli_detect_passes_the_outline_options_through(tmp_path, capsys):
    from host.cli import main
    from host.images import load_array

    lib = _small_library()
    folder = tmp_path / "lib"
    folder.mkdir()
    for n, m in lib.items():
        m.save(folder / f"{n}.json")
    img, _ = generate(21, size=(160, 160), objects=1, clutter=0, difficulty="easy",
                      library=lib)
    path = tmp_path / "s.npy"
    np.save(path, img)
    for extra, kw in [([], {}), (["--no-refine", "--max-misfit", "none"],
                                 {"refine": False, "max_misfit": None}),
                      (["--features", "edges", "--edges", "popeye"],
                       {"features": "edges", "edges": "popeye"})]:
        assert main(["detect", str(path), "--library", str(folder), "--json", *extra]) == 0
        got = json.loads(capsys.readouterr().out)["detections"]
        want = detect(load_array(str(path)), load_library(str(folder)), **kw)
        assert got == [d.as_dict() for d in want]
