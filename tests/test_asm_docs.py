"""The examples of docs/asm.md assemble and say what the assembler does."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import asm

DOC = (Path(__file__).resolve().parents[1] / "docs" / "asm.md").read_text()
BLOCKS = re.findall(r"^```[a-z]*\n(.*?)^```$", DOC, re.S | re.M)
SOURCES = [b for b in BLOCKS if b.lstrip()[:1] in (";", ".") and "disassembly of" not in b]


def test_the_reference_has_the_examples_it_promises():
    assert len(SOURCES) >= 5
    for needle in (".rept 8, J", ".macro ADD_BIT j", ".plane IMG, ROWS, 8", "row:    ld   a"):
        assert any(needle in s for s in SOURCES), needle


@pytest.mark.parametrize("source", SOURCES, ids=lambda s: s.lstrip().splitlines()[0][:40])
def test_every_source_example_of_the_reference_assembles(source):
    params = {"ROWS": 10} if "ROWS" in asm.declared_params(source) else None
    asm.assemble(source, params=params)


def test_the_plane_allocation_example_gives_the_addresses_the_reference_states():
    (source,) = [s for s in SOURCES if ".plane IMG, ROWS, 8" in s]
    stated = dict(re.findall(r"(\w+) = (\d+)", source))
    program = asm.assemble(source, params={"ROWS": 10})
    assert {k: program.planes[k].address for k in stated} == {k: int(v)
                                                             for k, v in stated.items()}


def test_the_error_example_of_the_reference_is_what_the_assembler_prints():
    (block,) = [b for b in BLOCKS if "lut operand 2 is 300" in b]
    _head, line, _caret = block.rstrip("\n").split("\n")
    try:
        asm.assemble("\n" * 8 + line, path="erode.asm")
    except asm.AsmError as exc:
        assert str(exc) == block.rstrip("\n")
    else:
        raise AssertionError("the example assembled")


@pytest.mark.parametrize("module", ["asm", "asm.errors", "asm.disasm"])
def test_the_docstring_examples_of_the_asm_package_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
