"""Properties of the assembler over generated programs.

- assemble -> disassemble -> assemble is the identity on words (and on planes and I/O);
- the listing and the object file describe the same words;
- the fuzz property: sources from the grammar and mutated valid sources either assemble or
  raise AsmError, and nothing else escapes.
"""

from __future__ import annotations

import json
import re

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import asm
from ais5000 import isa
from ais5000.program import Program
from tests import strategies as s


@given(s.asm_programs())
def test_assembling_the_disassembly_gives_back_the_same_words(source):
    program = asm.assemble(source)
    text = asm.disassemble(program)
    again = asm.assemble(text)
    assert np.array_equal(again.words, program.words)
    assert again.planes == program.planes
    assert (again.inputs, again.outputs) == (program.inputs, program.outputs)
    assert ".word" not in text  # assembled programs never need the raw-word fallback


@given(s.asm_programs())
def test_the_disassembly_is_a_fixed_point(source):
    once = asm.disassemble(asm.assemble(source))
    twice = asm.disassemble(asm.assemble(once))
    strip = lambda t: [re.sub(r"\s*;.*", "", line) for line in t.splitlines()]  # noqa: E731
    assert strip(twice) == strip(once)


@given(s.asm_programs())
def test_every_word_decodes_to_the_mnemonic_written_on_its_line(source):
    program = asm.assemble(source)
    written = [line.split(";")[0].split()[0].lower() for line in source.splitlines()
               if line.startswith("        ")]
    decoded = [isa.BY_OPCODE[isa.decode(int(w))["opcode"]].mnemonic for w in program.words]
    assert decoded == written


@given(s.asm_programs())
def test_the_listing_and_the_object_file_hold_the_same_words(source):
    program = asm.assemble(source)
    rows = [r for r in asm.listing(program).splitlines() if not r.startswith(";")]
    assert [int(r.split()[1], 16) for r in rows] == [int(w) for w in program.words]
    again = Program.from_dict(json.loads(json.dumps(program.to_dict())))
    assert np.array_equal(again.words, program.words)
    assert again.locations == program.locations and again.planes == program.planes


def _assembles_or_raises_asm_error(source: str, params=None) -> None:
    try:
        asm.assemble(source, params=params)
    except asm.AsmError as exc:
        text = str(exc)
        assert text.startswith(exc.file)
        if exc.line > 0:
            assert text.splitlines()[0].startswith(f"{exc.file}:{exc.line}:{exc.column}: ")
            assert exc.column >= 1


@given(s.asm_grammar_sources())
def test_sources_drawn_from_the_grammar_assemble_or_raise_asm_error(source):
    _assembles_or_raises_asm_error(source)


@given(s.asm_mutated_sources(), st.sampled_from([None, {"ROWS": 3}, {"Q": 1}]))
def test_mutated_sources_assemble_or_raise_asm_error(source, params):
    _assembles_or_raises_asm_error(source, params)


@given(s.asm_mutated_sources())
def test_declared_params_on_mutated_sources_returns_or_raises_asm_error(source):
    try:
        declared = asm.declared_params(source)
    except asm.AsmError:
        return
    assert all(v is None or isinstance(v, int) for v in declared.values())


@given(st.text(max_size=80))
def test_arbitrary_text_assembles_or_raises_asm_error(source):
    _assembles_or_raises_asm_error(source)
