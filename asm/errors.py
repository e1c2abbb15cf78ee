"""The one exception the assembler raises for bad input."""

from __future__ import annotations


class AsmError(Exception):
    """An error in an assembly source, with its place.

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

    ``str()`` is ``file:line:column: message``, then the source line, then a caret line.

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
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.source_line = source_line
        self.context = context
        super().__init__(str(self))

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}:{self.column}" if self.line > 0 else self.file
        head = f"{where}: {self.message}"
        if self.context:
            head += f" ({self.context})"
        if self.line <= 0 or not self.source_line:
            return head
        text = self.source_line.rstrip("\r\n")
        prefix = "".join("\t" if ch == "\t" else " " for ch in text[: max(self.column - 1, 0)])
        return f"{head}\n{text}\n{prefix}^"

    def __reduce__(self):  # picklable with its keyword arguments (multiprocessing, pytest-xdist)
        return (_rebuild, (self.message, self.file, self.line, self.column, self.source_line,
                           self.context))


def _rebuild(message, file, line, column, source_line, context):
    return AsmError(message, file=file, line=line, column=column, source_line=source_line,
                    context=context)
