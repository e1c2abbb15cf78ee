"""Pebble_Pond on the emulated AIS-5000: cycles and wall time until every pair has met.

Usage: ``python bench/pebble_pond.py [--quick] [--no-quality] [--only SECTION] [--seed S]``

Prints markdown tables (for docs/benchmarks_pond.md):
1. the three sizes of the issue (16 points on 128x128, 64 on 256x256, 256 on 512x512) on
   1024 PEs: compute cycles, I/O cycles, hardware time at 10 MHz, emulator wall time, and
   whether the messages equal the brute-force reference;
2. how cycles grow with n (fixed image) and with the image size (fixed n);
3. the digital GG(k) against the Euclidean GG(k): mean Jaccard and recall per k and metric;
4. (``--only euclid``) side by side: the Euclidean GG(0..2) from scipy.spatial.Delaunay plus
   exact emptiness tests, the brute-force reference and the array: wall times, ratios and
   agreement;
5. (``--only schedules``) every schedule on the image's lattice (the 16-gon ones there from
   host closed forms): mean Jaccard of GG(0..2) against the Euclidean ones and the cycles per
   step on the array;
6. (``--only fine``) schedules on a lattice 1, 2 and 4 times finer than the image's (waves
   growing a half or a quarter pixel a step, the midpoint exact): mean Jaccard of GG(0..2)
   against the Euclidean ones; the 16-gon's also on the array (metrics hexadecagonal-x2
   and -x4, multi-pass): cycles per step and pass, hardware and wall time, and whether its
   graphs equal the host's closed forms;
7. (``--only labels``) the one-pass label program (``bench/pond_labels.py``'s tables: 1000
   points on 1024x1024 under 10 s, exact; against the planes program and Euclidean;
   10,000 points on 2048x2048 unless --quick).
Evaluation seeds are drawn at run time (or given with --seed) and printed.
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
    METRICS,
    compare_with_euclidean,
    gabriel_graph,
    graph_agreement,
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


def _timed(fn, *a, **kw):
    t0 = time.perf_counter()
    out = fn(*a, **kw)
    return out, time.perf_counter() - t0


def _jaccards(msgs, eu) -> list[float]:
    return [graph_agreement(gabriel_graph(msgs, k), eu[k])["jaccard"] for k in range(3)]


def euclid_section(seed: int, quick: bool) -> None:
    """The Euclidean GG(0..2) (Delaunay + exact emptiness) beside the digital ones."""
    from host.pebble_pond.euclidean import euclidean_gabriel_graphs

    print(f"\n## Euclidean GG(0..2) (Delaunay + exact emptiness) beside the digital waves "
          f"(octagonal), seed {seed}\n")
    print("| points | image | Euclidean (Delaunay) | reference (host brute force) | array "
          "(emulator wall) | array (hardware at 10 MHz) | array / Euclidean wall | "
          "hardware / Euclidean | Jaccard k=0 / 1 / 2 | array = reference |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    euclidean_gabriel_graphs(random_points(8, (32, 32), 1), (32, 32))  # imports, warm
    cases = [(16, 128), (64, 256), (200, 128)] + ([] if quick else [(1000, 1024)])
    for k, (n, size) in enumerate(cases):
        pts = random_points(n, (size, size), seed + k)
        print(f"  {n} points on {size}x{size} ...", file=sys.stderr)
        eu, te = _timed(euclidean_gabriel_graphs, pts, (size, size))
        ref, tr = _timed(reference_messages, pts, (size, size))
        fits = n <= max_sources((size, size))
        if fits:
            program_for(n, (size, size))
            r, ta = _timed(run, pts, (size, size))
            equal = r.messages == ref
            hw = r.stats["hw_s"]
            cells = (f"{ta:.3f} s | {hw * 1e3:.1f} ms | {ta / te:.0f} | {hw / te:.2f}")
        else:
            equal = "not run"
            cells = (f"not run: {n} sources need {-(-n // (max_sources((size, size)) // 2))} "
                     f"groups of multi-pass | - | - | -")
        jac = " / ".join(f"{j:.3f}" for j in _jaccards(ref, eu))
        print(f"| {n} | {size}x{size} | {te * 1e3:.1f} ms | {tr:.3f} s | {cells} | {jac} | "
              f"{equal} |")


def _random_sets(seed: int, sets: int) -> tuple[list, list]:
    """``sets`` random sets of 50-100 points on 256x256 (set k from seed + k) and their
    Euclidean GG(0..2)."""
    from host.pebble_pond.euclidean import euclidean_gabriel_graphs

    cases = []
    for k in range(sets):
        rng = np.random.default_rng(seed + k)
        cases.append(random_points(int(rng.integers(50, 101)), (256, 256), seed + k))
    return cases, [euclidean_gabriel_graphs(c, (256, 256)) for c in cases]


def schedules_section(seed: int, quick: bool) -> None:
    """Mean Jaccard of GG(0..2) per schedule, and its cost per step on the array."""
    from host.pebble_pond.schedules import PATTERNS, schedule_meeting_step, schedule_tau

    sets = 4 if quick else 12
    print(f"\n## Schedules against the Euclidean GG(0..2): {sets} random sets of 50-100 "
          f"points on 256x256, seeds {seed}..{seed + sets - 1}\n")
    print("| schedule | period | on the array | mean Jaccard GG(0..2) | worst set | "
          "cycles / step (64 points, 256x256) | steps to the last meeting |")
    print("|---|---|---|---|---|---|---|")
    cases, eus = _random_sets(seed, sets)
    probe = random_points(64, (256, 256), seed + sets)
    for metric, pat in PATTERNS.items():
        print(f"  {metric} ...", file=sys.stderr)
        per_set = []
        for c, eu in zip(cases, eus):
            if metric in METRICS:
                msgs = reference_messages(c, (256, 256), metric=metric)
                per_set.append(np.mean(_jaccards(msgs, eu)))
            else:  # host closed forms only: the same definitions, vectorised here
                per_set.append(np.mean(_host_only_jaccards(c, eu, metric, schedule_tau,
                                                           schedule_meeting_step)))
        if metric in METRICS:
            program_for(64, (256, 256), metric=metric)
            r = run(probe, (256, 256), metric=metric)
            cost = f"{r.stats['cycles'] / r.stats['steps']:,.0f} | {r.stats['steps']}"
            where = "yes"
        else:
            cost = "- | -"
            where = "no (segment elements: the array runs them on finer lattices, " \
                    "where every midpoint is a lattice point: hexadecagonal-x2, -x4)"
        print(f"| {metric} | {len(pat)} | {where} | {np.mean(per_set):.4f} | "
              f"{min(per_set):.4f} | {cost} |")


def fine_section(seed: int, quick: bool) -> None:
    """Mean Jaccard of GG(0..2) against the Euclidean ones on finer lattices; the 16-gon's
    on the array too (metrics hexadecagonal-x2, -x4): cost, and the graphs equal to the
    host's closed forms."""
    from host.pebble_pond.schedules import MARGIN, fine_lattice_gabriel_graphs, fine_shape

    sets = 4 if quick else 12
    print(f"\n## Finer lattices against the Euclidean GG(0..2): {sets} random sets of 50-100 "
          f"points on 256x256, seeds {seed}..{seed + sets - 1}\n")
    print("| schedule | lattice | a step grows | on the array | mean Jaccard GG(0..2) | "
          "worst set | PEs and pixels for 256x256 | array: cycles / step (all passes) | "
          "array: steps, "
          "passes | array: hardware s (10 MHz) | array: emulator wall s | array = host |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    cases, eus = _random_sets(seed, sets)
    for metric in ("octagonal", "octagonal-5of12", "hexadecagonal"):
        for scale in (1, 2, 4):
            print(f"  {metric} x{scale} ...", file=sys.stderr)
            on_array = metric if scale == 1 and metric in METRICS else \
                f"{metric}-x{scale}" if f"{metric}-x{scale}" in METRICS else None
            per_set, cost = [], []
            for n_set, (c, eu) in enumerate(zip(cases, eus)):
                dig = fine_lattice_gabriel_graphs(c, (256, 256), metric=metric, scale=scale)
                per_set.append(np.mean([graph_agreement(dig[k], eu[k])["jaccard"]
                                        for k in range(3)]))
                if on_array:
                    pes = -(-fine_shape((256, 256), scale, MARGIN if scale > 1 else 0)[1]
                            // 8) * 8
                    print(f"    {on_array} set {n_set + 1}/{sets} on {pes} PEs", file=sys.stderr)
                    t0 = time.perf_counter()
                    r = run(c, (256, 256), metric=on_array, pes=pes, multipass=True)
                    wall = time.perf_counter() - t0
                    same = all(gabriel_graph(r.messages, q) == dig[q] for q in range(3))
                    cost.append((r.stats["cycles"], r.stats["steps"], r.stats["passes"],
                                 r.stats["hw_s"], wall, same))
            where = f"yes ({on_array})" if on_array else "no (host closed forms)"
            side = fine_shape((256, 256), scale, MARGIN if on_array and scale > 1 else 0)[1]
            row = (f"| {metric} | x{scale} | about 1/{scale} px | {where} | "
                   f"{np.mean(per_set):.4f} | {min(per_set):.4f} | {side} PEs, "
                   f"{side * side:,} pixels |")
            if cost:
                cyc, steps, passes, hw, wall, same = map(np.array, zip(*cost))
                row += (f" {np.sum(cyc) / np.sum(steps):,.0f} | {np.mean(steps):.0f}, "
                        f"{np.mean(passes):.1f} | {np.mean(hw):.1f} (max {np.max(hw):.1f}) | "
                        f"{np.mean(wall):.1f} (max {np.max(wall):.1f}) | "
                        f"{'yes' if same.all() else f'NO ({int((~same).sum())} sets)'} |")
            else:
                row += " - | - | - | - | - |"
            print(row)


def _host_only_jaccards(xy, eu, metric, tau_fn, meet_fn) -> list[float]:
    from host.pebble_pond import as_points

    xy, _ = as_points(xy, (256, 256))
    ii, jj = np.triu_indices(len(xy), 1)
    d = xy[jj] - xy[ii]
    t = meet_fn(d[:, 0], d[:, 1], metric)
    mid = (xy[ii] + xy[jj]) // 2
    reach = tau_fn(mid[:, None, 0] - xy[None, :, 0], mid[:, None, 1] - xy[None, :, 1], metric)
    cov = reach <= (t[:, None] - 1)
    rows = np.arange(len(ii))
    cov[rows, ii] = False
    cov[rows, jj] = False
    waves = cov.sum(axis=1)
    out = []
    for k in range(3):
        dig = {(int(a), int(b)) for a, b, w in zip(ii, jj, waves) if w <= k}
        out.append(graph_agreement(dig, eu[k])["jaccard"])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer growth points and sets "
                    "(default: all)")
    ap.add_argument("--no-quality", action="store_true", help="skip the GG(k) comparison "
                    "(default: run it)")
    ap.add_argument("--only", choices=("all", "speed", "euclid", "schedules", "fine",
                                       "labels"),
                    default="all",
                    help="run one section (default: all)")
    ap.add_argument("--seed", type=int, default=None,
                    help="first evaluation seed (default: drawn at random and printed)")
    args = ap.parse_args(argv)
    seed = args.seed if args.seed is not None else \
        int(np.random.SeedSequence().entropy % 1_000_000)
    print(f"evaluation seed: {seed}")
    print("warming up (numba compile)...", file=sys.stderr)
    run(random_points(4, (16, 16), 0), (16, 16))
    if args.only in ("all", "euclid"):
        euclid_section(seed, args.quick)
    if args.only in ("all", "schedules"):
        schedules_section(seed + 100, args.quick)
    if args.only in ("all", "fine"):
        fine_section(seed + 200, args.quick)
    if args.only in ("all", "labels"):
        labels_section(seed + 300, args.quick)
    if args.only in ("all", "speed"):
        speed_section(args)
    return 0


def labels_section(seed: int, quick: bool) -> None:
    """The one-pass label program's targets: ``bench/pond_labels.py``'s tables, here."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).with_name("pond_labels.py")
    spec = importlib.util.spec_from_file_location("pond_labels", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    print(f"\n## One pass by label propagation (bench/pond_labels.py, seed {seed})\n")
    mod.main(["--seed", str(seed), *(["--quick"] if quick else [])])


def speed_section(args) -> None:
    """The cycle and wall-time tables, and the quality table unless --no-quality."""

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


if __name__ == "__main__":
    sys.exit(main())
