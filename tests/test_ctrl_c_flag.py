"""A Ctrl-C that a library swallowed while the command was starting still stops the run:
the command line's SIGINT handler also sets a flag that the runner checks before every
slice."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from host import errors
from host.runner import run_program
from tests.test_hostile_cli import default_sigint

ROOT = Path(__file__).resolve().parents[1]

#: installs the command line's handler, sends itself SIGINT, swallows the KeyboardInterrupt
#: (as a library's bare ``except:`` would), then runs a program that never halts
_SWALLOWED = """
import os, signal, sys, time
import host.cli
host.cli._catch_ctrl_c()
try:
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(1)
except KeyboardInterrupt:
    pass
sys.exit(host.cli.main(["run", sys.argv[1], "--pes", "64", "--max-cycles", "1e12"]))
"""


def test_a_set_flag_stops_a_run_at_its_first_slice():
    errors.interrupt_requested.set()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_program("invert", {"SRC": np.zeros((4, 8), bool)}, pes=8)
    finally:
        errors.interrupt_requested.clear()
    assert run_program("invert", {"SRC": np.zeros((4, 8), bool)}, pes=8).stats["cycles"] > 0


def test_a_swallowed_ctrl_c_still_stops_the_command_line_run(tmp_path):
    src = tmp_path / "spin.asm"
    src.write_text(".plane DST, 1\n.output DST\nspin: b spin\n")
    run = subprocess.run([sys.executable, "-c", _SWALLOWED, str(src)], cwd=tmp_path,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True,
                         text=True, timeout=120, preexec_fn=default_sigint)
    assert run.returncode == 130, run.stderr[-2000:]
    assert run.stderr.strip().endswith("ais5000: interrupted")
