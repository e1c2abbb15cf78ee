"""From source text to a :class:`ais5000.Program`.

Pass 1 walks the parsed lines in order: it expands ``.include``, ``.macro`` calls and
``.rept`` blocks, defines constants (``.equ``, ``.param``, ``.plane``, evaluated when
reached, so they may use only names defined above them), allocates planes and gives every
label its address (one word per instruction).  Pass 2 encodes each instruction from the
instruction table, when every label is known (so branches may jump forward).

Everything about instructions comes from :mod:`ais5000.isa`: the mnemonics, the operand
kinds and the encoding field each fills.  Only the operand *kinds* have code here, one
encoder each; an instruction added to the table with existing kinds assembles as it is.
"""

from __future__ import annotations

import difflib
import itertools
import os
import re
import stat
from collections.abc import Iterable
from dataclasses import dataclass
from typing import cast

import numpy as np

from ais5000 import isa
from ais5000.program import Plane, Program, SourceLocation

from . import nodes as n
from .errors import AsmError
from .parser import INT_MAX, INT_MIN, MAX_LITERAL_LENGTH, parse_lines  # noqa: F401 - re-exported limit

# --- names the table reserves ---------------------------------------------------------

#: PE source operands written as names (a b c d e left right), from the table.
PE_SOURCE_NAMES = {name: code for name, code in isa.SOURCE_CODES.items()
                   if code != isa.SRC_MEM and not name.isdigit()}
_CONTROLLER_REGISTER = re.compile(r"r([0-9]+)\Z", re.IGNORECASE)

#: How each operand kind is described in "must be ..." messages.
KIND_PHRASES = {
    "preg": "a PE register " + ", ".join(isa.PE_REGISTERS[:-1]) + " or " + isa.PE_REGISTERS[-1],
    "psrc": "a PE source (" + ", ".join(PE_SOURCE_NAMES) + ", 0, 1 or [memory])",
    "mem": "a memory operand [address], [address + rN] or [rN]",
    "tt": "a truth table 0..255",
    "bit": "0 or 1",
    "creg": f"a controller register r0..r{isa.CONTROLLER_REGISTERS - 1}",
    "imm": "an integer expression",
    "reg_or_imm": f"a controller register r0..r{isa.CONTROLLER_REGISTERS - 1} "
                  "or an integer expression",
    "label": "a label or a code address",
    "xmem": "an indirect memory operand [address + x] or [address + rN + x] with x a PE "
            "register",
}
assert set(KIND_PHRASES) == set(isa.OPERAND_KINDS), "every operand kind needs a phrase"

# --- limits (docs/limits.md lists each with the error past it) ----------------------------
#: Largest source text, in UTF-8 bytes (``asm.assemble`` text or the file given).
MAX_SOURCE_BYTES = 4 * 1024 * 1024
#: Largest file one ``.include`` may read, in bytes.
MAX_INCLUDE_BYTES = 1024 * 1024
#: Most bytes all ``.include`` directives of one assembly may read together.
MAX_TOTAL_INCLUDE_BYTES = 4 * 1024 * 1024
#: Deepest nesting of ``.include`` (a file including a file including ...).
MAX_INCLUDE_DEPTH = 16
#: Largest ``.rept`` count.
MAX_REPT = 65536
#: Most lines parsed in one assembly: the source, included files and every line made by
#: macro calls and ``.rept`` copies.
MAX_EXPANDED_LINES = 50_000
#: Most tokens parsed in one assembly (counted like lines: expansions included); this is
#: what bounds the parser's time, about 2 s on a slow machine.
MAX_TOKENS = 25_000
#: Most characters of text handed to the parser in one assembly (comments included).
MAX_PARSED_CHARS = 16 * 1024 * 1024
#: Longest line a macro argument or ``.rept`` counter substitution may make.
MAX_LINE_LENGTH = 4096
#: Deepest nesting of macro calls and ``.rept`` blocks.
MAX_EXPANSION_DEPTH = 64
#: Most instruction words in a program (code addresses are 0..65535).
MAX_WORDS = 65536
MAX_PLANE_BITS = 64
MAX_SHIFT = 64
__all_limits__ = ("MAX_SOURCE_BYTES", "MAX_INCLUDE_BYTES", "MAX_TOTAL_INCLUDE_BYTES",
                  "MAX_INCLUDE_DEPTH", "MAX_REPT", "MAX_EXPANDED_LINES", "MAX_TOKENS",
                  "MAX_PARSED_CHARS", "MAX_LINE_LENGTH", "MAX_EXPANSION_DEPTH", "MAX_WORDS",
                  "MAX_PLANE_BITS", "MAX_SHIFT", "MAX_LITERAL_LENGTH", "INT_MIN", "INT_MAX")

#: What the parser counts as one token (a comment is none; a line end is one).
_TOKEN = re.compile(r';[^\n]*|"[^"\n]*"|[A-Za-z0-9_.]+|<<|>>|[^ \t\f\r;]')


def register_name(name: str) -> tuple[str, int] | None:
    """``("pe", code)`` for a b c d e left right, ``("creg", n)`` for rN, else None."""
    low = name.lower()
    if low in PE_SOURCE_NAMES:
        return ("pe", PE_SOURCE_NAMES[low])
    m = _CONTROLLER_REGISTER.match(low)
    if m:
        return ("creg", int(m.group(1)))
    return None


def display_name(name: str) -> str:
    """A name without the ``..N`` suffixes that make macro and .rept labels unique."""
    return re.sub(r"(\.\.[0-9]+)+\Z", "", name)


class _Unknown(Exception):
    """An expression needs a parameter whose value is not known (declared_params only)."""


@dataclass
class _Macro:
    name: str
    params: list[str]
    body: list[n.SourceLine]
    local_labels: set[str]
    node: n.MacroStart


_SUBST_TOKEN = re.compile(r'"[^"\n]*"|;.*|[A-Za-z_.][A-Za-z0-9_.]*|[0-9][A-Za-z0-9_]*')


def substitute(line: n.SourceLine, mapping: dict[str, str], context: str) -> n.SourceLine:
    """A copy of ``line`` with whole names replaced textually, keeping a column map."""
    text = line.text
    pieces: list[str] = []
    segments: list[tuple[int, int, int, int]] = []
    last = 0
    out_len = 0
    if mapping:
        for m in _SUBST_TOKEN.finditer(text):
            word = m.group()
            if word not in mapping:
                continue
            replacement = mapping[word]
            pieces.append(text[last:m.start()])
            out_len += m.start() - last
            segments.append((out_len, out_len + len(replacement), m.start(), m.end()))
            pieces.append(replacement)
            out_len += len(replacement)
            last = m.end()
            if out_len > MAX_LINE_LENGTH + len(text):
                break
    pieces.append(text[last:])
    new_text = "".join(pieces)
    if len(new_text) > MAX_LINE_LENGTH and len(new_text) > len(text):
        raise AsmError(f"a macro or .rept substitution makes a line longer than "
                       f"{MAX_LINE_LENGTH} characters", file=line.file, line=line.line,
                       column=1, source_line=line.shown, context=context)
    return n.SourceLine(new_text, line.file, line.line, parent=line,
                        segments=tuple(segments), context=context)


def split_arguments(text: str) -> list[str]:
    """Macro arguments: the text after the macro name, split at top-level commas."""
    cut = text.find(";")
    if cut >= 0:
        text = text[:cut]
    if not text.strip():
        return []
    args, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == "," and depth == 0:
            args.append(text[start:i].strip())
            start = i + 1
    args.append(text[start:].strip())
    return args


def source_lines(text: str, file: str, context: str = "") -> list[n.SourceLine]:
    """The lines of ``text`` as :class:`nodes.SourceLine` records (checked by check_text)."""
    return [n.SourceLine(t, file, i, context=context)
            for i, t in enumerate(text.split("\n"), start=1)]


def _place(text: str, index: int) -> tuple[int, int]:
    """1-based line and column of character ``index`` of ``text``."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def check_text(text: str, file: str, *, limit: int = MAX_SOURCE_BYTES, what: str = "source",
               context: str = "") -> None:
    """AsmError if ``text`` is too large, holds a NUL or is not encodable as UTF-8.

    Parameters
    ----------
    text : str
        The source text.
    file : str
        Its name, for the message.
    limit : int
        Most UTF-8 bytes allowed.
    what : str
        "source" or "include file", for the message.
    context : str
        Where it was included from, for the message.
    """
    try:
        size = len(text.encode("utf-8"))
    except UnicodeEncodeError as exc:
        line, column = _place(text, exc.start)
        raise AsmError(f"the {what} is not UTF-8 text (a lone surrogate character)",
                       file=file, line=line, column=column, context=context) from None
    if size > limit:
        raise AsmError(f"the {what} is too large ({size} bytes; at most {limit})", file=file,
                       context=context)
    lines = text.count("\n") + 1
    if lines > MAX_EXPANDED_LINES:
        raise AsmError(f"the program is too large: more than {MAX_EXPANDED_LINES} lines to "
                       "parse (the source, included files and macro and .rept expansions)",
                       file=file, context=context)
    nul = text.find("\0")
    if nul >= 0:
        line, column = _place(text, nul)
        raise AsmError(f"the {what} holds a NUL character (a binary file?)", file=file,
                       line=line, column=column, context=context)


def decode_source(data: bytes, file: str, *, what: str = "source", context: str = "") -> str:
    """``data`` as UTF-8 text; AsmError at the line and column of the first bad byte."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        message = ("not UTF-8 text (is it an object file?)" if what == "source"
                   else f"the {what} is not UTF-8 text (a binary file?)")
        raise AsmError(message, file=file, line=line, column=column, context=context) from None


def _in_range(value: int, node: n.Node, what: str = "") -> int:
    if not INT_MIN <= value <= INT_MAX:
        extra = f": {what}" if what else ""
        raise error_at(node, f"value out of range (64-bit){extra}; values are "
                             f"{INT_MIN}..{INT_MAX}")
    return value


def error_at(node: n.Node, message: str) -> AsmError:
    return AsmError(message, file=node.file, line=node.line, column=node.column,
                    source_line=node.origin.shown, context=node.origin.context)


def _c_div(a: int, b: int) -> int:
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


class Assembler:
    """One assembly run (use :func:`asm.assemble`; this class is the machinery)."""

    def __init__(self, *, params: dict | None, file: str, declare_only: bool = False,
                 include_path: Iterable | None = None) -> None:
        if params is not None and not isinstance(params, dict):
            raise AsmError(f"params must be a dict of name -> integer, got {type(params).__name__}",
                           file=file)
        self.include_path = include_folders(include_path, file)
        self.included_bytes = 0
        self.include_depth = 0
        #: (resolved path, mtime_ns, size) of every file ``.include`` read
        self.included_files: list[tuple[str, int, int]] = []
        self.tokens = 0
        self.parsed_chars = 0
        self.params = dict(params or {})
        self.file = file
        self.declare_only = declare_only
        self.symbols: dict[str, int | None] = {}
        self.labels: dict[str, int] = {}
        self.defined: dict[str, tuple[str, n.Node]] = {}  # name -> (what, node)
        self.planes: dict[str, Plane] = {}
        self.marks: list[n.Mark] = []
        self.param_values: dict[str, int] = {}
        self.declared: dict[str, int | None] = {}
        self.macros: dict[str, _Macro] = {}
        self.code: list[n.Node] = []  # Instruction or Word nodes, one word each
        self.include_stack: list[str] = []
        self.expansions = 0
        self.depth = 0
        self.expanded_lines = 0
        self.next_address: int | None = 0  # first guard row of the first plane at 0

    # --- names -----------------------------------------------------------------------
    def define(self, name_node: n.Name | n.Label, value: int | None, what: str) -> None:
        name = name_node.name
        if register_name(name) is not None:
            raise error_at(name_node, f"'{name}' is a register name and cannot name a {what}")
        if name in self.defined:
            prev_what, prev = self.defined[name]
            raise error_at(name_node, f"duplicate name '{display_name(name)}' (already defined "
                                      f"as a {prev_what} at {prev.file}:{prev.line})")
        self.defined[name] = (what, name_node)
        if what == "label":
            self.labels[name] = value  # type: ignore[assignment]
        else:
            self.symbols[name] = value

    # --- expressions -------------------------------------------------------------------
    def evaluate(self, node: n.Node) -> int:
        """Fold an expression to an integer; AsmError on an undefined name etc."""
        try:
            return self._eval(node)
        except RecursionError:
            raise error_at(node, "expression nested too deeply") from None

    def _eval(self, node: n.Node) -> int:
        if isinstance(node, n.Number):
            return node.value
        if isinstance(node, n.Name):
            name = node.name
            if name in self.symbols:
                value = self.symbols[name]
                if value is None:
                    raise _Unknown(name)
                return value
            if name in self.labels:
                return self.labels[name]
            if register_name(name) is not None:
                raise error_at(node, f"register '{name}' cannot be used in an expression")
            known = [k for k in list(self.symbols) + list(self.labels) if ".." not in k]
            close = difflib.get_close_matches(name, known, n=1, cutoff=0.75)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise error_at(node, f"undefined name '{display_name(name)}'{hint}")
        if isinstance(node, n.Unary):
            v = self._eval(node.operand)
            return _in_range(-v if node.op == "-" else ~v if node.op == "~" else v, node)
        if isinstance(node, n.Binary):
            a = self._eval(node.left)
            return _in_range(self._binary(node, a, self._eval(node.right)), node)
        if isinstance(node, n.Memory):
            raise error_at(node, "a memory operand cannot be used as a value here")
        raise error_at(node, "not an expression")  # pragma: no cover - grammar prevents it

    @staticmethod
    def _binary(node: n.Binary, a: int, b: int) -> int:
        op = node.op
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op in "/%":
            if b == 0:
                raise error_at(node.right, "division by zero")
            q = _c_div(a, b)
            return q if op == "/" else a - q * b
        if op in ("<<", ">>"):
            if not 0 <= b <= MAX_SHIFT:
                raise error_at(node.right,
                               f"value out of range: shift count {b} (0..{MAX_SHIFT})")
            return a << b if op == "<<" else a >> b
        if op == "&":
            return a & b
        if op == "|":
            return a | b
        raise error_at(node, "not an expression")  # pragma: no cover - grammar prevents it

    def evaluate_directive(self, node: n.Node) -> int | None:
        """Evaluate a directive's expression now; None if it needs an unknown parameter."""
        try:
            return self.evaluate(node)
        except _Unknown:
            if self.declare_only:
                return None
            raise  # pragma: no cover - unknown values exist only in declare_only mode

    # --- pass 1: expansion -----------------------------------------------------------
    def run(self, lines: list[n.SourceLine], path: str | None) -> None:
        if path is not None:
            self.include_stack.append(os.path.realpath(path))
        try:
            self.process(lines)
        except RecursionError:
            raise AsmError("macros, includes or .rept blocks nested too deeply",
                           file=self.file) from None

    def charge(self, lines: list[n.SourceLine]) -> None:
        """Count ``lines`` against the line, character and token budgets; AsmError past one."""
        first = lines[0] if lines else None

        def over(message: str) -> AsmError:
            if first is None:  # pragma: no cover - an empty chunk costs nothing
                return AsmError(message, file=self.file)
            return AsmError(message, file=first.file, line=first.line, column=1,
                            source_line=first.shown, context=first.context)

        self.expanded_lines += len(lines)
        if self.expanded_lines > MAX_EXPANDED_LINES:
            raise over(f"the program is too large: more than {MAX_EXPANDED_LINES} lines to "
                       "parse (the source, included files and macro and .rept expansions)")
        self.parsed_chars += sum(len(line.text) + 1 for line in lines)
        if self.parsed_chars > MAX_PARSED_CHARS:
            raise over(f"the program is too large: more than {MAX_PARSED_CHARS} characters "
                       "to parse (the source, included files and macro and .rept expansions)")
        left = MAX_TOKENS - self.tokens
        text = "\n".join(line.text for line in lines)
        counted = sum(1 for m in itertools.islice(_TOKEN.finditer(text), left + 1)
                      if not m.group().startswith(";"))
        self.tokens += counted + 1
        if self.tokens > MAX_TOKENS:
            raise over(f"the program is too large: more than {MAX_TOKENS} tokens to parse "
                       "(the source, included files and macro and .rept expansions)")

    def process(self, lines: list[n.SourceLine]) -> None:
        self.charge(lines)
        parsed = parse_lines(lines)
        i = 0
        while i < len(parsed):
            entry = parsed[i]
            if entry.label is not None:
                self.define(entry.label, len(self.code), "label")
            st = entry.statement
            if isinstance(st, (n.MacroStart, n.Rept)):
                end = self._find_end(parsed, i, st)
                body = lines[entry.index + 1:parsed[end].index]
                inner = parsed[i + 1:end]
                if isinstance(st, n.MacroStart):
                    self.define_macro(st, body, inner)
                else:
                    self.repeat(st, body, inner)
                i = end + 1
                continue
            if st is not None:
                self.statement(st)
            i += 1

    @staticmethod
    def _find_end(parsed: list[n.Line], i: int, start: n.Node) -> int:
        is_macro = isinstance(start, n.MacroStart)
        opener, closer, word = ((n.MacroStart, n.MacroEnd, ".macro") if is_macro
                                else (n.Rept, n.ReptEnd, ".rept"))
        depth = 0
        for j in range(i + 1, len(parsed)):
            st = parsed[j].statement
            if isinstance(st, opener):
                depth += 1
            elif isinstance(st, closer):
                if depth == 0:
                    return j
                depth -= 1
        ending = ".endm" if word == ".macro" else ".endr"
        raise error_at(start, f"{word} without a matching {ending}")

    def statement(self, st: n.Node) -> None:
        if isinstance(st, n.Instruction):
            mnemonic = st.mnemonic.lower()
            if mnemonic in isa.BY_MNEMONIC:
                self.emit(st)
            elif mnemonic in self.macros:
                self.call_macro(self.macros[mnemonic], st)
            else:
                known = list(isa.BY_MNEMONIC) + list(self.macros)
                close = difflib.get_close_matches(mnemonic, known, n=1, cutoff=0.5)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise error_at(st, f"unknown mnemonic '{st.mnemonic}'{hint}")
        elif isinstance(st, n.Word):
            self.emit(st)
        elif isinstance(st, n.Equ):
            self.define(st.name, self.evaluate_directive(st.value), "constant")
        elif isinstance(st, n.Param):
            self.param(st)
        elif isinstance(st, n.PlaneDecl):
            self.plane(st)
        elif isinstance(st, n.Mark):
            self.marks.append(st)
        elif isinstance(st, n.Include):
            self.include(st)
        elif isinstance(st, n.MacroEnd):
            raise error_at(st, ".endm without a .macro")
        elif isinstance(st, n.ReptEnd):
            raise error_at(st, ".endr without a .rept")
        else:  # pragma: no cover - every statement node is handled above
            raise error_at(st, f"unsupported statement {type(st).__name__}")

    def emit(self, st: n.Node) -> None:
        """Append one instruction word's statement; AsmError past :data:`MAX_WORDS`."""
        if len(self.code) >= MAX_WORDS:
            raise error_at(st, f"the program is too long: more than {MAX_WORDS} instructions "
                               f"(code addresses are 0..{MAX_WORDS - 1})")
        self.code.append(st)

    def param(self, st: n.Param) -> None:
        name = st.name.name
        default = self.evaluate_directive(st.default) if st.default is not None else None
        if name in self.defined:
            self.define(st.name, None, "parameter")  # raises: duplicate name
        self.declared[name] = default
        if name in self.params:
            value = self.params[name]
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise error_at(st.name, f"parameter {name} must be an integer, "
                                        f"got {value!r}")
            value = int(value)
            if not INT_MIN <= value <= INT_MAX:
                raise error_at(st.name, f"value out of range (64-bit): parameter {name} is "
                                        f"{value}; values are {INT_MIN}..{INT_MAX}")
        elif default is not None:
            value = default
        elif self.declare_only:
            value = None
        else:
            raise error_at(st.name, f"parameter {name} needs a value (--param {name}=N on "
                                    f"the command line, params={{'{name}': N}} from Python)")
        self.define(st.name, value, "parameter")
        if value is not None:
            self.param_values[name] = value

    def plane(self, st: n.PlaneDecl) -> None:
        name = st.name.name
        rows = self.evaluate_directive(st.rows)
        bits = self.evaluate_directive(st.bits) if st.bits is not None else 1
        if rows is not None and rows < 1:
            raise error_at(st.rows, f"value out of range: plane {name} has {rows} rows "
                                    "(at least 1)")
        if bits is not None and not 1 <= bits <= MAX_PLANE_BITS:
            raise error_at(st.bits or st, f"value out of range: plane {name} has {bits} bits "
                                    f"(1..{MAX_PLANE_BITS})")
        if rows is None or bits is None or self.next_address is None:
            self.next_address = None
            self.define(st.name, None, "plane")
            return
        address = self.next_address + 1
        if self.next_address + bits * (rows + 2) > INT_MAX:
            raise error_at(st.rows, f"value out of range (64-bit): plane {name} would end "
                                    f"past address {INT_MAX}")
        self.define(st.name, address, "plane")
        self.planes[name] = Plane(name, address, rows, bits)
        self.next_address += bits * (rows + 2)

    def include(self, st: n.Include) -> None:
        shown, real = self.resolve_include(st)
        if real in self.include_stack:
            loop = self.include_stack[self.include_stack.index(real):]
            chain = [os.path.basename(p) for p in loop]
            chain.append(os.path.basename(real))
            raise error_at(st, "include loop: " + " includes ".join(chain))
        if self.include_depth >= MAX_INCLUDE_DEPTH:
            raise error_at(st, f"includes nested too deeply (at most {MAX_INCLUDE_DEPTH} levels)")
        data = self.read_include(st, real)
        context = f"included from {st.file}:{st.line}"
        if st.origin.context:
            context += ", " + st.origin.context
        text = decode_source(data, shown, what="include file", context=context)
        check_text(text, shown, limit=MAX_INCLUDE_BYTES, what="include file", context=context)
        lines = source_lines(text, shown, context)
        self.include_stack.append(real)
        self.depth += 1
        self.include_depth += 1
        try:
            if self.depth > MAX_EXPANSION_DEPTH:
                raise error_at(st, "includes nested too deeply")
            self.process(lines)
        finally:
            self.depth -= 1
            self.include_depth -= 1
            self.include_stack.pop()

    def resolve_include(self, st: n.Include) -> tuple[str, str]:
        """The file an ``.include`` names: (path shown in messages, real path).

        A name is looked up, in order, in the including file's folder (none for source
        text without a path), the ``include_path`` folders and the bundled programs'
        folder; the file found (symbolic links resolved) must lie inside the folder it
        was found in and be a regular file.
        """
        name = st.path
        if not name:
            raise error_at(st, "include needs a file name")
        quoted = repr_path(name)
        if os.path.isabs(name) or name.startswith(("/", "\\")) or re.match(r"[A-Za-z]:", name):
            raise error_at(st, f"include file {quoted}: an include path must be relative (to "
                               "the including file's folder, an include_path folder or the "
                               "bundled programs)")
        roots: list[str] = []
        includer = st.file
        if not includer.startswith("<"):
            roots.append(os.path.dirname(includer) or os.curdir)
        roots.extend(self.include_path)
        bundled = bundled_programs_folder()
        if bundled is not None:
            roots.append(bundled)
        looked: list[str] = []
        escaped = False
        for root in roots:
            root_real = os.path.realpath(root)
            candidate = os.path.normpath(os.path.join(root, name))
            real = os.path.realpath(os.path.join(root_real, name))
            if os.path.commonpath([root_real, real]) != root_real:
                escaped = True
                continue
            looked.append(candidate)
            if os.path.lexists(real):
                return candidate, real
            self.included_files.append((real, -1, -1))  # absent: the cache checks it stays so
        if escaped:
            raise error_at(st, f"include file {quoted} is outside the folders an include may "
                               "read (the including file's folder, the include_path folders "
                               "and the bundled programs)")
        where = ", ".join(looked) if looked else "no folder: give include_path"
        raise error_at(st, f"include file {quoted} not found (looked for {where})")

    def read_include(self, st: n.Include, real: str) -> bytes:
        """The bytes of a resolved include file: a regular file within the size limits."""
        quoted = repr_path(st.path)
        try:
            fd = os.open(real, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        except OSError as exc:
            raise error_at(st, f"cannot read include file {quoted} "
                               f"({exc.strerror or type(exc).__name__})") from None
        try:
            info = os.fstat(fd)
            if not stat.S_ISREG(info.st_mode):
                what = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
                raise error_at(st, f"cannot read include file {quoted} ({what})")
            self.included_files.append((real, info.st_mtime_ns, info.st_size))
            budget = min(MAX_INCLUDE_BYTES, MAX_TOTAL_INCLUDE_BYTES - self.included_bytes)
            with os.fdopen(fd, "rb", closefd=False) as fh:
                data = fh.read(budget + 1)
        except OSError as exc:
            raise error_at(st, f"cannot read include file {quoted} "
                               f"({exc.strerror or type(exc).__name__})") from None
        finally:
            os.close(fd)
        if len(data) > MAX_INCLUDE_BYTES:
            raise error_at(st, f"include file {quoted} is too large (more than "
                               f"{MAX_INCLUDE_BYTES} bytes)")
        self.included_bytes += len(data)
        if self.included_bytes > MAX_TOTAL_INCLUDE_BYTES:
            raise error_at(st, f"the included files are too large together (more than "
                               f"{MAX_TOTAL_INCLUDE_BYTES} bytes)")
        return data

    # --- macros and .rept ----------------------------------------------------------------
    @staticmethod
    def _labels_in(inner: list[n.Line]) -> set[str]:
        return {line.label.name for line in inner if line.label is not None}

    def define_macro(self, st: n.MacroStart, body: list[n.SourceLine],
                     inner: list[n.Line]) -> None:
        name = st.name.name
        key = name.lower()
        if key in isa.BY_MNEMONIC:
            raise error_at(st.name, f"macro name '{name}' is an instruction mnemonic")
        if key in self.macros:
            prev = self.macros[key].node
            raise error_at(st.name, f"duplicate macro '{name}' (already defined at "
                                    f"{prev.file}:{prev.line})")
        params: list[str] = []
        for p in st.params:
            if register_name(p.name) is not None:
                raise error_at(p, f"'{p.name}' is a register name and cannot name a "
                                  "macro parameter")
            if p.name in params:
                raise error_at(p, f"duplicate macro parameter '{p.name}'")
            params.append(p.name)
        local = self._labels_in(inner) - set(params)
        self.macros[key] = _Macro(name, params, body, local, st)

    def _fresh_suffix(self) -> str:
        self.expansions += 1
        return f"..{self.expansions}"

    def _expand(self, lines: list[n.SourceLine], site: n.Node) -> None:
        self.depth += 1
        try:
            if self.depth > MAX_EXPANSION_DEPTH:
                raise error_at(site, "macro or .rept expansion nested too deeply "
                                     "(does a macro call itself?)")
            self.process(lines)
        finally:
            self.depth -= 1

    def call_macro(self, macro: _Macro, st: n.Instruction) -> None:
        args = split_arguments(st.origin.text[st.rest:])
        if len(args) != len(macro.params):
            want = len(macro.params)
            names = f" ({', '.join(macro.params)})" if macro.params else ""
            raise error_at(st, f"macro {macro.name} takes {want} argument"
                               f"{'' if want == 1 else 's'}{names}, got {len(args)}")
        if not macro.body:
            return
        suffix = self._fresh_suffix()
        mapping = dict(zip(macro.params, args))
        mapping.update({label: label + suffix for label in macro.local_labels})
        context = f"in macro {macro.name} called at {st.file}:{st.line}"
        if st.origin.context:
            context += ", " + st.origin.context
        self._expand([substitute(line, mapping, context) for line in macro.body], st)

    def repeat(self, st: n.Rept, body: list[n.SourceLine], inner: list[n.Line]) -> None:
        count = self.evaluate_directive(st.count)
        if count is None:
            return  # declared_params only: the count depends on an unknown parameter
        if not 0 <= count <= MAX_REPT:
            raise error_at(st.count, f"value out of range: .rept count {count} (0..{MAX_REPT})")
        counter = st.counter.name if st.counter is not None else None
        if st.counter is not None and counter is not None and register_name(counter) is not None:
            raise error_at(st.counter, f"'{counter}' is a register name and cannot name a "
                                       ".rept counter")
        if not body or count == 0:
            return
        if count * len(body) + self.expanded_lines > MAX_EXPANDED_LINES:
            raise error_at(st, f"the program is too large: more than {MAX_EXPANDED_LINES} "
                               "lines to parse (the source, included files and macro and "
                               ".rept expansions)")
        if count * sum(len(line.text) + 1 for line in body) + self.parsed_chars \
                > MAX_PARSED_CHARS:
            raise error_at(st, f"the program is too large: more than {MAX_PARSED_CHARS} "
                               "characters to parse (the source, included files and macro "
                               "and .rept expansions)")
        local = self._labels_in(inner) - ({counter} if counter else set())
        lines: list[n.SourceLine] = []
        for k in range(count):
            suffix = self._fresh_suffix()
            mapping = {label: label + suffix for label in local}
            if counter:
                mapping[counter] = str(k)
            context = f"in copy {k} of .rept at {st.file}:{st.line}"
            if st.origin.context:
                context += ", " + st.origin.context
            lines.extend(substitute(line, mapping, context) for line in body)
        self._expand(lines, st)

    # --- pass 2: encoding ------------------------------------------------------------------
    def finish(self, name: str) -> Program:
        undeclared = sorted(set(self.params) - set(self.declared))
        if undeclared:
            declared = ", ".join(self.declared) if self.declared else "no parameters"
            raise AsmError(f"unknown parameter {undeclared[0]!r} supplied (the program "
                           f"declares {declared})", file=self.file)
        inputs: list[str] = []
        outputs: list[str] = []
        for mark in self.marks:
            pname = mark.name.name
            if pname not in self.planes:
                what = "undefined" if pname not in self.defined else \
                    f"a {self.defined[pname][0]}, not a plane"
                raise error_at(mark.name, f".{mark.kind} {pname}: '{pname}' is {what} "
                                          "(.input and .output name a .plane)")
            marked = inputs if mark.kind == "input" else outputs
            if pname in marked:
                raise error_at(mark.name, f"'{pname}' is already marked .{mark.kind}")
            marked.append(pname)
        words = np.zeros(len(self.code), dtype=np.uint64)
        locations = []
        for pc, st in enumerate(self.code):
            words[pc] = (self.encode_word(st) if isinstance(st, n.Word)
                         else self.encode(cast(n.Instruction, st)))
            locations.append(SourceLocation(st.file, st.line, st.column, st.origin.shown))
        constants = {k: v for k, v in self.symbols.items() if v is not None}
        return Program(words=words, locations=locations, labels=dict(self.labels),
                       planes=dict(self.planes), inputs=inputs, outputs=outputs,
                       params=dict(self.param_values), symbols=constants, name=name)

    def encode_word(self, st: n.Word) -> int:
        value = self.evaluate(st.value)
        if not 0 <= value < 1 << 64:
            raise error_at(st.value, f"value out of range: .word {value} (0..2**64-1)")
        try:
            isa.decode(value)
        except isa.EncodingError as exc:
            raise error_at(st.value, f".word {value:#018x} is not an instruction word "
                                     f"({exc})") from None
        return value

    def encode(self, st: n.Instruction) -> int:
        spec = isa.BY_MNEMONIC[st.mnemonic.lower()]
        kinds = spec.operand_kinds
        if len(st.operands) != len(kinds):
            if kinds:
                what = ", ".join(KIND_PHRASES[k] for k in kinds)
                message = (f"{spec.mnemonic} takes {len(kinds)} operand"
                           f"{'' if len(kinds) == 1 else 's'} ({what}), got {len(st.operands)}")
            else:
                message = f"{spec.mnemonic} takes no operands, got {len(st.operands)}"
            where = st.operands[len(kinds)] if len(st.operands) > len(kinds) else st
            raise error_at(where, message)
        fields: dict[str, int] = {}
        first_memory = 0
        for position, (kind, field_name, operand) in enumerate(
                zip(kinds, spec.operand_fields, st.operands), start=1):
            if isinstance(operand, n.Memory):
                if first_memory:
                    raise error_at(operand, f"two memory operands: at most one memory operand "
                                            f"per instruction (operand {first_memory} is "
                                            "already one)")
                first_memory = position
            _OperandEncoder(self, spec, position, operand, fields).encode(kind, field_name)
        try:
            return isa.encode(spec.mnemonic, **fields)
        except isa.EncodingError as exc:
            raise error_at(st, f"value out of range: {exc}") from None


_FORMAT_FIELDS = {fmt: {f.name: f for f in fields} for fmt, fields in isa.FORMATS.items()}


class _OperandEncoder:
    """Fills the encoding fields of one operand according to its kind in the table."""

    def __init__(self, asm: Assembler, spec: isa.Instruction, position: int, operand: n.Node,
                 fields: dict[str, int]) -> None:
        self.asm = asm
        self.spec = spec
        self.position = position
        self.operand = operand
        self.fields = fields
        self.format_fields = _FORMAT_FIELDS[spec.format]

    def encode(self, kind: str, field_name: str) -> None:
        getattr(self, "kind_" + kind)(field_name)

    # --- helpers ---
    def wrong_kind(self, kind: str, got: str = "") -> AsmError:
        extra = f", not {got}" if got else ""
        return error_at(self.operand, f"{self.spec.mnemonic} operand {self.position} must be "
                                      f"{KIND_PHRASES[kind]}{extra}")

    def register(self) -> tuple[str, int] | None:
        op = self.operand
        return register_name(op.name) if isinstance(op, n.Name) else None

    def describe(self) -> str:
        op = self.operand
        if isinstance(op, n.Memory):
            return "a memory operand"
        reg = self.register()
        if reg is not None:
            return (f"the {'PE' if reg[0] == 'pe' else 'controller'} register "
                    f"'{getattr(op, 'name', '')}'")
        return ""

    def value(self, kind: str) -> int:
        if isinstance(self.operand, n.Memory) or self.register() is not None:
            raise self.wrong_kind(kind, self.describe())
        return self.asm.evaluate(self.operand)

    def put(self, field_name: str, value: int, node: n.Node, what: str = "") -> None:
        f = self.format_fields[field_name]
        if not f.min <= value <= f.max:
            label = what or f"{self.spec.mnemonic} operand {self.position}"
            raise error_at(node, f"value out of range: {label} is {value}; the {f.width}-bit "
                                 f"field {f.name} holds {f.min}..{f.max}")
        self.fields[field_name] = value

    def controller_register(self, number: int, node: n.Node) -> int:
        if number >= isa.CONTROLLER_REGISTERS:
            raise error_at(node, f"value out of range: there is no controller register "
                                 f"r{number} (r0..r{isa.CONTROLLER_REGISTERS - 1})")
        return number

    # --- one method per operand kind of isa.OPERAND_KINDS ---
    def kind_preg(self, field_name: str) -> None:
        reg = self.register()
        if reg is None or reg[0] != "pe" or reg[1] >= len(isa.PE_REGISTERS):
            raise self.wrong_kind("preg", self.describe())
        self.put(field_name, reg[1], self.operand)

    def kind_psrc(self, field_name: str) -> None:
        op = self.operand
        if isinstance(op, n.Memory):
            self.put(field_name, isa.SRC_MEM, op)
            self.memory(op)
            return
        reg = self.register()
        if reg is not None:
            if reg[0] != "pe":
                raise self.wrong_kind("psrc", self.describe())
            self.put(field_name, reg[1], op)
            return
        value = self.asm.evaluate(op)
        if value not in (0, 1):
            raise error_at(op, f"{self.spec.mnemonic} operand {self.position} must be "
                               f"{KIND_PHRASES['psrc']}, not the value {value}")
        self.put(field_name, isa.SOURCE_CODES[str(value)], op)

    def kind_mem(self, field_name: str) -> None:
        if not isinstance(self.operand, n.Memory):
            raise self.wrong_kind("mem", self.describe())
        self.memory(self.operand)

    def kind_tt(self, field_name: str) -> None:
        value = self.value("tt")
        if not 0 <= value <= 255:
            raise error_at(self.operand, f"value out of range: {self.spec.mnemonic} operand "
                                         f"{self.position} is {value}; a truth table is 0..255")
        self.put(field_name, value, self.operand)

    def kind_bit(self, field_name: str) -> None:
        value = self.value("bit")
        if value not in (0, 1):
            raise error_at(self.operand, f"value out of range: {self.spec.mnemonic} operand "
                                         f"{self.position} is {value}; it must be 0 or 1")
        self.put(field_name, value, self.operand)

    def kind_creg(self, field_name: str) -> None:
        reg = self.register()
        if reg is None or reg[0] != "creg":
            raise self.wrong_kind("creg", self.describe())
        self.put(field_name, self.controller_register(reg[1], self.operand), self.operand)

    def kind_imm(self, field_name: str) -> None:
        self.put(field_name, self.value("imm"), self.operand)

    def kind_reg_or_imm(self, field_name: str) -> None:
        reg = self.register()
        if reg is not None and reg[0] == "creg":
            self.put(field_name, self.controller_register(reg[1], self.operand), self.operand)
            return
        self.put("imm", self.value("reg_or_imm"), self.operand)
        self.put("cmp_imm", 1, self.operand)

    def kind_label(self, field_name: str) -> None:
        value = self.value("label")
        self.put(field_name, value, self.operand,
                 what=f"{self.spec.mnemonic} target (operand {self.position})")

    def kind_xmem(self, field_name: str) -> None:
        if not isinstance(self.operand, n.Memory):
            raise self.wrong_kind("xmem", self.describe())
        self.memory(self.operand, pe_field=field_name)

    # --- memory operands ---
    def memory(self, op: n.Memory, pe_field: str | None = None) -> None:
        """Encode ``[address + rN]``; with ``pe_field``, also one added PE register a..e
        (an indirect operand), whose code goes to that field."""
        terms: list[tuple[int, n.Node]] = []

        def flatten(node: n.Node, sign: int) -> None:
            if isinstance(node, n.Binary) and node.op in "+-":
                flatten(node.left, sign)
                flatten(node.right, sign if node.op == "+" else -sign)
            else:
                terms.append((sign, node))

        try:
            flatten(op.expr, 1)
        except RecursionError:
            raise error_at(op, "expression nested too deeply") from None
        index: int | None = None
        pe_index: int | None = None
        base = 0
        for sign, term in terms:
            term_name = term.name if isinstance(term, n.Name) else None
            reg = register_name(term_name) if term_name is not None else None
            if (reg is not None and reg[0] == "pe" and pe_field is not None
                    and reg[1] < len(isa.PE_REGISTERS)):
                if sign < 0 or pe_index is not None:
                    raise error_at(term, "an indirect memory operand adds exactly one PE "
                                         "register: [address + x]")
                pe_index = reg[1]
                continue
            if reg is not None and reg[0] == "pe":
                raise error_at(term, f"'{term_name}' is a PE register; a memory operand is "
                                     "[address], [address + rN] or [rN]")
            if reg is not None:
                if sign < 0:
                    raise error_at(term, f"the index register {term_name} must be added, "
                                         "not subtracted: [address + rN]")
                if index is not None:
                    raise error_at(term, "a memory operand may add only one controller "
                                         "register: [address + rN]")
                index = self.controller_register(reg[1], term)
                continue
            if _contains_register(term):
                raise error_at(term, "a controller register in a memory operand can only be "
                                     "added to the address: [address + rN]")
            base += sign * self.asm.evaluate(term)
        if pe_field is not None and pe_index is None:
            raise error_at(op, f"{self.spec.mnemonic} operand {self.position} must be "
                               f"{KIND_PHRASES['xmem']}")
        self.put("base", base, op, what="memory address")
        if index is not None:
            self.put("ix_en", 1, op)
            self.put("ix", index, op)
        if pe_field is not None and pe_index is not None:
            self.put(pe_field, pe_index, op)


def _contains_register(node: n.Node) -> bool:
    stack = [node]
    while stack:
        x = stack.pop()
        if isinstance(x, n.Name) and register_name(x.name) is not None:
            return True
        if isinstance(x, n.Unary):
            stack.append(x.operand)
        elif isinstance(x, n.Binary):
            stack.extend((x.left, x.right))
    return False


for _kind in isa.OPERAND_KINDS:
    assert hasattr(_OperandEncoder, "kind_" + _kind), f"no encoder for operand kind {_kind}"


# --- entry points ---------------------------------------------------------------------------


def repr_path(name: str) -> str:
    """A file name quoted for a message: escaped, and cut when very long."""
    if len(name) > 200:
        name = name[:200] + "..."
    return repr(name)


def bundled_programs_folder() -> str | None:
    """The folder of the bundled programs (``programs/``), or None if it is not a folder."""
    try:
        from importlib import resources
        folder = resources.files("programs")
        path = os.fspath(folder)  # type: ignore[call-overload]
    except (ImportError, TypeError, AttributeError):  # pragma: no cover - e.g. a zip install
        return None
    return path if os.path.isdir(path) else None


def include_folders(include_path, file: str = "<source>") -> list[str]:
    """The ``include_path`` argument as a list of folder paths; AsmError if one is not a folder."""
    if include_path is None:
        return []
    if isinstance(include_path, (str, bytes, os.PathLike)):
        include_path = [include_path]
    folders: list[str] = []
    try:
        items = list(include_path)
    except TypeError:
        raise AsmError(f"include_path must be a list of folders, not "
                       f"{type(include_path).__name__}", file=file) from None
    for item in items:
        if not isinstance(item, (str, os.PathLike)):
            raise AsmError(f"include_path entries must be folder paths, not "
                           f"{type(item).__name__}", file=file)
        folder = os.fspath(item)
        if not os.path.isdir(folder):
            raise AsmError(f"include_path folder {repr_path(folder)} is not a folder",
                           file=file)
        folders.append(folder)
    return folders


def _file_name(path) -> str:
    return os.fspath(path) if path is not None else "<source>"


def assemble(source: str, *, params: dict | None = None, path=None,
             include_path=None) -> Program:
    """See :func:`asm.assemble`."""
    return assemble_tracked(source, params=params, path=path, include_path=include_path)[0]


def assemble_tracked(source: str, *, params: dict | None = None, path=None,
                     include_path=None) -> tuple[Program, list[tuple[str, int, int]]]:
    """:func:`assemble`, and the (path, mtime_ns, size) of every file it included."""
    file = _file_name(path)
    check_text(source, file)
    asm = Assembler(params=params, file=file, include_path=include_path)
    asm.run(source_lines(source, file), file if path is not None else None)
    name = os.path.basename(file) if path is not None else "<source>"
    return asm.finish(name), list(asm.included_files)


def declared_params(source: str, *, path=None, include_path=None) -> dict[str, int | None]:
    """See :func:`asm.declared_params`."""
    return declared_params_tracked(source, path=path, include_path=include_path)[0]


def declared_params_tracked(source: str, *, path=None, include_path=None
                            ) -> tuple[dict[str, int | None], list[tuple[str, int, int]]]:
    """:func:`declared_params`, and the files it included (as :func:`assemble_tracked`)."""
    file = _file_name(path)
    check_text(source, file)
    asm = Assembler(params=None, file=file, declare_only=True, include_path=include_path)
    asm.run(source_lines(source, file), file if path is not None else None)
    return dict(asm.declared), list(asm.included_files)


def read_source(path) -> str:
    """The text of a source file; AsmError if it cannot be read or is not a source.

    Only a regular file is read, at most :data:`MAX_SOURCE_BYTES`; it must be UTF-8 text
    without NUL characters.
    """
    file = _file_name(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise AsmError("no such file", file=file) from None
    except IsADirectoryError:  # pragma: no cover - Linux opens folders read-only
        raise AsmError("is a folder, not a source file", file=file) from None
    except OSError as exc:
        raise AsmError(f"cannot read it ({exc.strerror or exc})", file=file) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise AsmError("is a folder, not a source file", file=file)
        if not stat.S_ISREG(info.st_mode):
            raise AsmError("not a regular file", file=file)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(MAX_SOURCE_BYTES + 1)
    except OSError as exc:
        raise AsmError(f"cannot read it ({exc.strerror or exc})", file=file) from None
    finally:
        os.close(fd)
    if len(data) > MAX_SOURCE_BYTES:
        raise AsmError(f"the source is too large (more than {MAX_SOURCE_BYTES} bytes)",
                       file=file)
    text = decode_source(data, file)
    check_text(text, file)
    return text
