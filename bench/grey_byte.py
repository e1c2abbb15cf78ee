"""Cycles of the grey operations, bit-serial (model v1) beside byte mode (model v2).

Run: ``python bench/grey_byte.py [--size N] [--pes P ...] [--seed S]``

For a random N x N 8-bit image (seed drawn at run time unless given, and printed), runs on
the emulator: grey erosion and dilation by the 3x3 square with ``host.morphology``
(bit-serial ``min8``-style passes) and with ``host.grey`` (byte mode); 8-bit add, min and
max with ``add8_sat`` / ``min8`` / ``max8`` and ``host.grey``; and the byte-mode lookup
table, histogram and threshold (no v1 counterpart).  Prints modelled cycles, cycles a row,
the ratio v1 / v2, and whether each result equals its NumPy / SciPy reference.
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
    cases = [
        ("grey erosion 3x3", lambda p: morph.grey_erode(img, "square:3", pes=p, return_stats=True),
         lambda p: grey.erode3(img, pes=p, return_stats=True), grey.reference("erode3", img)),
        ("grey dilation 3x3", lambda p: morph.grey_dilate(img, "square:3", pes=p,
                                                          return_stats=True),
         lambda p: grey.dilate3(img, pes=p, return_stats=True), grey.reference("dilate3", img)),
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
    print(f"{'PEs':>5}  {'operation':<20}{'v1 cycles':>11}{'v2 cycles':>11}{'v2 a row':>10}"
          f"{'v1/v2':>8}  correct (v1, v2)")
    for pes, name, c1, ok1, c2, ok2 in rows:
        ratio = f"{c1 / c2:7.2f}x" if c1 else "      -"
        print(f"{pes:5d}  {name:<20}{c1 if c1 else '-':>11}{c2:11d}{c2 / args.size:10.1f}"
              f"{ratio:>8}  {ok1 if ok1 is not None else '-'}, {ok2}")
    return 0


def _v1(name, x, y, pes, run_program):
    r = run_program(name, {"X": x, "Y": y}, pes=pes)
    return r.outputs["DST"], r.stats


if __name__ == "__main__":
    raise SystemExit(main())
