"""Differential check of the machine's two executors on random programs.

``ais5000 verify`` (the ``executors`` row; ``--ops executors`` alone) runs programs drawn
from the whole instruction table (:mod:`ais5000.random_programs`: control flow, calls,
byte mode, faults and all) on the fast
(numba) and the traced executor from the same random memory, and compares what each run
did (stop reason, cycles and instructions per ``sync``, the fault's kind, pc, cycle and
text) and the final machine states bit for bit. A mismatch is minimised (instructions
replaced by a branch to the next one while it persists) and printed as the disassembly
of the smallest program that still differs, with the memory seed and the machine size.

Examples
--------
>>> r = check_executors(cases=5, seed=3, pes=16)
>>> r["cases"], r["mismatches"]
(5, 0)
"""

from __future__ import annotations

import random

import numpy as np

from ais5000 import Machine, MachineFault, Program, isa
from ais5000.random_programs import Pick, build_machine_program

#: cycles each random program may run (its loops are bounded; faults end it sooner)
BUDGET = 3000
MEM_BITS = 32


def _machine(program: Program, pes: int, seed: int) -> Machine:
    m = Machine(pes=pes, mem_bits=MEM_BITS)
    m.load(program)
    m.write_plane(0, np.random.default_rng(seed).random((MEM_BITS, pes)) < 0.5)
    return m


def _outcome(m: Machine, executor: str) -> tuple:
    """Run (again after every sync) until halt, a fault or the budget; what happened."""
    runs: list[tuple] = []
    while True:
        try:
            stats = m.run(max_cycles=BUDGET - m.cycles, executor=executor)
        except MachineFault as fault:
            return tuple(runs), (fault.kind, fault.pc, fault.cycle, str(fault))
        runs.append((stats.stop, stats.cycles, stats.instructions))
        if stats.stop == "halt":
            return tuple(runs), None


def differs(program: Program, pes: int, seed: int) -> str | None:
    """What differs between the two executors on ``program``, or None.

    Parameters
    ----------
    program : the program.
    pes : PEs of the machine.
    seed : the seed of the random memory both machines start from.

    Returns
    -------
    str or None
        A one-line description of the first difference.

    Examples
    --------
    >>> import asm
    >>> differs(asm.assemble("li r1, 3\\nhalt"), pes=8, seed=0) is None
    True
    """
    fast, traced = _machine(program, pes, seed), _machine(program, pes, seed)
    a, b = _outcome(fast, "fast"), _outcome(traced, "traced")
    if a != b:
        return f"runs differ: fast {a}, traced {b}"
    diff = fast.state.first_difference(traced.state)
    return None if diff is None else f"final states differ: {diff}"


def _neutral(pc: int) -> int:
    """An instruction with no effect but the pc: a branch to the next address."""
    return isa.encode("b", target=(pc + 1) & 0xFFFF)


def shrink(program: Program, pes: int, seed: int) -> Program:
    """The program with as many instructions neutralised as keep the mismatch.

    Parameters
    ----------
    program : a program on which :func:`differs` is not None.
    pes, seed : as for :func:`differs`.

    Returns
    -------
    Program
        The same length (addresses stay put), fewer effective instructions.

    Examples
    --------
    >>> import asm
    >>> p = asm.assemble("li r1, 3\\nhalt")
    >>> len(shrink(p, 8, 0).words) == len(p.words)
    True
    """
    words = [int(w) for w in program.words]
    for pc in range(len(words)):
        if words[pc] == _neutral(pc):
            continue
        trial = list(words)
        trial[pc] = _neutral(pc)
        candidate = Program(words=np.asarray(trial, dtype=np.uint64),
                            locations=program.locations)
        if differs(candidate, pes, seed) is not None:
            words = trial
    return Program(words=np.asarray(words, dtype=np.uint64), locations=program.locations)


def _text(word: int) -> str:
    """One word as assembly text, or why it has none (an operand code no one writes)."""
    try:
        return isa.format_instruction(isa.decode(word), {})
    except Exception as err:     # a bad opcode or operand code: the executors fault on it
        return f"(no text: {err})"


def reproducer(program: Program, pes: int, seed: int) -> str:
    """Python that replays a mismatch: the words (disassembled in comments) and the check.

    The words are given as numbers because a random program may hold operand codes no
    assembler writes (the executors must fault alike on them).

    Parameters
    ----------
    program : the (minimised) program.
    pes, seed : as for :func:`differs`.

    Returns
    -------
    str

    Examples
    --------
    >>> import asm
    >>> code = reproducer(asm.assemble("li r1, 3\\nhalt"), 8, 0)
    >>> exec(code)
    None
    """
    lines = [f"# executors differ: {differs(program, pes, seed)}",
             "import numpy as np",
             "from ais5000 import Program, SourceLocation",
             "from host.verify_executors import differs",
             "words = ["]
    for w in program.words:
        lines.append(f"    0x{int(w):016x},  # {_text(int(w))}")
    lines += ["]",
              "p = Program(words=np.array(words, np.uint64),",
              "            locations=[SourceLocation('<repro>', i + 1)",
              "                       for i in range(len(words))])",
              f"print(differs(p, pes={pes}, seed={seed}))"]
    return "\n".join(lines) + "\n"


def check_executors(cases: int, seed: int, pes: int | None = None,
                    repros: list | None = None, progress=None) -> dict:
    """Run ``cases`` random programs on both executors; count the mismatches.

    Parameters
    ----------
    cases : how many programs.
    seed : the seed the programs and memories follow from.
    pes : PEs of the machine (a multiple of 8); None draws one per program among
        8, 16, ..., 256.
    repros : a list to append minimised reproducers to (at most 10 in all).
    progress : a callable given the number of cases done since its last call.

    Returns
    -------
    dict
        ``cases``, ``mismatches``.

    Examples
    --------
    >>> check_executors(cases=2, seed=0, pes=8)["mismatches"]
    0
    """
    rng = random.Random(seed)
    bad = 0
    for _ in range(cases):
        program = build_machine_program(Pick(rng), MEM_BITS)
        mem_seed = rng.randrange(2**31)
        width = pes if pes is not None else 8 * rng.randint(1, 32)
        if differs(program, width, mem_seed) is not None:
            bad += 1
            if repros is not None and len(repros) < 10:
                repros.append(reproducer(shrink(program, width, mem_seed), width, mem_seed))
        if progress is not None:
            progress(1)
    return {"cases": cases, "mismatches": bad}
