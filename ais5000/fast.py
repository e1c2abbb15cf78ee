"""The fast executor: a numba-compiled interpreter over the bit-packed PE rows.

It implements exactly the semantics of :mod:`ais5000.semantics` (the reference), dispatching
on the opcodes of the instruction table; a property test runs both executors on random
programs and compares every state.  The loop runs over instructions; within an instruction
it runs over the ``ceil(pes / 64)`` words of a PE row.  Branch conditions and controller
register arithmetic are :func:`ais5000.isa.branch_taken` and :func:`ais5000.isa.wrap`,
compiled: the traced executor runs the same two functions.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import isa
from .state import (
    BANK_EXTRA_ROWS,
    REG_A,
    REG_C,
    REG_E,
    ROW_A,
    ROW_BLEFT,
    ROW_BRIGHT,
    ROW_LEFT,
    ROW_RIGHT,
)

# Stop codes shared with ais5000.machine (STOP_STATE: the kernel was handed a state or
# arrays it cannot run safely; Machine checks first, so it is a last line of defence).
STOP_HALT, STOP_SYNC, STOP_BUDGET, STOP_ADDRESS, STOP_PC, STOP_STACK_OVER, STOP_STACK_UNDER, \
    STOP_OPCODE, STOP_STATE = range(9)
_GO = -1  # "no stop": the step helpers return it to go on

ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
ZERO = np.uint64(0)
ONE = np.uint64(1)
SH63 = np.uint64(63)

C_OP, C_DST, C_S1, C_S2, C_S3, C_TT, C_IXEN, C_IX, C_BASE, C_RA, C_RB, C_RC, C_CMPIMM, \
    C_TARGET, C_IMM = range(len(isa.DECODED_COLUMNS))
assert isa.DECODED_COLUMNS[C_IMM] == "imm" and isa.DECODED_COLUMNS[C_TARGET] == "target"

STACK_DEPTH = isa.CALL_STACK_DEPTH
N_CTRL = isa.CONTROLLER_REGISTERS
# The kernel tells array (and byte) from controller instructions by opcode.
assert all((i.opcode <= isa.ARRAY_LAST or i.opcode >= isa.BYTE_FIRST)
           == (i.format != "controller") for i in isa.INSTRUCTIONS)

_wrap = njit(inline="always")(isa.wrap)
_branch_taken = njit(inline="always")(isa.branch_taken)
_byte_alu = njit(inline="always")(isa.byte_alu)
GROUP = isa.GROUP


# The plan (the decoded program resolved to bank rows) is built in ais5000/plan.py.
from .plan import (  # noqa: E402
    LUT_AND3,
    LUT_GENERAL,
    LUT_OR3,
    LUT_XOR3,
    P_BAD,
    P_COST,
    P_D,
    P_INPLACE,
    P_LUTK,
    P_MEM,
    P_NBR,
    P_X,
    P_Y,
    P_Z,
    PLAN_COLUMNS,
)
from .plan import LUT_KINDS as LUT_KINDS  # noqa: E402  (re-exported)
from .plan import LUT_MAJORITY as LUT_MAJORITY  # noqa: E402
from .plan import cost_table as cost_table  # noqa: E402
from .plan import plan as plan  # noqa: E402

__all__ = ["LUT_KINDS", "PLAN_COLUMNS", "STOP_ADDRESS", "STOP_BUDGET", "STOP_HALT",
           "STOP_OPCODE", "STOP_PC", "STOP_STACK_OVER", "STOP_STACK_UNDER", "STOP_STATE",
           "STOP_SYNC", "cost_table", "plan", "run_kernel"]

# --- the kernel ---------------------------------------------------------------------------
# Helpers inlined into the kernel take values, never arrays: numba counts a reference for
# every array an inlined helper receives, on every call, which made the word loops of short
# rows up to twice as slow (see docs/architecture.md).

@njit(inline="always")
def _controller(op, pc, a, b, c, imm, target, cmp_imm, sp, flag, top):
    """One controller instruction, on values only (arrays passed to an inlined helper cost
    a reference count each per call): ``a``, ``b``, ``c`` are registers ra, rb, rc and
    ``top`` the top of the call stack.  Returns (stop code or _GO, next pc, stack pointer,
    whether ra is written, its value); the caller pushes pc + 1 when the pointer grows."""
    if op == isa.OP_LI:
        return _GO, pc + 1, sp, True, _wrap(imm)
    if op == isa.OP_ADDI:
        return _GO, pc + 1, sp, True, _wrap(b + imm)
    if op == isa.OP_LOOP:
        v = _wrap(a - 1)
        return _GO, target if v != 0 else pc + 1, sp, True, v
    if (op == isa.OP_BEQ or op == isa.OP_BNE or op == isa.OP_BLT or op == isa.OP_BGE
            or op == isa.OP_BF or op == isa.OP_BNF):
        taken = _branch_taken(op, a, imm if cmp_imm != 0 else b, flag)
        return _GO, target if taken else pc + 1, sp, False, 0
    if op == isa.OP_MOV:
        return _GO, pc + 1, sp, True, b
    if op == isa.OP_ADD:
        return _GO, pc + 1, sp, True, _wrap(b + c)
    if op == isa.OP_SUB:
        return _GO, pc + 1, sp, True, _wrap(b - c)
    if op == isa.OP_B:
        return _GO, target, sp, False, 0
    if op == isa.OP_CALL:
        if sp >= STACK_DEPTH:
            return STOP_STACK_OVER, pc, sp, False, 0
        return _GO, target, sp + 1, False, 0
    if op == isa.OP_RET:
        if sp == 0:
            return STOP_STACK_UNDER, pc, sp, False, 0
        return _GO, top, sp - 1, False, 0
    if op == isa.OP_HALT:
        return STOP_HALT, pc, sp, False, 0
    if op == isa.OP_SYNC:
        return STOP_SYNC, pc + 1, sp, False, 0
    return STOP_OPCODE, pc, sp, False, 0


@njit(inline="always")
def _unsafe(prog, bank, mem_bits, ctrl, stack, scal, pes, max_cycles, tmp):
    """True if the arrays or the state could make the kernel index out of bounds."""
    nw = (pes + 63) // 64
    return (pes < 1 or bank.shape[1] != nw or bank.shape[0] != mem_bits + BANK_EXTRA_ROWS
            or mem_bits < 1 or tmp.shape[0] < 2 or tmp.shape[1] < nw
            or ctrl.shape[0] < N_CTRL or stack.shape[0] < STACK_DEPTH or scal.shape[0] < 6
            or scal[3] < 0 or scal[3] > STACK_DEPTH or max_cycles < 0
            or prog.shape[1] != PLAN_COLUMNS or pes > nw * 64)


@njit(cache=True)
def _pe_links(bank, mem_bits, pes, edge, nbr):
    """The rows ``left`` (nbr & 1) and ``right`` (nbr & 2) for a byte instruction (the
    array instructions compute them in the kernel's body)."""
    nw = bank.shape[1]
    arow = bank[mem_bits + ROW_A + REG_A]
    lrow = bank[mem_bits + ROW_LEFT]
    rrow = bank[mem_bits + ROW_RIGHT]
    last_w = (pes - 1) >> 6
    last_bit = ONE << np.uint64((pes - 1) & 63)
    if nbr & 1:
        for w in range(nw - 1):
            u = np.uint64(w)
            lrow[u + ONE] = (arow[u + ONE] << ONE) | (arow[u] >> SH63)
        v = arow[0] << ONE
        lrow[0] = v | ONE if edge else v
    if nbr & 2:
        for w in range(nw - 1):
            u = np.uint64(w)
            rrow[u] = (arow[u] >> ONE) | (arow[u + ONE] << SH63)
        rrow[nw - 1] = arow[nw - 1] >> ONE
        v = rrow[last_w] & ~last_bit
        rrow[last_w] = v | last_bit if edge else v


@njit(cache=True)
def _group_links(bank, mem_bits, pes, edge, nbr):
    """The rows ``bleft`` (nbr & 4) and ``bright`` (nbr & 8): A of group g-1 / g+1, the end
    groups reading the edge bit in all 8 bits."""
    ng = pes // GROUP
    b8 = bank.view(np.uint8)
    ra_ = mem_bits + ROW_A + REG_A
    fill = np.uint8(255) if edge else np.uint8(0)
    if nbr & 4:
        bl = mem_bits + ROW_BLEFT
        for g in range(ng - 1, 0, -1):
            b8[bl, g] = b8[ra_, g - 1]
        b8[bl, 0] = fill
    if nbr & 8:
        br = mem_bits + ROW_BRIGHT
        for g in range(ng - 1):
            b8[br, g] = b8[ra_, g + 1]
        b8[br, ng - 1] = fill


@njit(cache=True)
def _byte_step(prog, pc, bank, mem_bits, ctrl, pes, edge, tmp):
    """One byte-mode instruction (format ``byte``): returns _GO or a stop code.  It is a
    separate compiled function, not inlined: byte instructions loop over groups, whose cost
    dwarfs the call."""
    op = prog[pc, C_OP]
    ng = pes // GROUP
    b8 = bank.view(np.uint8)
    t8 = tmp.view(np.uint8)
    re_ = mem_bits + ROW_A + REG_E
    x = prog[pc, P_X]
    y = prog[pc, P_Y]
    z = prog[pc, P_Z]
    d = prog[pc, P_D]
    if prog[pc, P_MEM] != 0:
        addr = prog[pc, C_BASE]
        if prog[pc, C_IXEN] != 0:
            addr += ctrl[prog[pc, C_IX]]
        if addr < 0 or addr >= mem_bits:
            return STOP_ADDRESS
        if x < 0:
            x = addr
        if y < 0:
            y = addr
        if z < 0:
            z = addr
    else:
        addr = 0
    nbr = prog[pc, P_NBR]
    if nbr & 3:
        _pe_links(bank, mem_bits, pes, edge, nbr)
    if nbr & 12:
        _group_links(bank, mem_bits, pes, edge, nbr)
    if op == isa.OP_BLI:
        v = np.uint8(prog[pc, C_TT])
        for g in range(ng):
            t8[0, g] = v
    elif op == isa.OP_LDX or op == isa.OP_STX:
        base = prog[pc, C_BASE]
        if prog[pc, C_IXEN] != 0:
            base += ctrl[prog[pc, C_IX]]
        xr = mem_bits + ROW_A + prog[pc, C_S2]
        for g in range(ng):
            a = base + b8[xr, g]
            if a < 0 or a >= mem_bits:
                return STOP_ADDRESS
        if op == isa.OP_LDX:
            for g in range(ng):
                t8[0, g] = b8[base + b8[xr, g], g]
        else:
            for g in range(ng):
                a = base + b8[xr, g]
                e = b8[re_, g]
                b8[a, g] = (b8[a, g] & ~e) | (b8[x, g] & e)
            return _GO
    elif op == isa.OP_TP:
        stride = ctrl[prog[pc, C_S2]]
        for k in range(GROUP):
            r = addr + k * stride
            if r < 0 or r >= mem_bits:
                return STOP_ADDRESS
        if stride == 0:
            return STOP_ADDRESS
        for g in range(ng):
            e = b8[re_, g]
            for j in range(GROUP):
                v = np.uint8(0)
                for k in range(GROUP):
                    v |= np.uint8(((b8[addr + k * stride, g] >> np.uint8(j)) & np.uint8(1))
                                  << np.uint8(k))
                t8[1, j] = v
            for j in range(GROUP):
                r = addr + j * stride
                b8[r, g] = (b8[r, g] & ~e) | (t8[1, j] & e)
        return _GO
    else:
        for g in range(ng):
            t8[0, g] = np.uint8(_byte_alu(op, np.int64(b8[x, g]), np.int64(b8[y, g]),
                                          np.int64(b8[z, g])))
    nw = bank.shape[1]
    for w in range(nw):
        bank[d, w] = tmp[0, w]
    return _GO


@njit(cache=True, nogil=True)
def run_kernel(prog, costs, bank, mem_bits, ctrl, stack, scal, pes, max_cycles, tmp):
    """Run from scal[pc] until halt, sync, a fault or ``max_cycles`` cycles more.

    ``prog`` is :func:`plan`'s output. ``bank`` is PE memory (rows 0..mem_bits-1) followed
    by the registers A..E and the scratch rows (see :mod:`ais5000.state`); ``tmp`` is two
    scratch rows outside the bank. ``scal`` holds pc, F, edge, sp, cycles, instructions
    (updated in place). Returns a stop code; on a fault the pc is that of the faulting
    instruction, which has not executed and is not counted.  Arrays of the wrong shape or a
    stack pointer outside 0..depth stop it with ``STOP_STATE`` before the first instruction.
    """
    if _unsafe(prog, bank, mem_bits, ctrl, stack, scal, pes, max_cycles, tmp):
        return STOP_STATE
    n = prog.shape[0]
    nw = bank.shape[1]
    ra_ = mem_bits + ROW_A + REG_A
    rc_ = mem_bits + ROW_A + REG_C
    re_ = mem_bits + ROW_A + REG_E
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
    lrow = bank[mem_bits + ROW_LEFT]
    rrow = bank[mem_bits + ROW_RIGHT]
    code = STOP_HALT
    while True:
        if pc < 0 or pc >= n:
            code = STOP_PC
            break
        op = prog[pc, C_OP]
        cost = prog[pc, P_COST]
        if cycles + cost > end:
            code = STOP_BUDGET
            break
        if op >= isa.BYTE_FIRST:
            if prog[pc, P_BAD] != 0:
                code = STOP_OPCODE
                break
            code = _byte_step(prog, pc, bank, mem_bits, ctrl, pes, edge, tmp)
            if code != _GO:
                break
            pc += 1
        elif op <= isa.ARRAY_LAST:
            if prog[pc, P_BAD] != 0:
                code = STOP_OPCODE
                break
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
            if nbr & 12:
                _group_links(bank, mem_bits, pes, edge, nbr)
            # The result goes to tmp first, then to its row: the loops then never read and
            # write the same row, which keeps them vectorised.
            if op == isa.OP_LD:
                for w in range(nw):
                    bank[d, w] = bank[x, w]
                d = -1
            elif op == isa.OP_AND:
                if prog[pc, P_INPLACE] != 0:
                    for w in range(nw):
                        bank[d, w] = bank[d, w] & bank[y, w]
                    d = -1
                else:
                    for w in range(nw):
                        t[w] = bank[x, w] & bank[y, w]
            elif op == isa.OP_ST:
                for w in range(nw):
                    e = bank[re_, w]
                    bank[addr, w] = (bank[addr, w] & ~e) | (bank[x, w] & e)
                d = -1
            elif op == isa.OP_LUT and prog[pc, P_LUTK] != LUT_GENERAL:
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
            elif op == isa.OP_LUT:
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
            elif op == isa.OP_OR:
                if prog[pc, P_INPLACE] != 0:
                    for w in range(nw):
                        bank[d, w] = bank[d, w] | bank[y, w]
                    d = -1
                else:
                    for w in range(nw):
                        t[w] = bank[x, w] | bank[y, w]
            elif op == isa.OP_FADD and prog[pc, P_INPLACE] != 0:
                for w in range(nw):
                    xw = bank[x, w]
                    yw = bank[y, w]
                    cw = bank[rc_, w]
                    bank[ra_, w] = xw ^ yw ^ cw
                    bank[rc_, w] = (xw & yw) | (xw & cw) | (yw & cw)
                d = -1
            elif op == isa.OP_FADD:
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
            elif op == isa.OP_NOT:
                for w in range(nw):
                    t[w] = ~bank[x, w]
            elif op == isa.OP_XOR:
                for w in range(nw):
                    t[w] = bank[x, w] ^ bank[y, w]
            elif op == isa.OP_ANDN:
                for w in range(nw):
                    t[w] = bank[x, w] & ~bank[y, w]
            elif op == isa.OP_ORN:
                for w in range(nw):
                    t[w] = bank[x, w] | ~bank[y, w]
            elif op == isa.OP_NAND:
                for w in range(nw):
                    t[w] = ~(bank[x, w] & bank[y, w])
            elif op == isa.OP_NOR:
                for w in range(nw):
                    t[w] = ~(bank[x, w] | bank[y, w])
            elif op == isa.OP_XNOR:
                for w in range(nw):
                    t[w] = ~(bank[x, w] ^ bank[y, w])
            elif op == isa.OP_GOR:
                f = 0
                for w in range(nw - 1):
                    if bank[ra_, w] != ZERO:
                        f = 1
                if bank[ra_, nw - 1] & last_mask:
                    f = 1
                flag = f
                d = -1
            elif op == isa.OP_EDGE:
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
            ra = prog[pc, C_RA]
            code, next_pc, next_sp, write, value = _controller(
                op, pc, ctrl[ra], ctrl[prog[pc, C_RB]], ctrl[prog[pc, C_RC]], prog[pc, C_IMM],
                prog[pc, C_TARGET], prog[pc, C_CMPIMM], sp, flag, stack[sp - 1] if sp > 0 else 0)
            if write:
                ctrl[ra] = value
            if next_sp > sp:
                stack[sp] = pc + 1
            sp = next_sp
            pc = next_pc
            if code != _GO:
                if code in (STOP_HALT, STOP_SYNC):
                    cycles += cost
                    instructions += 1
                break
        cycles += cost
        instructions += 1
    scal[0] = pc
    scal[1] = flag
    scal[2] = edge
    scal[3] = sp
    scal[4] = cycles
    scal[5] = instructions
    return code
