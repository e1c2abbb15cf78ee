"""Speed of the exact two-on-two search against naive, and its growth with M and N.

    PYTHONPATH=. python bench/mrm_speed.py [--sizes 10 20 40 60 100] [--factors 1]
        [--naive-max 20] [--timeout 60] [--seed S] [--positions]

Instances: a polygon model of M features (M/2 vertices and M/2 segments with their
attributes, bench/mrm_trials.py) and a scene holding all of it under a random similarity
with noise, plus clutter to N = factor * M, each from a seed drawn at run time (or
--seed) and printed.  For each size: the CPU time of ``match(method="exact")`` (numba
compiled beforehand; CPU time, since the machine is shared), the candidates and
assignments, and, up to --naive-max model features, the time of ``method="naive"``, the
ratio and whether both give the same bits (within 1e-9).  Each exact run has a --timeout
(seconds of wall time): a run that hits it is printed as incomplete (">") and left out
of the fit.  Last, per factor, the growth exponent fitted to log time against log M.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mrm_trials import make_trial

import host.matching.mrm as mrm


def instance(M: int, N: int, seed: int):
    """(model, scene): M model features (M/2 vertices, M/2 segments), N scene features."""
    trial = make_trial(seed, real_fraction=M / N, missing=(0.0, 0.0),
                       n_vertices=(M // 2, M // 2), overlap=False)
    return trial.model, trial.scene


def cpu(f):
    t0 = time.process_time()
    out = f()
    return time.process_time() - t0, out


def row(M: int, factor: int, seed: int, args) -> tuple[float, bool]:
    model, scene = instance(M, factor * M, seed)
    if args.positions:
        model, scene = model.without_attributes(), scene.without_attributes()
    te, ex = cpu(lambda: mrm.match(model, scene, timeout=args.timeout))
    naive = "-"
    same = "-"
    if args.naive_max >= M and ex.complete:
        tn, nv = cpu(lambda: mrm.match(model, scene, method="naive"))
        naive = f"{tn:.3f} ({tn / te:.0f}x)"
        same = "yes" if abs(nv.bits - ex.bits) <= 1e-9 else f"NO ({nv.bits:.6f} vs {ex.bits:.6f})"
    mark = "" if ex.complete else ">"
    print(f"| {M} | {len(scene)} | {seed} | {ex.candidates} | {ex.assignments} | "
          f"{mark}{te:.3f} | {ex.bits:.3f} | {naive} | {same} |", flush=True)
    return te, ex.complete


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[2:]))
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 40, 60, 100],
                    help="model sizes M (even; default 10 20 40 60 100)")
    ap.add_argument("--factors", type=int, nargs="+", default=[1],
                    help="N = factor * M (default 1)")
    ap.add_argument("--naive-max", type=int, default=20,
                    help="run naive up to this M (default 20; naive is O(M^2 N^2) "
                         "assignments)")
    ap.add_argument("--timeout", type=float, default=60.0,
                    help="wall-time limit of each exact run, seconds (default 60)")
    ap.add_argument("--seed", type=int, default=None,
                    help="base seed (default: drawn at run time); size M, factor f uses "
                         "seed + 100 M + f")
    ap.add_argument("--positions", action="store_true",
                    help="drop the attributes (kinds and positions only; default: "
                         "keep them)")
    args = ap.parse_args(argv)
    if any(M < 4 or M % 2 for M in args.sizes):
        ap.error("--sizes must be even numbers >= 4")
    base = int(np.random.SeedSequence().entropy % 10**6) if args.seed is None else args.seed
    print(f"base seed {base} ({'positions only' if args.positions else 'with attributes'}; "
          "CPU seconds)\n")
    model, scene = instance(10, 20, base)
    mrm.match(model, scene)                 # compile the numba kernels outside the timings
    print("| M | N | seed | candidates | assignments | exact s | bits | naive s (ratio) | "
          "same bits |")
    print("|---|---|---|---|---|---|---|---|---|")
    times: dict[int, list[tuple[int, float]]] = {f: [] for f in args.factors}
    for M in args.sizes:
        for f in args.factors:
            te, complete = row(M, f, base + 100 * M + f, args)
            if complete:
                times[f].append((M, te))
    print()
    for f, pts in times.items():
        pts = [(M, t) for M, t in pts if t > 0]
        if len(pts) >= 2:
            slope = np.polyfit([math.log(M) for M, _ in pts], [math.log(t) for _, t in pts],
                               1)[0]
            print(f"N = {f}M: exact time grows as M^{slope:.2f} over M = "
                  f"{pts[0][0]}..{pts[-1][0]} (complete runs only)")
        else:
            print(f"N = {f}M: too few complete runs to fit a growth exponent")
    return 0


if __name__ == "__main__":
    sys.exit(main())
