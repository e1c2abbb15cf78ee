"""The examples in host.matching.mrm's and host.matching.features's docstrings run and give what they show."""

import doctest

import pytest

import host.matching.features
import host.matching.mrm


@pytest.mark.parametrize("module", [host.matching.mrm, host.matching.features])
def test_docstring_examples_hold(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0
