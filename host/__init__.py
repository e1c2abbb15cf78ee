"""The host computer's side of the AIS-5000: running programs from NumPy, morphology,
Pebble_Pond, matching, the classifier system, pictures and the command line.

Subpackages: :mod:`host.morphology`, :mod:`host.pebble_pond`, :mod:`host.matching`,
:mod:`host.classifiers`, :mod:`host.cli`; modules :mod:`host.runner`, :mod:`host.images`,
:mod:`host.files`, :mod:`host.plots`, :mod:`host.reference`.

>>> from host import run_program
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import types
from typing import Any

from host.errors import UserError

#: Names of :mod:`host.runner` offered here, imported on first use so that ``import host``
#: (and the command line's start, and its ``--help``) does not load the emulator.
_LAZY = {"Result": "host.runner", "load_program": "host.runner", "run_program": "host.runner"}

__all__ = ["Result", "UserError", "load_program", "run_program"]

#: Module names of the first layout, kept working: each is the same module object as its
#: new home (``host.mrm is host.matching.mrm``).
MOVED = {
    "host.mrm": "host.matching.mrm",
    "host.features": "host.matching.features",
    "host.classifier": "host.classifiers.ga",
    "host.lcs": "host.classifiers.lcs",
    "host.point_classes": "host.classifiers.point_classes",
    "host.footprints": "host.morphology.footprints",
    "host.morphgen": "host.morphology.generator",
}


class _MovedModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old module name and hands out the module at its new home."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        if fullname in MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec: Any) -> types.ModuleType:
        return importlib.import_module(MOVED[spec.name])

    def exec_module(self, module: types.ModuleType) -> None:
        return None


if not any(isinstance(f, _MovedModuleFinder) for f in sys.meta_path):
    sys.meta_path.append(_MovedModuleFinder())


def __getattr__(name: str) -> Any:
    """``host.run_program`` and friends on first use; ``host.mrm`` and the other old
    module names as attributes of :mod:`host`."""
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if f"host.{name}" in MOVED:
        return importlib.import_module(f"host.{name}")
    raise AttributeError(f"module 'host' has no attribute {name!r}")
