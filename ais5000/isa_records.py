"""The two record types of the instruction table: a bit field and an instruction.

:mod:`ais5000.isa` builds its table from them and re-exports both
(``isa.Field``, ``isa.Instruction``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Field:
    """One bit field of the instruction word: bits ``hi`` down to ``lo``, maybe signed.

    Parameters
    ----------
    name : str
        The field's name (``opcode``, ``dst``, ``base``, ``imm``, ...).
    hi, lo : int
        The highest and lowest bit of the field in the 64-bit word.
    signed : bool
        Whether the field holds a two's-complement value.

    Examples
    --------
    >>> f = Field("imm", 23, 0, signed=True)
    >>> f.width, f.min, f.max
    (24, -8388608, 8388607)
    """

    name: str
    hi: int
    lo: int
    signed: bool = False

    @property
    def width(self) -> int:
        """The number of bits of the field."""
        return self.hi - self.lo + 1

    @property
    def min(self) -> int:
        """The smallest value the field holds."""
        return -(1 << (self.width - 1)) if self.signed else 0

    @property
    def max(self) -> int:
        """The largest value the field holds."""
        return (1 << (self.width - 1)) - 1 if self.signed else (1 << self.width) - 1


@dataclass(frozen=True)
class Instruction:
    """One row of the instruction table: how an instruction is written, encoded and costed.

    Parameters
    ----------
    mnemonic : str
        The assembly name (``ld``, ``fadd``, ``loop``, ...).
    opcode : int
        The value of the opcode field (bits 63..56).
    format : str
        The encoding format: ``array``, ``byte`` or ``controller``.
    operands : tuple of str
        The operands in source order, each ``"kind:field"`` (see :data:`ais5000.isa.OPERAND_KINDS`).
    cycles : int
        The cycles the instruction takes.
    semantics : str
        The name of its function in :mod:`ais5000.semantics`.
    summary : str
        A one-line description (for ``docs/isa.md``).

    Examples
    --------
    >>> from ais5000.isa import BY_MNEMONIC
    >>> spec = BY_MNEMONIC["fadd"]
    >>> spec.unit, spec.operand_kinds, spec.operand_fields
    ('array', ('psrc', 'psrc'), ('s1', 's2'))
    """

    mnemonic: str
    opcode: int
    format: str
    operands: tuple[str, ...]
    cycles: int
    semantics: str
    summary: str

    @property
    def unit(self) -> str:
        """The unit that executes it: ``controller`` or ``array`` (byte mode included)."""
        return "controller" if self.format == "controller" else "array"

    @property
    def operand_kinds(self) -> tuple[str, ...]:
        """The kind of each operand (``preg``, ``psrc``, ``mem``, ...)."""
        return tuple(op.split(":")[0] for op in self.operands)

    @property
    def operand_fields(self) -> tuple[str, ...]:
        """The encoding field each operand fills (``""`` for a memory operand)."""
        return tuple(op.split(":")[1] if ":" in op else "" for op in self.operands)


__all__ = ["Field", "Instruction"]
