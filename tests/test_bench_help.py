"""Every benchmark script answers ``--help`` at once, without running, and its options
follow the help-text rule of the command line (CONTRIBUTING.md, "Help texts").

Each script is run as a user runs it, ``python bench/X.py --help``, in a child process.
The time limit is generous for a shared machine (importing numba and the package takes a
few seconds there); it catches a script that starts its benchmark instead of printing the
help, since the shortest benchmark run takes far longer.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"
HELP_LIMIT_S = 15.0
#: bench/*.py files that are not scripts (no ``__main__`` block), and why.
HELPERS = {
    "mrm_trials.py": "the trial generator shared by fig7.py and mrm_speed.py, imported only",
}
SCRIPTS = sorted(p.name for p in BENCH.glob("*.py") if p.name not in HELPERS)

# In the child: when the script parses its arguments, report its parser's help problems
# (tests/test_cli_help.help_problems) as JSON instead of running.
_PROBE = """
import argparse, json, runpy, sys
sys.path.insert(0, {root!r})
from tests.test_cli_help import help_problems
def probe(self, args=None, namespace=None):
    print(json.dumps(help_problems(self.prog, self)))
    raise SystemExit(0)
argparse.ArgumentParser.parse_args = probe
sys.argv = [{script!r}]
runpy.run_path({script!r}, run_name="__main__")
"""


def _env() -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")


def test_every_file_is_a_script_or_a_named_helper():
    for name in HELPERS:
        text = (BENCH / name).read_text(encoding="utf-8")
        assert '__name__ == "__main__"' not in text, f"{name} is a script now: test it"
        users = [p.name for p in BENCH.glob("*.py")
                 if f"from {name[:-3]} import" in p.read_text(encoding="utf-8")]
        assert users, f"{name}: no bench script imports it"
    for name in SCRIPTS:
        assert '__name__ == "__main__"' in (BENCH / name).read_text(encoding="utf-8"), name


@pytest.mark.parametrize("name", SCRIPTS)
def test_help_prints_usage_at_once(name):
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, str(BENCH / name), "--help"], cwd=ROOT,
                          env=_env(), capture_output=True, text=True,
                          timeout=10 * HELP_LIMIT_S)
    took = time.perf_counter() - start
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"usage: {name}"), proc.stdout[:200]
    assert "--help" in proc.stdout
    assert took < HELP_LIMIT_S, f"{name} --help took {took:.1f} s: does it run?"


@pytest.mark.parametrize("name", SCRIPTS)
def test_options_state_their_defaults(name):
    code = _PROBE.format(root=str(ROOT), script=str(BENCH / name))
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=_env(),
                          capture_output=True, text=True, timeout=10 * HELP_LIMIT_S)
    assert proc.returncode == 0, proc.stderr
    problems = json.loads(proc.stdout.strip().splitlines()[-1])
    assert not problems, "\n".join(problems)
