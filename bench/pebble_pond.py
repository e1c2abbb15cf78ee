"""Pebble_Pond on the emulated AIS-5000: cycles and wall time until every pair has met.

Usage: ``python bench/pebble_pond.py [--quick] [--no-quality]``

Prints markdown tables (for docs/benchmarks.md):
1. the three sizes of the issue (16 points on 128x128, 64 on 256x256, 256 on 512x512) on
   1024 PEs: compute cycles, I/O cycles, hardware time at 10 MHz, emulator wall time, and
   whether the messages equal the brute-force reference;
2. how cycles grow with n (fixed image) and with the image size (fixed n);
3. the digital GG(k) against the Euclidean GG(k): mean Jaccard and recall per k and metric.
Each case is run once warm (the numba executor is compiled and the program assembled by a
small run first).  Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

sys.path.insert(0, __file__.rsplit("/bench/", 1)[0])

from host.errors import UserError
from host.pebble_pond import (
    compare_with_euclidean,
    max_sources,
    program_for,
    reference_messages,
    run,
)


def random_points(n: int, shape, seed: int) -> np.ndarray:
    rows, cols = shape
    rng = np.random.default_rng(seed)
    flat = rng.choice(rows * cols, size=n, replace=False)
    return np.stack([flat % cols, flat // cols], axis=1)


def measure(n: int, size: int, *, metric: str = "octagonal", seed: int = 0,
            check: bool = True, multipass: bool = False) -> dict:
    shape = (size, size)
    pts = random_points(n, shape, seed)
    if not multipass:
        program_for(n, shape, metric=metric)  # assemble outside the timing
    t0 = time.perf_counter()
    r = run(pts, shape, metric=metric, multipass=multipass,
            progress=lambda line: print("    " + line, file=sys.stderr))
    total = time.perf_counter() - t0
    ok = r.messages == reference_messages(pts, shape, metric=metric) if check else None
    s = r.stats
    return {"n": n, "size": size, "cycles": s["cycles"], "io_cycles": s["io_cycles"],
            "steps": s["steps"], "hw_s": s["hw_s"], "wall_s": s["wall_s"],
            "total_s": total, "syncs": s["syncs"], "equal": ok,
            "rate": s["cycles"] / s["wall_s"] if s["wall_s"] else float("nan"),
            "passes": s.get("passes", 1)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer growth points and sets")
    ap.add_argument("--no-quality", action="store_true", help="skip the GG(k) comparison")
    args = ap.parse_args(argv)
    print("warming up (numba compile)...", file=sys.stderr)
    run(random_points(4, (16, 16), 0), (16, 16))

    print("## Until every pair has met, octagonal, 1024 PEs\n")
    print("| points | image | steps | cycles | hardware at 10 MHz | I/O cycles | emulator wall | "
          "wall incl. host | Mcycles/s | messages = reference |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n, size in [(16, 128), (64, 256), (256, 512)]:
        print(f"  {n} points on {size}x{size} ...", file=sys.stderr)
        try:
            m = measure(n, size)
        except UserError as exc:
            print(f"| {n} | {size}x{size} | - | - | - | - | - | - | - | one pass does not fit: "
                  f"{exc} |")
            if args.quick:
                continue
            print(f"  {n} points on {size}x{size}, multi-pass ...", file=sys.stderr)
            m = measure(n, size, multipass=True)
            print(f"| {n} | {size}x{size}, {m['passes']} passes | {m['steps']} | "
                  f"{m['cycles']:,} | {m['hw_s'] * 1e3:.1f} ms | {m['io_cycles']} | "
                  f"{m['wall_s']:.3f} s | {m['total_s']:.3f} s | {m['rate'] / 1e6:.0f} | "
                  f"{m['equal']} |")
            continue
        print(f"| {n} | {size}x{size} | {m['steps']} | {m['cycles']:,} | "
              f"{m['hw_s'] * 1e3:.1f} ms | {m['io_cycles']} | {m['wall_s']:.3f} s | "
              f"{m['total_s']:.3f} s | {m['rate'] / 1e6:.0f} | {m['equal']} |")

    fit = max_sources((512, 512))
    print(f"\nLargest that fits on 512x512: {fit} sources.\n")
    m = measure(fit, 512, check=False)
    print(f"| {fit} | 512x512 | {m['steps']} | {m['cycles']:,} | {m['hw_s'] * 1e3:.1f} ms | "
          f"{m['io_cycles']} | {m['wall_s']:.3f} s | {m['total_s']:.3f} s | "
          f"{m['rate'] / 1e6:.0f} | not checked |")

    print("\n## Growth with the number of points (256x256)\n")
    print("| points | pairs | steps | cycles | cycles / (n * steps) | cycles / (pairs * steps) |")
    print("|---|---|---|---|---|---|")
    for n in ([8, 32, 64] if args.quick else [4, 8, 16, 32, 48, 64, 96, 120]):
        print(f"  n = {n} ...", file=sys.stderr)
        m = measure(n, 256, check=False)
        pairs = n * (n - 1) // 2
        print(f"| {n} | {pairs} | {m['steps']} | {m['cycles']:,} | "
              f"{m['cycles'] / (n * m['steps']):.0f} | {m['cycles'] / (pairs * m['steps']):.1f} |")

    print("\n## Growth with the image size (16 points)\n")
    print("| image | steps | cycles | cycles / steps | cycles / steps^2 |")
    print("|---|---|---|---|---|")
    for size in ([64, 256] if args.quick else [32, 64, 128, 256, 512, 1024]):
        print(f"  {size}x{size} ...", file=sys.stderr)
        m = measure(16, size, check=False)
        print(f"| {size}x{size} | {m['steps']} | {m['cycles']:,} | "
              f"{m['cycles'] / m['steps']:.0f} | {m['cycles'] / m['steps'] ** 2:.1f} |")

    if not args.no_quality:
        sets = 4 if args.quick else 10
        print(f"\n## GG(k) against the Euclidean GG(k): {sets} random sets of 50-100 points "
              "on 256x256\n")
        print("(the array's messages equal the reference's, so the reference computes them)\n")
        print("| metric | k=0 Jaccard / recall | k=1 | k=2 | k=3 | mean Jaccard |")
        print("|---|---|---|---|---|---|")
        print("  quality ...", file=sys.stderr)
        res = compare_with_euclidean(sets=sets, seed=0)
        for metric, by_k in res.items():
            cells = " | ".join(f"{v['jaccard']:.3f} / {v['recall']:.3f}" for v in by_k.values())
            mean = np.mean([v["jaccard"] for v in by_k.values()])
            print(f"| {metric} | {cells} | {mean:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
