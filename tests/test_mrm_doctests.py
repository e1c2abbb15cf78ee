"""The examples in host.mrm's and host.features's docstrings run and give what they show."""

import doctest

import pytest

import host.features
import host.mrm


@pytest.mark.parametrize("module", [host.mrm, host.features])
def test_docstring_examples_hold(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0
