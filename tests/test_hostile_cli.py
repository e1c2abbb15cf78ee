"""Hostile flags and values at the command line: budgets, interrupts, versions, messages that
name the flag, help with defaults, JSON output, include folders."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from host import runner
from host.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    np.save(tmp_path / "in.npy", np.eye(8, dtype=bool))
    (tmp_path / "spin.asm").write_text("spin: b spin\n")
    return tmp_path


def cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, err, *fragments):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ais5000: error: ")
    assert "Traceback" not in err
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    return lines[0]


# --- version and argparse errors -----------------------------------------------------------

def test_version_prints_the_package_version(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    out, err = capsys.readouterr()
    assert info.value.code == 0 and err == ""
    assert out.strip() == f"ais5000 {version('ais5000')}"


def test_version_through_the_module_entry_point():
    r = subprocess.run([sys.executable, "-m", "host.cli", "--version"], capture_output=True,
                       text=True, env=ENV, cwd=ROOT, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith("ais5000 ") and r.stderr == ""


@pytest.mark.parametrize("argv, fragment", [
    ([], "the following arguments are required: COMMAND"),
    (["frob"], "invalid choice: 'frob'"),
    (["run"], "run: the following arguments are required: FILE"),
    (["run", "invert", "--pes"], "run: argument --pes: expected one argument"),
])
def test_argparse_errors_have_one_prefix(capsys, argv, fragment):
    line = one_line_error(*cli(capsys, *argv)[::2], fragment)
    assert line.count("ais5000") == 1, line


# --- budgets -------------------------------------------------------------------------------

@pytest.mark.parametrize("command", ["run", "trace"])
@pytest.mark.parametrize("value", ["1e20", "-5", "0", "2**63", "9223372036854775808", "abc",
                                   "1.5"])
def test_max_cycles_out_of_range_names_the_flag_and_the_range(work, capsys, command, value):
    line = one_line_error(*cli(capsys, command, "invert", "-i", "SRC=in.npy", "--max-cycles",
                               value)[::2], "--max-cycles", f"1..{runner.MAX_CYCLES_LIMIT}")
    assert "budget of" not in line


def test_max_cycles_takes_scientific_notation(work, capsys):
    code, out, err = cli(capsys, "run", "invert", "-i", "SRC=in.npy", "--max-cycles", "1e3",
                         "--json")
    assert code == 0, err
    assert json.loads(out)["stats"]["cycles"] <= 1000


@pytest.mark.parametrize("value, fragment", [
    ("12", "not a multiple of 8"), ("0", "outside the allowed range 8..8192"),
    ("9000", "outside the allowed range 8..8192"), ("x", "not an integer"),
])
def test_bad_pes_names_the_flag(work, capsys, value, fragment):
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=in.npy", "--pes", value)[::2],
                   "argument --pes", fragment)


def test_a_huge_machine_is_refused_before_it_is_built(work, capsys):
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=in.npy", "--pes", "8192",
                        "--mem-bits", str(1 << 23))[::2], "--mem-bits 8388608",
                   "more than the limit of")


def test_traced_runs_default_to_a_small_budget_and_say_how_to_raise_it(work, capsys,
                                                                       monkeypatch):
    assert runner.TRACED_DEFAULT_MAX_CYCLES <= 10_000_000
    assert runner.TRACED_DEFAULT_MAX_CYCLES < runner.DEFAULT_MAX_CYCLES
    monkeypatch.setattr(runner, "TRACED_DEFAULT_MAX_CYCLES", 300)
    for argv in (["trace", "spin.asm"], ["run", "spin.asm", "--profile"],
                 ["run", "spin.asm", "--trace", "t.txt"]):
        one_line_error(*cli(capsys, *argv)[::2], "cycle budget of 300 cycles exceeded",
                       "default budget with a trace or profile", "--max-cycles")
    assert not (work / "t.txt").exists()
    code, out, _err = cli(capsys, "trace", "spin.asm", "--max-cycles", "400", "--limit", "3")
    assert code == 0 and len(out.splitlines()) == 3


def test_trace_help_shows_its_own_default_budget(capsys):
    with pytest.raises(SystemExit) as info:
        main(["trace", "--help"])
    assert info.value.code == 0
    assert f"{runner.TRACED_DEFAULT_MAX_CYCLES:.0e}" in capsys.readouterr().out


def test_slices_change_no_cycle_count(monkeypatch):
    img = np.eye(16, dtype=bool)
    whole = runner.run_program("erode3_square", {"SRC": img}, pes=16)
    monkeypatch.setattr(runner, "SLICE_CYCLES", 7)
    monkeypatch.setattr(runner, "MIN_SLICE_CYCLES", 7)
    monkeypatch.setattr(runner, "MAX_SLICE_CYCLES", 13)
    sliced = runner.run_program("erode3_square", {"SRC": img}, pes=16)
    assert sliced.stats["cycles"] == whole.stats["cycles"]
    assert sliced.stats["instructions"] == whole.stats["instructions"]
    assert (sliced.outputs["DST"] == whole.outputs["DST"]).all()
    with pytest.raises(runner.MachineFault, match="cycle budget of 100 cycles exceeded"):
        runner.run_program("spin: b spin\n", pes=8, max_cycles=100)


# --- Ctrl-C --------------------------------------------------------------------------------

def default_sigint() -> None:
    """In the child: SIGINT's default action, whatever the test run inherited. A run
    started in the background from a shell ignores SIGINT, its children inherit that,
    and Python then installs no KeyboardInterrupt handler: a Ctrl-C is ignored, as the
    parent asked, and these tests would see a run that does not stop."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


#: Starts the command line after its imports and says so, so that the signal below reaches
#: the run and not the interpreter's start-up (importing the ``host`` package, numpy and
#: numba takes over a second on a loaded machine, before ``main`` is entered).
_READY = ("import sys, host.cli; sys.stderr.write('ready\\n'); sys.stderr.flush(); "
          "sys.argv = ['ais5000', *sys.argv[1:]]; sys.exit(host.cli.main())")


@pytest.mark.slow
@pytest.mark.parametrize("extra", [[], ["--trace", "t.txt"], ["-o", "DST=o.png"]])
def test_ctrl_c_stops_a_long_run_within_a_second_leaving_no_file(tmp_path, extra):
    src = tmp_path / "long.asm"
    src.write_text(".plane DST, 1\n.output DST\nspin: b spin\n")
    before = set(os.listdir(tmp_path))
    p = subprocess.Popen([sys.executable, "-c", _READY, "run", str(src), "--pes", "8192",
                          "--max-cycles", "1e12", *extra], cwd=tmp_path, env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=default_sigint)
    try:
        assert p.stderr.readline() == "ready\n"
        time.sleep(1.0)
        assert p.poll() is None, p.communicate()
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        _out, err = p.communicate(timeout=30)
        waited = time.monotonic() - t0
    finally:                  # a run the signal did not stop must not spin on after the test
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 130, err
    assert waited < 2.0, waited
    assert err == "ais5000: interrupted\n"
    assert set(os.listdir(tmp_path)) == before


# --- messages name flags, not Python ----------------------------------------------------------

def test_row_mismatch_and_missing_rows_name_the_flag(work, capsys):
    (work / "r.asm").write_text(".param ROWS\n.plane SRC, ROWS\n.input SRC\nhalt\n")
    line = one_line_error(*cli(capsys, "run", "r.asm")[::2], "--param ROWS=N")
    assert "params=" not in line
    line = one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=in.npy", "--param",
                               "ROWS=3")[::2], "--param ROWS=8")
    assert "params=" not in line


def test_a_too_wide_image_without_pes_talks_about_the_default(work, capsys):
    np.save(work / "wide.npy", np.zeros((2, 1500), bool))
    line = one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=wide.npy")[::2],
                          "1500 columns wide", "default 1024 PEs", "--pes N",
                          "from 1504 to 8192")
    assert "machine has" not in line
    np.save(work / "huge.npy", np.zeros((2, 9000), bool))
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=huge.npy")[::2],
                   "more than the 8192 PEs")
    code, _out, err = cli(capsys, "run", "invert", "-i", "SRC=wide.npy", "--pes", "1504",
                         "-o", "DST=o.npy")
    assert code == 0, err
    assert np.load(work / "o.npy").all()


def test_a_message_with_a_newline_in_a_path_stays_one_line(work, capsys):
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=a\nb.npy")[::2], "a\\nb.npy")


# --- help and JSON ---------------------------------------------------------------------------

def _subparser(name: str) -> argparse.ArgumentParser:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[name]


@pytest.mark.parametrize("command", ["run", "asm", "morph", "trace", "demo"])
def test_every_option_of_my_commands_documents_its_default(command):
    p = _subparser(command)
    for action in p._actions:
        if isinstance(action, argparse._HelpAction) or not action.option_strings:
            continue
        text = p._get_formatter()._expand_help(action)
        assert "default" in text, (command, action.option_strings, text)


def test_json_output_of_run_asm_morph_and_trace(work, capsys):
    (work / "h.asm").write_text("halt\n")
    code, out, err = cli(capsys, "run", "invert", "-i", "SRC=in.npy", "-o", "DST=o.npy",
                         "--json")
    assert code == 0 and json.loads(out)["outputs"] == {"DST": "o.npy"}
    code, out, err = cli(capsys, "asm", "h.asm", "--json")
    assert code == 0 and json.loads(out)["instructions"] == 1
    code, out, err = cli(capsys, "morph", "erode", "in.npy", "e.npy", "--json")
    assert code == 0 and json.loads(out)["op"] == "erode"
    code, out, err = cli(capsys, "trace", "invert", "-i", "SRC=in.npy", "--json")
    assert code == 0, err
    records = [json.loads(line) for line in out.splitlines()]
    assert all("trace" in r for r in records[:-1])
    assert records[-1]["stats"]["instructions"] == len(records) - 1


def test_a_broken_pipe_exits_quietly(work):
    shell = (f"{sys.executable} -m host.cli trace spin.asm --max-cycles 1000000 | head -n 1; "
             "exit ${PIPESTATUS[0]}")
    r = subprocess.run(["bash", "-c", shell], capture_output=True, text=True, env=ENV,
                       cwd=work, timeout=120)
    assert r.stdout.startswith("cycle=") and r.stderr == "", r.stderr
    assert r.returncode == 0


# --- include folders -------------------------------------------------------------------------

def test_include_dir_must_be_a_folder(work, capsys):
    (work / "h.asm").write_text("halt\n")
    one_line_error(*cli(capsys, "asm", "h.asm", "-I", "nowhere")[::2],
                   "--include-dir nowhere: no such folder")


def test_include_dir_is_searched_by_asm_run_and_trace(work, capsys):
    (work / "lib").mkdir()
    (work / "lib" / "body.inc").write_text("        not  a, a\n")
    (work / "p.asm").write_text(".param ROWS\n.plane SRC, ROWS\n.plane DST, ROWS\n.input SRC\n"
                                ".output DST\n        li r1, 0\nrow:    ld a, [SRC + r1]\n"
                                '.include "body.inc"\n        st [DST + r1], a\n'
                                "        addi r1, r1, 1\n        blt r1, ROWS, row\n        halt\n")
    assert cli(capsys, "asm", "p.asm", "--param", "ROWS=8", "-I", "lib")[0] == 0
    code, _out, err = cli(capsys, "run", "p.asm", "-i", "SRC=in.npy", "-o", "DST=o.npy",
                         "--include-dir", "lib")
    assert code == 0, err
    assert (np.load(work / "o.npy") == ~np.eye(8, dtype=bool)).all()
    assert cli(capsys, "trace", "p.asm", "-i", "SRC=in.npy", "-I", "lib", "--limit", "2")[0] == 0
