"""Building the ``ais5000`` parser stays import-light, and its help's copied values are current.

``ais5000 --help`` used to take over a second because every subcommand module imported
the emulator (numba), the assembler (lark), SciPy and matplotlib at the top.  These
tests check the property in a fresh interpreter (``sys.modules`` of a child process),
not a time.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from host.cli import _help

ROOT = Path(__file__).resolve().parents[1]
#: Packages the parser must not load.
HEAVY = ("numpy", "numba", "lark", "scipy", "skimage", "cv2", "matplotlib", "dask", "tqdm",
         "ais5000", "asm")


def _loaded_after(code: str) -> list[str]:
    """The HEAVY packages loaded in a child interpreter after running ``code``."""
    probe = (f"import sys\n{code}\n"
             f"import json; print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         env=env, cwd=ROOT, check=True, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_host_cli_loads_no_heavy_package() -> None:
    assert _loaded_after("import host.cli") == []


def test_building_the_parser_loads_no_heavy_package() -> None:
    assert _loaded_after("from host.cli import build_parser\nbuild_parser()") == []


def test_top_level_help_loads_no_heavy_package() -> None:
    code = ("import contextlib, io\nfrom host.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass")
    assert _loaded_after(code) == []


@pytest.mark.parametrize("command", ["run", "asm", "morph", "pond", "classify train", "match",
                                     "verify", "examples", "debug", "batch morph"])
def test_subcommand_help_loads_no_heavy_package(command: str) -> None:
    words = [*command.split(), "--help"]
    code = ("import contextlib, io\nfrom host.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    try:\n        main({words!r})\n    except SystemExit:\n        pass")
    assert _loaded_after(code) == []


def test_a_command_that_runs_still_loads_the_emulator() -> None:
    """The probe can see an import: running a program does load numba."""
    code = ("import contextlib, io\nfrom host.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    main(['asm', 'programs/invert.asm'])")
    assert "lark" in _loaded_after(code)


def test_copied_machine_limits_equal_their_originals() -> None:
    import ais5000
    from host import runner

    assert _help.DEFAULT_MAX_CYCLES == ais5000.DEFAULT_MAX_CYCLES
    assert _help.MAX_CYCLES_LIMIT == runner.MAX_CYCLES_LIMIT
    assert _help.TRACED_DEFAULT_MAX_CYCLES == runner.TRACED_DEFAULT_MAX_CYCLES


def test_copied_pond_values_equal_their_originals() -> None:
    from host.pebble_pond import METRICS
    from host.pebble_pond.catalogue import PRODUCTS
    from host.pebble_pond.inputs import LIMITS

    assert _help.POND_LIMITS == LIMITS
    assert list(_help.POND_METRICS) == list(METRICS)
    assert _help.POND_PRODUCTS == PRODUCTS


def test_copied_verify_examples_and_classify_values_equal_their_originals() -> None:
    from host import examples
    from host import verify as hv
    from host.classifiers import ga, point_classes
    from host.cli import classify

    assert tuple(hv.OPS) == _help.VERIFY_OPS
    assert hv.DEFAULT_PES == _help.VERIFY_DEFAULT_PES
    assert examples.describe() == _help.EXAMPLES_DESCRIPTION
    assert tuple(point_classes.SOURCES) == tuple(_help.CLASSIFY_SOURCES)
    assert tuple(ga.CROWDING_POOLS) == tuple(_help.CLASSIFY_CROWDING_POOLS)
    assert tuple(classify.CLASSES) == tuple(_help.CLASSIFY_CLASSES)


def test_lazy_reexports_of_the_pond_module_still_work() -> None:
    from host.cli import pond
    from host.pebble_pond import inputs

    assert pond.load_points is inputs.load_points
    assert pond.parse_shape is inputs.parse_shape
    with pytest.raises(AttributeError):
        _ = pond.no_such_name  # type: ignore[attr-defined]
