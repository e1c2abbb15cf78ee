"""The assembly language: operands, expressions, directives and what they encode to.

Expected words are built with ``isa.encode`` from explicit field values, never by the
assembler under test.
"""

from __future__ import annotations

import numpy as np
import pytest

import asm
from ais5000 import isa
from ais5000.program import Plane, Program

ERODE3 = """\
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, 0
row:    ld   a, [SRC - 1 + r1]     ; vertical AND of rows y-1, y, y+1
        and  a, a, [SRC + r1]
        and  a, a, [SRC + 1 + r1]
        ld   b, a
        and  b, b, left            ; with the left and right neighbours
        and  a, b, right
        st   [DST + r1], a
        addi r1, r1, 1
        blt  r1, ROWS, row
        halt
"""


def words(source: str, **kw) -> list[int]:
    return [int(w) for w in asm.assemble(source, **kw).words]


def one(source: str, **kw) -> int:
    (w,) = words(source, **kw)
    return w


MEM = isa.SRC_MEM


# --- the example of design/asm.md ------------------------------------------------------------


def test_the_3x3_erosion_of_the_design_note_assembles_to_the_expected_words():
    program = asm.assemble(ERODE3, params={"ROWS": 10})
    src, dst = 1, 1 + 12
    e = isa.encode
    expected = [
        e("li", ra=1, imm=0),
        e("ld", dst=0, s1=MEM, base=src - 1, ix_en=1, ix=1),
        e("and", dst=0, s1=0, s2=MEM, base=src, ix_en=1, ix=1),
        e("and", dst=0, s1=0, s2=MEM, base=src + 1, ix_en=1, ix=1),
        e("ld", dst=1, s1=0),
        e("and", dst=1, s1=1, s2=isa.SRC_LEFT),
        e("and", dst=0, s1=1, s2=isa.SRC_RIGHT),
        e("st", s1=0, base=dst, ix_en=1, ix=1),
        e("addi", ra=1, rb=1, imm=1),
        e("blt", ra=1, imm=10, cmp_imm=1, target=1),
        e("halt"),
    ]
    assert [int(w) for w in program.words] == expected
    assert program.labels == {"row": 1}
    assert program.planes == {"SRC": Plane("SRC", 1, 10, 1), "DST": Plane("DST", 13, 10, 1)}
    assert program.inputs == ["SRC"] and program.outputs == ["DST"]
    assert program.params == {"ROWS": 10}
    assert program.symbols == {"ROWS": 10, "SRC": 1, "DST": 13}


def test_each_instruction_carries_its_file_line_column_and_source_text():
    program = asm.assemble(ERODE3, params={"ROWS": 4}, path="erode.asm")
    loc = program.locations[1]
    assert (loc.file, loc.line, loc.column) == ("erode.asm", 7, 9)
    assert loc.text.startswith("row:    ld   a, [SRC - 1 + r1]")
    assert program.name == "erode.asm"
    assert asm.assemble("halt").name == "<source>"


def test_assemble_returns_the_program_class_that_asm_re_exports():
    assert asm.Program is Program
    assert isinstance(asm.assemble("halt"), Program)


# --- every instruction of the table -----------------------------------------------------------

_SAMPLE_TEXT = {"preg": "d", "psrc": "right", "mem": "[7 + r3]", "tt": "0x96", "bit": "1",
                "creg": "r5", "imm": "-42", "reg_or_imm": "r9", "label": "here",
                "xmem": "[7 + r3 + b]"}
_SAMPLE_FIELDS = {"preg": 3, "psrc": isa.SRC_RIGHT, "tt": 0x96, "bit": 1, "creg": 5,
                  "imm": -42, "reg_or_imm": 9, "label": 0}


@pytest.mark.parametrize("spec", isa.INSTRUCTIONS, ids=lambda s: s.mnemonic)
def test_every_instruction_of_the_table_assembles_with_one_operand_of_each_of_its_kinds(spec):
    operands = ", ".join(_SAMPLE_TEXT[k] for k in spec.operand_kinds)
    fields: dict[str, int] = {}
    for kind, field in zip(spec.operand_kinds, spec.operand_fields):
        if kind in ("mem", "xmem"):
            fields.update(base=7, ix_en=1, ix=3)
            if kind == "xmem":
                fields[field] = 1
        else:
            fields[field] = _SAMPLE_FIELDS[kind]
    assert one(f"here: {spec.mnemonic} {operands}") == isa.encode(spec.mnemonic, **fields)


@pytest.mark.parametrize("spec", isa.INSTRUCTIONS, ids=lambda s: s.mnemonic)
def test_mnemonics_are_case_insensitive(spec):
    operands = ", ".join(_SAMPLE_TEXT[k] for k in spec.operand_kinds)
    lower = words(f"here: {spec.mnemonic} {operands}")
    assert words(f"here: {spec.mnemonic.upper()} {operands.upper().replace('HERE', 'here')}") \
        == lower


# --- operands -------------------------------------------------------------------------------


@pytest.mark.parametrize("text, code", [("a", 0), ("b", 1), ("c", 2), ("d", 3), ("e", 4),
                                        ("left", isa.SRC_LEFT), ("RIGHT", isa.SRC_RIGHT),
                                        ("0", isa.SRC_ZERO), ("1", isa.SRC_ONE),
                                        ("2 - 1", isa.SRC_ONE)])
def test_pe_sources_encode_to_their_source_codes(text, code):
    assert one(f"ld b, {text}") == isa.encode("ld", dst=1, s1=code)


@pytest.mark.parametrize("text, base, ix", [
    ("[12]", 12, None), ("[12 + r4]", 12, 4), ("[r4 + 12]", 12, 4), ("[r4]", 0, 4),
    ("[r4 - 3]", -3, 4), ("[X - 1 + r2]", 99, 2), ("[2 * X + R2]", 200, 2),
    ("[(X) + r15]", 100, 15), ("[-5]", -5, None)])
def test_memory_operands_split_into_base_and_index_register(text, base, ix):
    fields = dict(base=base, ix_en=0 if ix is None else 1, ix=ix or 0)
    assert one(f".equ X, 100\n ld a, {text}") == isa.encode("ld", dst=0, s1=MEM, **fields)


def test_a_store_takes_the_memory_operand_first():
    assert one("st [5], e") == isa.encode("st", s1=4, base=5)


def test_branches_compare_with_a_register_or_with_a_constant():
    assert one("x: beq r1, r2, x") == isa.encode("beq", ra=1, rb=2, target=0)
    assert one("x: beq r1, 2, x") == isa.encode("beq", ra=1, imm=2, cmp_imm=1, target=0)


def test_labels_may_be_used_before_they_are_defined():
    assert words("b end\n halt\nend: halt") == [isa.encode("b", target=2), isa.encode("halt"),
                                                isa.encode("halt")]


def test_a_label_on_its_own_line_names_the_next_instruction():
    program = asm.assemble("halt\nstart:\n\n  ; comment\n halt")
    assert program.labels == {"start": 1}


def test_a_branch_target_may_be_an_expression():
    assert one("x: b x + 3") == isa.encode("b", target=3)


# --- expressions -----------------------------------------------------------------------------


@pytest.mark.parametrize("expr, value", [
    ("7", 7), ("0x1F", 31), ("0b101", 5), ("0X1f", 31), ("007", 7), ("1 + 2 * 3", 7),
    ("(1 + 2) * 3", 9), ("-7 / 2", -3), ("7 / -2", -3), ("-7 % 3", -1), ("7 % 3", 1),
    ("1 << 4", 16), ("256 >> 4", 16), ("~0", -1), ("6 & 3", 2), ("6 | 3", 7),
    ("1 | 2 & 3", 3), ("1 + 1 << 2", 8), ("- -3", 3), ("+5", 5), ("10 - 4 - 3", 3),
    ("100 / 10 / 5", 2), ("Q * 2", 84), ("Q.b + _x", 5)])
def test_expressions_fold_with_c_precedence_and_truncating_division(expr, value):
    source = f".equ Q, 42\n.equ Q.b, 2\n.equ _x, 3\n li r1, {expr}"
    assert one(source) == isa.encode("li", ra=1, imm=value)


def test_comments_blank_lines_and_crlf_line_ends_are_ignored():
    text = "; header\r\n\r\n  li r1, 3 ; three\r\n\thalt\r\n"
    assert words(text) == [isa.encode("li", ra=1, imm=3), isa.encode("halt")]


# --- directives ------------------------------------------------------------------------------


def test_planes_are_allocated_in_order_with_a_guard_row_on_each_side():
    program = asm.assemble(".plane A1, 5\n.plane IMG, 3, 8\n.plane Z, 1\n halt")
    # guard row at 0, A1 rows 1..5, guard 6; IMG bit plane j at 8 + j*5; Z after 8 planes
    assert program.planes["A1"] == Plane("A1", 1, 5, 1)
    assert program.planes["IMG"] == Plane("IMG", 8, 3, 8)
    assert program.planes["Z"] == Plane("Z", 8 + 8 * 5, 1, 1)
    assert program.symbols["IMG"] == 8
    assert program.mem_required == 8 + 8 * 5 + 2


def test_bit_plane_j_of_a_multi_bit_plane_is_at_name_plus_j_times_rows_plus_two():
    src = ".param ROWS\n.plane X, ROWS, 8\n ld a, [X + 3 * (ROWS + 2)]"
    assert one(src, params={"ROWS": 6}) == isa.encode("ld", dst=0, s1=MEM, base=1 + 3 * 8)


def test_a_param_takes_the_value_supplied_else_its_default():
    src = ".param K, 3\n li r1, K"
    assert one(src) == isa.encode("li", ra=1, imm=3)
    assert one(src, params={"K": 9}) == isa.encode("li", ra=1, imm=9)
    assert one(src, params={"K": np.int64(4)}) == isa.encode("li", ra=1, imm=4)
    assert asm.assemble(src, params={"K": 9}).params == {"K": 9}


def test_declared_params_lists_the_params_with_their_defaults():
    src = (".param ROWS\n.param BITS, 8\n.equ HALF, ROWS / 2\n.param N, HALF\n"
           ".plane X, ROWS\n.rept ROWS\n nop_is_not_an_instruction\n.endr\n halt")
    assert asm.declared_params(src) == {"ROWS": None, "BITS": 8, "N": None}


def test_declared_params_looks_into_included_files(tmp_path):
    (tmp_path / "size.inc").write_text(".param COLS, 16\n")
    src = '.include "size.inc"\n.param ROWS\n'
    assert asm.declared_params(src, path=tmp_path / "main.asm") == {"COLS": 16, "ROWS": None}


def test_input_and_output_are_listed_in_declaration_order():
    program = asm.assemble(".plane A1, 2\n.plane B1, 2\n.output B1\n.input B1\n.input A1\nhalt")
    assert program.inputs == ["B1", "A1"] and program.outputs == ["B1"]


def test_include_is_relative_to_the_including_file(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "a.inc").write_text('.include "b.inc"\n li r1, K\n')
    (tmp_path / "lib" / "b.inc").write_text(".equ K, 11\n")
    (tmp_path / "main.asm").write_text('.include "lib/a.inc"\n halt\n')
    program = asm.assemble_file(tmp_path / "main.asm")
    assert [int(w) for w in program.words] == [isa.encode("li", ra=1, imm=11),
                                               isa.encode("halt")]
    assert program.locations[0].file == str(tmp_path / "lib" / "a.inc")
    assert program.locations[0].line == 2


def test_include_without_a_path_reads_the_include_path_not_the_current_folder(tmp_path,
                                                                           monkeypatch):
    (tmp_path / "k.inc").write_text(".equ K, 5\n")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(asm.AsmError) as info:
        asm.assemble('.include "k.inc"\n li r2, K')
    bundled = asm.assembler.bundled_programs_folder()
    assert info.value.message == f"include file 'k.inc' not found (looked for {bundled}/k.inc)"
    program = asm.assemble('.include "k.inc"\n li r2, K', include_path=[tmp_path])
    assert [int(w) for w in program.words] == [isa.encode("li", ra=2, imm=5)]


def test_a_macro_substitutes_its_parameters_textually():
    src = ".macro AND3 dst, base\n and dst, dst, [base + r1]\n.endm\n AND3 b, 40\n AND3 C, 2*3"
    assert words(src) == [isa.encode("and", dst=1, s1=1, s2=MEM, base=40, ix_en=1, ix=1),
                          isa.encode("and", dst=2, s1=2, s2=MEM, base=6, ix_en=1, ix=1)]


def test_textual_substitution_can_make_a_line_that_does_not_parse():
    src = ".macro AND3 dst, base\n and dst, dst, [base + r1]\n.endm\n AND3 c, [9]"
    with pytest.raises(asm.AsmError) as info:  # the body becomes "[[9] + r1]"
        asm.assemble(src)
    assert info.value.message.startswith("unexpected '['; expected an expression")
    assert info.value.line == 2 and info.value.context == "in macro AND3 called at <source>:4"


def test_labels_inside_a_macro_are_unique_per_expansion():
    src = ".macro WAIT\nspin: bnf spin\n b spin\n.endm\n WAIT\n WAIT"
    assert words(src) == [isa.encode("bnf", target=0), isa.encode("b", target=0),
                          isa.encode("bnf", target=2), isa.encode("b", target=2)]


def test_a_macro_argument_may_be_a_memory_operand_with_commas_only_inside_brackets():
    src = ".macro LD2 x, y\n ld x, y\n.endm\n LD2 a, [3 + r1]  ; comment, with a comma"
    assert one(src) == isa.encode("ld", dst=0, s1=MEM, base=3, ix_en=1, ix=1)


def test_macros_may_call_macros_and_names_are_case_insensitive():
    src = (".macro ONE r\n li r, 1\n.endm\n.macro TWO r, s\n one r\n One s\n.endm\n"
           " two r3, r4")
    assert words(src) == [isa.encode("li", ra=3, imm=1), isa.encode("li", ra=4, imm=1)]


def test_rept_repeats_a_block_with_a_counter():
    src = ".rept 3, I\n ld a, [10 + I]\n st [20 + I], a\n.endr\n halt"
    expected = []
    for i in range(3):
        expected += [isa.encode("ld", dst=0, s1=MEM, base=10 + i),
                     isa.encode("st", s1=0, base=20 + i)]
    assert words(src) == [*expected, isa.encode("halt")]


def test_rept_labels_are_unique_per_copy_and_rept_nests():
    src = ".rept 2\nx: b x\n.rept 2, J\n li r1, J\n.endr\n.endr"
    assert words(src) == [isa.encode("b", target=0), isa.encode("li", ra=1, imm=0),
                          isa.encode("li", ra=1, imm=1), isa.encode("b", target=3),
                          isa.encode("li", ra=1, imm=0), isa.encode("li", ra=1, imm=1)]


def test_rept_zero_times_emits_nothing_and_its_count_may_use_params():
    assert words(".rept 0\n halt\n.endr\n li r1, 1") == [isa.encode("li", ra=1, imm=1)]
    assert len(asm.assemble(".param N\n.rept N - 1\n halt\n.endr", params={"N": 5})) == 4


def test_word_emits_a_raw_instruction_word():
    w = isa.encode("li", ra=2, imm=-1)
    assert one(f".word {w:#x}") == w


# --- errors: their form --------------------------------------------------------------------


def test_an_error_shows_file_line_column_the_source_line_and_a_caret():
    with pytest.raises(asm.AsmError) as info:
        asm.assemble("halt\n\tld  a, [b]\n", path="p.asm")
    exc = info.value
    assert (exc.file, exc.line, exc.column) == ("p.asm", 2, 10)
    assert str(exc).split("\n") == [f"p.asm:2:10: {exc.message}", "\tld  a, [b]", "\t        ^"]
    assert isinstance(exc, Exception)


def test_errors_inside_a_macro_point_at_the_macro_body_and_name_the_call():
    src = ".macro M x\n  ld a, [x + r1]\n.endm\n\n  M b"
    with pytest.raises(asm.AsmError) as info:
        asm.assemble(src, path="m.asm")
    exc = info.value
    assert (exc.line, exc.column) == (2, 10)  # the x in the body, where 'b' was substituted
    assert exc.context == "in macro M called at m.asm:5"
    assert str(exc).splitlines()[1:] == ["  ld a, [x + r1]", "         ^"]


def test_errors_inside_a_rept_name_the_copy():
    with pytest.raises(asm.AsmError) as info:
        asm.assemble(".rept 2, I\n li r1, 1 / (I - 1)\n.endr")
    assert info.value.message == "division by zero"
    assert info.value.context == "in copy 1 of .rept at <source>:1"
    assert (info.value.line, info.value.column) == (2, 14)


def test_errors_in_an_included_file_name_that_file(tmp_path):
    (tmp_path / "bad.inc").write_text("\n  frob\n")
    (tmp_path / "main.asm").write_text('.include "bad.inc"\n')
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file(tmp_path / "main.asm")
    assert (info.value.file, info.value.line) == (str(tmp_path / "bad.inc"), 2)
    assert info.value.context == f"included from {tmp_path / 'main.asm'}:1"


# --- listing and disassembly -------------------------------------------------------------------


def test_the_listing_has_address_encoding_cycles_place_and_source_per_instruction():
    program = asm.assemble(ERODE3, params={"ROWS": 4}, path="erode.asm")
    rows = [line for line in asm.listing(program).splitlines() if not line.startswith(";")]
    assert len(rows) == len(program)
    for pc, row in enumerate(rows):
        address, encoding, cycles, place, *text = row.split()
        assert int(address) == pc
        assert int(encoding, 16) == int(program.words[pc]) and len(encoding) == 16
        spec = isa.BY_OPCODE[int(encoding, 16) >> 56]
        assert int(cycles) == spec.cycles
        assert place == f"erode.asm:{program.locations[pc].line}"
        assert " ".join(text) == " ".join(program.locations[pc].text.split())


def test_the_disassembly_labels_branch_targets_and_reassembles_to_the_same_program():
    program = asm.assemble(ERODE3, params={"ROWS": 4})
    text = asm.disassemble(program)
    assert "L1:" in text and "blt r1, 4, L1" in text
    again = asm.assemble(text)
    assert np.array_equal(again.words, program.words)
    assert again.planes == program.planes
    assert (again.inputs, again.outputs) == (program.inputs, program.outputs)


def test_the_disassembly_of_a_non_canonical_word_falls_back_to_word():
    w = isa.encode("ld", dst=0, s1=1, base=77)  # a base without a memory operand
    program = Program(words=[w], locations=[asm.assemble("halt").locations[0]])
    text = asm.disassemble(program)
    assert f".word 0x{w:016x}" in text
    assert int(asm.assemble(text).words[0]) == w


def test_every_bundled_program_assembles_and_round_trips():
    import programs

    for name in programs.names():
        path = str(programs.path(name))
        with open(path, encoding="utf-8") as f:
            declared = asm.declared_params(f.read(), path=path)
        program = asm.assemble_file(path, params={k: 6 for k, v in declared.items()
                                                  if v is None})
        again = asm.assemble(asm.disassemble(program))
        assert np.array_equal(again.words, program.words), name
        assert again.planes == program.planes, name


def test_directive_keywords_are_case_insensitive():
    program = asm.assemble(".PARAM N, 2\n.Equ K, N + 1\n.PLANE P, K\n.INPUT P\n"
                           ".REPT 2\n li r1, K\n.ENDR\n.Macro M\n halt\n.ENDM\n M")
    assert program.planes["P"] == Plane("P", 1, 3, 1) and program.inputs == ["P"]
    assert [int(w) for w in program.words] == [isa.encode("li", ra=1, imm=3)] * 2 + \
        [isa.encode("halt")]


def test_a_label_may_share_a_line_with_a_macro_call_and_names_its_first_word():
    program = asm.assemble(".macro M\n li r1, 1\n li r2, 2\n.endm\n halt\nhere: M")
    assert program.labels["here"] == 1 and len(program) == 3
