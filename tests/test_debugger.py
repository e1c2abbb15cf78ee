"""The debugger: the chapter docs/debugging.md run command by command, and the API."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from host.debugger import Debugger, MachineView

ROOT = Path(__file__).resolve().parent.parent
CHAPTER = ROOT / "docs" / "debugging.md"


def chapter_parts() -> tuple[dict[str, str], list[tuple[str, list[str]]]]:
    """The files of the chapter (``File `name`:`` then a code block) and its console
    blocks (the ``$`` command and the lines it prints), in order."""
    text = CHAPTER.read_text()
    files: dict[str, str] = {}
    for m in re.finditer(r"^File `([^`]+)`[^\n]*:\n\n```\w*\n(.*?)```", text, re.M | re.S):
        files[m.group(1)] = m.group(2)
    consoles = []
    for m in re.finditer(r"^```console\n(.*?)```", text, re.M | re.S):
        lines = m.group(1).splitlines()
        assert lines[0].startswith("$ "), lines[0]
        consoles.append((lines[0][2:], lines[1:]))
    return files, consoles


def test_the_chapter_runs_and_prints_what_it_shows(tmp_path):
    files, consoles = chapter_parts()
    assert {"brighten.asm", "session.txt", "brighten_fixed.asm", "check.txt",
            "typos.txt"} <= set(files)
    for name, body in files.items():
        if name == "brighten_fixed.asm":
            # the chapter shows the one changed line: put it in place of the table line
            lines = files["brighten.asm"].splitlines(keepends=True)
            k = next(i for i, ln in enumerate(lines) if ln.startswith("table:"))
            lines[k] = body
            body = "".join(lines)
            assert body != files["brighten.asm"]
        (tmp_path / name).write_text(body)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    assert len(consoles) == 4
    for command, expected in consoles:
        argv = shlex.split(command)
        if argv[0] == "ais5000":
            argv = [sys.executable, "-m", "host.cli", *argv[1:]]
        elif argv[0] == "python":
            argv = [sys.executable, *argv[1:]]
        done = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 0, done.stderr
        assert done.stdout.splitlines() == expected, command


def test_bad_input_files_are_one_line_errors(tmp_path):
    (tmp_path / "p.asm").write_text(".plane SRC, 2\n.input SRC\nhalt\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-m", "host.cli", "debug", "p.asm", "-i",
                           "SRC=missing.png", "--commands", "none.txt"], cwd=tmp_path,
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("ais5000: error: ")


SOURCE = """
.plane P, 1
        li   r1, 3
again:  call sub
        loop r1, again
        halt
sub:    ld   a, [P]
        not  a, a
        st   [P], a
        ret
"""


def test_next_runs_a_call_through_and_step_goes_into_it():
    d = Debugger(SOURCE, pes=16, mem_bits=8)
    d.command("step")
    assert d.command("next").startswith("cycle=6 pc=2")
    assert d.command("step").startswith("cycle=7 pc=1")
    assert d.command("step").startswith("cycle=8 pc=4")


def test_a_watchpoint_on_a_plane_row_stops_where_it_changes():
    d = Debugger(SOURCE, pes=16, mem_bits=8)
    print_ = d.command("watch P")
    assert print_ == "watchpoint 1: P = " + "0" * 16
    stop = d.command("continue")
    assert stop.startswith("watchpoint 1: P " + "0" * 16 + " -> " + "1" * 16)
    assert "pc=7" in stop


def test_a_cycle_breakpoint_and_reverse_step_give_back_the_same_states():
    d = Debugger(SOURCE, pes=16, mem_bits=8)
    assert d.command("break @9") == "breakpoint 1 at cycle 9"
    assert d.command("continue").startswith("breakpoint 1 (cycle 9): cycle=9")
    at9 = d.machine.state.copy()
    d.command("step 7")
    d.command("reverse-step 7")
    assert d.machine.state.first_difference(at9) is None
    d.command("reverse-step 9")
    assert d.machine.cycles == 0 and d.machine.get_register(1) == 0


def test_reverse_step_reaches_back_past_many_snapshots():
    rng = np.random.default_rng()
    n = int(rng.integers(100, 400))
    print("instructions back:", n)
    d = Debugger(f"li r1, {n}\nagain: addi r2, r2, 1\nloop r1, again\nhalt", pes=8)
    d.command("continue")
    total = d.machine.instructions
    d.command(f"reverse-step {n}")
    assert d.machine.instructions == total - n
    assert d.machine.get_register(2) == (total - n) // 2


@pytest.mark.parametrize("line, message", [
    ("step 0", "at least 1"), ("step x", "is not a count"), ("watch r16", "r16"),
    ("print [99]", "outside memory"), ("delete 4", "no breakpoint or watchpoint 4"),
    ("show", "give a plane"), ("print a/x", "unknown format"), ("diff nope.npz", "no such"),
    ("break 3:99", "no instruction at")])
def test_bad_commands_print_one_error_line(line, message):
    out = Debugger(SOURCE, pes=16, mem_bits=8).command(line)
    assert out.startswith("error: ") and message in out and "\n" not in out


def test_the_jupyter_view_shows_every_plane():
    d = Debugger(".plane P, 3\n.plane G, 2, 8\nhalt\n", pes=8, mem_bits=64)
    html = d._repr_html_()
    assert html.count("<img") == 2 and "P (3 x 8, 1 bit)" in html
    assert MachineView(d.machine, d.program)._repr_html_() == html
    assert d.machine.io_cycles == 0
