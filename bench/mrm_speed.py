"""``exact`` against ``naive`` two-on-two matching, side by side in one run.

    PYTHONPATH=. python bench/mrm_speed.py [--full-naive] [--repeats 3]

Instances: a polygon model of M features (M/2 vertices and M/2 segments, bench/mrm_trials.py)
and a scene holding all of it under a random similarity with noise, plus clutter to N = 2M
(50 % real), seed 1000 + M.  "points" keeps positions only and one kind (so every model pair
meets every ordered data pair: M(M-1)/2 * N(N-1) transforms); "positions" keeps the vertex and
segment kinds; "attributes" uses kinds and all attributes.
For each, the wall time of ``match(method="exact")`` (best of --repeats, numba compiled
beforehand) and of ``method="naive"``, their ratio, and whether both return the same bits.

``naive`` solves about M^2 N^2 / 2 assignments; above M = 20 it is timed on a random sample of
2000 of its candidate transforms and the full time extrapolated linearly (marked "est."),
unless --full-naive is given, which runs it in full (minutes) and checks the bits.
Then the growth of ``exact`` alone with M and N.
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


def instance(M: int, N: int | None = None, seed: int | None = None):
    N = 2 * M if N is None else N
    trial = make_trial(1000 + M if seed is None else seed, real_fraction=M / N,
                       missing=(0.0, 0.0), n_vertices=(M // 2, M // 2), overlap=False)
    return trial.model, trial.scene


def one_kind(fs):
    return mrm.FeatureSet(fs.xy)


def best_time(f, repeats):
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def naive_time(model, scene, full: bool, sample: int = 2000, seed: int = 0):
    """(seconds, bits or None, estimated?)"""
    if full:
        t0 = time.perf_counter()
        m = mrm.match(model, scene, method="naive")
        return time.perf_counter() - t0, m.bits, False
    p = mrm._Problem(model, scene, s_a=5.5, weights=None, length=0.0, model_term=False,
                     criterion="mrm")
    cands = mrm._Candidates(p)
    zs, ts = [], []
    for k in range(len(cands.ii)):
        _, z, t = cands.for_model_pair(k)
        zs.append(z)
        ts.append(t)
    z, t = np.concatenate(zs), np.concatenate(ts)
    pick = np.random.default_rng(seed).choice(len(z), size=min(sample, len(z)), replace=False)
    t0 = time.perf_counter()
    for q in pick:
        mrm.padded_assignment(p.cost_matrix(complex(z[q]), complex(t[q])), p.s_a)
    per = (time.perf_counter() - t0) / len(pick)
    return per * len(z), None, True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full-naive", action="store_true",
                    help="run naive in full at every size (M = 30 takes minutes)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 30])
    ap.add_argument("--labels", nargs="+", default=["points", "positions", "attributes"],
                    choices=["points", "positions", "attributes"],
                    help="points: one kind, positions only (every model pair against every "
                         "ordered data pair); positions: vertex and segment kinds, no "
                         "attributes; attributes: kinds and all attributes")
    ap.add_argument("--no-growth", action="store_true", help="skip the growth table")
    args = ap.parse_args(argv)

    model, scene = instance(10)
    mrm.match(model, scene)                 # compile the numba kernel outside the timings
    print("| M | N | features | candidates | assignments (exact) | exact s | naive s | "
          "naive / exact | same bits |")
    print("|---|---|---|---|---|---|---|---|---|")
    for M in args.sizes:
        for label in args.labels:
            model, scene = instance(M)
            if label in ("positions", "points"):
                model, scene = model.without_attributes(), scene.without_attributes()
            if label == "points":
                model, scene = one_kind(model), one_kind(scene)
            te, ex = best_time(lambda: mrm.match(model, scene), args.repeats)
            full = args.full_naive or M <= 20
            print(f"  M={M} {label}: exact {te:.3f} s, running naive "
                  f"({'full' if full else 'sampled'}) ...", file=sys.stderr, flush=True)
            tn, nbits, est = naive_time(model, scene, full)
            same = "n/a (sampled)" if nbits is None else \
                ("yes" if abs(nbits - ex.bits) < 1e-9 else f"NO ({nbits:.6f} vs {ex.bits:.6f})")
            print(f"| {M} | {len(scene)} | {label} | {ex.candidates} | {ex.assignments} | "
                  f"{te:.3f} | {tn:.1f}{' est.' if est else ''} | {tn / te:.0f} | {same} |",
                  flush=True)

    if args.no_growth:
        return 0
    print("\nGrowth of exact (points: one kind, positions only, best of "
          f"{args.repeats}; N = 2M and N = 4M):\n")
    print("| M | N | candidates | assignments | exact s |")
    print("|---|---|---|---|---|")
    rows = []
    for M in (10, 20, 30, 40, 50):
        for factor in (2, 4):
            model, scene = instance(M, factor * M)
            model, scene = one_kind(model), one_kind(scene)
            te, ex = best_time(lambda: mrm.match(model, scene), args.repeats)
            rows.append((M, factor * M, te))
            print(f"| {M} | {factor * M} | {ex.candidates} | {ex.assignments} | {te:.3f} |",
                  flush=True)
    for factor in (2, 4):
        pts = [(math.log(M), math.log(t)) for M, N, t in rows if factor * M == N]
        slope = np.polyfit(*zip(*pts), 1)[0]
        print(f"\nN = {factor}M: time grows about as M^{slope:.1f} "
              f"(candidates grow as M^4)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
