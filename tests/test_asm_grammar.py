"""The grammar file and the instruction table as the assembler's only sources of truth."""

from __future__ import annotations

import pytest

import asm
import asm.parser
from ais5000 import isa


def test_the_grammar_is_lalr_without_conflicts_or_terminal_collisions():
    pytest.importorskip("interegular", reason="lark's strict mode needs the interegular package")
    parser = asm.parser.grammar(strict=True)  # raises on shift/reduce conflicts, collisions
    assert parser.options.parser == "lalr"


def test_the_grammar_names_no_mnemonic_and_no_register():
    text = asm.parser.GRAMMAR_TEXT.lower()
    for spec in isa.INSTRUCTIONS:
        assert f'"{spec.mnemonic}"' not in text
    for name in isa.SOURCE_CODES:
        assert f'"{name}"' not in text


def test_an_instruction_added_to_the_table_assembles_without_touching_the_assembler(
        monkeypatch):
    opcode = max(isa.BY_OPCODE) + 1
    new = isa.Instruction("blend", opcode, "array", ("preg:dst", "psrc:s1", "tt:tt"), 1,
                          "lut", "a made-up instruction for this test")
    monkeypatch.setitem(isa.BY_MNEMONIC, "blend", new)
    monkeypatch.setitem(isa.BY_OPCODE, opcode, new)
    program = asm.assemble("  BLEND c, [4 + r2], 0x0f")
    assert int(program.words[0]) == isa.encode("blend", dst=2, s1=isa.SRC_MEM, base=4,
                                               ix_en=1, ix=2, tt=0x0F)
    assert "blend c, [4 + r2], 0x0f" in asm.disassemble(program)
    with pytest.raises(asm.AsmError, match=r"blend operand 3 must be a truth table 0\.\.255"):
        asm.assemble("blend a, b, c")


def test_every_operand_kind_of_the_table_has_a_phrase_for_messages():
    from asm.assembler import KIND_PHRASES

    assert set(KIND_PHRASES) == set(isa.OPERAND_KINDS)
    used = {k for spec in isa.INSTRUCTIONS for k in spec.operand_kinds}
    assert used <= set(isa.OPERAND_KINDS)
