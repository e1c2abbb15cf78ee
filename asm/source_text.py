"""The assembler's source-text layer: reserved names, limits, lines, includes and files.

Everything the two passes (:mod:`asm.passes`) need before they look at a statement: the
names the instruction table reserves, the limits on sources (``docs/limits.md``), macro
argument substitution, the checks on source text, the include folders and reading a
source file.  :mod:`asm.assembler` re-exports all of it.
"""

from __future__ import annotations

import itertools
import os
import re
import stat
from collections.abc import Iterator
from dataclasses import dataclass

from ais5000 import isa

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


def count_tokens(text: str, limit: int | None = None) -> int:
    """The tokens the parser would count for ``text`` (as a whole source: its line ends
    and one for its end included); with ``limit``, counting stops past it.

    Generators that split long programs use it to stay within :data:`MAX_TOKENS`.

    Examples
    --------
    >>> count_tokens("ld a, 0 ; load")
    5
    """
    tokens: Iterator[re.Match[str]] = (m for m in _TOKEN.finditer(text)
                                       if not m.group().startswith(";"))
    if limit is not None:
        tokens = itertools.islice(tokens, limit + 1)
    return sum(1 for _ in tokens) + 1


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
    """The :class:`AsmError` ``message`` placed at ``node``'s file, line and column.

    Parameters
    ----------
    node : asm.nodes.Node
        The syntax-tree node the error is about.
    message : str
        What is wrong.

    Returns
    -------
    AsmError
        The error (the caller raises it), showing the line as the programmer wrote it.

    Examples
    --------
    >>> at = n.Number(value=1, origin=n.SourceLine("ld a, 1", "x.asm", 3), column=7)
    >>> str(error_at(at, "not a register")).splitlines()[0]
    'x.asm:3:7: not a register'
    """
    return AsmError(message, file=node.file, line=node.line, column=node.column,
                    source_line=node.origin.shown, context=node.origin.context)


def _c_div(a: int, b: int) -> int:
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


def fold_binary(node: n.Binary, a: int, b: int) -> int:
    """The value of the binary expression ``node`` with operand values ``a`` and ``b``.

    Division and remainder truncate toward zero (as in C); shifts take a count from 0 to
    :data:`MAX_SHIFT`.

    Parameters
    ----------
    node : asm.nodes.Binary
        The expression (its ``op`` and, for messages, its position).
    a, b : int
        The values of its left and right operands.

    Returns
    -------
    int
        The exact result (the caller checks its range).

    Raises
    ------
    AsmError
        On a division by zero or a shift count out of range.

    Examples
    --------
    >>> at = {"origin": n.SourceLine("-7 / 2", "<doc>", 1), "column": 1}
    >>> node = n.Binary(op="/", left=n.Number(value=-7, **at), right=n.Number(value=2, **at),
    ...                 **at)
    >>> fold_binary(node, -7, 2), fold_binary(node, 7, -2)
    (-3, -3)
    """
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
