"""``ais5000 match``: feature files and images in, transform, pairs and size out."""

import json

import numpy as np
import pytest

from host.cli import main
from host.matching.mrm import FeatureSet, Transform


@pytest.fixture
def files(tmp_path):
    rng = np.random.default_rng(4)
    model = rng.uniform(0, 100, (7, 2))
    T = Transform(10.0, -5.0, 0.7, 1.5)                  # scene -> model
    scene = np.vstack([T.inverse().apply(model), rng.uniform(-50, 150, (6, 2))])
    mp, sp = tmp_path / "model.json", tmp_path / "scene.json"
    FeatureSet(model).save(mp)
    FeatureSet(scene).save(sp)
    return mp, sp, T


def test_match_prints_the_transform_pairs_and_size_as_json(files, capsys, tmp_path):
    mp, sp, T = files
    png = tmp_path / "m.png"
    assert main(["match", str(mp), str(sp), "--json", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    inst = out["instances"][0]
    assert inst["transform"]["s"] == pytest.approx(T.s, rel=1e-6)
    assert inst["transform"]["theta"] == pytest.approx(T.theta, abs=1e-6)
    assert sorted(map(tuple, inst["pairs"]))[:7] == [(i, i) for i in range(7)]
    assert inst["bits"] == pytest.approx(6 * 5.5)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_match_text_output_names_the_size_and_the_transform(files, capsys):
    mp, sp, _ = files
    assert main(["match", str(mp), str(sp)]) == 0
    text = capsys.readouterr().out
    assert "33.00 bits" in text and "transform scene -> model" in text


def test_match_reads_images_and_extracts_features(tmp_path, capsys):
    from host.images import save_array

    img = np.full((60, 60), 255, np.uint8)
    img[10:50, 28:32] = 0
    img[28:32, 10:50] = 0
    img[10:14, 10:30] = 0
    p = tmp_path / "cross.png"
    save_array(p, img)
    assert main(["match", str(p), str(p), "--json", "--positions-only"]) == 0
    inst = json.loads(capsys.readouterr().out)["instances"][0]
    assert inst["transform"]["s"] == pytest.approx(1.0)
    assert inst["bits"] == pytest.approx(0.0)


@pytest.mark.parametrize("argv, text", [
    (["match", "nope.json", "nope2.json"], "no such file"),
    (["match", "{m}", "{s}", "--scale", "0", "2"], "zero scale"),
    (["match", "{m}", "{s}", "--s-a", "-1"], "S_a"),
])
def test_bad_input_exits_2_with_one_line(files, capsys, argv, text):
    mp, sp, _ = files
    argv = [a.format(m=mp, s=sp) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert text in err and len(err.strip().splitlines()) == 1


def test_a_malformed_feature_file_exits_2(tmp_path, files, capsys):
    mp, _, _ = files
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "ais5000-features", "version": 1, "xy": [[0, 0]]}')
    assert main(["match", str(mp), str(bad)]) == 2
    assert "feature" in capsys.readouterr().err
