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


#: The opcodes object files have used since format version 1 (recorded literally: the
#: table must keep them, whatever order its records are in).
OPCODES_OF_OBJECT_FORMAT_1 = {
    "ld": 0x01, "st": 0x02, "not": 0x03, "and": 0x04, "or": 0x05, "xor": 0x06, "andn": 0x07,
    "orn": 0x08, "nand": 0x09, "nor": 0x0A, "xnor": 0x0B, "lut": 0x0C, "fadd": 0x0D,
    "gor": 0x0E, "edge": 0x0F, "li": 0x10, "mov": 0x11, "addi": 0x12, "add": 0x13, "sub": 0x14,
    "b": 0x15, "beq": 0x16, "bne": 0x17, "blt": 0x18, "bge": 0x19, "bf": 0x1A, "bnf": 0x1B,
    "loop": 0x1C, "call": 0x1D, "ret": 0x1E, "halt": 0x1F, "sync": 0x20,
}


def test_every_format_has_a_contiguous_run_of_distinct_opcodes():
    for fmt in isa.FORMATS:
        codes = sorted(i.opcode for i in isa.INSTRUCTIONS if i.format == fmt)
        assert len(codes) == len(set(codes)), fmt
        assert codes == list(range(codes[0], codes[0] + len(codes))), fmt
    array = [i.opcode for i in isa.INSTRUCTIONS if i.format == "array"]
    assert min(array) == 1 and max(array) == isa.ARRAY_LAST
    byte = [i.opcode for i in isa.INSTRUCTIONS if i.format == "byte"]
    controller = [i.opcode for i in isa.INSTRUCTIONS if i.format == "controller"]
    assert min(byte) == isa.BYTE_FIRST == max(controller) + 1


def test_the_table_keeps_the_opcodes_of_existing_object_files():
    table = {i.mnemonic: i.opcode for i in isa.INSTRUCTIONS}
    assert {m: table[m] for m in OPCODES_OF_OBJECT_FORMAT_1} == OPCODES_OF_OBJECT_FORMAT_1
    # model v2 only adds byte-mode instructions, after every opcode of format 1
    new = set(table) - set(OPCODES_OF_OBJECT_FORMAT_1)
    assert all(isa.BY_MNEMONIC[m].format == "byte" for m in new)
    assert min(table[m] for m in new) > max(OPCODES_OF_OBJECT_FORMAT_1.values())


def test_assembled_programs_give_the_words_of_the_old_numbering():
    import asm

    source = ("li r1, 3\nagain: ld a, [r1 + 2]\nand b, a, left\nlut c, 0x96, a, b, right\n"
              "st [5], c\ngor\nbf skip\ncall sub\nskip: loop r1, again\nhalt\nsub: ret\n")
    words = [int(w) for w in asm.assemble(source).words]
    assert [w >> 56 for w in words] == [OPCODES_OF_OBJECT_FORMAT_1[m] for m in (
        "li", "ld", "and", "lut", "st", "gor", "bf", "call", "loop", "halt", "ret")]
    assert words[0] == 0x1010000000000003
    assert words[2] == 0x0410500000000000
    assert words[9] == 0x1F00000000000000


def test_the_generated_opcode_constants_are_up_to_date():
    text = Path(isa.__file__).read_text()
    block = text.split("# BEGIN GENERATED OPCODE CONSTANTS\n")[1].split(
        "# END GENERATED OPCODE CONSTANTS")[0]
    assert block == isa.opcode_constants(), (
        "run `python -m ais5000.isa --constants` and paste it between the markers")
    for i in isa.INSTRUCTIONS:
        assert getattr(isa, f"OP_{i.mnemonic.upper()}") == i.opcode


def test_every_instruction_has_exactly_one_registered_semantic_function():
    from ais5000 import semantics

    assert set(semantics.BY_MNEMONIC) == set(isa.BY_MNEMONIC)
    for i in isa.INSTRUCTIONS:
        assert semantics.BY_MNEMONIC[i.mnemonic].__name__.rstrip("_") == i.semantics
    with pytest.raises(ValueError, match="registered twice"):
        semantics.semantics("and")(semantics.bool2)


def test_branch_conditions_are_one_function_shared_by_both_executors():
    from ais5000 import fast

    assert fast._branch_taken.py_func is isa.branch_taken
    assert fast._wrap.py_func is isa.wrap
    assert fast._byte_alu.py_func is isa.byte_alu


def test_an_indirect_operand_round_trips_through_the_assembler_and_disassembler():
    import asm

    for text in ("ldx b, [7 + a]", "ldx c, [r3 + d]", "stx [2 + r1 + e], bleft",
                 "ldx a, [0 + b]"):
        program = asm.assemble(text)
        assert isa.format_instruction(program.fields(0)) == text
        assert int(asm.assemble(isa.format_instruction(program.fields(0))).words[0]) == \
            int(program.words[0])


@pytest.mark.parametrize("text, message", [
    ("ldx a, [7]", "indirect memory operand"),
    ("ldx a, [7 + a + b]", "exactly one PE register"),
    ("ldx a, [7 - a]", "exactly one PE register"),
    ("ld a, [7 + a]", "is a PE register"),
    ("bmin a, bleft, right, 3", "takes 3 operands")])
def test_bad_indirect_operands_are_refused_with_one_line(text, message):
    import asm

    with pytest.raises(asm.AsmError, match=message):
        asm.assemble(text)
