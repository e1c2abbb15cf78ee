"""``ais5000 asm`` and ``ais5000 disasm``: results, and bad input exiting 2 cleanly."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import asm
from ais5000.program import Program
from host.cli import main

ROOT = Path(__file__).resolve().parents[1]

SOURCE = """\
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, 0
row:    ld   a, [SRC + r1]
        not  a, a
        st   [DST + r1], a
        addi r1, r1, 1
        blt  r1, ROWS, row
        halt
"""


@pytest.fixture
def source(tmp_path) -> Path:
    path = tmp_path / "inv.asm"
    path.write_text(SOURCE)
    return path


def run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_clean_failure(code, out, err, *needles):
    assert code == 2
    first = err.splitlines()[0]
    assert first.startswith("ais5000: error: ")
    for needle in needles:
        assert needle in first
    assert "Traceback" not in err


def test_asm_writes_an_object_file_that_loads_back_to_the_same_program(source, tmp_path, capsys):
    out_file = tmp_path / "inv.aso"
    code, out, err = run(["asm", source, "--param", "ROWS=5", "-o", out_file], capsys)
    assert code == 0 and err == ""
    assert "7 instructions" in out and str(out_file) in out
    loaded = Program.from_dict(json.loads(out_file.read_text()))
    direct = asm.assemble(SOURCE, params={"ROWS": 5})
    assert np.array_equal(loaded.words, direct.words)
    assert loaded.planes == direct.planes and loaded.params == {"ROWS": 5}


def test_asm_listing_prints_one_line_per_instruction(source, capsys):
    code, out, _ = run(["asm", source, "--param", "ROWS=0x5", "--listing"], capsys)
    assert code == 0
    rows = [r for r in out.splitlines() if not r.startswith(";")]
    words = asm.assemble(SOURCE, params={"ROWS": 5}).words
    assert [int(r.split()[1], 16) for r in rows] == [int(w) for w in words]


def test_asm_json_summarises_the_program(source, capsys):
    code, out, _ = run(["asm", source, "--param", "ROWS=3", "--json"], capsys)
    assert code == 0
    info = json.loads(out)
    assert info["instructions"] == 7 and info["inputs"] == ["SRC"]
    assert info["planes"]["DST"] == {"address": 6, "rows": 3, "bits": 1}


def test_disasm_of_an_object_file_and_of_a_source_print_the_same_code(source, tmp_path, capsys):
    obj = tmp_path / "inv.aso"
    assert run(["asm", source, "--param", "ROWS=4", "-o", obj], capsys)[0] == 0
    code, from_object, _ = run(["disasm", obj], capsys)
    assert code == 0
    code, from_source, _ = run(["disasm", source, "--param", "ROWS=4"], capsys)
    assert code == 0
    assert np.array_equal(asm.assemble(from_object).words, asm.assemble(from_source).words)
    assert np.array_equal(asm.assemble(from_object).words,
                          asm.assemble(SOURCE, params={"ROWS": 4}).words)


@pytest.mark.parametrize("bad, needle", [
    ("ROWS", "--param 'ROWS': expected NAME=INTEGER"),
    ("ROWS=x", "--param 'ROWS=x': 'x' is not an integer"),
    ("=3", "--param '=3': expected NAME=INTEGER"),
    ("COLS=3", "unknown parameter 'COLS' supplied"),
])
def test_a_malformed_or_unknown_param_exits_2_and_writes_nothing(source, tmp_path, capsys, bad,
                                                                  needle):
    out_file = tmp_path / "x.aso"
    code, out, err = run(["asm", source, "--param", "ROWS=2", "--param", bad, "-o", out_file],
                         capsys)
    assert_clean_failure(code, out, err, needle)
    assert not out_file.exists()
    assert list(tmp_path.iterdir()) == [source]


def test_an_assembly_error_exits_2_with_its_place_first_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.asm"
    bad.write_text("  halt\n  lut a, 300, a, b, c\n")
    out_file = tmp_path / "bad.aso"
    code, out, err = run(["asm", bad, "-o", out_file], capsys)
    assert_clean_failure(code, out, err, f"{bad}:2:10: value out of range")
    assert "^" in err.splitlines()[-1]
    assert not out_file.exists()


@pytest.mark.parametrize("args, needle", [
    (["asm", "missing.asm"], "missing.asm: no such program file"),
    (["disasm", "missing.aso"], "missing.aso: no such program file"),
])
def test_a_missing_file_exits_2(args, needle, capsys):
    assert_clean_failure(*run(args, capsys), needle)


def test_disasm_of_a_broken_object_file_exits_2(tmp_path, capsys):
    broken = tmp_path / "b.aso"
    broken.write_text('{"format": "ais5000-object", "version": 1, "words": ["zz"]}')
    assert_clean_failure(*run(["disasm", broken], capsys),
                         "object file field 'words[0]': expected 1..16 hex digits")
    broken.write_text('{"format": "something else"}')
    assert_clean_failure(*run(["disasm", broken], capsys),
                         "object file field 'format': expected 'ais5000-object'")
    broken.write_text("{not json")
    assert_clean_failure(*run(["disasm", broken], capsys), "invalid JSON")


def test_asm_to_a_folder_that_does_not_exist_exits_2(source, tmp_path, capsys):
    target = tmp_path / "no" / "x.aso"
    assert_clean_failure(*run(["asm", source, "--param", "ROWS=2", "-o", target], capsys),
                         "does not exist")


def test_the_installed_command_line_shows_no_traceback_for_bad_input(tmp_path):
    bad = tmp_path / "bad.asm"
    bad.write_text("ld a,\n")
    result = subprocess.run([sys.executable, "-m", "host.cli", "asm", str(bad)], cwd=ROOT,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.splitlines()[0] == \
        f"ais5000: error: {bad}:1:6: unexpected end of line; expected an operand"
    assert "Traceback" not in result.stderr


def test_asm_and_disasm_have_help(capsys):
    for command in ("asm", "disasm"):
        with pytest.raises(SystemExit) as info:
            main([command, "--help"])
        assert info.value.code == 0
        assert "FILE" in capsys.readouterr().out
