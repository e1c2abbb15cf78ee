"""The fast executor: a numba-compiled interpreter over the bit-packed PE rows.

It implements exactly the semantics of :mod:`ais5000.semantics` (the reference), dispatching
on the opcodes of the instruction table; a property test runs both executors on random
programs and compares every state.  The loop runs over instructions; within an instruction
it runs over the ``ceil(pes / 64)`` words of a PE row.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import isa
from .isa import (OP_ADD, OP_ADDI, OP_AND, OP_ANDN, OP_B, OP_BEQ, OP_BF, OP_BGE, OP_BLT,
                  OP_BNE, OP_BNF, OP_CALL, OP_EDGE, OP_FADD, OP_GOR, OP_HALT, OP_LD, OP_LI,
                  OP_LOOP, OP_LUT, OP_MOV, OP_NAND, OP_NOR, OP_NOT, OP_OR, OP_ORN, OP_RET,
                  OP_ST, OP_SUB, OP_SYNC, OP_XNOR, OP_XOR)

# Stop codes shared with ais5000.machine
STOP_HALT, STOP_SYNC, STOP_BUDGET, STOP_ADDRESS, STOP_PC, STOP_STACK_OVER, STOP_STACK_UNDER, \
    STOP_OPCODE = range(8)

ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
ZERO = np.uint64(0)
ONE = np.uint64(1)
SH63 = np.uint64(63)

C_OP, C_DST, C_S1, C_S2, C_S3, C_TT, C_IXEN, C_IX, C_BASE, C_RA, C_RB, C_RC, C_CMPIMM, \
    C_TARGET, C_IMM = range(len(isa.DECODED_COLUMNS))
assert isa.DECODED_COLUMNS[C_IMM] == "imm" and isa.DECODED_COLUMNS[C_TARGET] == "target"

STACK_DEPTH = isa.CALL_STACK_DEPTH
# The kernel tells array from controller instructions by opcode: the table lists the
# array instructions first, ending with edge.
assert all((i.opcode <= OP_EDGE) == (i.format == "array") for i in isa.INSTRUCTIONS)


def cost_table() -> np.ndarray:
    costs = np.zeros(256, dtype=np.int64)
    for ins in isa.INSTRUCTIONS:
        costs[ins.opcode] = ins.cycles
    return costs


# Extra columns of the executor's plan, after the decoded fields: bank rows of the operands
# (memory operands, -1, are resolved per instruction), which neighbour rows to compute, and
# whether the instruction addresses memory.
P_X, P_Y, P_Z, P_D, P_NBR, P_MEM, P_LUTK, P_INPLACE = range(len(isa.DECODED_COLUMNS),
                                                            len(isa.DECODED_COLUMNS) + 8)
PLAN_COLUMNS = len(isa.DECODED_COLUMNS) + 8
#: Instructions whose result may be computed in place when its row is the first operand's
#: (operands of the symmetric ones are reordered so that it is).
_IN_PLACE = {"and", "or", "xor", "not", "lut"}
_SYMMETRIC = {"and", "or", "xor", "lut"}
# Truth tables the kernel has a short loop for (any other table takes the general loop).
LUT_GENERAL, LUT_AND3, LUT_OR3, LUT_XOR3, LUT_MAJORITY = range(5)
LUT_KINDS = {0x80: LUT_AND3, 0xFE: LUT_OR3, 0x96: LUT_XOR3, 0xE8: LUT_MAJORITY}


def plan(decoded: np.ndarray, mem_bits: int) -> np.ndarray:
    """The decoded program plus the columns the kernel needs, resolved for ``mem_bits``."""
    n = decoded.shape[0]
    out = np.zeros((n, PLAN_COLUMNS), dtype=np.int64)
    out[:, : decoded.shape[1]] = decoded
    row_of = np.array([mem_bits + k for k in range(9)] + [-1], dtype=np.int64)
    for pc in range(n):
        op = int(decoded[pc, C_OP])
        spec = isa.BY_OPCODE[op]
        if spec.format != "array":
            continue
        codes = [int(decoded[pc, c]) for c in (C_S1, C_S2, C_S3)]
        kinds = dict(zip(spec.operand_fields, spec.operand_kinds))
        used = [kinds.get(name) == "psrc" for name in ("s1", "s2", "s3")]
        for col, code, u in zip((P_X, P_Y, P_Z), codes, used):
            out[pc, col] = row_of[code] if (u and code < 10) else mem_bits + 7
        nbr = 0
        for code, u in zip(codes, used):
            if u and code == isa.SRC_LEFT:
                nbr |= 1
            if u and code == isa.SRC_RIGHT:
                nbr |= 2
        out[pc, P_NBR] = nbr
        out[pc, P_MEM] = int(spec.mnemonic == "st" or any(
            u and code == isa.SRC_MEM for code, u in zip(codes, used)))
        if spec.mnemonic == "lut":
            out[pc, P_LUTK] = LUT_KINDS.get(int(decoded[pc, C_TT]), LUT_GENERAL)
        dst = int(decoded[pc, C_DST])
        out[pc, P_D] = mem_bits + dst if "dst" in kinds else -1
        # In place: a loop that reads and writes the same row through the same index stays
        # vectorised, and saves the trip through tmp.
        name = spec.mnemonic
        if name == "st":
            out[pc, P_INPLACE] = 1
        elif name == "fadd":
            # A and C are written where they are read only if neither operand is A or C
            out[pc, P_INPLACE] = int(not {out[pc, P_X], out[pc, P_Y]} & {mem_bits, mem_bits + 2})
        elif name in _IN_PLACE and (name != "lut" or out[pc, P_LUTK] != LUT_GENERAL):
            d = out[pc, P_D]
            rows = [out[pc, P_X], out[pc, P_Y], out[pc, P_Z]]
            width = 3 if name == "lut" else 1 if name == "not" else 2
            if name in _SYMMETRIC and d in rows[:width] and rows[0] != d:
                k = rows.index(d)
                rows[0], rows[k] = rows[k], rows[0]
                out[pc, P_X], out[pc, P_Y], out[pc, P_Z] = rows
            out[pc, P_INPLACE] = int(rows[0] == d)
    return out


@njit(cache=True)
def run_kernel(prog, costs, bank, mem_bits, ctrl, stack, scal, pes, max_cycles, tmp):
    """Run from scal[pc] until halt, sync, a fault or ``max_cycles`` cycles more.

    ``prog`` is :func:`plan`'s output. ``bank`` is PE memory (rows 0..mem_bits-1) followed
    by the registers A..E and the scratch rows (see :mod:`ais5000.state`); ``tmp`` is two
    scratch rows outside the bank. ``scal`` holds pc, F, edge, sp, cycles, instructions
    (updated in place). Returns a stop code; on a fault the pc is that of the faulting
    instruction, which has not executed and is not counted.
    """
    n = prog.shape[0]
    nw = bank.shape[1]
    ra_ = mem_bits          # row of register A
    rc_ = mem_bits + 2      # row of register C
    re_ = mem_bits + 4      # row of register E
    rleft = mem_bits + 5
    rright = mem_bits + 6
    last_w = (pes - 1) >> 6
    last_bit = ONE << np.uint64((pes - 1) & 63)
    last_mask = last_bit | (last_bit - ONE)
    pc = scal[0]
    flag = scal[1]
    edge = scal[2]
    sp = scal[3]
    cycles = scal[4]
    instructions = scal[5]
    end = cycles + max_cycles
    t = tmp[0]
    arow = bank[ra_]
    lrow = bank[rleft]
    rrow = bank[rright]
    code = STOP_HALT
    while True:
        if pc < 0 or pc >= n:
            code = STOP_PC
            break
        op = prog[pc, C_OP]
        cost = costs[op]
        if cycles + cost > end:
            code = STOP_BUDGET
            break
        if op <= OP_EDGE:
            # ---------------- array instructions ----------------
            x = prog[pc, P_X]
            y = prog[pc, P_Y]
            z = prog[pc, P_Z]
            d = prog[pc, P_D]
            addr = 0
            if prog[pc, P_MEM] != 0:
                addr = prog[pc, C_BASE]
                if prog[pc, C_IXEN] != 0:
                    addr += ctrl[prog[pc, C_IX]]
                if addr < 0 or addr >= mem_bits:
                    code = STOP_ADDRESS
                    break
                if x < 0:
                    x = addr
                if y < 0:
                    y = addr
                if z < 0:
                    z = addr
            nbr = prog[pc, P_NBR]
            if nbr & 1:
                # left: A of PE c-1; PE 0 reads the edge value
                for w in range(nw - 1):
                    u = np.uint64(w)
                    lrow[u + ONE] = (arow[u + ONE] << ONE) | (arow[u] >> SH63)
                v = arow[0] << ONE
                lrow[0] = v | ONE if edge else v
            if nbr & 2:
                # right: A of PE c+1; PE pes-1 reads the edge value
                for w in range(nw - 1):
                    u = np.uint64(w)
                    rrow[u] = (arow[u] >> ONE) | (arow[u + ONE] << SH63)
                rrow[nw - 1] = arow[nw - 1] >> ONE
                v = rrow[last_w] & ~last_bit
                rrow[last_w] = v | last_bit if edge else v
            # The result goes to tmp first, then to its row: the loops then never read and
            # write the same row, which keeps them vectorised.
            if op == OP_LD:
                for w in range(nw):
                    bank[d, w] = bank[x, w]
                d = -1
            elif op == OP_AND:
                if prog[pc, P_INPLACE] != 0:
                    for w in range(nw):
                        bank[d, w] = bank[d, w] & bank[y, w]
                    d = -1
                else:
                    for w in range(nw):
                        t[w] = bank[x, w] & bank[y, w]
            elif op == OP_ST:
                for w in range(nw):
                    e = bank[re_, w]
                    bank[addr, w] = (bank[addr, w] & ~e) | (bank[x, w] & e)
                d = -1
            elif op == OP_LUT and prog[pc, P_LUTK] != LUT_GENERAL:
                lk = prog[pc, P_LUTK]
                if prog[pc, P_INPLACE] != 0 and lk == LUT_AND3:
                    for w in range(nw):
                        bank[d, w] = bank[d, w] & bank[y, w] & bank[z, w]
                    d = -1
                elif prog[pc, P_INPLACE] != 0 and lk == LUT_OR3:
                    for w in range(nw):
                        bank[d, w] = bank[d, w] | bank[y, w] | bank[z, w]
                    d = -1
                elif lk == LUT_AND3:
                    for w in range(nw):
                        t[w] = bank[x, w] & bank[y, w] & bank[z, w]
                elif lk == LUT_OR3:
                    for w in range(nw):
                        t[w] = bank[x, w] | bank[y, w] | bank[z, w]
                elif lk == LUT_XOR3:
                    for w in range(nw):
                        t[w] = bank[x, w] ^ bank[y, w] ^ bank[z, w]
                else:
                    for w in range(nw):
                        p = bank[x, w]
                        q = bank[y, w]
                        r = bank[z, w]
                        t[w] = (p & q) | (p & r) | (q & r)
            elif op == OP_LUT:
                tt = prog[pc, C_TT]
                t0 = ONES if tt & 1 else ZERO
                t1 = ONES if tt & 2 else ZERO
                t2 = ONES if tt & 4 else ZERO
                t3 = ONES if tt & 8 else ZERO
                t4 = ONES if tt & 16 else ZERO
                t5 = ONES if tt & 32 else ZERO
                t6 = ONES if tt & 64 else ZERO
                t7 = ONES if tt & 128 else ZERO
                for w in range(nw):
                    p = bank[x, w]
                    q = bank[y, w]
                    r = bank[z, w]
                    nq = ~q
                    nr = ~r
                    g0 = (nq & nr & t0) | (nq & r & t1) | (q & nr & t2) | (q & r & t3)
                    g1 = (nq & nr & t4) | (nq & r & t5) | (q & nr & t6) | (q & r & t7)
                    t[w] = (~p & g0) | (p & g1)
            elif op == OP_OR:
                if prog[pc, P_INPLACE] != 0:
                    for w in range(nw):
                        bank[d, w] = bank[d, w] | bank[y, w]
                    d = -1
                else:
                    for w in range(nw):
                        t[w] = bank[x, w] | bank[y, w]
            elif op == OP_FADD and prog[pc, P_INPLACE] != 0:
                for w in range(nw):
                    xw = bank[x, w]
                    yw = bank[y, w]
                    cw = bank[rc_, w]
                    bank[ra_, w] = xw ^ yw ^ cw
                    bank[rc_, w] = (xw & yw) | (xw & cw) | (yw & cw)
                d = -1
            elif op == OP_FADD:
                t2 = tmp[1]
                for w in range(nw):
                    xw = bank[x, w]
                    yw = bank[y, w]
                    cw = bank[rc_, w]
                    t[w] = xw ^ yw ^ cw
                    t2[w] = (xw & yw) | (xw & cw) | (yw & cw)
                for w in range(nw):
                    bank[rc_, w] = t2[w]
                d = ra_
            elif op == OP_NOT:
                for w in range(nw):
                    t[w] = ~bank[x, w]
            elif op == OP_XOR:
                for w in range(nw):
                    t[w] = bank[x, w] ^ bank[y, w]
            elif op == OP_ANDN:
                for w in range(nw):
                    t[w] = bank[x, w] & ~bank[y, w]
            elif op == OP_ORN:
                for w in range(nw):
                    t[w] = bank[x, w] | ~bank[y, w]
            elif op == OP_NAND:
                for w in range(nw):
                    t[w] = ~(bank[x, w] & bank[y, w])
            elif op == OP_NOR:
                for w in range(nw):
                    t[w] = ~(bank[x, w] | bank[y, w])
            elif op == OP_XNOR:
                for w in range(nw):
                    t[w] = ~(bank[x, w] ^ bank[y, w])
            elif op == OP_GOR:
                f = 0
                for w in range(nw - 1):
                    if bank[ra_, w] != ZERO:
                        f = 1
                if bank[ra_, nw - 1] & last_mask:
                    f = 1
                flag = f
                d = -1
            elif op == OP_EDGE:
                edge = prog[pc, C_TT] & 1
                d = -1
            else:
                code = STOP_OPCODE
                break
            if d >= 0:
                for w in range(nw):
                    bank[d, w] = t[w]
            pc += 1
        else:
            # ---------------- controller instructions ----------------
            next_pc = pc + 1
            if op == OP_LI:
                ctrl[prog[pc, C_RA]] = prog[pc, C_IMM]
            elif op == OP_ADDI:
                ctrl[prog[pc, C_RA]] = ctrl[prog[pc, C_RB]] + prog[pc, C_IMM]
            elif op == OP_LOOP:
                ra = prog[pc, C_RA]
                ctrl[ra] -= 1
                if ctrl[ra] != 0:
                    next_pc = prog[pc, C_TARGET]
            elif op == OP_BEQ or op == OP_BNE or op == OP_BLT or op == OP_BGE:
                xv = ctrl[prog[pc, C_RA]]
                yv = prog[pc, C_IMM] if prog[pc, C_CMPIMM] != 0 else ctrl[prog[pc, C_RB]]
                if op == OP_BEQ:
                    taken = xv == yv
                elif op == OP_BNE:
                    taken = xv != yv
                elif op == OP_BLT:
                    taken = xv < yv
                else:
                    taken = xv >= yv
                if taken:
                    next_pc = prog[pc, C_TARGET]
            elif op == OP_MOV:
                ctrl[prog[pc, C_RA]] = ctrl[prog[pc, C_RB]]
            elif op == OP_ADD:
                ctrl[prog[pc, C_RA]] = ctrl[prog[pc, C_RB]] + ctrl[prog[pc, C_RC]]
            elif op == OP_SUB:
                ctrl[prog[pc, C_RA]] = ctrl[prog[pc, C_RB]] - ctrl[prog[pc, C_RC]]
            elif op == OP_B:
                next_pc = prog[pc, C_TARGET]
            elif op == OP_BF:
                if flag == 1:
                    next_pc = prog[pc, C_TARGET]
            elif op == OP_BNF:
                if flag == 0:
                    next_pc = prog[pc, C_TARGET]
            elif op == OP_CALL:
                if sp >= STACK_DEPTH:
                    code = STOP_STACK_OVER
                    break
                stack[sp] = pc + 1
                sp += 1
                next_pc = prog[pc, C_TARGET]
            elif op == OP_RET:
                if sp == 0:
                    code = STOP_STACK_UNDER
                    break
                sp -= 1
                next_pc = stack[sp]
            elif op == OP_HALT:
                cycles += cost
                instructions += 1
                code = STOP_HALT
                break
            elif op == OP_SYNC:
                cycles += cost
                instructions += 1
                pc += 1
                code = STOP_SYNC
                break
            else:
                code = STOP_OPCODE
                break
            pc = next_pc
        cycles += cost
        instructions += 1
    scal[0] = pc
    scal[1] = flag
    scal[2] = edge
    scal[3] = sp
    scal[4] = cycles
    scal[5] = instructions
    return code
