"""The ``ais5000 pond`` subcommand."""

from __future__ import annotations

import json
import sys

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
    ("{\"nope\": 1}", "8x8", "unknown key 'nope'"),
    ("{\"shape\": [8, 8]}", "8x8", "expected a list"),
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
    assert main([*args, "--saturate"]) == 0
    assert "1111111" in capsys.readouterr().out


# --- hostile input --------------------------------------------------------------------------

def _one_line_error(capsys, *needles):
    err = capsys.readouterr().err
    assert err.startswith("ais5000: error:") and len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err
    return err


@pytest.mark.parametrize("content,message", [
    ("[1, 2, 3]", "entry 0 is 1, not a pair [x, y]"),
    ("1e30", "expected a list of [x, y] points"),
    ("[[16.7, 2]]", "x is 16.7, not an integer"),
    ("[[true, 2]]", "x is true, not an integer"),
    ("{\"points\": [[1, 1]], \"shape\": 5}", "\"shape\" must be [rows, cols]"),
    ("{\"points\": [[1, 1]], \"shape\": \"16by16\"}", "malformed"),
    ("{\"points\": [[1, 1]], \"sahpe\": [4, 4]}", "unknown key 'sahpe'"),
    ("[" * 100000 + "]" * 100000, "nested too deeply"),
])
def test_hostile_json_is_refused_in_one_line(tmp_path, capsys, content, message):
    src = tmp_path / "bad.json"
    src.write_text(content)
    assert main(["pond", str(src), "--shape", "32x32"]) == 2
    _one_line_error(capsys, message)


def test_a_string_shape_in_the_json_is_parsed_whole(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps({"points": [[1, 1], [14, 15]], "shape": "16x16"}))
    assert main(["pond", str(src), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["shape"] == [16, 16]


def test_a_semicolon_csv_gives_its_points(tmp_path, capsys):
    src = tmp_path / "pts.csv"
    src.write_text("x;y\n0;0\n6;0\n3;5\n")
    assert main(["pond", str(src), "--shape", "8x8", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["points"] == [[0, 0], [6, 0], [3, 5]] and len(doc["messages"]) == 3


def test_a_csv_line_that_is_not_two_integers_names_its_line(tmp_path, capsys):
    src = tmp_path / "pts.csv"
    src.write_text("x,y\n0,0\n6.5,0\n")
    assert main(["pond", str(src), "--shape", "8x8"]) == 2
    _one_line_error(capsys, "pts.csv:3:", "not two integers")


def test_a_folder_is_not_a_point_file(tmp_path, capsys):
    assert main(["pond", str(tmp_path), "--shape", "8x8"]) == 2
    _one_line_error(capsys, "is a folder")


@pytest.mark.parametrize("horizon", ["0", "99999999999", "33"])
def test_a_horizon_out_of_range_names_the_range(tmp_path, capsys, horizon):
    src = tmp_path / "pts.json"
    src.write_text("[[1, 1], [5, 5]]")
    assert main(["pond", str(src), "--shape", "16x16", "--horizon", horizon]) == 2
    _one_line_error(capsys, "--horizon must be 1..32 on a 16x16 image")


def test_frames_too_big_are_refused_before_anything_runs(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps([[x, 5] for x in range(0, 1000, 20)]))
    assert main(["pond", str(src), "--shape", "1024x1024", "--frames",
                 str(tmp_path / "w.gif")]) == 2
    _one_line_error(capsys, "--frames:", "GiB; the limit is 1.0 GiB")
    assert not (tmp_path / "w.gif").exists()


def test_too_many_points_and_too_big_images_are_refused_with_the_limit(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps([[x, y] for x in range(60) for y in range(60)]))
    assert main(["pond", str(src), "--shape", "64x64"]) == 2
    _one_line_error(capsys, "3600 points", "at most 3000")
    assert main(["pond", str(src), "--shape", "100000x64"]) == 2
    _one_line_error(capsys, "rows must be 1..8192")


def test_unknown_products_and_formats_are_refused(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text("[[1, 1], [5, 5]]")
    assert main(["pond", str(src), "--shape", "8x8", "--products", "vt2,nope"]) == 2
    _one_line_error(capsys, "unknown product 'nope'")
    assert main(["pond", str(src), "--shape", "8x8", "--class-bit", "1", "--format",
                 "i3x"]) == 2
    _one_line_error(capsys, "'i3x' is not a field and a width")


def test_auto_format_encodes_ids_past_15(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps([[x, y] for x in range(0, 40, 8) for y in range(0, 32, 8)]))
    args = ["pond", str(src), "--shape", "40x40", "--class-bit", "1"]
    assert main(args) == 2
    _one_line_error(capsys, "field j = 16 does not fit its 4-bit field (0..15) of --format "
                    "report; use --format auto")
    assert main([*args, "--format", "auto", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    from host.pebble_pond import MessageFormat

    fmt = MessageFormat.parse(doc["format"]["spec"])
    assert doc["format"]["width"] == fmt.width == len(doc["bits"][0])
    assert [decode(b, fmt)[0].as_dict() for b in doc["bits"]] == doc["messages"]


def test_products_are_printed_drawn_and_in_the_json(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps([[5, 5], [9, 5], [8, 4], [2, 12], [13, 13], [7, 10]]))
    png = tmp_path / "g.png"
    names = "vt2,covariance,collinear,coconvex,crossings,triggers"
    assert main(["pond", str(src), "--shape", "16x16", "--products", names, "--png",
                 str(png)]) == 0
    out = capsys.readouterr().out
    assert "# VT(2):" in out and "# co-variance:" in out and "# crossing clusters" in out
    for name in names.split(","):
        assert (tmp_path / f"g-{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["pond", str(src), "--shape", "16x16", "--products", names, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["products"]) == set(names.split(","))
    assert doc["ids"].startswith("line-scan order")


def test_the_help_says_ids_are_renumbered_and_gives_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["pond", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "renumbered in line-scan order" in out and "(default: octagonal" in out


def test_huge_machines_and_images_are_refused_before_they_are_allocated(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text("[[1, 1], [5, 5]]")
    assert main(["pond", str(src), "--shape", "8x8", "--pes", "1000000000"]) == 2
    _one_line_error(capsys, "--pes must be 1..8192")
    big = tmp_path / "big.npy"
    np.save(big, np.zeros((9000, 10), dtype=bool))
    assert main(["pond", str(big)]) == 2
    _one_line_error(capsys, "the image 9000x10: rows must be 1..8192")
    from PIL import Image

    png = tmp_path / "big.png"
    Image.new("1", (9000, 4)).save(png)
    assert main(["pond", str(png)]) == 2
    _one_line_error(capsys, "the image 4x9000", "columns 1..8192")
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not a png")
    assert main(["pond", str(junk)]) == 2
    _one_line_error(capsys, "cannot read it as an image")


def test_pond_labels_gives_the_low_order_messages_and_vt_from_the_lists(tmp_path, capsys):
    rng = np.random.default_rng(77)
    flat = rng.choice(40 * 40, 30, replace=False)
    pts = np.stack([flat % 40, flat // 40], axis=1)
    src = tmp_path / "pts.json"
    src.write_text(json.dumps({"points": pts.tolist(), "shape": [40, 40]}))
    png = tmp_path / "vt2.png"
    assert main(["pond", str(src), "--metric", "city-block", "--max-order", "1",
                 "--algorithm", "labels", "--products", "vt2", "--json", "--pes", "40",
                 "--mem-bits", "65536", "--png", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    ref = reference_messages(pts, (40, 40), metric="city-block")
    assert doc["messages"] == [m.as_dict() for m in ref if m.waves <= 1]
    assert doc["stats"]["algorithm"] == "labels" and doc["products"]["vt2"]["k"] == 2
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "vt2-vt2.png").read_bytes()[:4] == b"\x89PNG"


def test_pond_labels_refusals_are_one_line_errors(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps({"points": [[1, 1], [5, 6], [7, 2]], "shape": [10, 10]}))
    assert main(["pond", str(src), "--algorithm", "labels"]) == 2
    assert "fixed neighbourhoods" in capsys.readouterr().err
    assert main(["pond", str(src), "--algorithm", "labels", "--metric", "chessboard",
                 "--mem-bits", "100"]) == 2
    assert "mem_bits=" in capsys.readouterr().err
    assert main(["pond", str(src), "--mem-bits", "0"]) == 2
    assert "--mem-bits must be" in capsys.readouterr().err
    assert main(["pond", str(src), "--pes", "8192", "--mem-bits", str(1 << 23)]) == 2
    assert "bytes of host memory" in capsys.readouterr().err


def test_pond_shows_progress_on_a_terminal_only(tmp_path, capsys, monkeypatch):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps({"points": [[1, 1], [5, 6], [7, 2]], "shape": [10, 10]}))
    args = ["pond", str(src), "--metric", "chessboard", "--max-order", "1", "--pes", "16"]
    assert main(args) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "labels: step 1," in err and err.endswith("\n")


def test_pond_auto_takes_labels_for_vt_with_max_order_and_planes_without(tmp_path, capsys):
    src = tmp_path / "pts.json"
    src.write_text(json.dumps({"points": [[1, 1], [5, 6], [7, 2], [3, 8]], "shape": [10, 10]}))
    base = ["pond", str(src), "--pes", "16", "--json", "--products", "vt2", "--mem-bits",
            "65536"]
    assert main([*base, "--metric", "chessboard", "--max-order", "1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["stats"]["algorithm"] == "labels"
    assert main([*base, "--metric", "chessboard"]) == 0
    assert json.loads(capsys.readouterr().out)["stats"]["algorithm"] == "planes"
    assert main([*base, "--metric", "octagonal", "--max-order", "1"]) == 0
    doc2 = json.loads(capsys.readouterr().out)
    assert doc2["stats"]["algorithm"] == "planes"


def test_a_fine_lattice_metric_covers_the_image_for_vt_and_takes_its_longer_horizon(
        tmp_path, capsys):
    from host.pebble_pond import as_points, higher_order_voronoi, tau
    from host.pebble_pond.reference import cover_step
    from host.pebble_pond.structures import voronoi_regions

    pts = [[0, 0], [9, 2], [4, 7], [11, 8], [2, 5]]
    src = tmp_path / "pts.json"
    src.write_text(json.dumps(pts))
    metric = "hexadecagonal-x4"
    assert main(["pond", str(src), "--shape", "9x12", "--metric", metric, "--products", "vt2",
                 "--json", "--pes", "64"]) == 0
    doc = json.loads(capsys.readouterr().out)
    xy, _ = as_points(pts, (9, 12))
    yy, xx = np.mgrid[0:9, 0:12]
    closed = higher_order_voronoi(np.stack([tau(xx - x, yy - y, metric) for x, y in xy]), 2)
    idx, names = voronoi_regions(closed)
    assert doc["products"]["vt2"]["labels"] == idx.tolist()
    assert doc["products"]["vt2"]["regions"] == [list(r) for r in names]
    assert doc["messages"] == [m.as_dict() for m in reference_messages(pts, (9, 12),
                                                                       metric=metric)]
    # the waves of the finer lattice take longer to cover the image than rows + cols steps
    cover = cover_step((9, 12), metric)
    assert cover > 21
    assert main(["pond", str(src), "--shape", "9x12", "--metric", metric, "--horizon",
                 str(cover), "--pes", "64"]) == 0
    capsys.readouterr()
    assert main(["pond", str(src), "--shape", "9x12", "--metric", metric, "--horizon",
                 str(cover + 1), "--pes", "64"]) == 2
    _one_line_error(capsys, f"--horizon must be 1..{cover} on a 9x12 image")
