"""Machine state: one plain object holding everything the AIS-5000 model remembers.

PE memory and PE registers are bit-packed: PE ``c`` is bit ``c % 64`` of word ``c // 64``
of a row of ``words = ceil(pes / 64)`` uint64 words.  Bits past the last PE (padding) have
no meaning: they are masked out whenever the state is read, compared or saved.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import isa

#: Version of the ``.npz`` state format written by :meth:`MachineState.save`.
STATE_FORMAT_VERSION = 1

REGISTER_NAMES = ("A", "B", "C", "D", "E")
REG_A, REG_B, REG_C, REG_D, REG_E = range(5)

# Scalar slots of the controller, shared by both executors.
S_PC, S_FLAG, S_EDGE, S_SP, S_CYCLES, S_INSTRUCTIONS = range(6)
N_SCALARS = 6

MIN_PES, MAX_PES = 8, 8192

# Rows of the bank after PE memory, relative to mem_bits: the registers A..E, then the rows
# the fast executor uses for neighbour reads and constants.
ROW_A, ROW_LEFT, ROW_RIGHT, ROW_ZERO, ROW_ONES = 0, 5, 6, 7, 8
BANK_EXTRA_ROWS = 9


def words_for(pes: int) -> int:
    return (pes + 63) // 64


def padding_mask(pes: int) -> np.ndarray:
    """A row with ones exactly at the bits that are real PEs."""
    mask = np.full(words_for(pes), np.uint64(0xFFFFFFFFFFFFFFFF), dtype=np.uint64)
    rem = pes % 64
    if rem:
        mask[-1] = np.uint64((1 << rem) - 1)
    return mask


def pack_plane(bits: np.ndarray, pes: int) -> np.ndarray:
    """Pack a (rows, width) bool array into (rows, words) uint64; width <= pes."""
    rows, width = bits.shape
    padded = np.zeros((rows, words_for(pes) * 64), dtype=bool)
    padded[:, :width] = bits
    packed = np.packbits(padded.reshape(rows, -1, 64), axis=2, bitorder="little")
    return packed.view("<u8").reshape(rows, -1).astype(np.uint64)


def unpack_plane(words: np.ndarray, width: int) -> np.ndarray:
    """Unpack (rows, words) uint64 into a (rows, width) bool array."""
    words = np.ascontiguousarray(words, dtype="<u8")
    rows = words.shape[0]
    as_bytes = words.view(np.uint8).reshape(rows, -1)
    bits = np.unpackbits(as_bytes, axis=1, bitorder="little")
    return bits[:, :width].astype(bool)


@dataclass
class Difference:
    """Where two machine states first differ."""

    what: str  # "memory", "register A", "controller r3", "pc", ...
    address: int | None = None
    pe: int | None = None
    left: int | None = None
    right: int | None = None

    def __str__(self) -> str:
        where = self.what
        if self.address is not None:
            where += f" at address {self.address}"
        if self.pe is not None:
            where += f" in PE {self.pe}"
        return f"{where}: {self.left} != {self.right}"


class MachineState:
    """All the state of the model: PE memory and registers, the controller, the counters."""

    def __init__(self, pes: int = 1024, mem_bits: int = 32768):
        if not isinstance(pes, (int, np.integer)) or pes % 8 or not MIN_PES <= pes <= MAX_PES:
            raise ValueError(f"pes must be a multiple of 8 from {MIN_PES} to {MAX_PES}, not {pes}")
        if not isinstance(mem_bits, (int, np.integer)) or not 1 <= mem_bits <= 1 << 23:
            raise ValueError(f"mem_bits must be from 1 to {1 << 23}, not {mem_bits}")
        self.pes = int(pes)
        self.mem_bits = int(mem_bits)
        self.words = words_for(self.pes)
        self._set_bank(np.zeros((self.mem_bits + BANK_EXTRA_ROWS, self.words), dtype=np.uint64))
        self.ctrl = np.zeros(isa.CONTROLLER_REGISTERS, dtype=np.int64)
        self.stack = np.zeros(isa.CALL_STACK_DEPTH, dtype=np.int64)
        self.scalars = np.zeros(N_SCALARS, dtype=np.int64)
        self.io_cycles = 0
        self.halted = False
        self.reset_registers()

    def _set_bank(self, bank: np.ndarray) -> None:
        # One array holds PE memory, the PE registers and the executors' scratch rows, so
        # that the fast executor names every operand by a row number (no array views).
        self.bank = bank
        self.mem = bank[: self.mem_bits]
        self.regs = bank[self.mem_bits: self.mem_bits + 5]
        bank[self.mem_bits + ROW_ONES - ROW_A] = np.uint64(0xFFFFFFFFFFFFFFFF)
        bank[self.mem_bits + ROW_ZERO - ROW_A] = 0

    # --- reset ---------------------------------------------------------------------
    def reset_registers(self) -> None:
        """PE registers to their reset values (E = 1, others 0) and the controller to 0."""
        self.regs[:] = 0
        self.regs[REG_E] = padding_mask(self.pes)
        self.ctrl[:] = 0
        self.stack[:] = 0
        pc_cycles = self.scalars[[S_CYCLES, S_INSTRUCTIONS]].copy()
        self.scalars[:] = 0
        self.scalars[[S_CYCLES, S_INSTRUCTIONS]] = pc_cycles
        self.halted = False

    # --- scalar views --------------------------------------------------------------
    pc = property(lambda s: int(s.scalars[S_PC]))
    flag = property(lambda s: int(s.scalars[S_FLAG]))
    edge = property(lambda s: int(s.scalars[S_EDGE]))
    cycles = property(lambda s: int(s.scalars[S_CYCLES]))
    instructions = property(lambda s: int(s.scalars[S_INSTRUCTIONS]))

    # --- copy, compare, save, load -------------------------------------------------
    def copy(self) -> "MachineState":
        other = MachineState.__new__(MachineState)
        other.pes, other.mem_bits, other.words = self.pes, self.mem_bits, self.words
        other._set_bank(self.bank.copy())
        other.ctrl = self.ctrl.copy()
        other.stack = self.stack.copy()
        other.scalars = self.scalars.copy()
        other.io_cycles = self.io_cycles
        other.halted = self.halted
        return other

    def first_difference(self, other: "MachineState") -> Difference | None:
        """The first place where two states differ (memory by address then PE), or None."""
        if (self.pes, self.mem_bits) != (other.pes, other.mem_bits):
            return Difference("shape", left=self.pes, right=other.pes)
        mask = padding_mask(self.pes)
        for name, a, b in (("memory", self.mem, other.mem),):
            diff = (a ^ b) & mask
            rows = np.flatnonzero(diff.any(axis=1))
            if rows.size:
                r = int(rows[0])
                pe = _first_bit(diff[r])
                return Difference(name, address=r, pe=pe, left=_bit(a[r], pe), right=_bit(b[r], pe))
        for k, regname in enumerate(REGISTER_NAMES):
            diff = (self.regs[k] ^ other.regs[k]) & mask
            if diff.any():
                pe = _first_bit(diff)
                return Difference(f"register {regname}", pe=pe, left=_bit(self.regs[k], pe),
                                  right=_bit(other.regs[k], pe))
        for k in range(isa.CONTROLLER_REGISTERS):
            if self.ctrl[k] != other.ctrl[k]:
                return Difference(f"controller r{k}", left=int(self.ctrl[k]), right=int(other.ctrl[k]))
        names = ("pc", "flag F", "edge", "stack pointer", "cycles", "instructions")
        for k, n in enumerate(names):
            if self.scalars[k] != other.scalars[k]:
                return Difference(n, left=int(self.scalars[k]), right=int(other.scalars[k]))
        sp = int(self.scalars[S_SP])
        for k in range(sp):
            if self.stack[k] != other.stack[k]:
                return Difference(f"call stack entry {k}", left=int(self.stack[k]),
                                  right=int(other.stack[k]))
        if self.io_cycles != other.io_cycles:
            return Difference("io cycles", left=self.io_cycles, right=other.io_cycles)
        return None

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MachineState) and self.first_difference(other) is None

    def save(self, path: str | Path) -> None:
        """Save to ``.npz`` (format version :data:`STATE_FORMAT_VERSION`), atomically."""
        import io
        import os
        import tempfile

        mask = padding_mask(self.pes)
        buf = io.BytesIO()
        np.savez_compressed(buf, format_version=np.int64(STATE_FORMAT_VERSION),
                            pes=np.int64(self.pes), mem_bits=np.int64(self.mem_bits),
                            mem=self.mem & mask, regs=self.regs & mask, ctrl=self.ctrl,
                            stack=self.stack, scalars=self.scalars,
                            io_cycles=np.int64(self.io_cycles), halted=np.bool_(self.halted))
        path = Path(path)
        fd, tmp = tempfile.mkstemp(dir=path.parent or ".", prefix="." + path.name, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(buf.getvalue())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: str | Path) -> "MachineState":
        with np.load(path, allow_pickle=False) as z:
            version = int(z["format_version"]) if "format_version" in z else None
            if version != STATE_FORMAT_VERSION:
                raise ValueError(f"{path}: machine state format version {version} is not "
                                 f"supported (this build reads {STATE_FORMAT_VERSION})")
            state = cls(int(z["pes"]), int(z["mem_bits"]))
            state.mem[:] = z["mem"]
            state.regs[:] = z["regs"]
            state.ctrl[:] = z["ctrl"]
            state.stack[:] = z["stack"]
            state.scalars[:] = z["scalars"]
            state.io_cycles = int(z["io_cycles"])
            state.halted = bool(z["halted"])
        return state


def _first_bit(row: np.ndarray) -> int:
    w = int(np.flatnonzero(row)[0])
    v = int(row[w])
    return w * 64 + ((v & -v).bit_length() - 1)


def _bit(row: np.ndarray, pe: int) -> int:
    return (int(row[pe // 64]) >> (pe % 64)) & 1
