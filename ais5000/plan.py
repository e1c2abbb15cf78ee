"""The fast executor's plan: the decoded program plus, per instruction, the bank rows of its
operands, its cycles and what the kernel needs to run it (re-exported by :mod:`ais5000.fast`).
"""

from __future__ import annotations

import numpy as np

from . import isa
from .state import (
    REG_A,
    REG_C,
    ROW_A,
    ROW_BLEFT,
    ROW_BRIGHT,
    ROW_LEFT,
    ROW_ONES,
    ROW_RIGHT,
    ROW_ZERO,
)

C_OP, C_DST, C_S1, C_S2, C_S3, C_TT = range(6)
assert isa.DECODED_COLUMNS[:6] == ("opcode", "dst", "s1", "s2", "s3", "tt")

__all__ = ["LUT_KINDS", "PLAN_COLUMNS", "cost_table", "plan"]


def cost_table() -> np.ndarray:
    """Cycles of each opcode (0 for opcodes not in the table), indexed by opcode.

    Returns
    -------
    np.ndarray
        int64, 256 entries.

    Examples
    --------
    >>> int(cost_table()[isa.OP_AND])
    1
    """
    costs = np.zeros(256, dtype=np.int64)
    for ins in isa.INSTRUCTIONS:
        costs[ins.opcode] = ins.cycles
    return costs


# Extra columns of the executor's plan, after the decoded fields: bank rows of the operands
# (memory operands, -1, are resolved per instruction), which neighbour rows to compute,
# whether the instruction addresses memory, the short loop of a lut, whether the result is
# computed in place, and whether an operand code is bad (an opcode fault).
# P_COST is the instruction's cycles on the machine (isa.instruction_cycles).
P_X, P_Y, P_Z, P_D, P_NBR, P_MEM, P_LUTK, P_INPLACE, P_BAD, P_COST = range(
    len(isa.DECODED_COLUMNS), len(isa.DECODED_COLUMNS) + 10)
PLAN_COLUMNS = len(isa.DECODED_COLUMNS) + 10
#: Instructions whose result may be computed in place when its row is the first operand's
#: (operands of the symmetric ones are reordered so that it is).
_IN_PLACE = {"and", "or", "xor", "not", "lut"}
_SYMMETRIC = {"and", "or", "xor", "lut"}
# Truth tables the kernel has a short loop for (any other table takes the general loop).
LUT_GENERAL, LUT_AND3, LUT_OR3, LUT_XOR3, LUT_MAJORITY = range(5)
LUT_KINDS = {0x80: LUT_AND3, 0xFE: LUT_OR3, 0x96: LUT_XOR3, 0xE8: LUT_MAJORITY}


def _source_rows(mem_bits: int) -> dict[int, int]:
    """Bank row of each source operand code (memory: -1, resolved per instruction)."""
    rows = {isa.SOURCE_CODES[r]: mem_bits + ROW_A + k for k, r in enumerate(isa.PE_REGISTERS)}
    rows.update({isa.SRC_LEFT: mem_bits + ROW_LEFT, isa.SRC_RIGHT: mem_bits + ROW_RIGHT,
                 isa.SRC_ZERO: mem_bits + ROW_ZERO, isa.SRC_ONE: mem_bits + ROW_ONES,
                 isa.SRC_MEM: -1, isa.SRC_BLEFT: mem_bits + ROW_BLEFT,
                 isa.SRC_BRIGHT: mem_bits + ROW_BRIGHT})
    return rows


def plan(decoded: np.ndarray, mem_bits: int, subsections: int = 1) -> np.ndarray:
    """The decoded program plus the columns the kernel needs, resolved for ``mem_bits``.

    Parameters
    ----------
    decoded : np.ndarray
        :attr:`ais5000.Program.decoded`.
    mem_bits : int
        PE memory size of the machine that runs it.
    subsections : int
        Subsections of that machine (the cycles of each instruction depend on it).

    Returns
    -------
    np.ndarray
        int64, one row per instruction, :data:`PLAN_COLUMNS` columns.

    Examples
    --------
    >>> row = plan(np.array([[isa.OP_LD, 1, 0] + [0] * 12]), 16)[0]
    >>> int(row[P_D]), int(row[P_X])
    (17, 16)
    """
    n = decoded.shape[0]
    out = np.zeros((n, PLAN_COLUMNS), dtype=np.int64)
    out[:, : decoded.shape[1]] = decoded
    row_of = _source_rows(mem_bits)
    for pc in range(n):
        spec = isa.BY_OPCODE[int(decoded[pc, C_OP])]
        fields = dict(zip(isa.DECODED_COLUMNS, (int(v) for v in decoded[pc])))
        out[pc, P_COST] = isa.instruction_cycles(spec.opcode, isa.reads_neighbour(fields)
                                                 if isa.operand_problem(fields) is None
                                                 else False, subsections)
        if spec.format != "controller":
            _plan_array(out[pc], spec, row_of, mem_bits)
    return out


def _plan_array(row: np.ndarray, spec: isa.Instruction, row_of: dict[int, int],
                mem_bits: int) -> None:
    fields = dict(zip(isa.DECODED_COLUMNS, (int(v) for v in row)))
    if isa.operand_problem(fields) is not None:
        row[P_BAD] = 1
        return
    codes = [int(row[c]) for c in (C_S1, C_S2, C_S3)]
    kinds = dict(zip(spec.operand_fields, spec.operand_kinds))
    used = [kinds.get(name) == "psrc" for name in ("s1", "s2", "s3")]
    for col, code, u in zip((P_X, P_Y, P_Z), codes, used):
        row[col] = row_of[code] if u else mem_bits + ROW_ZERO
    row[P_NBR] = sum(bit * int(any(u and c == src for c, u in zip(codes, used)))
                     for bit, src in ((1, isa.SRC_LEFT), (2, isa.SRC_RIGHT),
                                      (4, isa.SRC_BLEFT), (8, isa.SRC_BRIGHT)))
    name = spec.mnemonic
    row[P_MEM] = int(name in ("st", "tp")
                     or any(u and c == isa.SRC_MEM for c, u in zip(codes, used)))
    if name == "lut":
        row[P_LUTK] = LUT_KINDS.get(int(row[C_TT]), LUT_GENERAL)
    row[P_D] = mem_bits + ROW_A + int(row[C_DST]) if "dst" in kinds else -1
    # In place: a loop that reads and writes the same row through the same index stays
    # vectorised, and saves the trip through tmp.
    if name == "st":
        row[P_INPLACE] = 1
    elif name == "fadd":
        # A and C are written where they are read only if neither operand is A or C
        a_c = {mem_bits + ROW_A + REG_A, mem_bits + ROW_A + REG_C}
        row[P_INPLACE] = int(not {int(row[P_X]), int(row[P_Y])} & a_c)
    elif name in _IN_PLACE and (name != "lut" or row[P_LUTK] != LUT_GENERAL):
        d = int(row[P_D])
        rows = [int(row[P_X]), int(row[P_Y]), int(row[P_Z])]
        width = 3 if name == "lut" else 1 if name == "not" else 2
        if name in _SYMMETRIC and d in rows[:width] and rows[0] != d:
            k = rows.index(d)
            rows[0], rows[k] = rows[k], rows[0]
            row[P_X], row[P_Y], row[P_Z] = rows
        row[P_INPLACE] = int(rows[0] == d)
