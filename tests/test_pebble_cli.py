"""The ``ais5000 pond`` subcommand."""

from __future__ import annotations

import json

import numpy as np
import pytest

from host.cli import main
from host.pebble_pond import decode, reference_messages


def test_pond_prints_the_messages_in_the_seeds_table_form(tmp_path, capsys):
    src = tmp_path / "tri.json"
    src.write_text(json.dumps([[5, 5], [9, 5], [8, 4]]))
    assert main(["pond", str(src), "--shape", "16x16"]) == 0
    out = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in out if not line.startswith("#")][1:]
    assert [tuple(map(int, r)) for r in rows] == [
        (m.t, m.i, m.j, m.x, m.y, m.waves, m.theta)
        for m in reference_messages([(5, 5), (9, 5), (8, 4)], (16, 16))]
    assert "# GG(0): 2 edges: 0-1 0-2" in out


def test_pond_json_carries_messages_graph_and_cycles(tmp_path, capsys):
    src = tmp_path / "pts.csv"
    src.write_text("x,y\n0,0\n6,0\n3,5\n")
    assert main(["pond", str(src), "--shape", "8x8", "--json", "--k", "1",
                 "--metric", "chessboard", "--class-bit", "1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    ref = reference_messages([(0, 0), (6, 0), (3, 5)], (8, 8), metric="chessboard")
    assert doc["messages"] == [m.as_dict() for m in ref]
    assert [decode(b) for b in doc["bits"]] == [(m, 1) for m in ref]
    assert doc["stats"]["cycles"] > 0 and doc["shape"] == [8, 8]
    assert sum(doc["meeting_histogram"]) == 3


def test_pond_reads_a_binary_image_and_writes_png_and_gif(tmp_path, capsys):
    img = np.zeros((12, 20), dtype=bool)
    img[2, 3] = img[9, 15] = img[5, 10] = True
    src = tmp_path / "img.npy"
    np.save(src, img)
    png, gif, strip = tmp_path / "g.png", tmp_path / "w.gif", tmp_path / "w.png"
    assert main(["pond", str(src), "--png", str(png), "--frames", str(gif)]) == 0
    assert main(["pond", str(src), "--frames", str(strip)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG" and strip.read_bytes()[:4] == b"\x89PNG"
    assert gif.read_bytes()[:3] == b"GIF"


@pytest.mark.parametrize("content,shape,message", [
    ("[[1, 1], [1, 1]]", "8x8", "duplicate point"),
    ("[[1, 1], [9, 1]]", "8x8", "outside the 8x8 image"),
    ("[[1, 1], [2]]", "8x8", "not a pair"),
    ("{\"nope\": 1}", "8x8", "expected a list"),
    ("[[1, 1]]", "8by8", "malformed"),
])
def test_pond_bad_input_is_a_one_line_error_with_exit_2(tmp_path, capsys, content, shape,
                                                        message):
    src = tmp_path / "bad.json"
    src.write_text(content)
    assert main(["pond", str(src), "--shape", shape]) == 2
    err = capsys.readouterr().err
    assert message in err and err.startswith("ais5000: error:") and len(err.splitlines()) == 1


def test_pond_an_image_wider_than_the_array_exits_2(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text("[[0, 0], [40, 0]]")
    assert main(["pond", str(src), "--shape", "4x48", "--pes", "32"]) == 2
    assert "48 columns wide but the array has 32 PEs" in capsys.readouterr().err


def test_pond_a_field_overflowing_the_42_bit_encoding_exits_2_unless_saturated(tmp_path,
                                                                               capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps([[0, 0], [260, 0]]))  # they meet at t = 130 > 127
    args = ["pond", str(src), "--shape", "1x261", "--pes", "512", "--class-bit", "0"]
    assert main(args) == 2
    assert "field t = 130 does not fit its 7-bit field (0..127)" in capsys.readouterr().err
    assert main(args + ["--saturate"]) == 0
    assert "1111111" in capsys.readouterr().out
