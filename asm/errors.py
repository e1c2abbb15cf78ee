"""The one exception the assembler raises for bad input."""

from __future__ import annotations

import unicodedata

#: Longest part of a source line shown under a message (a window around the column).
MAX_SHOWN_LINE = 160
#: Longest message kept (longer ones, e.g. quoting a huge name, are cut with "...").
MAX_MESSAGE = 1000


def _escape_char(ch: str) -> str:
    if ch == "\t":
        return ch
    if ch < " " or ch == "\x7f" or unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Zl", "Zp"):
        code = ord(ch)
        return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 \
            else f"\\U{code:08x}"
    return ch


def escape_text(text: str) -> str:
    """``text`` with control and format characters written as escapes (``\\x1b``).

    Examples
    --------
    >>> from asm.errors import escape_text
    >>> escape_text("ld a\x1b[2J, b")
    'ld a\\\\x1b[2J, b'
    """
    if text.isprintable():
        return text
    return "".join(_escape_char(ch) for ch in text)


def shown_line(text: str, column: int) -> tuple[str, str]:
    """The source line as displayed under a message, and the caret line for ``column``.

    Control characters are escaped and a long line is cut to a window of about
    :data:`MAX_SHOWN_LINE` characters around the column (``...`` marks a cut).
    """
    text = text.rstrip("\r\n")
    col = max(column - 1, 0)
    start = 0
    if len(text) > MAX_SHOWN_LINE:
        start = max(0, min(col - MAX_SHOWN_LINE // 2, len(text) - MAX_SHOWN_LINE))
    window = text[start:start + MAX_SHOWN_LINE]
    before = "".join(_escape_char(ch) for ch in window[:col - start])
    shown = before + "".join(_escape_char(ch) for ch in window[col - start:])
    if start > 0:
        shown, before = "..." + shown, "..." + before
    if start + MAX_SHOWN_LINE < len(text):
        shown += "..."
    prefix = "".join("\t" if ch == "\t" else " " for ch in before)
    return shown, prefix + "^"


def clean_message(message: str) -> str:
    """A message made safe to print: escaped control characters, cut at :data:`MAX_MESSAGE`."""
    message = escape_text(message)
    if len(message) > MAX_MESSAGE:
        message = message[:MAX_MESSAGE - 3] + "..."
    return message


class AsmError(Exception):
    """An error in an assembly source, with its place.

    ``str()`` is ``file:line:column: message``, then the source line, then a caret line.
    The file name and the message have control characters escaped; the source line is shown
    escaped too, and cut to a window around the column when it is long.

    Attributes
    ----------
    file : str
        The source file (``<source>`` for text without a path).
    line, column : int
        1-based position of the error; 0 when the error has no place in the source (e.g. a
        parameter supplied that the program does not declare).
    message : str
        What is wrong and what was expected, without the position.
    source_line : str
        The text of the line, shown under the message with a caret at ``column``.
    context : str
        Where a macro, ``.rept`` or ``.include`` expansion came from ("" at top level).

    Examples
    --------
    >>> import asm
    >>> try:
    ...     asm.assemble("  frob a, b")
    ... except asm.AsmError as exc:
    ...     print(exc)
    <source>:1:3: unknown mnemonic 'frob'
      frob a, b
      ^
    """

    def __init__(self, message: str, *, file: str = "<source>", line: int = 0,
                 column: int = 0, source_line: str = "", context: str = "") -> None:
        self.message = clean_message(str(message))
        self.file = str(file)
        self.line = line
        self.column = column
        self.source_line = source_line
        self.context = context
        super().__init__(str(self))

    def __str__(self) -> str:
        file = clean_message(self.file)
        where = f"{file}:{self.line}:{self.column}" if self.line > 0 else file
        head = f"{where}: {self.message}"
        if self.context:
            head += f" ({self.context})"
        if self.line <= 0 or not self.source_line:
            return head
        text, caret = shown_line(self.source_line, self.column)
        return f"{head}\n{text}\n{caret}"

    def __reduce__(self):  # picklable with its keyword arguments (multiprocessing, pytest-xdist)
        return (_rebuild, (self.message, self.file, self.line, self.column, self.source_line,
                           self.context))


def _rebuild(message, file, line, column, source_line, context):
    return AsmError(message, file=file, line=line, column=column, source_line=source_line,
                    context=context)
