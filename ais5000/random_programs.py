"""Random programs over the whole instruction table whose every run ends.

Used by the test suite (through Hypothesis) and by ``ais5000 verify --ops executors``
(from a seed) to check that the fast and the traced executor agree on states, cycle
counts and faults, control flow and calls included.

Examples
--------
>>> progs = seeded_programs(seed=1, count=3)
>>> len(progs), all(len(p.words) > 5 for p in progs)
(3, True)
"""

from __future__ import annotations

import random

import numpy as np

from . import isa
from .program import Program, SourceLocation


class Pick:
    """The choices a program generator makes, from a seeded :class:`random.Random`.

    Subclass it and override :meth:`integer` to draw from elsewhere (the test suite draws
    from Hypothesis, so that failures shrink).

    Parameters
    ----------
    rng : the random source (``random.Random(seed)``).

    Examples
    --------
    >>> import random
    >>> p = Pick(random.Random(1))
    >>> 0 <= p.integer(0, 9) <= 9 and p.choice("ab") in "ab"
    True
    """

    def __init__(self, rng: random.Random | None = None) -> None:
        self._rng = rng or random.Random(0)

    def integer(self, lo: int, hi: int) -> int:
        """An integer in ``lo..hi`` inclusive."""
        return self._rng.randint(lo, hi)

    def choice(self, options):
        """One of ``options``."""
        options = list(options)
        return options[self.integer(0, len(options) - 1)]

    def rarely(self) -> bool:
        """True once in 16."""
        return self.integer(0, 15) == 0


#: Controller registers of a generated program: r1..r3 index memory (small values, never
#: written), r15 counts the one backward loop, the body writes only r4..r14.
_INDEX_REGISTERS = (1, 2, 3)
_LOOP_REGISTER = 15
_WRITABLE = tuple(range(4, 15))
#: The instructions that end a run or pop the stack: drawn rarely in straight-line code.
_RARE = {"ret", "halt", "sync"}


def _operand_fields(pick: Pick, spec, pc: int, forward_end: int, subroutines: list[int],
                    mem_bits: int) -> dict[str, int]:
    """Field values for every operand of ``spec`` at ``pc``, drawn by operand kind."""
    fields: dict[str, int] = {}
    memory = spec.mnemonic == "st"
    for kind, name in zip(spec.operand_kinds, spec.operand_fields):
        if kind == "preg":
            fields[name] = pick.integer(0, 15) if pick.rarely() else pick.integer(0, 4)
        elif kind == "psrc":
            code = (pick.integer(isa.SRC_LAST + 1, 15) if pick.rarely()
                    else pick.integer(0, isa.SRC_LAST))
            memory = memory or code == isa.SRC_MEM
            fields[name] = code
        elif kind == "xmem":
            # the PE register whose byte each group adds (rarely a bad code)
            fields[name] = pick.integer(0, 15) if pick.rarely() else pick.integer(0, 4)
            memory = True
        elif kind == "tt":
            # small byte constants now and then, so that bli makes in-range indices
            fields[name] = pick.integer(0, 7) if pick.integer(0, 1) else pick.integer(0, 255)
        elif kind == "bit":
            fields[name] = pick.integer(0, 1)
        elif kind == "creg":
            writes = name == "ra" and spec.mnemonic not in ("beq", "bne", "blt", "bge")
            if writes:
                fields[name] = pick.choice(_WRITABLE)
            elif spec.mnemonic == "tp" and pick.integer(0, 1):
                fields[name] = pick.choice(_INDEX_REGISTERS)  # a small stride
            else:
                fields[name] = pick.integer(0, 15)
        elif kind == "imm":
            f = isa.FORMATS[spec.format][-1]
            fields[name] = (pick.integer(f.min, f.max) if pick.integer(0, 3) == 0
                            else pick.integer(-100, 100))
        elif kind == "reg_or_imm":
            if pick.integer(0, 1):
                fields.update(cmp_imm=1, imm=pick.integer(-8, 8))
            else:
                fields["rb"] = pick.integer(0, 15)
        elif kind == "label":
            if spec.mnemonic == "call":
                fields[name] = pick.choice(subroutines)
            elif pick.rarely():
                fields[name] = pick.integer(0, (1 << 16) - 1)   # anywhere: may leave the code
            else:
                fields[name] = pick.integer(pc + 1, forward_end)  # forward only
    if memory:
        if pick.rarely():
            fields["base"] = pick.integer(-4, mem_bits + 4)     # may fault
        elif pick.integer(0, 1):
            fields.update(ix_en=1, ix=pick.choice(_INDEX_REGISTERS),
                          base=pick.integer(0, mem_bits - 8))
        else:
            fields["base"] = pick.integer(0, mem_bits - 1)
    return fields


def _instruction(pick: Pick, pc: int, forward_end: int, subroutines: list[int],
                 mem_bits: int) -> int:
    spec = pick.choice(isa.INSTRUCTIONS)
    while spec.mnemonic in _RARE and not pick.rarely():
        spec = pick.choice(isa.INSTRUCTIONS)
    if spec.mnemonic == "call" and not subroutines:
        spec = isa.BY_MNEMONIC["b"]
    return isa.encode(spec.mnemonic, **_operand_fields(pick, spec, pc, forward_end,
                                                        subroutines, mem_bits))


def build_machine_program(pick: Pick, mem_bits: int = 32, max_body: int = 24) -> Program:
    """A random program over the whole instruction table whose run always ends.

    Layout: index registers r1..r3 get 0..7, register D a byte 0..7 in every group; a body
    of instructions drawn from
    :data:`ais5000.isa.INSTRUCTIONS` (control flow and calls included) runs 1..4 times under
    ``loop r15``; ``halt``; then up to three subroutines, each a few instructions and
    ``ret``.  Branches in the body and in subroutines go forward only (now and then to any
    address, which may leave the program), calls go to a later subroutine, so every run
    ends: by ``halt``, a fault, or the cycle budget.  Memory operands stay inside
    ``mem_bits`` except now and then; operand codes are valid except now and then.

    Parameters
    ----------
    pick : where the choices come from.
    mem_bits : the memory size the operands aim at.
    max_body : the most instructions in the loop body.

    Returns
    -------
    Program
        Words with a ``<generated>`` location each.

    Examples
    --------
    >>> import random
    >>> p = build_machine_program(Pick(random.Random(3)))
    >>> isa.BY_OPCODE[int(p.words[-1]) >> isa.OPCODE.lo].mnemonic in ("halt", "ret")
    True
    """
    E = isa.encode
    words = [E("li", ra=r, imm=pick.integer(0, 7)) for r in _INDEX_REGISTERS]
    # register D starts with a small byte in every group (an in-range index for ldx / stx)
    words.append(E("bli", dst=isa.PE_REGISTERS.index("d"), tt=pick.integer(0, 7)))
    words.append(E("li", ra=_LOOP_REGISTER, imm=pick.integer(1, 4)))
    body_start = len(words)
    n = pick.integer(1, max_body)
    loop_pc = body_start + n
    sub_sizes = [pick.integer(1, 4) for _ in range(pick.integer(0, 3))]
    sub_starts = []
    at = loop_pc + 2
    for size in sub_sizes:
        sub_starts.append(at)
        at += size + 1
    for pc in range(body_start, loop_pc):
        words.append(_instruction(pick, pc, loop_pc, sub_starts, mem_bits))
    words.append(E("loop", ra=_LOOP_REGISTER, target=body_start))
    words.append(E("halt"))
    for k, (start, size) in enumerate(zip(sub_starts, sub_sizes)):
        ret_pc = start + size
        for pc in range(start, ret_pc):
            words.append(_instruction(pick, pc, ret_pc, sub_starts[k + 1:], mem_bits))
        words.append(E("ret"))
    locations = [SourceLocation("<generated>", i + 1) for i in range(len(words))]
    return Program(words=np.asarray(words, dtype=np.uint64), locations=locations)


def seeded_programs(seed: int, count: int, mem_bits: int = 32) -> list[Program]:
    """``count`` programs of :func:`build_machine_program` from one seed.

    Parameters
    ----------
    seed : the seed of the :class:`random.Random` the choices come from.
    count : how many programs.
    mem_bits : the memory size the operands aim at.

    Returns
    -------
    list of Program

    Examples
    --------
    >>> a, b = seeded_programs(7, 2), seeded_programs(7, 2)
    >>> [list(p.words) for p in a] == [list(p.words) for p in b]
    True
    """
    rng = random.Random(seed)
    return [build_machine_program(Pick(rng), mem_bits) for _ in range(count)]
