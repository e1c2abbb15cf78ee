"""Encoding one operand of an instruction by its kind in the instruction table.

One method per operand kind (``kind_preg``, ``kind_psrc``, ``kind_mem``, ...); an instruction
added to :mod:`ais5000.isa` with existing kinds needs no code here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ais5000 import isa

from . import nodes as n
from .errors import AsmError
from .source_text import KIND_PHRASES, error_at, register_name

if TYPE_CHECKING:
    from .passes import Assembler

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


