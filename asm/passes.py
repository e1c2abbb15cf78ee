"""The two passes of the assembler: the :class:`Assembler` that walks the parsed lines.

Pass 1 expands includes, macros and ``.rept`` blocks, defines constants and planes and
gives every label its address; pass 2 encodes every instruction (:mod:`asm.operands`).
"""

from __future__ import annotations

import difflib
import os
import re
import stat
from collections.abc import Iterable
from typing import cast

import numpy as np

from ais5000 import isa
from ais5000.program import Plane, Program, SourceLocation

from . import nodes as n
from .errors import AsmError
from .operands import _OperandEncoder
from .parser import INT_MAX, INT_MIN, parse_lines
from .source_text import (
    KIND_PHRASES,
    MAX_EXPANDED_LINES,
    MAX_EXPANSION_DEPTH,
    MAX_INCLUDE_BYTES,
    MAX_INCLUDE_DEPTH,
    MAX_PARSED_CHARS,
    MAX_PLANE_BITS,
    MAX_REPT,
    MAX_TOKENS,
    MAX_TOTAL_INCLUDE_BYTES,
    MAX_WORDS,
    _in_range,
    _Macro,
    _Unknown,
    bundled_programs_folder,
    check_text,
    count_tokens,
    decode_source,
    display_name,
    error_at,
    fold_binary,
    include_folders,
    register_name,
    repr_path,
    source_lines,
    split_arguments,
    substitute,
)


class Assembler:
    """One assembly run (use :func:`asm.assemble`; this class is the machinery)."""

    def __init__(self, *, params: dict | None, file: str, declare_only: bool = False,
                 include_path: Iterable | None = None, max_words: int = MAX_WORDS) -> None:
        if params is not None and not isinstance(params, dict):
            raise AsmError(f"params must be a dict of name -> integer, got {type(params).__name__}",
                           file=file)
        self.include_path = include_folders(include_path, file)
        #: the most instruction words a program may have (:data:`MAX_WORDS` unless given)
        self.max_words = max_words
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
            return _in_range(fold_binary(node, a, self._eval(node.right)), node)
        if isinstance(node, n.Memory):
            raise error_at(node, "a memory operand cannot be used as a value here")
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
        text = "\n".join(line.text for line in lines)
        self.tokens += count_tokens(text, MAX_TOKENS - self.tokens)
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
        """Append one instruction word's statement; AsmError past :attr:`max_words`."""
        limit = self.max_words
        if len(self.code) >= limit:
            raise error_at(st, f"the program is too long: more than {limit} instructions "
                               f"(code addresses are 0..{limit - 1})")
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

