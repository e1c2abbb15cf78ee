"""Every docstring example of every module runs and gives what it shows.

Modules are found by walking the packages, so a new module's examples are run without
anyone listing it; a module that fails to import fails here too.
"""

import doctest
import importlib
import pkgutil

import pytest

import ais5000
import asm
import host
import programs

MODULES = sorted(m.name for pkg in (ais5000, asm, programs, host)
                 for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + ".")
                 if not m.name.endswith("__main__"))


def test_the_walk_finds_the_packages_modules():
    assert {"ais5000.machine", "asm.parser", "host.runner", "host.cli.run"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_the_docstring_examples_of_the_module_hold(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS, report=True)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"
