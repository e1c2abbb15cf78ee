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

ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
U1, U63 = np.uint64(1), np.uint64(63)


class Stop(Exception):
    """The machine stops: ``reason`` is "halt", "sync" or a fault kind with a message."""

    def __init__(self, reason: str, message: str = ""):
        super().__init__(message or reason)
        self.reason = reason
        self.message = message


# --- PE-array primitives --------------------------------------------------------------

def neighbour_left(a: np.ndarray, edge: int) -> np.ndarray:
    """What every PE reads as ``left``: A of PE c-1; PE 0 reads the edge value.

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The value PE 0 reads.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> int(neighbour_left(np.array([0b101], np.uint64), 1)[0])
    11
    """
    out = a << U1
    out[1:] |= a[:-1] >> U63
    out[0] = (out[0] & ~U1) | np.uint64(edge)
    return out


def neighbour_right(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every PE reads as ``right``: A of PE c+1; PE pes-1 reads the edge value.

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The value PE ``pes - 1`` reads.
    pes : int
        The number of PEs.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> int(neighbour_right(np.array([0b101], np.uint64), 1, 8)[0])
    130
    """
    out = a >> U1
    out[:-1] |= a[1:] << U63
    last, bit = divmod(pes - 1, 64)
    b = np.uint64(1 << bit)
    out[last] = (out[last] & ~b) | (b if edge else np.uint64(0))
    return out


def group_left(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every group reads as ``bleft``: the byte of A in group g-1; group 0 reads the
    edge value in every bit (0 or 255).

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The edge bit.
    pes : int
        The number of PEs.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> hex(int(group_left(np.array([0x1234], np.uint64), 1, 64)[0]))
    '0x1234ff'
    """
    out = np.zeros_like(a)
    b, o = a.view(np.uint8), out.view(np.uint8)
    groups = pes // isa.GROUP
    o[1:groups] = b[: groups - 1]
    o[0] = 255 if edge else 0
    return out


def group_right(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every group reads as ``bright``: the byte of A in group g+1; the last group
    reads the edge value in every bit.

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The edge bit.
    pes : int
        The number of PEs.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> hex(int(group_right(np.array([0x1234], np.uint64), 0, 16)[0]))
    '0x12'
    """
    out = np.zeros_like(a)
    b, o = a.view(np.uint8), out.view(np.uint8)
    groups = pes // isa.GROUP
    o[: groups - 1] = b[1:groups]
    o[groups - 1] = 255 if edge else 0
    return out


def group_bytes(row: np.ndarray, pes: int) -> np.ndarray:
    """The byte of every group of a bit-packed row (a copy), group 0 first.

    Examples
    --------
    >>> group_bytes(np.array([0x0201], np.uint64), 16).tolist()
    [1, 2]
    """
    return row.view(np.uint8)[: pes // isa.GROUP].copy()


def byte_row(values: np.ndarray, words: int) -> np.ndarray:
    """A bit-packed row holding ``values`` as the bytes of groups 0, 1, ... (rest 0).

    Examples
    --------
    >>> hex(int(byte_row(np.array([1, 2], np.uint8), 1)[0]))
    '0x201'
    """
    out = np.zeros(words, dtype=np.uint64)
    out.view(np.uint8)[: len(values)] = values
    return out


def transpose8(block: np.ndarray) -> np.ndarray:
    """The 8x8 bit transpose of every group: ``block`` is (8, groups) uint8, row k's bit j
    becomes row j's bit k.

    Examples
    --------
    >>> transpose8(np.array([[1]] + [[0]] * 7, np.uint8)).ravel().tolist()
    [1, 0, 0, 0, 0, 0, 0, 0]
    >>> transpose8(np.array([[2]] + [[0]] * 7, np.uint8)).ravel().tolist()
    [0, 1, 0, 0, 0, 0, 0, 0]
    """
    bits = np.unpackbits(block[:, :, None], axis=2, bitorder="little")  # [k, g, j]
    return np.packbits(bits.transpose(2, 1, 0), axis=2, bitorder="little")[:, :, 0]


def majority(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Bitwise majority of three rows (the carry of a full adder).

    Examples
    --------
    >>> r = lambda v: np.array([v], np.uint64)
    >>> int(majority(r(0b110), r(0b011), r(0b101))[0])
    7
    """
    return (x & y) | (x & z) | (y & z)


def truth_table(tt: int, s1: np.ndarray, s2: np.ndarray, s3: np.ndarray) -> np.ndarray:
    """Bit (s1*4 + s2*2 + s3) of the 8-bit truth table, in every PE.

    Examples
    --------
    >>> r = lambda v: np.array([v], np.uint64)
    >>> int(truth_table(0x80, r(0b11), r(0b01), r(0b11))[0])
    1
    """
    out = np.zeros_like(s1)
    for k in range(8):
        if (tt >> k) & 1:
            t1 = s1 if k & 4 else ~s1
            t2 = s2 if k & 2 else ~s2
            t3 = s3 if k & 1 else ~s3
            out |= t1 & t2 & t3
    return out


def boolean2(name: str, s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
    """The two-input Boolean function ``name`` of :data:`ais5000.isa.BOOLEAN2`, bitwise.

    Examples
    --------
    >>> r = lambda v: np.array([v], np.uint64)
    >>> int(boolean2("andn", r(0b1100), r(0b1010))[0])
    4
    """
    t = isa.BOOLEAN2[name]  # outputs for (s1, s2) = 00 01 10 11
    out = np.zeros_like(s1)
    for k, (a, b) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
        if t[k]:
            out |= (s1 if a else ~s1) & (s2 if b else ~s2)
    return out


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
    return cpu.write_register(f["dst"], cpu.source(f["s1"], f))


@semantics("st")
def store(cpu: Step, f: dict) -> str:
    value = cpu.source(f["s1"], f)
    addr = cpu.address(f)
    enable = cpu.s.regs[REG_E]
    cpu.s.mem[addr] = (cpu.s.mem[addr] & ~enable) | (value & enable)
    return f"M[{addr}]:{popcount(cpu.s.mem[addr], cpu.s.pes)}"


@semantics("not")
def not_(cpu: Step, f: dict) -> str:
    return cpu.write_register(f["dst"], ~cpu.source(f["s1"], f))


@semantics(*isa.BOOLEAN2)
def bool2(cpu: Step, f: dict) -> str:
    name = isa.BY_OPCODE[f["opcode"]].mnemonic
    value = boolean2(name, cpu.source(f["s1"], f), cpu.source(f["s2"], f))
    return cpu.write_register(f["dst"], value)


@semantics("lut")
def lut(cpu: Step, f: dict) -> str:
    value = truth_table(f["tt"], cpu.source(f["s1"], f), cpu.source(f["s2"], f),
                        cpu.source(f["s3"], f))
    return cpu.write_register(f["dst"], value)


@semantics("fadd")
def fadd(cpu: Step, f: dict) -> str:
    x, y = cpu.source(f["s1"], f), cpu.source(f["s2"], f)
    c = cpu.s.regs[REG_C].copy()
    cpu.s.regs[REG_C] = majority(x, y, c)
    cpu.s.regs[REG_A] = x ^ y ^ c
    return (f"A:{popcount(cpu.s.regs[REG_A], cpu.s.pes)} "
            f"C:{popcount(cpu.s.regs[REG_C], cpu.s.pes)}")


@semantics("gor")
def gor(cpu: Step, f: dict) -> str:
    flag = int(bool((cpu.s.regs[REG_A] & padding_mask(cpu.s.pes)).any()))
    cpu.s.scalars[S_FLAG] = flag
    return f"F={flag}"


@semantics("edge")
def edge(cpu: Step, f: dict) -> str:
    cpu.s.scalars[S_EDGE] = f["tt"] & 1
    return f"edge={f['tt'] & 1}"


@semantics("badd", "bsub", "badds", "bmin", "bmax", "bcge", "bceq", "bmin3", "bmax3", "bany")
def byte2(cpu: Step, f: dict) -> str:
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
    out = np.full(cpu.s.pes // isa.GROUP, f["tt"], dtype=np.uint8)
    return cpu.write_register(f["dst"], byte_row(out, cpu.s.words))


@semantics("ldx")
def ldx(cpu: Step, f: dict) -> str:
    addrs = cpu.group_addresses(f)
    mem8 = cpu.s.mem.view(np.uint8)
    out = mem8[addrs, np.arange(addrs.size)]
    return cpu.write_register(f["dst"], byte_row(out, cpu.s.words))


@semantics("stx")
def stx(cpu: Step, f: dict) -> str:
    value = group_bytes(cpu.source(f["s1"], f), cpu.s.pes)
    addrs = cpu.group_addresses(f)
    enable = group_bytes(cpu.s.regs[REG_E], cpu.s.pes)
    mem8 = cpu.s.mem.view(np.uint8)
    g = np.arange(addrs.size)
    mem8[addrs, g] = (mem8[addrs, g] & ~enable) | (value & enable)
    return f"M[x]:{addrs.size} groups"


@semantics("tp")
def tp(cpu: Step, f: dict) -> str:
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
    return _set(cpu, f["ra"], f["imm"])


@semantics("mov")
def mov(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]))


@semantics("addi")
def addi(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) + f["imm"])


@semantics("add")
def add(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) + int(cpu.s.ctrl[f["rc"]]))


@semantics("sub")
def sub(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) - int(cpu.s.ctrl[f["rc"]]))


@semantics("b")
def jump(cpu: Step, f: dict) -> str:
    return cpu.jump(f["target"])


@semantics("beq", "bne", "blt", "bge")
def branch(cpu: Step, f: dict) -> str:
    x = int(cpu.s.ctrl[f["ra"]])
    y = f["imm"] if f["cmp_imm"] else int(cpu.s.ctrl[f["rb"]])
    taken = isa.branch_taken(f["opcode"], x, y, int(cpu.s.scalars[S_FLAG]))
    return cpu.jump(f["target"]) if taken else "not taken"


@semantics("bf", "bnf")
def branch_flag(cpu: Step, f: dict) -> str:
    taken = isa.branch_taken(f["opcode"], 0, 0, int(cpu.s.scalars[S_FLAG]))
    return cpu.jump(f["target"]) if taken else "not taken"


@semantics("loop")
def loop(cpu: Step, f: dict) -> str:
    text = _set(cpu, f["ra"], int(cpu.s.ctrl[f["ra"]]) - 1)
    if cpu.s.ctrl[f["ra"]] != 0:
        text += " " + cpu.jump(f["target"])
    return text


@semantics("call")
def call(cpu: Step, f: dict) -> str:
    sp = int(cpu.s.scalars[S_SP])
    if sp >= isa.CALL_STACK_DEPTH:
        raise Stop("stack", errors.stack_overflow_text(isa.CALL_STACK_DEPTH))
    cpu.s.stack[sp] = cpu.s.scalars[S_PC] + 1
    cpu.s.scalars[S_SP] = sp + 1
    return cpu.jump(f["target"])


@semantics("ret")
def ret(cpu: Step, f: dict) -> str:
    sp = int(cpu.s.scalars[S_SP])
    if sp == 0:
        raise Stop("stack", errors.STACK_UNDERFLOW_TEXT)
    cpu.s.scalars[S_SP] = sp - 1
    return cpu.jump(int(cpu.s.stack[sp - 1]))


@semantics("halt")
def halt(cpu: Step, f: dict) -> str:
    raise Stop("halt")


@semantics("sync")
def sync(cpu: Step, f: dict) -> str:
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
