"""The upstream measure: SciPy's installed test_morphology.py with ``ndimage`` replaced by
a proxy that runs every 2-D call the project can express on the emulated array as well and
compares the two results (host.morphology.upstream)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from host.morphology import upstream

BINARY_GREY = {"binary_erosion", "binary_dilation", "binary_opening", "binary_closing",
               "binary_hit_or_miss", "binary_propagation", "grey_erosion", "grey_dilation",
               "grey_opening", "grey_closing", "morphological_gradient", "white_tophat",
               "black_tophat", "binary_fill_holes", "morphological_laplace"}
#: what the array does not express, by design (docs/verification.md says why)
KNOWN_REFUSALS: tuple[str, ...] = ()


@pytest.fixture(scope="module")
def report():
    try:
        path = upstream.upstream_file()
    except Exception as err:     # SciPy installed without its tests
        pytest.skip(f"SciPy's tests are missing: {err}")
    print("upstream file", path)
    # a pytest run inside this one would share pytest's global mark registry: run the
    # command line (ais5000 verify --upstream --json) in a child process
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, PYTHONPATH=root)
    run = subprocess.run([sys.executable, "-m", "host.cli", "verify", "--upstream", "--json"],
                         capture_output=True, text=True, env=env, cwd=root, timeout=900)
    assert run.returncode in (0, 1), run.stderr[-2000:]
    return json.loads(run.stdout)


def test_every_routed_call_equals_scipy(report):
    print(upstream.summary(report))
    assert report["routed"] > 0
    assert report["different"] == 0, "\n\n".join(report["reproducers"][:5])
    assert report["equal"] == report["routed"]


def test_every_2d_binary_and_grey_function_of_the_file_is_routed(report):
    assert set(report["by_function"]) >= BINARY_GREY


def test_refusals_are_only_the_documented_ones(report):
    unexpected = {k: v for k, v in report["refused"].items()
                  if not any(r in k for r in KNOWN_REFUSALS)}
    assert not unexpected


def test_upstream_tests_still_pass_with_the_proxy(report):
    assert report["tests"].get("failed", 0) == 0
    assert report["tests"].get("passed", 0) > 0


def test_the_project_refuses_what_scipy_refuses(report):
    accepted = [k for k in report["scipy_raised"] if "project accepted" in k]
    assert not accepted


def test_scipy_fixtures_load_whatever_the_working_directory():
    """Regression: from a working directory at or below SciPy's tests (a fresh venv in a
    temporary folder), pytest rooted the run below scipy/conftest.py, so SciPy's ``xp``
    fixture was missing and every upstream test errored."""
    path = upstream.upstream_file()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = ("import json; from host.morphology import upstream; "
            "print(json.dumps(upstream.run_upstream(pes=8, select='test_binary_erosion20')))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=root), cwd=os.path.dirname(path),
                         timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["tests"].get("passed", 0) > 0 and not out["tests"].get("failed", 0)
    assert out["routed"] > 0 and out["equal"] == out["routed"]


def test_the_upstream_run_ignores_the_callers_pytest_options():
    """Regression: in a fresh checkout with its virtual environment inside it, the run of
    SciPy's tests found this project's ``pyproject.toml`` above the installed scipy and
    took its ``-n auto``: SciPy's tests ran in xdist workers, where the proxy is not
    installed, and no call was routed. The run now reads no configuration file; here the
    same options come through ``PYTEST_ADDOPTS``, which the run also ignores."""
    pytest.importorskip("xdist", reason="pytest-xdist (the [test] extra) is not installed")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = ("import json; from host.morphology import upstream; "
            "print(json.dumps(upstream.run_upstream(pes=8, select='test_binary_erosion20')))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=root, PYTEST_ADDOPTS="-n 2"),
                         cwd=root, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["routed"] > 0 and out["equal"] == out["routed"]
    assert upstream.upstream_argv("t.py", "/s")[1:3] == ["-c", os.devnull]
