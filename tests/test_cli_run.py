"""The run / trace / demo subcommands: results, and bad input that exits 2 with one line."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from host import images as hio
from host.cli import main

ROOT = Path(__file__).resolve().parent.parent

SHIFT_DOWN_BY_HAND = """
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    ld   a, [SRC - 2 + r1]
        st   [DST - 1 + r1], a
        loop r1, row
        halt
"""


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "down.asm").write_text(SHIFT_DOWN_BY_HAND)
    img = np.zeros((5, 12), bool)
    img[1, 3] = img[3, 7] = True
    hio.save_array(tmp_path / "in.png", img)
    np.save(tmp_path / "in.npy", img)
    return tmp_path


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, *fragments):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ais5000: error: ")
    assert "Traceback" not in err
    for f in fragments:
        assert f in lines[0], (f, lines[0])


def test_run_writes_the_output_png_and_prints_stats(work, capsys):
    code, out, err = run_cli(capsys, "run", "down.asm", "-i", "SRC=in.png", "-o", "DST=out.png",
                             "--stats", "--pes", "16")
    assert code == 0, err
    out_img = hio.load_array(work / "out.png") == 255
    expected = np.zeros((5, 12), bool)
    expected[2, 3] = expected[4, 7] = True
    assert (out_img == expected).all()
    assert "cycles 17 " in out  # li + 5 rows x 3 + halt


def test_run_json_reports_cycles_and_io_cycles(work, capsys):
    code, out, err = run_cli(capsys, "run", "down.asm", "-i", "SRC=in.npy", "-o", "DST=out.npy",
                             "--json", "--pes", "16")
    assert code == 0, err
    report = json.loads(out)
    assert report["stats"]["cycles"] == 17 and report["stats"]["io_cycles"] == 10
    assert np.load(work / "out.npy").dtype == bool


def test_trace_prints_one_line_per_instruction_up_to_the_limit(work, capsys):
    code, out, _err = run_cli(capsys, "trace", "down.asm", "-i", "SRC=in.png", "--pes", "16",
                             "--limit", "4")
    assert code == 0
    lines = out.splitlines()
    assert len(lines) == 4 and all(line.startswith("cycle=") for line in lines)
    assert "down.asm:9" in lines[2] and "st [" in lines[2]  # the third instruction


@pytest.mark.parametrize("argv,fragments", [
    (["run", "missing.asm", "-i", "SRC=in.png"], ["missing.asm: no such program file"]),
    (["run", "down.asm", "-i", "SRC=nothere.png"], ["nothere.png: no such file"]),
    (["run", "down.asm", "-i", "SRC=in.png", "--pes", "8"],
     ["12 columns wide but --pes is 8", "--pes 16"]),
    (["run", "down.asm", "-i", "SRC=grey.png"], ["binary plane is expected", "--threshold"]),
    (["run", "down.asm", "-i", "SRC=float.npy"], ["needs a bool or integer array, not float64"]),
    (["run", "down.asm"], ["ROWS comes from the input images' shape"]),
    (["run", "down.asm", "--param", "ROWS=5"], ["input 'SRC' is not supplied"]),
    (["run", "down.asm", "-i", "SRC=in.png", "-i", "EXTRA=in.png"], ["unknown input 'EXTRA'"]),
    (["run", "down.asm", "-i", "SRC=in.png", "--param", "ROWS"], ["--param 'ROWS' is malformed"]),
    (["run", "down.asm", "-i", "SRC=in.png", "--param", "ROWS=five"], ["is not an integer"]),
    (["run", "spin.asm", "--max-cycles", "5000"],
     ["cycle budget of 5000 cycles exceeded", "at pc", "spin.asm:1", "cycle 5000",
      "--max-cycles"]),
    (["run", "down.asm", "-i", "SRC=in.png", "-o", "NOPE=out.png"], ["no such output"]),
    (["run", "down.asm", "-i", "SRC=in.png", "--pes", "12"],
     ["argument --pes: 12 is not a multiple of 8"]),
    (["demo", "nosuchdemo"], ["no demo named 'nosuchdemo'"]),
    (["frobnicate"], ["invalid choice"]),
])
def test_bad_input_exits_2_with_one_line_and_leaves_no_output_file(work, capsys, argv, fragments):
    hio.save_array(work / "grey.png", np.arange(60, dtype=np.uint8).reshape(5, 12))
    np.save(work / "float.npy", np.zeros((5, 12)))
    (work / "spin.asm").write_text("spin: b spin\n")
    before = set(p.name for p in work.iterdir())
    if argv[:2] == ["run", "down.asm"] and "-o" not in argv:
        argv = [*argv, "-o", "DST=result.png"]
    code, _out, err = run_cli(capsys, *argv)
    assert_one_line_error(code, err, *fragments)
    after = set(p.name for p in work.iterdir())
    assert after == before, after - before


def test_an_assembler_error_names_file_line_and_column_then_shows_a_caret(work, capsys):
    (work / "bad.asm").write_text("halt\n  frob a, b\n")
    code, _out, err = run_cli(capsys, "run", "bad.asm")
    assert code == 2
    first, source, caret = err.rstrip("\n").splitlines()
    assert first.startswith("ais5000: error: bad.asm:2:3: ")
    assert "frob" in source and caret.strip() == "^"


def test_the_console_script_runs_the_demo_and_writes_its_png(tmp_path):
    result = subprocess.run([sys.executable, "-m", "host.cli", "demo", "--out", str(tmp_path),
                             "--json"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["equal_to_scipy"] is True
    assert report["stats"]["cycles"] > 0
    assert (tmp_path / "ais5000-demo-erode.png").stat().st_size > 1000


def test_run_profile_prints_cycles_per_source_line(work, capsys):
    code, out, err = run_cli(capsys, "run", "down.asm", "-i", "SRC=in.png", "--profile",
                             "--pes", "16")
    assert code == 0, err
    rows = [line for line in out.splitlines() if "down.asm:" in line]
    assert [r.split()[0] for r in rows] == ["1", "5", "5", "5", "1"]
    assert "cycles 17 " in out


def test_output_files_get_the_usual_permissions_not_the_temporary_files(work, capsys):
    import os
    code, _out, err = run_cli(capsys, "run", "down.asm", "-i", "SRC=in.png", "-o", "DST=out.png",
                             "--pes", "16")
    assert code == 0, err
    umask = os.umask(0)
    os.umask(umask)
    assert (work / "out.png").stat().st_mode & 0o777 == 0o666 & ~umask
