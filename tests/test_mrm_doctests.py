"""The examples in the matching modules' docstrings run and give what they show."""

import doctest

import pytest

import host.matching.bounds
import host.matching.cost
import host.matching.features
import host.matching.featureset
import host.matching.kernels
import host.matching.mrm
import host.matching.results
import host.matching.search
import host.matching.transform

MODULES = [host.matching.mrm, host.matching.featureset, host.matching.transform,
           host.matching.cost, host.matching.results, host.matching.features]
#: Modules of private helpers only: their docstrings may hold no example.
PRIVATE = [host.matching.bounds, host.matching.search, host.matching.kernels]


@pytest.mark.parametrize("module", MODULES + PRIVATE, ids=lambda m: m.__name__)
def test_docstring_examples_hold(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    if module in MODULES:
        assert result.attempted > 0
