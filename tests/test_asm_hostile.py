"""Hostile input: every source assembles or raises one AsmError, quickly, reading only
the files it may, and object files are checked field by field."""

from __future__ import annotations

import json
import os
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import asm
from asm import assembler as A
from asm.objfile import MAX_OBJECT_BYTES, ObjectFileError, read_object, validate_object
from tests import strategies as s

RANGE = f"values are {A.INT_MIN}..{A.INT_MAX}"


def error(source: str, **kw) -> asm.AsmError:
    with pytest.raises(asm.AsmError) as info:
        asm.assemble(source, **kw)
    return info.value


def timed_error(source: str, seconds: float = 2.0, **kw) -> asm.AsmError:
    start = time.perf_counter()
    exc = error(source, **kw)
    assert time.perf_counter() - start < seconds
    return exc


# --- includes ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["/etc/passwd", "/proc/self/environ", "/dev/zero"])
def test_an_absolute_include_is_refused_without_reading_it(name):
    exc = error(f'.include "{name}"')
    assert exc.message == (f"include file '{name}': an include path must be relative (to the "
                           "including file's folder, an include_path folder or the bundled "
                           "programs)")
    assert "root" not in str(exc) and (exc.line, exc.column) == (1, 1)


def test_a_dotdot_include_cannot_leave_the_including_folder(tmp_path):
    (tmp_path / "secret.txt").write_text("root:x:0:0\n")
    (tmp_path / "sub").mkdir()
    exc = error('.include "../secret.txt"', path=tmp_path / "sub" / "m.asm")
    assert exc.message == ("include file '../secret.txt' is outside the folders an include "
                           "may read (the including file's folder, the include_path folders "
                           "and the bundled programs)")
    assert "root:x" not in str(exc)


def test_a_symlink_out_of_the_folder_is_refused(tmp_path):
    (tmp_path / "outside.inc").write_text("halt\n")
    (tmp_path / "src").mkdir()
    os.symlink(tmp_path / "outside.inc", tmp_path / "src" / "link.inc")
    os.symlink("/dev/zero", tmp_path / "src" / "zero.inc")
    exc = error('.include "link.inc"', path=tmp_path / "src" / "m.asm")
    assert exc.message.startswith("include file 'link.inc' is outside the folders")
    exc = timed_error('.include "zero.inc"', path=tmp_path / "src" / "m.asm")
    assert exc.message.startswith("include file 'zero.inc' is outside the folders")


def test_a_symlink_inside_the_folder_is_followed(tmp_path):
    (tmp_path / "real.inc").write_text("halt\n")
    os.symlink(tmp_path / "real.inc", tmp_path / "link.inc")
    assert len(asm.assemble('.include "link.inc"', path=tmp_path / "m.asm")) == 1


def test_only_regular_files_are_included(tmp_path):
    os.mkfifo(tmp_path / "fifo.inc")
    exc = timed_error('.include "fifo.inc"', path=tmp_path / "m.asm")
    assert exc.message == "cannot read include file 'fifo.inc' (not a regular file)"


def test_an_include_too_large_is_refused(tmp_path):
    (tmp_path / "big.inc").write_text(";" * (A.MAX_INCLUDE_BYTES + 1))
    exc = error('.include "big.inc"', path=tmp_path / "m.asm")
    assert exc.message == f"include file 'big.inc' is too large (more than " \
                          f"{A.MAX_INCLUDE_BYTES} bytes)"


def test_includes_together_are_bounded(tmp_path):
    (tmp_path / "h.inc").write_text(";" * (A.MAX_INCLUDE_BYTES // 2) + "\n")
    exc = error('.rept 9\n.include "h.inc"\n.endr', path=tmp_path / "m.asm")
    assert exc.message == (f"the included files are too large together (more than "
                           f"{A.MAX_TOTAL_INCLUDE_BYTES} bytes)")


def test_include_depth_is_bounded(tmp_path):
    for k in range(A.MAX_INCLUDE_DEPTH + 2):
        (tmp_path / f"i{k}.inc").write_text(f'.include "i{k + 1}.inc"\n')
    exc = error('.include "i0.inc"', path=tmp_path / "m.asm")
    assert exc.message == f"includes nested too deeply (at most {A.MAX_INCLUDE_DEPTH} levels)"


def test_a_binary_include_is_refused_without_quoting_it(tmp_path):
    (tmp_path / "bin.inc").write_bytes(b"halt\nsecret\xff\xfe")
    exc = error('.include "bin.inc"', path=tmp_path / "m.asm")
    assert exc.message == "the include file is not UTF-8 text (a binary file?)"
    assert (exc.line, exc.column) == (2, 7) and "secret" not in str(exc)
    (tmp_path / "nul.inc").write_bytes(b"halt\n\0secret")
    exc = error('.include "nul.inc"', path=tmp_path / "m.asm")
    assert exc.message == "the include file holds a NUL character (a binary file?)"
    assert "secret" not in str(exc)


def test_include_path_folders_are_searched_in_order(tmp_path):
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    (tmp_path / "two" / "k.inc").write_text(".equ K, 2\n")
    program = asm.assemble('.include "k.inc"\n li r1, K',
                           include_path=[tmp_path / "one", str(tmp_path / "two")])
    assert program.symbols["K"] == 2
    (tmp_path / "one" / "k.inc").write_text(".equ K, 1\n")
    program = asm.assemble('.include "k.inc"\n li r1, K',
                           include_path=[tmp_path / "one", tmp_path / "two"])
    assert program.symbols["K"] == 1


def test_a_bad_include_path_is_an_asm_error(tmp_path):
    exc = error("halt", include_path=[tmp_path / "nope"])
    assert exc.message == f"include_path folder {str(tmp_path / 'nope')!r} is not a folder"
    assert error("halt", include_path=[3]).message == \
        "include_path entries must be folder paths, not int"


def test_text_without_a_path_includes_the_bundled_programs():
    program = asm.assemble('.include "bitserial.inc"\n halt')
    assert len(program) >= 1


# --- hangs and resources -------------------------------------------------------------------

def test_squaring_constants_stops_at_64_bits():
    src = ".equ A0, 3\n" + "".join(f".equ A{k + 1}, A{k} * A{k}\n" for k in range(40))
    exc = timed_error(src)
    assert exc.message == f"value out of range (64-bit); {RANGE}"
    assert (exc.line, exc.column) == (7, 10)


@pytest.mark.parametrize("source, column", [
    (".equ X, 0x7fffffffffffffff + 1", 9),
    (".equ X, -0x7fffffffffffffff - 2", 10),
    (".equ X, 1 << 63", 9),
    (".equ X, ~0x7fffffffffffffff - 2", 10),
])
def test_every_intermediate_value_is_64_bit(source, column):
    exc = error(source)
    assert exc.message == f"value out of range (64-bit); {RANGE}"
    assert exc.column == column


def test_the_64_bit_extremes_are_allowed():
    p = asm.assemble(".equ HI, 0x7fffffffffffffff\n.equ LO, -HI - 1\nhalt")
    assert (p.symbols["HI"], p.symbols["LO"]) == (A.INT_MAX, A.INT_MIN)


def test_a_literal_above_64_bits_or_too_long_is_an_error():
    assert error(".equ X, 9223372036854775808").message == (
        "value out of range (64-bit): the literal 9223372036854775808 is above "
        f"{A.INT_MAX}")
    exc = error(".equ X, " + "9" * 4301)
    assert exc.message == "number literal too long (4301 characters; at most 256)"
    assert exc.column == 9


def test_a_param_value_beyond_64_bits_is_an_error():
    assert error(".param N\nhalt", params={"N": 1 << 64}).message == (
        f"value out of range (64-bit): parameter N is {1 << 64}; {RANGE}")


def test_doubling_macros_stop_at_the_line_length_limit():
    src = ".macro M0 x\n li r1, x\n.endm\n" + "".join(
        f".macro M{k + 1} x\n M{k} (x)+(x)\n.endm\n" for k in range(30)) + " M30 1\n"
    exc = timed_error(src)
    assert exc.message == (f"a macro or .rept substitution makes a line longer than "
                           f"{A.MAX_LINE_LENGTH} characters")


def test_nested_huge_rept_is_refused_before_expanding():
    exc = timed_error(".rept 65536\n.rept 65536\n halt\n.endr\n.endr\n", seconds=1.0)
    assert exc.message == (f"the program is too large: more than {A.MAX_EXPANDED_LINES} lines "
                           "to parse (the source, included files and macro and .rept "
                           "expansions)")


def test_the_token_budget_bounds_many_macro_calls():
    src = ".macro M x\n li r1, x\n li r2, x\n.endm\n.rept 9000\n M 1\n.endr\n"
    exc = timed_error(src)
    assert exc.message == (f"the program is too large: more than {A.MAX_TOKENS} tokens to "
                           "parse (the source, included files and macro and .rept "
                           "expansions)")


def test_too_many_words_is_an_error(monkeypatch):
    monkeypatch.setattr(A, "MAX_WORDS", 5)
    exc = error(".rept 6\n halt\n.endr")
    assert exc.message == "the program is too long: more than 5 instructions " \
                          "(code addresses are 0..4)"


def test_too_many_lines_and_too_large_sources_are_refused_quickly():
    exc = timed_error("\n" * 3_000_000, seconds=1.0)
    assert exc.message.startswith(f"the program is too large: more than "
                                  f"{A.MAX_EXPANDED_LINES} lines")
    exc = timed_error(";" * (A.MAX_SOURCE_BYTES + 1), seconds=1.0)
    assert exc.message == f"the source is too large ({A.MAX_SOURCE_BYTES + 1} bytes; at " \
                          f"most {A.MAX_SOURCE_BYTES})"


def test_nul_and_lone_surrogates_are_located_errors(tmp_path):
    exc = error("halt\n ha\0lt")
    assert exc.message == "the source holds a NUL character (a binary file?)"
    assert (exc.line, exc.column) == (2, 4)
    exc = error("halt\nx\udcff")
    assert exc.message == "the source is not UTF-8 text (a lone surrogate character)"
    assert (exc.line, exc.column) == (2, 2)
    (tmp_path / "b.asm").write_bytes(b"halt\n  \xff")
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file(tmp_path / "b.asm")
    assert (info.value.message, info.value.line, info.value.column) == \
        ("not UTF-8 text (is it an object file?)", 2, 3)


def test_assemble_file_reads_only_regular_files(tmp_path):
    with pytest.raises(asm.AsmError) as info:
        asm.assemble_file("/dev/zero")
    assert info.value.message == "not a regular file"


# --- what errors show ---------------------------------------------------------------------

def test_control_characters_are_escaped_in_the_caret_line():
    text = str(error("  ld a\x1b[2J, b"))
    assert "\x1b" not in text
    assert text.splitlines()[1:] == ["  ld a\\x1b[2J, b", "      ^"]


def test_a_long_source_line_is_cut_around_the_column():
    exc = error(" li r1, 1" + " " * 400 + "+ frob")
    lines = str(exc).splitlines()
    assert len(lines[1]) <= 170 and lines[1].startswith("...")
    assert lines[1][lines[2].index("^"):].startswith("frob")


def test_a_huge_name_in_a_message_is_cut():
    exc = error("x" * 100_000)
    assert len(exc.message) == 1000 and exc.message.endswith("...")


# --- object files -------------------------------------------------------------------------

def good_object() -> dict:
    return asm.assemble(".plane P, 4\n.input P\ntop: halt").to_dict()


@pytest.mark.parametrize("change, message", [
    (lambda o: o.update(words=["-1"]), "field 'words[0]': expected 1..16 hex digits, got '-1'"),
    (lambda o: o.update(words=["1" * 17]), ("field 'words[0]': expected 1..16 hex digits, got "
                                           "'11111111111111111'")),
    (lambda o: o.update(words=[-1]), "field 'words[0]': expected 1..16 hex digits, got -1"),
    (lambda o: o.update(labels=[["top", 0]]), ("field 'labels': expected a map of label to "
                                              "address, got [[\"top\", 0]]")),
    (lambda o: o.update(planes={"P": [-5, 4, 1]}), ("field 'planes.P[0] (address)': value -5 "
                                                   f"out of range (1..{A.INT_MAX})")),
    (lambda o: o.update(planes={"P": [1, 4, 65]}), ("field 'planes.P[2] (bits)': value 65 out "
                                                   "of range (1..64)")),
    (lambda o: o.update(params={"N": "3"}), "field 'params.N': expected an integer, got '3'"),
    (lambda o: o.update(version=True), "field 'version': expected 1 or 2, got true"),
    (lambda o: o.update(locations=[]), ("field 'locations': 0 locations for 1 words (one per "
                                       "word)")),
    (lambda o: o.update(inputs=["Q"]), ("field 'inputs[0]': expected the name of a plane, got "
                                       "'Q'")),
    (lambda o: o.update(symbols={"P": 1 << 70}), (f"field 'symbols.P': value {1 << 70} out of "
                                                 f"range ({A.INT_MIN}..{A.INT_MAX})")),
])
def test_a_bad_object_file_names_the_field(change, message):
    obj = good_object()
    change(obj)
    with pytest.raises(ObjectFileError) as info:
        validate_object(obj, file="x.aso")
    assert info.value.message == "object file " + message
    assert str(info.value) == "x.aso: object file " + message
    assert isinstance(info.value, ValueError) and isinstance(info.value, asm.AsmError)


def test_read_object_round_trips_and_refuses_bad_files(tmp_path):
    good = tmp_path / "good.aso"
    good.write_text(json.dumps(good_object()))
    assert read_object(good).labels == {"top": 0}
    deep = tmp_path / "deep.aso"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ObjectFileError) as info:
        read_object(deep)
    assert str(info.value) == f"{deep}: not an ais5000 object file (JSON nested too deeply)"
    big = tmp_path / "big.aso"
    with open(big, "wb") as fh:
        fh.truncate(MAX_OBJECT_BYTES + 1)
    with pytest.raises(ObjectFileError) as info:
        read_object(big)
    assert info.value.message == f"object file too large (more than {MAX_OBJECT_BYTES} bytes)"
    with pytest.raises(ObjectFileError) as info:
        read_object("/dev/zero")
    assert info.value.message == "not a regular file"


# --- fuzz ---------------------------------------------------------------------------------

HOSTILE = [".rept 65536\n.rept 65536\n halt\n.endr\n.endr", ".equ Z, " + "9" * 5000,
           '.include "/etc/passwd"', '.include "../x.inc"', '.include "/dev/zero"',
           ".macro D x\n li r1, (x)+(x)\n.endm", " D 1", ".equ B, 0x7fffffffffffffff * 3",
           "\x1b[2J", "\0", " li r1, " + "(" * 3000 + "1" + ")" * 3000]


@st.composite
def hostile_sources(draw) -> str:
    base = draw(st.one_of(s.asm_mutated_sources(), s.asm_grammar_sources()))
    lines = base.split("\n")
    for _ in range(draw(st.integers(0, 3))):
        at = draw(st.integers(0, len(lines)))
        lines.insert(at, draw(st.sampled_from(HOSTILE)))
    return "\n".join(lines)


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=60)
@given(hostile_sources())
def test_hostile_sources_assemble_or_raise_asm_error_within_two_seconds(source):
    start = time.perf_counter()
    try:
        asm.assemble(source)
    except asm.AsmError as exc:
        assert str(exc).startswith(exc.file)
        assert "root:" not in str(exc)
    assert time.perf_counter() - start < 2.0


def test_comments_do_not_hide_tokens_from_the_token_budget():
    # regression: comments among the first tokens let a 40,000-term line through to lark
    from asm.source_text import MAX_TOKENS

    source = "; a comment\n" * 20 + "li r1, " + "+".join(["1"] * (MAX_TOKENS // 2 + 10)) + "\n"
    t0 = time.perf_counter()
    with pytest.raises(asm.AsmError, match=f"more than {MAX_TOKENS} tokens"):
        asm.assemble(source)
    assert time.perf_counter() - t0 < 2
