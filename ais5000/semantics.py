"""What each instruction does, in a few lines over named PE-array primitives.

This is the reference semantics, run by the traced executor one instruction at a time with
NumPy over the bit-packed PE rows.  The fast executor (:mod:`ais5000.fast`) implements the
same table in a numba-compiled loop; a property test runs both and compares every state.

Each semantic function takes ``(cpu, f)``: ``cpu`` the :class:`Step` context (state plus
helpers) and ``f`` the decoded fields of the instruction.  It returns a short text of what
it wrote (for the trace) and may set ``cpu.next_pc`` or raise :class:`Stop`.  It is
registered for the mnemonics it implements where it is defined, with ``@semantics(...)``;
its name is the ``semantics`` column of those instructions in the table (a trailing ``_``
aside), which the decorator checks.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import errors, isa
from .primitives import (
    ONES,
    boolean2,
    byte_row,
    group_bytes,
    group_left,
    group_right,
    majority,
    neighbour_left,
    neighbour_right,
    transpose8,
    truth_table,
)
from .state import (
    REG_A,
    REG_C,
    REG_E,
    REGISTER_NAMES,
    S_EDGE,
    S_FLAG,
    S_PC,
    S_SP,
    MachineState,
    padding_mask,
)


class Stop(Exception):
    """The machine stops: ``reason`` is "halt", "sync" or a fault kind with a message."""

    def __init__(self, reason: str, message: str = ""):
        super().__init__(message or reason)
        self.reason = reason
        self.message = message


# --- the step context -------------------------------------------------------------------

class Step:
    """One instruction's view of the machine: operand reads at the start of the cycle."""

    def __init__(self, state: MachineState, program_length: int):
        self.s = state
        self.n = program_length
        self.next_pc = 0

    def address(self, f: dict) -> int:
        addr = f["base"] + (int(self.s.ctrl[f["ix"]]) if f["ix_en"] else 0)
        if not 0 <= addr < self.s.mem_bits:
            raise Stop("address", errors.address_text(addr, self.s.mem_bits))
        return addr

    def source(self, code: int, f: dict) -> np.ndarray:
        s = self.s
        if code <= isa.SRC_E:
            return s.regs[code].copy()
        if code == isa.SRC_LEFT:
            return neighbour_left(s.regs[REG_A], int(s.scalars[S_EDGE]))
        if code == isa.SRC_RIGHT:
            return neighbour_right(s.regs[REG_A], int(s.scalars[S_EDGE]), s.pes)
        if code == isa.SRC_ZERO:
            return np.zeros(s.words, dtype=np.uint64)
        if code == isa.SRC_ONE:
            return np.full(s.words, ONES, dtype=np.uint64)
        if code == isa.SRC_BLEFT:
            return group_left(s.regs[REG_A], int(s.scalars[S_EDGE]), s.pes)
        if code == isa.SRC_BRIGHT:
            return group_right(s.regs[REG_A], int(s.scalars[S_EDGE]), s.pes)
        # isa.operand_problem has refused any other code before the instruction runs
        return s.mem[self.address(f)].copy()

    def group_addresses(self, f: dict) -> np.ndarray:
        """The address every group forms for an ``xmem`` operand; Stop if one is outside."""
        base = f["base"] + (int(self.s.ctrl[f["ix"]]) if f["ix_en"] else 0)
        addrs = base + group_bytes(self.s.regs[f["s2"]], self.s.pes).astype(np.int64)
        bad = np.flatnonzero((addrs < 0) | (addrs >= self.s.mem_bits))
        if bad.size:
            raise Stop("address", errors.address_text(int(addrs[bad[0]]), self.s.mem_bits))
        return addrs

    def write_register(self, reg: int, value: np.ndarray) -> str:
        self.s.regs[reg] = value
        return f"{REGISTER_NAMES[reg]}:{popcount(value, self.s.pes)}"

    def jump(self, target: int) -> str:
        self.next_pc = target
        return f"pc->{target}"


def popcount(row: np.ndarray, pes: int) -> int:
    """The number of PEs whose bit is 1 in a bit-packed row (for the trace)."""
    return int(np.unpackbits((row & padding_mask(pes)).view(np.uint8)).sum())


# --- the semantics, one function per table entry ----------------------------------------

#: mnemonic -> semantic function, filled by :func:`semantics` where each is defined
BY_MNEMONIC: dict[str, Callable[[Step, dict], str]] = {}
#: semantics name (the table's ``semantics`` column) -> function
SEMANTICS: dict[str, Callable[[Step, dict], str]] = {}


def semantics(*mnemonics: str) -> Callable[[Callable[[Step, dict], str]],
                                           Callable[[Step, dict], str]]:
    """Register the decorated function as the semantics of ``mnemonics``.

    Parameters
    ----------
    *mnemonics : str
        Mnemonics of the instruction table; their ``semantics`` column must be the
        function's name (a trailing ``_`` aside).

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.

    Raises
    ------
    ValueError
        For a mnemonic not in the table, registered twice, or whose table entry names
        another function.

    Examples
    --------
    >>> BY_MNEMONIC["and"] is BY_MNEMONIC["xnor"] is bool2
    True
    """
    def register(fn: Callable[[Step, dict], str]) -> Callable[[Step, dict], str]:
        name = fn.__name__.rstrip("_")
        for m in mnemonics:
            spec = isa.BY_MNEMONIC.get(m)
            if spec is None or m in BY_MNEMONIC or spec.semantics != name:
                raise ValueError(f"@semantics({m!r}) on {fn.__name__}: not in the table, "
                                 "registered twice, or the table names another function")
            BY_MNEMONIC[m] = fn
        SEMANTICS[name] = fn
        return fn
    return register


@semantics("ld")
def load(cpu: Step, f: dict) -> str:
    """``ld x, s``: x <- s on every PE (a register, a neighbour, a constant or memory)."""
    return cpu.write_register(f["dst"], cpu.source(f["s1"], f))


@semantics("st")
def store(cpu: Step, f: dict) -> str:
    """``st [addr], s``: memory row addr <- s on every PE where E = 1."""
    value = cpu.source(f["s1"], f)
    addr = cpu.address(f)
    enable = cpu.s.regs[REG_E]
    cpu.s.mem[addr] = (cpu.s.mem[addr] & ~enable) | (value & enable)
    return f"M[{addr}]:{popcount(cpu.s.mem[addr], cpu.s.pes)}"


@semantics("not")
def not_(cpu: Step, f: dict) -> str:
    """``not x, s``: x <- not s on every PE."""
    return cpu.write_register(f["dst"], ~cpu.source(f["s1"], f))


@semantics(*isa.BOOLEAN2)
def bool2(cpu: Step, f: dict) -> str:
    """``and`` ... ``xnor`` ``x, s1, s2``: x <- s1 op s2 on every PE."""
    name = isa.BY_OPCODE[f["opcode"]].mnemonic
    value = boolean2(name, cpu.source(f["s1"], f), cpu.source(f["s2"], f))
    return cpu.write_register(f["dst"], value)


@semantics("lut")
def lut(cpu: Step, f: dict) -> str:
    """``lut x, tt, s1, s2, s3``: x <- bit (s1*4 + s2*2 + s3) of tt on every PE."""
    value = truth_table(f["tt"], cpu.source(f["s1"], f), cpu.source(f["s2"], f),
                        cpu.source(f["s3"], f))
    return cpu.write_register(f["dst"], value)


@semantics("fadd")
def fadd(cpu: Step, f: dict) -> str:
    """``fadd s1, s2``: full adder on every PE, A <- s1 xor s2 xor C, C <- majority."""
    x, y = cpu.source(f["s1"], f), cpu.source(f["s2"], f)
    c = cpu.s.regs[REG_C].copy()
    cpu.s.regs[REG_C] = majority(x, y, c)
    cpu.s.regs[REG_A] = x ^ y ^ c
    return (f"A:{popcount(cpu.s.regs[REG_A], cpu.s.pes)} "
            f"C:{popcount(cpu.s.regs[REG_C], cpu.s.pes)}")


@semantics("gor")
def gor(cpu: Step, f: dict) -> str:
    """``gor``: the controller's flag F <- OR of register A over all PEs."""
    flag = int(bool((cpu.s.regs[REG_A] & padding_mask(cpu.s.pes)).any()))
    cpu.s.scalars[S_FLAG] = flag
    return f"F={flag}"


@semantics("edge")
def edge(cpu: Step, f: dict) -> str:
    """``edge b``: PE 0 reads b as ``left`` and the last PE reads b as ``right``."""
    cpu.s.scalars[S_EDGE] = f["tt"] & 1
    return f"edge={f['tt'] & 1}"


@semantics("badd", "bsub", "badds", "bmin", "bmax", "bcge", "bceq", "bmin3", "bmax3", "bany")
def byte2(cpu: Step, f: dict) -> str:
    """``badd`` ... ``bany`` ``x, s1, s2``: x <- op(s1, s2) on every group's byte."""
    spec = isa.BY_OPCODE[f["opcode"]]
    pes = cpu.s.pes
    zero = np.zeros(pes // isa.GROUP, dtype=np.uint8)
    ins = [group_bytes(cpu.source(f[name], f), pes) if kind == "psrc" else zero
           for kind, name in zip(spec.operand_kinds[1:], spec.operand_fields[1:])]
    ins += [zero] * (3 - len(ins))
    out = np.array([isa.byte_alu(f["opcode"], int(x), int(y), int(z))
                    for x, y, z in zip(*ins)], dtype=np.uint8)
    return cpu.write_register(f["dst"], byte_row(out, cpu.s.words))


@semantics("bli")
def bli(cpu: Step, f: dict) -> str:
    """``bli x, k``: x <- the byte k in every group of 8 PEs."""
    out = np.full(cpu.s.pes // isa.GROUP, f["tt"], dtype=np.uint8)
    return cpu.write_register(f["dst"], byte_row(out, cpu.s.words))


@semantics("ldx")
def ldx(cpu: Step, f: dict) -> str:
    """``ldx x, [addr + i]``: every group's byte of x <- memory[addr + its byte of i]."""
    addrs = cpu.group_addresses(f)
    mem8 = cpu.s.mem.view(np.uint8)
    out = mem8[addrs, np.arange(addrs.size)]
    return cpu.write_register(f["dst"], byte_row(out, cpu.s.words))


@semantics("stx")
def stx(cpu: Step, f: dict) -> str:
    """``stx [addr + i], s``: memory[addr + group's byte of i] <- s, where E = 1."""
    value = group_bytes(cpu.source(f["s1"], f), cpu.s.pes)
    addrs = cpu.group_addresses(f)
    enable = group_bytes(cpu.s.regs[REG_E], cpu.s.pes)
    mem8 = cpu.s.mem.view(np.uint8)
    g = np.arange(addrs.size)
    mem8[addrs, g] = (mem8[addrs, g] & ~enable) | (value & enable)
    return f"M[x]:{addrs.size} groups"


@semantics("tp")
def tp(cpu: Step, f: dict) -> str:
    """``tp [addr], rS``: transpose every group's 8x8 block of rows addr + k*rS, where E = 1."""
    base = cpu.address(f)
    stride = int(cpu.s.ctrl[f["s2"]])
    rows = [base + k * stride for k in range(isa.GROUP)]
    for r in rows:
        if not 0 <= r < cpu.s.mem_bits:
            raise Stop("address", errors.address_text(r, cpu.s.mem_bits))
    pes = cpu.s.pes
    block = np.array([group_bytes(cpu.s.mem[r], pes) for r in rows])
    if len(set(rows)) < len(rows):
        raise Stop("address", errors.transpose_rows_text(stride))
    out = transpose8(block)
    enable = cpu.s.regs[REG_E]
    for k, r in enumerate(rows):
        new = byte_row(out[k], cpu.s.words)
        cpu.s.mem[r] = (cpu.s.mem[r] & ~enable) | (new & enable)
    return f"M[{base}..]:transposed"


def _set(cpu: Step, rd: int, value: int) -> str:
    """Write a controller register, wrapped around to its width."""
    cpu.s.ctrl[rd] = np.int64(isa.wrap(value))
    return f"r{rd}={int(cpu.s.ctrl[rd])}"


@semantics("li")
def li(cpu: Step, f: dict) -> str:
    """``li rd, k``: controller register rd <- k (wrapped to 32 bits)."""
    return _set(cpu, f["ra"], f["imm"])


@semantics("mov")
def mov(cpu: Step, f: dict) -> str:
    """``mov rd, rs``: controller register rd <- rs."""
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]))


@semantics("addi")
def addi(cpu: Step, f: dict) -> str:
    """``addi rd, rs, k``: controller register rd <- rs + k (wrapped to 32 bits)."""
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) + f["imm"])


@semantics("add")
def add(cpu: Step, f: dict) -> str:
    """``add rd, rs, rt``: controller register rd <- rs + rt (wrapped to 32 bits)."""
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) + int(cpu.s.ctrl[f["rc"]]))


@semantics("sub")
def sub(cpu: Step, f: dict) -> str:
    """``sub rd, rs, rt``: controller register rd <- rs - rt (wrapped to 32 bits)."""
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) - int(cpu.s.ctrl[f["rc"]]))


@semantics("b")
def jump(cpu: Step, f: dict) -> str:
    """``b target``: the controller jumps to target; the PE rows are untouched."""
    return cpu.jump(f["target"])


@semantics("beq", "bne", "blt", "bge")
def branch(cpu: Step, f: dict) -> str:
    """``beq``/``bne``/``blt``/``bge`` ``rs, rt|k, target``: jump if the test holds."""
    x = int(cpu.s.ctrl[f["ra"]])
    y = f["imm"] if f["cmp_imm"] else int(cpu.s.ctrl[f["rb"]])
    taken = isa.branch_taken(f["opcode"], x, y, int(cpu.s.scalars[S_FLAG]))
    return cpu.jump(f["target"]) if taken else "not taken"


@semantics("bf", "bnf")
def branch_flag(cpu: Step, f: dict) -> str:
    """``bf``/``bnf`` ``target``: jump if the flag F (set by ``gor``) is 1 / 0."""
    taken = isa.branch_taken(f["opcode"], 0, 0, int(cpu.s.scalars[S_FLAG]))
    return cpu.jump(f["target"]) if taken else "not taken"


@semantics("loop")
def loop(cpu: Step, f: dict) -> str:
    """``loop rd, target``: rd <- rd - 1, then jump to target if rd != 0."""
    text = _set(cpu, f["ra"], int(cpu.s.ctrl[f["ra"]]) - 1)
    if cpu.s.ctrl[f["ra"]] != 0:
        text += " " + cpu.jump(f["target"])
    return text


@semantics("call")
def call(cpu: Step, f: dict) -> str:
    """``call target``: push the next instruction's address and jump there."""
    sp = int(cpu.s.scalars[S_SP])
    if sp >= isa.CALL_STACK_DEPTH:
        raise Stop("stack", errors.stack_overflow_text(isa.CALL_STACK_DEPTH))
    cpu.s.stack[sp] = cpu.s.scalars[S_PC] + 1
    cpu.s.scalars[S_SP] = sp + 1
    return cpu.jump(f["target"])


@semantics("ret")
def ret(cpu: Step, f: dict) -> str:
    """``ret``: pop the return address and jump there."""
    sp = int(cpu.s.scalars[S_SP])
    if sp == 0:
        raise Stop("stack", errors.STACK_UNDERFLOW_TEXT)
    cpu.s.scalars[S_SP] = sp - 1
    return cpu.jump(int(cpu.s.stack[sp - 1]))


@semantics("halt")
def halt(cpu: Step, f: dict) -> str:
    """``halt``: the machine stops (:class:`Stop` with reason ``halt``)."""
    raise Stop("halt")


@semantics("sync")
def sync(cpu: Step, f: dict) -> str:
    """``sync``: pause and hand control to the host (:class:`Stop`, ``sync``)."""
    raise Stop("sync")


_missing = sorted(set(isa.BY_MNEMONIC) - set(BY_MNEMONIC))
assert not _missing, f"instructions without semantics: {_missing}"

__all__ = [
    "BY_MNEMONIC",
    "SEMANTICS",
    "Step",
    "Stop",
    "boolean2",
    "byte_row",
    "group_bytes",
    "group_left",
    "group_right",
    "majority",
    "neighbour_left",
    "neighbour_right",
    "semantics",
    "transpose8",
    "truth_table",
]
