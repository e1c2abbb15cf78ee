"""Every kind of assembler error, asserted by its message text and its place."""

from __future__ import annotations

import pytest

import asm


def error(source: str, **kw) -> asm.AsmError:
    with pytest.raises(asm.AsmError) as info:
        asm.assemble(source, **kw)
    return info.value


def test_an_unknown_mnemonic_is_named_with_a_suggestion():
    exc = error("  ldd a, b")
    assert exc.message == "unknown mnemonic 'ldd' (did you mean 'ld'?)"
    assert (exc.line, exc.column) == (1, 3)


def test_an_unknown_mnemonic_far_from_any_gets_no_suggestion():
    assert error("zzzzzz").message == "unknown mnemonic 'zzzzzz'"


@pytest.mark.parametrize("source, message", [
    ("lut a, b, a, b, c",
     "lut operand 2 must be a truth table 0..255, not the PE register 'b'"),
    ("lut a, [3], a, b, c", "lut operand 2 must be a truth table 0..255, not a memory operand"),
    ("ld r1, a", "ld operand 1 must be a PE register a, b, c, d or e, "
                 "not the controller register 'r1'"),
    ("ld left, a", "ld operand 1 must be a PE register a, b, c, d or e, "
                   "not the PE register 'left'"),
    ("li a, 3", "li operand 1 must be a controller register r0..r15, not the PE register 'a'"),
    ("li 3, 3", "li operand 1 must be a controller register r0..r15"),
    ("st a, b", "st operand 1 must be a memory operand [address], [address + rN] or [rN], "
                "not the PE register 'a'"),
    ("ld a, r2", "ld operand 2 must be a PE source (a, b, c, d, e, left, right, bleft, "
                 "bright, 0, 1 or [memory]), not the controller register 'r2'"),
    ("ld a, 5", "ld operand 2 must be a PE source (a, b, c, d, e, left, right, bleft, "
                "bright, 0, 1 or [memory]), not the value 5"),
    ("x: beq r1, a, x", "beq operand 2 must be a controller register r0..r15 or an integer "
                        "expression, not the PE register 'a'"),
    ("b [4]", "b operand 1 must be a label or a code address, not a memory operand"),
    ("addi r1, r2, r3", "addi operand 3 must be an integer expression, "
                        "not the controller register 'r3'"),
])
def test_a_wrong_operand_kind_says_what_was_expected(source, message):
    exc = error(source)
    assert exc.message == message


def test_a_wrong_operand_kind_points_at_the_operand():
    exc = error("  lut a, b, a, b, c")
    assert exc.column == 10


@pytest.mark.parametrize("source, message", [
    ("ld a", "ld takes 2 operands (a PE register a, b, c, d or e, a PE source (a, b, c, d, "
             "e, left, right, bleft, bright, 0, 1 or [memory])), got 1"),
    ("halt 1", "halt takes no operands, got 1"),
    ("edge 1, 0", "edge takes 1 operand (0 or 1), got 2"),
])
def test_a_wrong_number_of_operands_lists_the_kinds_expected(source, message):
    assert error(source).message == message


def test_two_memory_operands_are_an_error_at_the_second():
    exc = error("  and a, [1], [2 + r1]")
    assert exc.message == ("two memory operands: at most one memory operand per instruction "
                           "(operand 2 is already one)")
    assert exc.column == 15
    assert error("st [1], [2]").message.startswith("two memory operands")


@pytest.mark.parametrize("source, column", [("li r1, FOO", 8), ("b nowhere", 3),
                                            ("ld a, [SRC + r1]", 8), (".equ X, Y + 1", 9),
                                            (".plane P, ROWS", 11)])
def test_an_undefined_name_is_named_where_it_is_used(source, column):
    exc = error(source)
    assert exc.message.startswith("undefined name '")
    assert exc.column == column


def test_an_undefined_name_close_to_a_defined_one_gets_a_suggestion():
    assert error(".param ROWS, 3\n li r1, ROW").message == \
        "undefined name 'ROW' (did you mean 'ROWS'?)"
    assert error("loop1: b loop2").message == "undefined name 'loop2' (did you mean 'loop1'?)"


def test_a_constant_must_be_defined_above_the_directive_that_uses_it():
    assert error(".equ X, Y\n.equ Y, 1").message == "undefined name 'Y'"


def test_a_duplicate_label_names_the_first_definition():
    exc = error("x: halt\n\nx: halt", path="d.asm")
    assert exc.message == "duplicate name 'x' (already defined as a label at d.asm:1)"
    assert (exc.line, exc.column) == (3, 1)


@pytest.mark.parametrize("source, what", [
    (".equ N, 1\n.equ N, 2", "constant"), (".equ N, 1\nN: halt", "constant"),
    (".plane N, 2\n.equ N, 2", "plane"), (".param N, 1\n.param N, 2", "parameter"),
    ("N: halt\n.plane N, 3", "label")])
def test_a_duplicate_name_is_an_error_across_labels_and_constants(source, what):
    assert error(source).message == \
        f"duplicate name 'N' (already defined as a {what} at <source>:1)"


def test_a_label_repeated_inside_one_macro_expansion_is_a_duplicate_by_its_own_name():
    exc = error(".macro M\nx: halt\nx: halt\n.endm\n M")
    assert exc.message.startswith("duplicate name 'x' (already defined as a label at <source>:2)")


@pytest.mark.parametrize("source, message", [
    ("li r1, 0x800000",
     "value out of range: li operand 2 is 8388608; the 24-bit field imm holds -8388608..8388607"),
    ("li r1, -8388609",
     "value out of range: li operand 2 is -8388609; the 24-bit field imm holds -8388608..8388607"),
    ("lut a, 256, a, b, c", "value out of range: lut operand 2 is 256; a truth table is 0..255"),
    ("lut a, -1, a, b, c", "value out of range: lut operand 2 is -1; a truth table is 0..255"),
    ("edge 2", "value out of range: edge operand 1 is 2; it must be 0 or 1"),
    ("b 65536", "value out of range: b target (operand 1) is 65536; "
                "the 16-bit field target holds 0..65535"),
    ("b -1", "value out of range: b target (operand 1) is -1; "
             "the 16-bit field target holds 0..65535"),
    ("ld a, [8388608]", "value out of range: memory address is 8388608; "
                        "the 24-bit field base holds -8388608..8388607"),
    ("li r16, 1", "value out of range: there is no controller register r16 (r0..r15)"),
    ("ld a, [r16]", "value out of range: there is no controller register r16 (r0..r15)"),
    ("li r1, 1 << 65", "value out of range: shift count 65 (0..64)"),
    ("li r1, 1 >> -1", "value out of range: shift count -1 (0..64)"),
    (".plane P, 0", "value out of range: plane P has 0 rows (at least 1)"),
    (".plane P, 4, 0", "value out of range: plane P has 0 bits (1..64)"),
    (".rept 65537\n.endr", "value out of range: .rept count 65537 (0..65536)"),
    (".rept -1\n.endr", "value out of range: .rept count -1 (0..65536)"),
    (".word -1", "value out of range: .word -1 (0..2**64-1)"),
])
def test_a_value_out_of_range_gives_the_value_and_the_range(source, message):
    assert error(source).message == message


def test_a_word_that_is_no_instruction_is_an_error():
    assert error(".word 0").message == (".word 0x0000000000000000 is not an instruction word "
                                        "(unknown opcode 0x00 in word 0x0000000000000000)")


def test_an_include_loop_is_an_error_naming_the_chain(tmp_path):
    (tmp_path / "a.asm").write_text('.include "b.inc"\n')
    (tmp_path / "b.inc").write_text('halt\n.include "a.asm"\n')
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file(tmp_path / "a.asm")
    exc = info.value
    assert exc.message == "include loop: a.asm includes b.inc includes a.asm"
    assert (exc.file, exc.line, exc.column) == (str(tmp_path / "b.inc"), 2, 1)


def test_a_file_including_itself_is_an_include_loop(tmp_path):
    (tmp_path / "self.asm").write_text('.include "self.asm"\n')
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file(tmp_path / "self.asm")
    assert info.value.message == "include loop: self.asm includes self.asm"


def test_including_the_same_file_twice_in_a_row_is_not_a_loop(tmp_path):
    (tmp_path / "h.inc").write_text("halt\n")
    (tmp_path / "m.asm").write_text('.include "h.inc"\n.include "h.inc"\n')
    assert len(asm.assemble_file(tmp_path / "m.asm")) == 2


def test_a_missing_include_file_says_where_it_was_looked_for(tmp_path):
    (tmp_path / "m.asm").write_text('\n.include "nope.inc"\n')
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file(tmp_path / "m.asm")
    bundled = asm.assembler.bundled_programs_folder()
    assert info.value.message == f"include file 'nope.inc' not found (looked for " \
                                 f"{tmp_path / 'nope.inc'}, {bundled}/nope.inc)"
    assert info.value.line == 2


def test_an_include_of_a_folder_or_of_nothing_is_an_error(tmp_path):
    assert error('.include ""').message == "include needs a file name"
    (tmp_path / "sub").mkdir()
    exc = error('.include "sub"', path=tmp_path / "m.asm")
    assert exc.message.startswith("cannot read include file 'sub' (")


@pytest.mark.parametrize("call, message", [
    ("M 1", "macro M takes 2 arguments (x, y), got 1"),
    ("M 1, 2, 3", "macro M takes 2 arguments (x, y), got 3"),
    ("M", "macro M takes 2 arguments (x, y), got 0"),
])
def test_a_macro_called_with_the_wrong_number_of_arguments(call, message):
    exc = error(f".macro M x, y\n li r1, x + y\n.endm\n  {call}")
    assert exc.message == message
    assert (exc.line, exc.column) == (4, 3)


def test_a_macro_without_parameters_called_with_one():
    assert error(".macro N\n halt\n.endm\n N 1").message == "macro N takes 0 arguments, got 1"


def test_macro_definitions_are_checked():
    assert error(".macro ld x\n.endm").message == "macro name 'ld' is an instruction mnemonic"
    assert error(".macro M\n.endm\n.macro m\n.endm").message == \
        "duplicate macro 'm' (already defined at <source>:1)"
    assert error(".macro M x, x\n.endm").message == "duplicate macro parameter 'x'"
    assert error(".macro M a\n.endm").message == \
        "'a' is a register name and cannot name a macro parameter"
    assert error(".macro M\n halt").message == ".macro without a matching .endm"
    assert error(" halt\n.endm").message == ".endm without a .macro"
    assert error(".rept 2\n halt").message == ".rept without a matching .endr"
    assert error(".endr").message == ".endr without a .rept"


def test_a_macro_that_calls_itself_is_stopped():
    exc = error(".macro M\n M\n.endm\n M")
    assert exc.message == ("macro or .rept expansion nested too deeply "
                           "(does a macro call itself?)")


@pytest.mark.parametrize("source, message", [
    ("  ld a,", "unexpected end of line; expected an operand"),
    ("  ld a,\nhalt", "unexpected end of line; expected an operand"),
    ("  ld a, , b", "unexpected ','; expected an operand"),
    ("  ld a b", "unexpected 'b'; expected ',', an operator or end of line"),
    ("  li r1, 2 +", "unexpected end of line; expected an expression"),
    ("  li r1, (2", "unexpected end of line; expected ')'"),
    ("  ld a, [3", "unexpected end of line; expected ']'"),
    ("  ld a, @", "unexpected character '@'; expected an operand"),
    (".equ 5, 3", "unexpected '5'; expected a name"),
    (".equ X 3", "unexpected '3'; expected ','"),
    (".include foo", "unexpected 'foo'; expected a quoted file name"),
    ("x: y: halt", "unexpected ':'; expected an operand or end of line"),
    (": halt", "unexpected ':'; expected an instruction, a directive, a label or end of line"),
    (".macro M, x", "unexpected ','; expected a name or end of line"),
    (".plane P", "unexpected end of line; expected ','"),
    ("  ld a, b .equ", "unexpected directive '.equ'; expected ',', an operator or end of line"),
    ("  halt\n.equ", "unexpected end of line; expected a name"),
])
def test_a_syntax_error_says_what_was_expected(source, message):
    exc = error(source)
    assert exc.message == message


def test_a_syntax_error_points_at_the_offending_token():
    exc = error("halt\n  ld a b ; x")
    assert (exc.line, exc.column) == (2, 8)


def test_a_param_without_a_value_says_how_to_pass_one():
    exc = error(".param ROWS\n halt")
    assert exc.message == ("parameter ROWS needs a value (--param ROWS=N on the command line, "
                           "params={'ROWS': N} from Python)")
    assert (exc.line, exc.column) == (1, 8)


def test_an_unknown_param_supplied_is_an_error():
    exc = error(".param ROWS\n halt", params={"ROWS": 3, "COLS": 4})
    assert exc.message == "unknown parameter 'COLS' supplied (the program declares ROWS)"
    assert error("halt", params={"K": 1}).message == \
        "unknown parameter 'K' supplied (the program declares no parameters)"
    assert str(error("halt", params={"K": 1}, path="x.asm")).startswith("x.asm: unknown")


def test_a_param_value_must_be_an_integer():
    assert error(".param K\n halt", params={"K": "3"}).message == \
        "parameter K must be an integer, got '3'"
    assert error(".param K\n halt", params={"K": True}).message == \
        "parameter K must be an integer, got True"


def test_division_by_zero_is_an_error_at_the_divisor():
    exc = error("  li r1, 4 % (2 - 2)")
    assert exc.message == "division by zero" and exc.column == 15


def test_inputs_and_outputs_must_name_planes():
    assert error(".input SRC").message == \
        ".input SRC: 'SRC' is undefined (.input and .output name a .plane)"
    assert error(".equ K, 1\n.output K").message == \
        ".output K: 'K' is a constant, not a plane (.input and .output name a .plane)"
    assert error(".plane P, 2\n.input P\n.input P").message == "'P' is already marked .input"


@pytest.mark.parametrize("source, message", [
    (".equ a, 1", "'a' is a register name and cannot name a constant"),
    ("R3: halt", "'R3' is a register name and cannot name a label"),
    (".plane LEFT, 3", "'LEFT' is a register name and cannot name a plane"),
    (".rept 1, r2\n.endr", "'r2' is a register name and cannot name a .rept counter"),
])
def test_register_names_are_reserved(source, message):
    assert error(source).message == message


@pytest.mark.parametrize("source, message", [
    ("li r1, r2 + 1", "register 'r2' cannot be used in an expression"),
    ("ld a, [r1 * 2]", "a controller register in a memory operand can only be added to the "
                       "address: [address + rN]"),
    ("ld a, [5 - r1]", "the index register r1 must be added, not subtracted: [address + rN]"),
    ("ld a, [r1 + r2]", "a memory operand may add only one controller register: "
                        "[address + rN]"),
    ("ld a, [b + 1]", "'b' is a PE register; a memory operand is [address], [address + rN] "
                      "or [rN]"),
])
def test_registers_in_expressions_and_memory_operands_are_checked(source, message):
    assert error(source).message == message


def test_assemble_file_of_a_missing_or_binary_file_is_an_asm_error(tmp_path):
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file(tmp_path / "none.asm")
    assert str(info.value) == f"{tmp_path / 'none.asm'}: no such file"
    (tmp_path / "bin.asm").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file(tmp_path / "bin.asm")
    assert info.value.message == "not UTF-8 text (is it an object file?)"


def test_deeply_nested_expressions_are_an_asm_error_or_fold():
    assert asm.assemble("li r1, " + "(" * 3000 + "1" + ")" * 3000).words[0] == \
        asm.assemble("li r1, 1").words[0]  # parentheses make no node
    exc = error("li r1, " + "-" * 3000 + "1")
    assert exc.message == "expression nested too deeply"
    exc = error("li r1, " + " + ".join(["1"] * 3000))
    assert exc.message == "expression nested too deeply"


def test_asm_error_pickles_with_its_place():
    import pickle

    exc = error("  frob", path="f.asm")
    again = pickle.loads(pickle.dumps(exc))
    assert (again.file, again.line, again.column, again.message, str(again)) == \
        (exc.file, exc.line, exc.column, exc.message, str(exc))
