"""Positioned syntax-tree nodes and the source lines they come from.

Every node knows the :class:`SourceLine` it was parsed from and its column in the
*original* text of that line, so errors inside macro, ``.rept`` and ``.include``
expansions point at what the programmer wrote.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True, eq=False)
class SourceLine:
    """One line handed to the parser.

    ``text`` is what is parsed.  A line made by macro or ``.rept`` substitution has a
    ``parent`` (the line as written) and ``segments``, the replaced regions as 0-based
    ``(new_start, new_end, old_start, old_end)``, which map its columns back to the parent.
    """

    text: str
    file: str
    line: int
    parent: SourceLine | None = None
    segments: tuple[tuple[int, int, int, int], ...] = ()
    context: str = ""

    @property
    def shown(self) -> str:
        """The text as the programmer wrote it (the root of the substitution chain)."""
        line = self
        while line.parent is not None:
            line = line.parent
        return line.text

    def original_column(self, column: int) -> int:
        """Map a 1-based column of ``text`` to a 1-based column of :attr:`shown`."""
        col = column - 1
        mapped = col
        for new_start, new_end, old_start, old_end in self.segments:
            if col < new_start:
                break
            if col < new_end:
                mapped = old_start
                break
            mapped = col + (old_end - new_end)
        if self.parent is None:
            return mapped + 1
        return self.parent.original_column(mapped + 1)


@dataclass(kw_only=True, eq=False)
class Node:
    """Base of all nodes: the source line and the (original) 1-based column."""

    origin: SourceLine = field(repr=False)
    column: int
    #: 0-based index of the line in the chunk it was parsed from
    index: int = field(default=-1, repr=False)

    @property
    def file(self) -> str:
        """The file of the source line."""
        return self.origin.file

    @property
    def line(self) -> int:
        """The 1-based line number in that file."""
        return self.origin.line


# --- expressions --------------------------------------------------------------------


@dataclass(kw_only=True, eq=False)
class Number(Node):
    """An integer literal in an expression: ``42``, ``0x2A``, ``0b101010``."""

    value: int


@dataclass(kw_only=True, eq=False)
class Name(Node):
    """A name in an expression or operand: a constant, label, parameter or register."""

    name: str


@dataclass(kw_only=True, eq=False)
class Unary(Node):
    """A unary expression: ``-x``, ``+x`` or ``~x``."""

    op: str  # "-", "+", "~"
    operand: Node


@dataclass(kw_only=True, eq=False)
class Binary(Node):
    """A binary expression ``left op right`` (``+ - * / % << >> & |``)."""

    op: str  # "+ - * / % << >> & |"
    left: Node
    right: Node


# --- operands -------------------------------------------------------------------------


@dataclass(kw_only=True, eq=False)
class Memory(Node):
    """``[expr]``; the expression may hold one controller register added to the rest."""

    expr: Node


# --- statements -----------------------------------------------------------------------


@dataclass(kw_only=True, eq=False)
class Label(Node):
    """A label definition at the start of a line: ``name:``."""

    name: str


@dataclass(kw_only=True, eq=False)
class Instruction(Node):
    """An instruction or a macro call: ``mnemonic operand, operand ...``."""

    mnemonic: str
    operands: list
    #: 0-based index in ``origin.text`` just after the mnemonic (macro arguments start here)
    rest: int = 0


@dataclass(kw_only=True, eq=False)
class Equ(Node):
    """A constant definition: ``.equ NAME, expr``."""

    name: Name
    value: Node


@dataclass(kw_only=True, eq=False)
class Param(Node):
    """A program parameter: ``.param NAME`` or ``.param NAME, default``."""

    name: Name
    default: Node | None


@dataclass(kw_only=True, eq=False)
class PlaneDecl(Node):
    """A plane declaration: ``.plane NAME, rows`` or ``.plane NAME, rows, bits``."""

    name: Name
    rows: Node
    bits: Node | None


@dataclass(kw_only=True, eq=False)
class Mark(Node):
    """``.input NAME`` or ``.output NAME``."""

    kind: str
    name: Name


@dataclass(kw_only=True, eq=False)
class Include(Node):
    """An include directive: ``.include "file"``."""

    path: str


@dataclass(kw_only=True, eq=False)
class MacroStart(Node):
    """The start of a macro definition: ``.macro NAME param, param ...``."""

    name: Name
    params: list[Name]


@dataclass(kw_only=True, eq=False)
class MacroEnd(Node):
    """The end of a macro definition: ``.endm``."""


@dataclass(kw_only=True, eq=False)
class Rept(Node):
    """The start of a repeated block: ``.rept count`` or ``.rept count, counter``."""

    count: Node
    counter: Name | None


@dataclass(kw_only=True, eq=False)
class ReptEnd(Node):
    """The end of a repeated block: ``.endr``."""


@dataclass(kw_only=True, eq=False)
class Word(Node):
    """A raw instruction word: ``.word expr``."""

    value: Node


@dataclass(eq=False)
class Line:
    """One non-empty source line: an optional label and an optional statement.

    ``index`` is the 0-based position of the line in the chunk that was parsed.
    """

    index: int
    label: Label | None
    statement: Node | None
