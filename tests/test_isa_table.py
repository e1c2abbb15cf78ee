"""The one instruction table: consistent encodings and a docs/isa.md that is up to date."""

from pathlib import Path

import pytest

from ais5000 import isa

DOCS = Path(__file__).resolve().parent.parent / "docs" / "isa.md"


def test_opcodes_and_mnemonics_are_unique():
    assert len({i.opcode for i in isa.INSTRUCTIONS}) == len(isa.INSTRUCTIONS)
    assert len({i.mnemonic for i in isa.INSTRUCTIONS}) == len(isa.INSTRUCTIONS)
    assert all(0 < i.opcode < 256 for i in isa.INSTRUCTIONS)


@pytest.mark.parametrize("fmt", sorted(isa.FORMATS))
def test_the_fields_of_a_format_never_overlap_each_other_or_the_opcode(fmt):
    taken = set(range(isa.OPCODE.lo, isa.OPCODE.hi + 1))
    for f in isa.FORMATS[fmt]:
        bits = set(range(f.lo, f.hi + 1))
        assert not bits & taken, f.name
        taken |= bits
    assert max(taken) <= 63


def test_every_operand_names_a_field_of_its_instructions_format():
    for ins in isa.INSTRUCTIONS:
        names = {f.name for f in isa.FORMATS[ins.format]}
        for kind, field in zip(ins.operand_kinds, ins.operand_fields):
            assert kind in isa.OPERAND_KINDS, (ins.mnemonic, kind)
            if kind not in ("mem", "reg_or_imm"):
                assert field in names, (ins.mnemonic, field)


@pytest.mark.parametrize("ins", isa.INSTRUCTIONS, ids=lambda i: i.mnemonic)
def test_encode_then_decode_gives_back_every_field(ins):
    fields = {f.name: (f.max if not f.signed else f.min) for f in isa.FORMATS[ins.format]}
    word = isa.encode(ins.mnemonic, **fields)
    decoded = isa.decode(word)
    assert decoded["opcode"] == ins.opcode
    assert all(decoded[k] == v for k, v in fields.items())


def test_a_value_too_wide_for_its_field_is_refused():
    with pytest.raises(isa.EncodingError, match="24-bit field"):
        isa.encode("li", ra=1, imm=1 << 23)


def test_docs_isa_md_is_generated_from_the_table_and_up_to_date():
    assert DOCS.read_text() == isa.isa_markdown(), (
        "docs/isa.md is stale: run `python -m ais5000.isa > docs/isa.md`")
