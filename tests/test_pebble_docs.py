"""The docstring examples of host.pebble_pond run and pass."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["host.pebble_pond.reference", "host.pebble_pond.encoding",
           "host.pebble_pond.products", "host.pebble_pond.report_examples",
           "host.pebble_pond.array", "host.pebble_pond.formats",
           "host.pebble_pond.statistics", "host.pebble_pond.structures",
           "host.pebble_pond.schedules", "host.pebble_pond.euclidean",
           "host.pebble_pond.inputs", "host.pebble_pond.catalogue", "host.pebble_pond.plots",
           "host.pebble_pond.waves"]


@pytest.mark.parametrize("name", MODULES)
def test_the_docstring_examples_of_each_pebble_pond_module_pass(name):
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0
