"""``ais5000 demo match``: the horse model found in an occluded, cluttered scene."""

import json

from host.cli import main


def test_the_match_demo_finds_the_horse_and_writes_a_png(tmp_path, capsys):
    assert main(["demo", "match", "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["correct"] is True
    assert out["mean_node_error_px"] < 3.0
    assert abs(out["rotation_error_deg"]) < 3.0 and abs(out["scale_error_percent"]) < 3.0
    assert out["scene_features"] > out["model_features"]
    assert (tmp_path / "ais5000-demo-match.png").read_bytes()[:4] == b"\x89PNG"
