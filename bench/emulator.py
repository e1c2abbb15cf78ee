"""Emulator speed: emulated cycles per wall second, as a ratio to the 10 MHz hardware.

Run: ``python bench/emulator.py`` (add ``--quick`` for a short run;
``--bound`` for the memory-traffic bound of the fast executor beside its measured rate).

(a) a 512-row 3x3 square erosion, repeated in an outer loop on the array;
(b) a mixed program: bit-serial 8-bit addition (fadd), a global-OR test of the carry and a
    data-dependent branch that saturates, per row;
for the fast and the traced executor, at 128, 1024 and 8192 PEs, plus the one-time JIT
warm-up (compiling the fast executor with an empty numba cache, in a subprocess).
All figures come from one run, side by side.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import asm
from ais5000 import CLOCK_HZ, Machine

EROSION = """
.param ROWS
.param REPS
.plane SRC, ROWS
.plane DST, ROWS
        li   r2, REPS
again:  li   r1, ROWS
row:    ld   a, [SRC - 2 + r1]
        and  a, a, [SRC - 1 + r1]
        and  a, a, [SRC + r1]
        lut  a, 0x80, left, a, right
        st   [DST - 1 + r1], a
        loop r1, row
        loop r2, again
        halt
"""

MIXED = """
.param ROWS
.param REPS
.plane X, ROWS, 8
.plane Y, ROWS, 8
.plane S, ROWS, 8
.equ P, ROWS + 2
.macro ADDBIT j
        ld   b, [X + j * P + r1]
        fadd b, [Y + j * P + r1]
        st   [S + j * P + r1], a
.endm
.macro SATBIT j
        ld   a, [S + j * P + r1]
        or   a, a, b
        st   [S + j * P + r1], a
.endm
        li   r2, REPS
again:  li   r1, 0
row:    ld   c, 0
        ADDBIT 0
        ADDBIT 1
        ADDBIT 2
        ADDBIT 3
        ADDBIT 4
        ADDBIT 5
        ADDBIT 6
        ADDBIT 7
        ld   a, c
        gor
        bnf  next                 ; no PE overflowed: nothing to saturate
        ld   b, c
        SATBIT 0
        SATBIT 1
        SATBIT 2
        SATBIT 3
        SATBIT 4
        SATBIT 5
        SATBIT 6
        SATBIT 7
next:   addi r1, r1, 1
        blt  r1, ROWS, row
        loop r2, again
        halt
"""


def measure(source: str, params: dict, pes: int, executor: str, planes: dict,
            repeats: int = 1) -> tuple[int, float, float]:
    """Cycles, and the best and median wall time over ``repeats`` runs (the machine is
    shared: the best run is the one least disturbed by other work)."""
    cycles, best, median, _ = measure_all(source, params, pes, executor, planes, repeats)
    return cycles, best, median


def measure_all(source: str, params: dict, pes: int, executor: str, planes: dict,
                repeats: int = 1) -> tuple[int, float, float, int]:
    """As :func:`measure`, and the instructions executed."""
    program = asm.assemble(source, params=params)
    m = Machine(pes=pes, mem_bits=max(32768, program.mem_required))
    rng = np.random.default_rng(0)
    for name, bits in planes.items():
        plane = program.planes[name]
        for j in range(bits):
            m.write_plane(plane.plane_address(j), rng.random((plane.rows, pes)) < 0.7)
    walls = []
    cycles = None
    for _ in range(repeats):
        m.load(program)
        stats = m.run(executor=executor)
        assert cycles in (None, stats.cycles), "cycle counts must not vary between runs"
        cycles = stats.cycles
        walls.append(stats.wall_s)
    return cycles, min(walls), float(np.median(walls)), stats.instructions


def warm_up_seconds() -> float:
    """Seconds to import, compile and run the fast executor once with an empty numba cache."""
    code = ("import time; t=time.perf_counter(); import asm; from ais5000 import Machine; "
            "m=Machine(pes=64, mem_bits=64); m.load(asm.assemble('halt')); m.run(); "
            "print(time.perf_counter()-t)")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache,
                   PYTHONPATH=str(Path(__file__).resolve().parent.parent))
        cold = float(subprocess.check_output([sys.executable, "-c", code], env=env))
        warm = float(subprocess.check_output([sys.executable, "-c", code], env=env))
    return cold, warm


def _row_bandwidth(rows: int, words: int, repeats: int = 200) -> float:
    """Bytes per second of ``c = a & b`` on (rows, words) uint64 rows (2 read, 1 written):
    the host's bandwidth for a working set the size of the program's planes."""
    rng = np.random.default_rng(0)
    a, b = (rng.integers(0, 2**63, (rows, words), dtype=np.uint64) for _ in range(2))
    c = np.empty_like(a)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        np.bitwise_and(a, b, out=c)
        best = min(best, time.perf_counter() - t0)
    return 3 * a.nbytes / best


def _array_share(source: str, params: dict, planes: dict) -> float:
    """The share of the cycles spent in array instructions (traced profile of a 16-row
    run on 64 PEs): only those move rows."""
    from ais5000 import isa

    program = asm.assemble(source, params=dict(params, REPS=1) if "REPS" in params
                           else params)
    m = Machine(pes=64, mem_bits=max(4096, program.mem_required))
    rng = np.random.default_rng(0)
    for name, bits in planes.items():
        plane = program.planes[name]
        for j in range(bits):
            m.write_plane(plane.plane_address(j), rng.random((plane.rows, 64)) < 0.7)
    m.load(program)
    counts = np.zeros(len(program), dtype=np.int64)
    m.run(executor="traced", profile=counts)
    ops = program.decoded[:, 0] if program.decoded.ndim == 2 else program.decoded["opcode"]
    array = np.array([isa.BY_OPCODE[int(op)].format != "controller" for op in ops])
    return float(counts[array].sum() / max(1, counts.sum()))


def _thin_case(name: str) -> tuple[str, dict, dict]:
    from host.morphology.operations import _shipped

    return _shipped(name)[0], {"ROWS": 512}, {"SRC": 1}


def bound_table(quick: bool) -> None:
    """Measured rate beside the memory-traffic bound: every array instruction reads two rows
    and writes one (3 x words x 8 bytes), at the bandwidth numpy gets on a working set of
    the same size; the fraction is measured rate / bound."""
    from ais5000.state import words_for

    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"{'program':34s} {'pes':>5s} {'instr':>10s} {'cycles/s':>10s} {'x 10 MHz':>9s} "
          f"{'GB/s':>6s} {'bound x':>8s} {'fraction':>8s} {'ns/instr':>8s}")
    reps = 5 if quick else 40
    cases = [("(a) 3x3 erosion, 512 rows", EROSION, {"ROWS": 512, "REPS": reps}, {"SRC": 1}),
             ("(b) mixed: add8 + saturate", MIXED, {"ROWS": 512, "REPS": reps},
              {"X": 8, "Y": 8})]
    cases += [(f"(c) {n}, 512 rows, random", *_thin_case(n)) for n in ("thin", "skeletonize")]
    for title, source, params, planes in cases:
        for pes in (1024, 8192):
            program = asm.assemble(source, params=params)
            measure(source, params, pes, "fast", planes)  # warm caches
            cycles, best, _, instr = measure_all(source, params, pes, "fast", planes,
                                                 repeats=5)
            words = words_for(pes)
            rows = sum(program.planes[n].rows * b for n, b in planes.items()) * 2
            bw = _row_bandwidth(rows, words)
            share = _array_share(source, dict(params, ROWS=16), planes)
            bound_rate = bw / (3 * words * 8 * share)
            rate = cycles / best
            print(f"{title:34s} {pes:5d} {instr:10d} {rate:10.3g} {rate / CLOCK_HZ:9.2f} "
                  f"{bw / 1e9:6.1f} {bound_rate / CLOCK_HZ:8.1f} {rate / bound_rate:8.2f} "
                  f"{best / instr * 1e9:8.2f}", flush=True)
    print("\nbound x = the 10 MHz multiple if every array cycle only moved its 3 rows at the "
          "measured bandwidth\n(controller cycles free); fraction = measured / bound; "
          "ns/instr = wall time per executed instruction.")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (default: 300 "
                    "per measurement, 10 with --quick)")
    ap.add_argument("--bound", action="store_true",
                    help="the fast executor's rate beside the memory-traffic bound, and "
                         "thin / skeletonize (default: the rate table)")
    args = ap.parse_args()
    if args.bound:
        bound_table(args.quick)
        return
    reps = 10 if args.quick else 300
    # a second of emulation first, so that the processor has left any idle clock state
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 1.0:
        measure(EROSION, {"ROWS": 512, "REPS": 20}, 1024, "fast", {"SRC": 1})
    cold, warm = warm_up_seconds()
    print(f"JIT warm-up: first run with an empty numba cache {cold:.2f} s; "
          f"with the cache {warm:.2f} s (import included)")
    print()
    print(f"{'program':28s} {'executor':8s} {'pes':>5s} {'cycles':>11s} {'best s':>8s} "
          f"{'cycles/s':>10s} {'x 10 MHz':>9s} {'median':>7s}")
    cases = [("(a) 3x3 erosion, 512 rows", EROSION, {"ROWS": 512}, {"SRC": 1}),
             ("(b) mixed: add8 + saturate", MIXED, {"ROWS": 512}, {"X": 8, "Y": 8})]
    for title, source, params, planes in cases:
        for pes in (128, 1024, 8192):
            for executor in ("fast", "traced"):
                if executor == "traced" and pes != 1024:
                    continue
                r = reps if executor == "fast" else 1
                if pes == 8192:
                    r = max(1, r // 8)
                p = dict(params, REPS=r)
                if executor == "traced":
                    p["ROWS"] = 16
                measure(source, dict(p, REPS=1), pes, executor, planes)  # warm caches
                cycles, best, median = measure(source, p, pes, executor, planes,
                                               repeats=7 if executor == "fast" else 3)
                rate = cycles / best
                print(f"{title:28s} {executor:8s} {pes:5d} {cycles:11d} {best:8.4f} "
                      f"{rate:10.3g} {rate / CLOCK_HZ:9.2f} {cycles / median / CLOCK_HZ:7.2f}")
    print()
    print("x 10 MHz = emulated cycles per wall second (best of the repeats) / 1e7, the modelled")
    print("hardware's clock; 'median' is the same ratio for the median repeat.")


if __name__ == "__main__":
    main()
