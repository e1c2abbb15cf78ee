"""Cost of single instructions in the fast executor, in nanoseconds of wall time.

Run: ``python bench/instructions.py`` (``--help`` for the options)

Each case is a loop of 20 copies of one instruction, run 2e4 times straight through
``ais5000.fast.run_kernel``; the figure is the best of 40 runs (the machine is shared: the
best run is the least disturbed), for rows of 1, 16 and 128 words (64, 1024, 8192 PEs).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ais5000 import fast, isa
from ais5000.program import Program, SourceLocation

E = isa.encode
CASES = {
    "ld a, b": E("ld", dst=0, s1=1),
    "ld a, [5 + r2]": E("ld", dst=0, s1=9, base=5, ix_en=1, ix=2),
    "and a, a, b": E("and", dst=0, s1=0, s2=1),
    "and a, a, [5]": E("and", dst=0, s1=0, s2=9, base=5),
    "and b, a, c": E("and", dst=1, s1=0, s2=2),
    "and b, a, left": E("and", dst=1, s1=0, s2=5),
    "st [5], a": E("st", s1=0, base=5),
    "lut a, 0x80, left, a, right": E("lut", dst=0, tt=0x80, s1=5, s2=0, s3=6),
    "lut b, 0x96, a, c, d": E("lut", dst=1, tt=0x96, s1=0, s2=2, s3=3),
    "lut b, 0x1b, a, c, d": E("lut", dst=1, tt=0x1B, s1=0, s2=2, s3=3),
    "fadd b, [5]": E("fadd", s1=1, s2=9, base=5),
    "fadd a, b": E("fadd", s1=0, s2=1),
    "addi r3, r3, 1": E("addi", ra=3, rb=3, imm=1),
}


def cost_ns(word: int, words_per_row: int, reps: int = 20000, trials: int = 40) -> float:
    body = [E("li", ra=1, imm=reps)] + [word] * 20 + [E("loop", ra=1, target=1), E("halt")]
    program = Program(words=body, locations=[SourceLocation("bench", 1)] * len(body))
    mem_bits = 64
    plan = fast.plan(program.decoded, mem_bits)
    bank = np.zeros((mem_bits + 9, words_per_row), np.uint64)
    ctrl = np.zeros(16, np.int64)
    stack = np.zeros(16, np.int64)
    tmp = np.zeros((2, words_per_row), np.uint64)
    costs = fast.cost_table()
    best = float("inf")
    for _ in range(trials):
        scal = np.zeros(6, np.int64)
        ctrl[:] = 0
        t0 = time.perf_counter()
        fast.run_kernel(plan, costs, bank, mem_bits, ctrl, stack, scal, words_per_row * 64,
                        10**10, tmp)
        best = min(best, (time.perf_counter() - t0) / scal[4] * 1e9)
    return best


def main(argv: list[str] | None = None) -> None:
    """Print the cost of every instruction of ``CASES`` at 64, 1024 and 8192 PEs."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 epilog="Prints one row per instruction: ns of wall time per "
                                        "emulated cycle at 64, 1024 and 8192 PEs.")
    ap.add_argument("--trials", type=int, default=40,
                    help="runs per case; the best is reported (default 40)")
    ap.add_argument("--reps", type=int, default=20000,
                    help="loop iterations per run (default 20000)")
    args = ap.parse_args(argv)
    print(f"{'instruction':30s} {'64 PEs':>8s} {'1024 PEs':>9s} {'8192 PEs':>9s}   ns a cycle")
    for name, word in CASES.items():
        costs = (cost_ns(word, nw, reps=args.reps, trials=args.trials) for nw in (1, 16, 128))
        print(f"{name:30s} " + " ".join(f"{c:8.2f} " for c in costs))


if __name__ == "__main__":
    main()
