"""Pebble_Pond by order-K label propagation: GG(k) and VT(k) for k <= 2 in one pass.

Usage: ``python bench/pond_labels.py [--quick] [--only SECTION] [--seed S]``

Prints markdown tables (for docs/benchmarks_pond.md), evaluation seeds drawn at run time
(or given with --seed) and printed:
1. ``one-pass``: 1000 random points on 1024x1024 (1024 PEs), chessboard and city-block:
   wall time, cycles, hardware time at 10 MHz, memory, and whether the lists, VT(1), VT(2)
   and the messages of GG(0..2) equal the brute-force definitions;
2. ``planes``: the same messages from the planes algorithm (one wave plane per source)
   beside the label program on sets the planes program runs in one pass: wall times,
   cycles and their ratios;
3. ``euclid``: the Euclidean GG(0..2) from scipy.spatial.Delaunay plus exact emptiness
   tests beside the label program: wall-time ratio and Jaccard agreement;
4. ``large`` (not with --quick): 10,000 points on 2048x2048 on 2048 PEs, checked against the
   k-d tree brute force.
Each case is run once, warm (the numba executor compiled and the program assembled by a
small run first).  Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

sys.path.insert(0, __file__.rsplit("/bench/", 1)[0])

from host.pebble_pond import gabriel_graph, graph_agreement, labels, reference_messages, run
from host.pebble_pond.labels import memory_needed
from host.pebble_pond.labels_reference import reference_lists_kdtree, reference_low_order

METRICS = ("chessboard", "city-block")


def random_points(n: int, side: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    flat = rng.choice(side * side, size=n, replace=False)
    return np.stack([flat % side, flat // side], axis=1)


def _timed(fn, *a, **kw):
    t0 = time.perf_counter()
    out = fn(*a, **kw)
    return out, time.perf_counter() - t0


def _labels(pts, side: int, metric: str, pes: int | None = None):
    shape = (side, side)
    mem = memory_needed(len(pts), shape, metric=metric)
    lay, _ = labels.plan(len(pts), shape, metric=metric)
    labels._program(lay.k, lay.w, lay.s, side, metric)        # assembled before timing
    return _timed(run, pts, shape, metric=metric, max_order=2, algorithm="labels",
                  pes=pes or max(8, side), mem_bits=mem)


def _exact(r, side: int, metric: str, full_reference: bool) -> str:
    """'yes' when the lists, VT(1), VT(2) and GG(0..2)'s messages equal brute force."""
    ids, steps = reference_lists_kdtree(r.points, (side, side), metric=metric, k=5)
    lists_ok = np.array_equal(r.labels.ids, ids) and np.array_equal(r.labels.steps, steps)
    if full_reference:    # every pair against every source: the plain definition
        ref = [m for m in reference_messages(r.points, (side, side), metric=metric)
               if m.waves <= 2]
    else:
        ref = reference_low_order(r.points, (side, side), metric=metric, max_order=2)
    return (f"lists {'=' if lists_ok else '!='}, messages "
            f"{'=' if r.messages == ref else '!='} ({len(ref)})")


def one_pass_section(seed: int, sizes, full_reference: bool) -> None:
    print(f"\n## One pass: GG(0..2) and VT(1..5) by label propagation, seed {seed}\n")
    print("| points | image | metric | wall (run) | emulator | cycles | hardware at 10 MHz | "
          "I/O cycles | steps | PE memory bits | exact (lists; messages of GG(0..2)) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for k, (n, side) in enumerate(sizes):
        for metric in METRICS:
            print(f"  {n} points on {side}x{side}, {metric} ...", file=sys.stderr)
            pts = random_points(n, side, seed + k)
            r, wall = _labels(pts, side, metric)
            s = r.stats
            print(f"| {n} | {side}x{side} | {metric} | {wall:.2f} s | {s['wall_s']:.2f} s | "
                  f"{s['cycles']:,} | {s['hw_s']:.1f} s | {s['io_cycles']:,} | {s['steps']} | "
                  f"{s['mem_bits_used']:,} | {_exact(r, side, metric, full_reference)} |")


def planes_section(seed: int) -> None:
    print(f"\n## The planes algorithm beside the label program (max_order=2), seed {seed}\n")
    print("| points | image | metric | planes wall | labels wall | planes / labels | planes "
          "cycles | labels cycles | planes / labels | equal |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for k, (n, side) in enumerate([(16, 128), (60, 256), (120, 256), (60, 512)]):
        for metric in METRICS:
            print(f"  {n} points on {side}x{side}, {metric} ...", file=sys.stderr)
            pts = random_points(n, side, seed + k)
            p, tp = _timed(run, pts, (side, side), metric=metric, max_order=2,
                           algorithm="planes")
            r, tl = _labels(pts, side, metric, pes=1024)
            pc, lc = p.stats["cycles"], r.stats["cycles"]
            print(f"| {n} | {side}x{side} | {metric} | {tp:.2f} s | {tl:.2f} s | "
                  f"{tp / tl:.2f} | {pc:,} | {lc:,} | {pc / lc:.2f} | "
                  f"{p.messages == r.messages} |")


def euclid_section(seed: int, sizes) -> None:
    from host.pebble_pond.euclidean import euclidean_gabriel_graphs

    print(f"\n## The Euclidean GG(0..2) (Delaunay + exact emptiness) beside the label "
          f"program, seed {seed}\n")
    print("| points | image | metric | Euclidean | labels (wall) | labels / Euclidean | "
          "hardware / Euclidean | Jaccard k=0 / 1 / 2 | recall k=0 / 1 / 2 |")
    print("|---|---|---|---|---|---|---|---|---|")
    euclidean_gabriel_graphs(random_points(8, 32, 1), (32, 32))      # imports, warm
    for k, (n, side) in enumerate(sizes):
        pts = random_points(n, side, seed + k)
        eu, te = _timed(euclidean_gabriel_graphs, pts, (side, side))
        for metric in METRICS:
            print(f"  {n} points on {side}x{side}, {metric} ...", file=sys.stderr)
            r, tl = _labels(pts, side, metric)
            agree = [graph_agreement(gabriel_graph(r.messages, q), eu[q]) for q in range(3)]
            jac = " / ".join(f"{a['jaccard']:.3f}" for a in agree)
            rec = " / ".join(f"{a['recall']:.3f}" for a in agree)
            print(f"| {n} | {side}x{side} | {metric} | {te * 1e3:.1f} ms | {tl:.2f} s | "
                  f"{tl / te:.0f} | {r.stats['hw_s'] / te:.0f} | {jac} | {rec} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="smaller sets, no 10,000-point run (default: the full sizes)")
    ap.add_argument("--only", choices=("all", "one-pass", "planes", "euclid", "large"),
                    default="all", help="run one section (default: all)")
    ap.add_argument("--seed", type=int, default=None,
                    help="first evaluation seed (default: drawn at random and printed)")
    args = ap.parse_args(argv)
    seed = args.seed if args.seed is not None else \
        int(np.random.SeedSequence().entropy % 1_000_000)
    print(f"evaluation seed: {seed}")
    print("warming up (numba compile, programs assembled)...", file=sys.stderr)
    sizes = [(200, 256)] if args.quick else [(200, 256), (1000, 1024)]
    _labels(random_points(8, 64, 0), 64, "chessboard")
    if args.only in ("all", "one-pass"):
        one_pass_section(seed, sizes, full_reference=True)
    if args.only in ("all", "planes"):
        planes_section(seed + 10)
    if args.only in ("all", "euclid"):
        euclid_section(seed + 20, sizes)
    if args.only in ("all", "large") and not args.quick:
        one_pass_section(seed + 30, [(10_000, 2048)], full_reference=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
