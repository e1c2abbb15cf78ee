"""Cycles of the grey operations, bit-serial (model v1) beside byte mode (model v2).

Run: ``python bench/grey_byte.py [--size N] [--pes P ...] [--seed S]``

For a random N x N 8-bit image (seed drawn at run time unless given, and printed), runs on
the emulator: grey erosion and dilation by the 3x3 square with ``host.morphology``
(bit-serial ``min8``-style passes) and with ``host.grey`` in byte mode, in the slice layout
(``grey_erode3_byte``, halo columns) and in the blocked layout (``grey_erode3_blocked``, the
default); 8-bit add, min and max with ``add8_sat`` / ``min8`` / ``max8`` and ``host.grey``;
and the byte-mode lookup table, histogram and threshold (no v1 counterpart).  Prints
modelled cycles, cycles a row, the ratio v1 / v2, whether each result equals its NumPy /
SciPy reference, and for erosion and dilation the slice / blocked ratio, the blocked
program's closed-form cycles (``host.grey_blocked.blocked_cycles``) and whether v1 / v2
reaches the 4x target.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=512, help="image rows and columns (default "
                    "%(default)s)")
    ap.add_argument("--pes", type=int, nargs="+", default=[1024, 512],
                    help="machine sizes (default 1024 512)")
    ap.add_argument("--seed", type=int, default=None, help="image seed (default: random)")
    args = ap.parse_args()
    from tqdm import tqdm

    from host import grey
    from host import morphology as morph
    from host.runner import run_program

    seed = args.seed if args.seed is not None else int(np.random.SeedSequence().entropy % 2**32)
    print(f"seed {seed}, image {args.size} x {args.size}")
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 256, (args.size, args.size), dtype=np.uint8)
    other = rng.integers(0, 256, img.shape, dtype=np.uint8)
    table = rng.integers(0, 256, 256, dtype=np.uint8)
    rows = []
    erode_v1 = _once(lambda p: morph.grey_erode(img, "square:3", pes=p, return_stats=True))
    dilate_v1 = _once(lambda p: morph.grey_dilate(img, "square:3", pes=p, return_stats=True))
    cases = [
        ("erosion 3x3 slices", erode_v1,
         lambda p: grey.erode3(img, pes=p, return_stats=True, layout="slices"),
         grey.reference("erode3", img)),
        ("erosion 3x3 blocked", erode_v1,
         lambda p: grey.erode3(img, pes=p, return_stats=True, layout="blocked"),
         grey.reference("erode3", img)),
        ("dilation 3x3 slices", dilate_v1,
         lambda p: grey.dilate3(img, pes=p, return_stats=True, layout="slices"),
         grey.reference("dilate3", img)),
        ("dilation 3x3 blocked", dilate_v1,
         lambda p: grey.dilate3(img, pes=p, return_stats=True, layout="blocked"),
         grey.reference("dilate3", img)),
        ("add (saturating)", lambda p: _v1("add8_sat", img, other, p, run_program),
         lambda p: grey.add(img, other, pes=p, return_stats=True),
         grey.reference("add", img, other)),
        ("min", lambda p: _v1("min8", img, other, p, run_program),
         lambda p: grey.minimum(img, other, pes=p, return_stats=True),
         grey.reference("minimum", img, other)),
        ("max", lambda p: _v1("max8", img, other, p, run_program),
         lambda p: grey.maximum(img, other, pes=p, return_stats=True),
         grey.reference("maximum", img, other)),
        ("lut 256 entries", None, lambda p: grey.lut(img, table, pes=p, return_stats=True),
         grey.reference("lut", img, table)),
        ("histogram", None, lambda p: grey.histogram(img, pes=p, return_stats=True),
         grey.reference("histogram", img)),
        ("threshold", None, lambda p: grey.threshold(img, 128, pes=p, return_stats=True),
         grey.reference("threshold", img, 128)),
    ]
    for pes in args.pes:
        for name, v1, v2, ref in tqdm(cases, desc=f"{pes} PEs", leave=False):
            c1 = ok1 = None
            if v1 is not None and args.size <= pes:
                out1, st1 = v1(pes)
                c1, ok1 = st1["cycles"], bool((out1 == ref).all())
            out2, st2 = v2(pes)
            rows.append((pes, name, c1, ok1, st2["cycles"], bool((np.asarray(out2) == ref).all())))
    print(f"{'PEs':>5}  {'operation':<22}{'v1 cycles':>11}{'v2 cycles':>11}{'v2 a row':>10}"
          f"{'v1/v2':>8}  correct (v1, v2)")
    for pes, name, c1, ok1, c2, ok2 in rows:
        ratio = f"{c1 / c2:7.2f}x" if c1 else "      -"
        print(f"{pes:5d}  {name:<22}{c1 if c1 else '-':>11}{c2:11d}{c2 / args.size:10.1f}"
              f"{ratio:>8}  {ok1 if ok1 is not None else '-'}, {ok2}")
    _layouts(rows, args.size)
    return 0


def _layouts(rows, size):
    """The slice layout beside the blocked one, with the closed-form cycles and the target."""
    from host.grey_blocked import blocked_cycles, blocked_slices

    by = {(pes, name): (c1, c2) for pes, name, c1, _, c2, _ in rows}
    print(f"\n{'PEs':>5}  {'operation':<14}{'slices':>9}{'blocked':>9}{'slices/blocked':>16}"
          f"{'formula':>9}{'v1/blocked':>12}  4x target")
    for pes, op in sorted({(p, n.split(' 3x3')[0]) for p, n in by if '3x3' in n}, reverse=True):
        c1, old = by[(pes, f"{op} 3x3 slices")]
        _, new = by[(pes, f"{op} 3x3 blocked")]
        formula = blocked_cycles(size, blocked_slices(size, pes // 8))
        target = "-" if not c1 else ("met" if c1 / new >= 4 else "NOT met")
        v1 = f"{c1 / new:11.2f}x" if c1 else f"{'-':>12}"
        print(f"{pes:5d}  {op:<14}{old:9d}{new:9d}{old / new:15.2f}x{formula:9d}{v1}  "
              f"{target}{'' if formula == new else '  (formula differs!)'}")


def _once(call):
    """``call(pes)``, run once per ``pes`` (the v1 run serves the slice and blocked rows)."""
    done: dict = {}

    def run(pes):
        if pes not in done:
            done[pes] = call(pes)
        return done[pes]
    return run


def _v1(name, x, y, pes, run_program):
    r = run_program(name, {"X": x, "Y": y}, pes=pes)
    return r.outputs["DST"], r.stats


if __name__ == "__main__":
    raise SystemExit(main())
