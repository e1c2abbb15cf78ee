"""How often the global optimum of s(p) is not a two-on-two transform (the 1989 report's
Monte Carlo experiment, section "Numerical optimization").

    PYTHONPATH=. python bench/mrm_global.py [--trials 100] [--seed-start S]
        [--modes positions attributes] [--model-size 6 12] [--noise 1.0]
        [--missing 0.0 0.3] [--clutter 0.0 0.5] [--max-boxes 20000] [--tolerance 0.01]

Each trial (seed = seed start + trial number, the start drawn at run time unless given,
and printed): a random model of M points (M uniform in --model-size) in a 100 x 100
square; the data are the model under a random similarity (scale 0.5-2, any rotation,
shift up to 50), with Gaussian position noise of --noise pixels (data frame), a fraction
of the model missing (uniform in --missing) and clutter points added (a fraction of M,
uniform in --clutter).  With attributes each point also has a length (noise 5 %) and a
slope (noise 0.05 rad), both turned and scaled with the points.  Every trial runs in
each of --modes.

Per trial and mode: ``match(method="exact")`` (the best two-on-two transform),
``refine=True`` (Nelder-Mead from it) and ``method="global"`` (branch and bound plus
random adaptive search, seeded with the trial's seed), CPU seconds each.  A trial's
global optimum is **not two-on-two** when global's size is below exact's by more than
1e-6 bits (also counted: by more than 0.1 bit).  Printed: that fraction with a 95 %
Wilson interval, the distribution of the size difference exact - global and of the pose
difference between the two (the largest displacement of a model point, in model pixels,
between the exact and the global transform), how often global proved its optimum within
--tolerance (and within 0.1 bit) with the proven gaps, and the time per trial of each
method, side by side; every odd trial (not two-on-two, global above refine, not proved)
is printed too.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from tqdm import tqdm

import host.matching.mrm as mrm
from host.matching.mrm import Attribute, FeatureSet, Transform

#: The size difference beyond which a global optimum is not a two-on-two transform, bits.
TIE = 1e-6
#: A difference that matters, bits.
MINOR = 0.1


def trial(seed: int, args, attributes: bool) -> tuple[FeatureSet, FeatureSet, Transform]:
    """(model, data, the true transform data -> model) of one trial."""
    rng = np.random.default_rng(seed)
    m = int(rng.integers(args.model_size[0], args.model_size[1] + 1))
    model_xy = rng.uniform(0, 100, (m, 2))
    T = Transform(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-np.pi, np.pi),
                  float(np.exp(rng.uniform(math.log(0.5), math.log(2.0)))))
    n_miss = round(rng.uniform(*args.missing) * m)
    keep = np.sort(rng.permutation(m)[:max(2, m - n_miss)])
    real = T.inverse().apply(model_xy[keep]) + rng.normal(0, args.noise, (len(keep), 2))
    lo, hi = real.min(0) - 20, real.max(0) + 20
    n_clutter = round(rng.uniform(*args.clutter) * m)
    data_xy = np.vstack([real, rng.uniform(lo, hi, (n_clutter, 2))])
    if not attributes:
        return FeatureSet(model_xy), FeatureSet(data_xy), T
    info = [Attribute("length", "length", 0.5), Attribute("slope", "slope", 4.0)]
    ma = np.column_stack([rng.uniform(5, 30, m), rng.uniform(0, np.pi, m)])
    da_real = np.column_stack([ma[keep, 0] / T.s * (1 + rng.normal(0, 0.05, len(keep))),
                               np.mod(ma[keep, 1] - T.theta
                                      + rng.normal(0, 0.05, len(keep)), np.pi)])
    da_clutter = np.column_stack([rng.uniform(5, 30, n_clutter) / T.s,
                                  rng.uniform(0, np.pi, n_clutter)])
    return (FeatureSet(model_xy, attributes=ma, attribute_info=info),
            FeatureSet(data_xy, attributes=np.vstack([da_real, da_clutter]),
                       attribute_info=info), T)


def cpu(f):
    t0 = time.process_time()
    out = f()
    return time.process_time() - t0, out


def pose_difference(model: FeatureSet, a: Transform, b: Transform) -> float:
    """The largest distance, over the model's points, between the model point and its
    image under b after a's inverse (model pixels)."""
    back = b.apply(a.inverse().apply(model.xy))
    return float(np.hypot(*(back - model.xy).T).max())


def run_one(seed: int, args, attributes: bool) -> dict:
    model, data, _T = trial(seed, args, attributes)
    te, ex = cpu(lambda: mrm.match(model, data))
    tr, rf = cpu(lambda: mrm.match(model, data, refine=True))
    tg, gl = cpu(lambda: mrm.match(model, data, method="global", seed=seed,
                                   max_boxes=args.max_boxes, tolerance=args.tolerance))
    return {"seed": seed, "mode": "attributes" if attributes else "positions",
            "M": len(model), "N": len(data), "exact": ex.bits, "refine": rf.bits,
            "global": gl.bits, "diff": ex.bits - gl.bits, "proved": gl.proved,
            "gap": gl.gap_bits, "boxes": gl.boxes,
            "pose": pose_difference(model, ex.transform, gl.transform),
            "t_exact": te, "t_refine": tr, "t_global": tg}


def wilson(k: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson interval of a proportion k / n."""
    if n == 0:
        return (math.nan, math.nan)
    z = 1.96
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, c - h), min(1.0, c + h))


def odd(r: dict) -> list[str]:
    why = []
    if r["diff"] > TIE:
        why.append(f"not two-on-two (by {r['diff']:.4f} bits)")
    if r["global"] > r["refine"] + TIE:
        why.append(f"global above refine by {r['global'] - r['refine']:.4f} bits")
    if not r["proved"]:
        why.append(f"not proved (gap {r['gap']:.3f} bits)")
    return why


def summary(rows: list[dict], mode: str) -> None:
    n = len(rows)
    if n == 0:
        return
    diff = np.array([r["diff"] for r in rows])
    k1, k2 = int((diff > TIE).sum()), int((diff > MINOR).sum())
    lo1, hi1 = wilson(k1, n)
    lo2, hi2 = wilson(k2, n)
    below = diff[diff > TIE]
    pose = np.array([r["pose"] for r in rows if r["diff"] > TIE])
    proved = sum(r["proved"] for r in rows)
    print(f"\n{mode}: {n} trials")
    print(f"  global optimum not two-on-two (> {TIE:g} bits below exact): {k1}/{n} = "
          f"{100 * k1 / n:.1f} % (95 % CI {100 * lo1:.1f}-{100 * hi1:.1f} %)")
    print(f"  ... by more than {MINOR:g} bit: {k2}/{n} = {100 * k2 / n:.1f} % "
          f"(95 % CI {100 * lo2:.1f}-{100 * hi2:.1f} %)")
    for name, v in (("size difference exact - global, all trials, bits", diff),
                    ("size difference where not two-on-two, bits", below),
                    ("pose difference where not two-on-two, model px", pose)):
        if len(v):
            print(f"  {name}: median {np.median(v):.4g}, 90th percentile "
                  f"{np.percentile(v, 90):.4g}, max {v.max():.4g}")
    refine_gain = np.array([r["exact"] - r["refine"] for r in rows])
    print(f"  refine below exact by > {TIE:g} bits: {int((refine_gain > TIE).sum())}/{n}; "
          f"global below refine by > {TIE:g}: "
          f"{sum(r['refine'] - r['global'] > TIE for r in rows)}/{n}")
    near = sum(r["gap"] <= MINOR for r in rows)
    gaps = np.array([r["gap"] for r in rows])
    print(f"  global proved optimal within --tolerance: {proved}/{n}; within {MINOR:g} bit: "
          f"{near}/{n}; proven gap median {np.median(gaps):.3g}, 90th percentile "
          f"{np.percentile(gaps, 90):.3g}, max {gaps.max():.3g} bits; median boxes "
          f"{np.median([r['boxes'] for r in rows]):.0f}")
    te, tr, tg = (np.mean([r[k] for r in rows]) for k in ("t_exact", "t_refine", "t_global"))
    print(f"  CPU s per trial: exact {te:.3f} | refine {tr:.3f} ({tr / te:.1f}x) | "
          f"global {tg:.3f} ({tg / te:.0f}x)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__)
    ap.add_argument("--trials", type=int, default=100, help="trials (default 100)")
    ap.add_argument("--seed-start", type=int, default=None,
                    help="seed of the first trial (default: drawn at run time, printed)")
    ap.add_argument("--modes", nargs="+", choices=("positions", "attributes"),
                    default=["positions", "attributes"],
                    help="run each trial on positions only and/or with attributes "
                         "(default both)")
    ap.add_argument("--model-size", type=int, nargs=2, default=[6, 12], metavar=("LO", "HI"),
                    help="model points, uniform in LO..HI (default 6 12)")
    ap.add_argument("--noise", type=float, default=1.0,
                    help="position noise sigma, data pixels (default 1.0)")
    ap.add_argument("--missing", type=float, nargs=2, default=[0.0, 0.3],
                    help="fraction of the model missing, uniform (default 0.0 0.3)")
    ap.add_argument("--clutter", type=float, nargs=2, default=[0.0, 0.5],
                    help="clutter points as a fraction of M, uniform (default 0.0 0.5)")
    ap.add_argument("--max-boxes", type=int, default=mrm.DEFAULT_MAX_BOXES,
                    help=f"global: box budget (default {mrm.DEFAULT_MAX_BOXES})")
    ap.add_argument("--tolerance", type=float, default=mrm.DEFAULT_TOLERANCE,
                    help=f"global: bits of the proof (default {mrm.DEFAULT_TOLERANCE})")
    args = ap.parse_args()
    start = (int(np.random.default_rng().integers(10**6)) if args.seed_start is None
             else args.seed_start)
    print(f"seeds {start}..{start + args.trials - 1} (--seed-start {start}); modes "
          f"{' '.join(args.modes)}; noise {args.noise} px; M {args.model_size}; missing "
          f"{args.missing}; clutter {args.clutter}; max boxes {args.max_boxes}; "
          f"tolerance {args.tolerance}", flush=True)
    warm = FeatureSet([[0, 0], [10, 0], [10, 5]])        # numba compiles before timing
    for method in ("exact", "global"):
        mrm.match(warm, warm, method=method, max_boxes=10)
    rows: list[dict] = []
    jobs = [(start + k, mode) for k in range(args.trials) for mode in args.modes]
    for seed, mode in tqdm(jobs, desc="trials", mininterval=5):
        r = run_one(seed, args, mode == "attributes")
        rows.append(r)
        why = odd(r)
        if why:
            tqdm.write(f"odd trial seed {seed} {mode} M={r['M']} N={r['N']}: exact "
                       f"{r['exact']:.4f} refine {r['refine']:.4f} global {r['global']:.4f}"
                       f" pose {r['pose']:.3f} px: " + "; ".join(why))
    for mode in args.modes:
        summary([r for r in rows if r["mode"] == mode], mode)


if __name__ == "__main__":
    main()
