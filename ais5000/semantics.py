"""What each instruction does, in a few lines over named PE-array primitives.

This is the reference semantics, run by the traced executor one instruction at a time with
NumPy over the bit-packed PE rows.  The fast executor (:mod:`ais5000.fast`) implements the
same table in a numba-compiled loop; a property test runs both and compares every state.

Each semantic function takes ``(cpu, f)``: ``cpu`` the :class:`Step` context (state plus
helpers) and ``f`` the decoded fields of the instruction.  It returns a short text of what
it wrote (for the trace) and may set ``cpu.next_pc`` or raise :class:`Stop`.
"""

from __future__ import annotations

import numpy as np

from . import isa
from .state import (REG_A, REG_E, REGISTER_NAMES, S_EDGE, S_FLAG, S_PC, S_SP,
                    MachineState, padding_mask)

ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
U1, U63 = np.uint64(1), np.uint64(63)


class Stop(Exception):
    """The machine stops: ``reason`` is "halt", "sync" or a fault kind with a message."""

    def __init__(self, reason: str, message: str = ""):
        super().__init__(message or reason)
        self.reason = reason
        self.message = message


# --- PE-array primitives --------------------------------------------------------------

def neighbour_left(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every PE reads as ``left``: A of PE c-1; PE 0 reads the edge value."""
    out = a << U1
    out[1:] |= a[:-1] >> U63
    out[0] = (out[0] & ~U1) | np.uint64(edge)
    return out


def neighbour_right(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every PE reads as ``right``: A of PE c+1; PE pes-1 reads the edge value."""
    out = a >> U1
    out[:-1] |= a[1:] << U63
    last, bit = divmod(pes - 1, 64)
    b = np.uint64(1 << bit)
    out[last] = (out[last] & ~b) | (b if edge else np.uint64(0))
    return out


def majority(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    return (x & y) | (x & z) | (y & z)


def truth_table(tt: int, s1: np.ndarray, s2: np.ndarray, s3: np.ndarray) -> np.ndarray:
    """Bit (s1*4 + s2*2 + s3) of the 8-bit truth table, in every PE."""
    out = np.zeros_like(s1)
    for k in range(8):
        if (tt >> k) & 1:
            t1 = s1 if k & 4 else ~s1
            t2 = s2 if k & 2 else ~s2
            t3 = s3 if k & 1 else ~s3
            out |= t1 & t2 & t3
    return out


def boolean2(name: str, s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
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
            raise Stop("address", f"address {addr} out of range 0..{self.s.mem_bits - 1}")
        return addr

    def source(self, code: int, f: dict) -> np.ndarray:
        s = self.s
        if code <= isa.SRC_E:
            return s.regs[code].copy()
        if code == isa.SRC_LEFT:
            return neighbour_left(s.regs[REG_A], int(s.scalars[S_EDGE]), s.pes)
        if code == isa.SRC_RIGHT:
            return neighbour_right(s.regs[REG_A], int(s.scalars[S_EDGE]), s.pes)
        if code == isa.SRC_ZERO:
            return np.zeros(s.words, dtype=np.uint64)
        if code == isa.SRC_ONE:
            return np.full(s.words, ONES, dtype=np.uint64)
        if code == isa.SRC_MEM:
            return s.mem[self.address(f)].copy()
        raise Stop("opcode", f"bad source operand code {code}")

    def write_register(self, reg: int, value: np.ndarray) -> str:
        if not 0 <= reg <= REG_E:
            raise Stop("opcode", f"bad destination register code {reg}")
        self.s.regs[reg] = value
        return f"{REGISTER_NAMES[reg]}:{popcount(value, self.s.pes)}"

    def jump(self, target: int) -> str:
        self.next_pc = target
        return f"pc->{target}"


def popcount(row: np.ndarray, pes: int) -> int:
    return int(np.unpackbits((row & padding_mask(pes)).view(np.uint8)).sum())


# --- the semantics, one function per table entry ----------------------------------------

def load(cpu: Step, f: dict) -> str:
    return cpu.write_register(f["dst"], cpu.source(f["s1"], f))


def store(cpu: Step, f: dict) -> str:
    value = cpu.source(f["s1"], f)
    addr = cpu.address(f)
    enable = cpu.s.regs[REG_E]
    cpu.s.mem[addr] = (cpu.s.mem[addr] & ~enable) | (value & enable)
    return f"M[{addr}]:{popcount(cpu.s.mem[addr], cpu.s.pes)}"


def not_(cpu: Step, f: dict) -> str:
    return cpu.write_register(f["dst"], ~cpu.source(f["s1"], f))


def bool2(cpu: Step, f: dict) -> str:
    name = isa.BY_OPCODE[f["opcode"]].mnemonic
    value = boolean2(name, cpu.source(f["s1"], f), cpu.source(f["s2"], f))
    return cpu.write_register(f["dst"], value)


def lut(cpu: Step, f: dict) -> str:
    value = truth_table(f["tt"], cpu.source(f["s1"], f), cpu.source(f["s2"], f),
                        cpu.source(f["s3"], f))
    return cpu.write_register(f["dst"], value)


def fadd(cpu: Step, f: dict) -> str:
    x, y = cpu.source(f["s1"], f), cpu.source(f["s2"], f)
    c = cpu.s.regs[isa.SRC_C].copy()
    cpu.s.regs[isa.SRC_C] = majority(x, y, c)
    cpu.s.regs[REG_A] = x ^ y ^ c
    return (f"A:{popcount(cpu.s.regs[REG_A], cpu.s.pes)} "
            f"C:{popcount(cpu.s.regs[isa.SRC_C], cpu.s.pes)}")


def gor(cpu: Step, f: dict) -> str:
    flag = int(bool((cpu.s.regs[REG_A] & padding_mask(cpu.s.pes)).any()))
    cpu.s.scalars[S_FLAG] = flag
    return f"F={flag}"


def edge(cpu: Step, f: dict) -> str:
    cpu.s.scalars[S_EDGE] = f["tt"] & 1
    return f"edge={f['tt'] & 1}"


def _set(cpu: Step, rd: int, value: int) -> str:
    cpu.s.ctrl[rd] = np.int64(value)
    return f"r{rd}={int(cpu.s.ctrl[rd])}"


def li(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], f["imm"])


def mov(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]))


def addi(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) + f["imm"])


def add(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) + int(cpu.s.ctrl[f["rc"]]))


def sub(cpu: Step, f: dict) -> str:
    return _set(cpu, f["ra"], int(cpu.s.ctrl[f["rb"]]) - int(cpu.s.ctrl[f["rc"]]))


def jump(cpu: Step, f: dict) -> str:
    return cpu.jump(f["target"])


def branch(cpu: Step, f: dict) -> str:
    x = int(cpu.s.ctrl[f["ra"]])
    y = f["imm"] if f["cmp_imm"] else int(cpu.s.ctrl[f["rb"]])
    op = isa.BY_OPCODE[f["opcode"]].mnemonic
    taken = {"beq": x == y, "bne": x != y, "blt": x < y, "bge": x >= y}[op]
    return cpu.jump(f["target"]) if taken else "not taken"


def branch_flag(cpu: Step, f: dict) -> str:
    flag = int(cpu.s.scalars[S_FLAG])
    want = 1 if isa.BY_OPCODE[f["opcode"]].mnemonic == "bf" else 0
    return cpu.jump(f["target"]) if flag == want else "not taken"


def loop(cpu: Step, f: dict) -> str:
    text = _set(cpu, f["ra"], int(cpu.s.ctrl[f["ra"]]) - 1)
    if cpu.s.ctrl[f["ra"]] != 0:
        text += " " + cpu.jump(f["target"])
    return text


def call(cpu: Step, f: dict) -> str:
    sp = int(cpu.s.scalars[S_SP])
    if sp >= isa.CALL_STACK_DEPTH:
        raise Stop("stack", f"call stack overflow (depth {isa.CALL_STACK_DEPTH})")
    cpu.s.stack[sp] = cpu.s.scalars[S_PC] + 1
    cpu.s.scalars[S_SP] = sp + 1
    return cpu.jump(f["target"])


def ret(cpu: Step, f: dict) -> str:
    sp = int(cpu.s.scalars[S_SP])
    if sp == 0:
        raise Stop("stack", "ret with an empty call stack")
    cpu.s.scalars[S_SP] = sp - 1
    return cpu.jump(int(cpu.s.stack[sp - 1]))


def halt(cpu: Step, f: dict) -> str:
    raise Stop("halt")


def sync(cpu: Step, f: dict) -> str:
    raise Stop("sync")


#: semantics name (from the table) -> function
SEMANTICS = {
    "load": load, "store": store, "not": not_, "bool2": bool2, "lut": lut, "fadd": fadd,
    "gor": gor, "edge": edge, "li": li, "mov": mov, "addi": addi, "add": add, "sub": sub,
    "jump": jump, "branch": branch, "branch_flag": branch_flag, "loop": loop, "call": call,
    "ret": ret, "halt": halt, "sync": sync,
}

__all__ = ["SEMANTICS", "Step", "Stop", "neighbour_left", "neighbour_right", "S_PC"]
