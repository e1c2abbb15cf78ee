"""The paper's Fig. 7 table, and baselines on the very same trials.

    PYTHONPATH=. python bench/fig7.py [--trials 200] [--sweep-trials 50] [--json OUT]

Trials follow the protocol of bench/mrm_trials.py: a random polygon model, a scene by a
random similarity (any rotation, scale in [0.5, 2], any translation) with position noise
(sigma = 1 scene unit), 10-35 % of the model's features missing, an overlapping polygon and
synthetic clutter until at most 42 % of the scene's features are real.  Trial k uses seed k
(the sweep uses seeds 10000 + k).

A match is correct (fixed before any run) when the recovered transform maps the model's
polygon vertices within a mean of 3 noise sigmas (model units) of their true instances and
more than half of the true correspondences are recovered (for the baselines, the
correspondences are the paper's assignment at their transform).

Methods, each on the strategy's features:
  mrm        host.mrm.match (exact two-on-two, S_a = 5.5)
  mse        the same search with the least-squares position criterion (criterion="mse"),
             positions only (strategies 1 and 3)
  ransac     skimage.measure.ransac + SimilarityTransform over all same-kind model-data pairs
  ransac+p   the same with the scale prior s in [0.5, 2] (is_model_valid)
  descr      nearest neighbours in invariant vertex attributes (degree, angle gaps), then
             cv2.estimateAffinePartial2D (RANSAC); only where vertex attributes are used
  cpd        pycpd.RigidRegistration (rigid with scale), on normalised positions
  icp        trimmed ICP (40 % kept), 12 rotation starts, same-kind nearest neighbours
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mrm_trials import STRATEGIES, is_correct, make_trial, transform_error

from host.matching.mrm import Transform, match, representation_size, two_on_two

RANSAC_TRIALS = 3000
RESIDUAL = 4.0          # model units, for every RANSAC variant
METHODS = ("mrm", "mse", "ransac", "ransac+p", "descr", "cpd", "icp")


# -- baselines ------------------------------------------------------------------------------
def _transform_from_map(f) -> Transform:
    pts = np.array([[0.0, 0.0], [100.0, 0.0]])
    return two_on_two(f(pts), pts)


def run_ransac(model, scene, seed, prior: bool):
    from skimage.measure import ransac
    from skimage.transform import SimilarityTransform

    mk, dk = np.array(model.kinds), np.array(scene.kinds)
    mi, di = np.nonzero(mk[:, None] == dk[None, :])
    src, dst = scene.xy[di], model.xy[mi]

    def valid(tf, *args):
        return 0.5 <= tf.scale <= 2.0

    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tf, _inliers = ransac((src, dst), SimilarityTransform, min_samples=2,
                             residual_threshold=RESIDUAL, max_trials=RANSAC_TRIALS,
                             is_model_valid=valid if prior else None, rng=seed)
    if tf is None:
        return None
    m = np.asarray(tf.params)
    return Transform(float(m[0, 2]), float(m[1, 2]), math.atan2(m[1, 0], m[0, 0]),
                     float(math.hypot(m[0, 0], m[1, 0])))


def _vertex_descriptor(fs):
    names = fs.attribute_names
    cols = [names.index(c) for c in ("enter0", "enter1", "enter2")]
    deg = fs.attributes[:, names.index("segments")]
    out = []
    for row, d in zip(fs.attributes[:, cols], deg):
        a = np.sort(row[~np.isnan(row)])
        gaps = np.diff(np.concatenate([a, [a[0] + 2 * np.pi]])) if len(a) else np.zeros(1)
        out.append([3.0 * d, gaps.min(), gaps.max()])
    return np.array(out)


def run_descriptor(model, scene, seed):
    import cv2
    from scipy.spatial import cKDTree

    mv = [i for i, k in enumerate(model.kinds) if k == "vertex"]
    dv = [i for i, k in enumerate(scene.kinds) if k == "vertex"]
    if len(mv) < 2 or len(dv) < 2:
        return None
    md = _vertex_descriptor(model.subset(mv))
    dd = _vertex_descriptor(scene.subset(dv))
    _, nn = cKDTree(md).query(dd, k=min(2, len(mv)))
    nn = nn.reshape(len(dv), -1)
    src = np.repeat(scene.xy[dv], nn.shape[1], axis=0).astype(np.float32)
    dst = model.xy[mv][nn.ravel()].astype(np.float32)
    cv2.setRNGSeed(seed)
    A, _ = cv2.estimateAffinePartial2D(src, dst, method=cv2.RANSAC,
                                       ransacReprojThreshold=RESIDUAL, maxIters=2000,
                                       confidence=0.995)
    if A is None:
        return None
    return Transform(float(A[0, 2]), float(A[1, 2]), math.atan2(A[1, 0], A[0, 0]),
                     float(math.hypot(A[0, 0], A[1, 0])))


def _normalise(xy):
    c = xy.mean(axis=0)
    r = math.sqrt(((xy - c) ** 2).sum(axis=1).mean())
    return c, r


def run_cpd(model, scene, seed):
    from pycpd import RigidRegistration

    cm, rm = _normalise(model.xy)
    cu, ru = _normalise(scene.xy)
    X = (model.xy - cm) / rm
    Y = (scene.xy - cu) / ru
    reg = RigidRegistration(X=X, Y=Y, w=0.5, max_iterations=100, tolerance=1e-6)
    reg.register()
    s, R, t = reg.s, reg.R, reg.t

    def f(u):
        return (s * ((u - cu) / ru) @ R + t) * rm + cm

    return _transform_from_map(f)


def _fit_similarity(u, x):
    """Least-squares similarity x ~ z u + t (complex form, Umeyama without reflection)."""
    uc = u[:, 0] + 1j * u[:, 1]
    xc = x[:, 0] + 1j * x[:, 1]
    um, xm = uc.mean(), xc.mean()
    den = (np.abs(uc - um) ** 2).sum()
    if den == 0:
        return None
    z = ((xc - xm) * np.conj(uc - um)).sum() / den
    return z, xm - z * um


def run_icp(model, scene, seed, starts: int = 12, keep: float = 0.4, iterations: int = 40):
    from scipy.spatial import cKDTree

    mk, dk = np.array(model.kinds), np.array(scene.kinds)
    trees = {k: (cKDTree(model.xy[mk == k]), np.flatnonzero(mk == k)) for k in set(mk)}
    cm, rm = _normalise(model.xy)
    cu, ru = _normalise(scene.xy)
    uc = scene.xy[:, 0] + 1j * scene.xy[:, 1]
    best = (math.inf, None)
    n_keep = max(2, round(keep * len(scene)))
    for k in range(starts):
        th = 2 * math.pi * k / starts
        z = rm / ru * complex(math.cos(th), math.sin(th))
        t = complex(*cm) - z * complex(*cu)
        score = math.inf
        for _ in range(iterations):
            mapped = z * uc + t
            mxy = np.column_stack([mapped.real, mapped.imag])
            dist = np.full(len(scene), np.inf)
            idx = np.zeros(len(scene), dtype=int)
            for kind, (tree, where) in trees.items():
                sel = dk == kind
                if sel.any():
                    d, j = tree.query(mxy[sel])
                    dist[sel], idx[sel] = d, where[j]
            order = np.argsort(dist)[:n_keep]
            fit = _fit_similarity(scene.xy[order], model.xy[idx[order]])
            if fit is None:
                break
            z, t = fit
            new = float((dist[order] ** 2).mean())
            if abs(score - new) < 1e-9:
                break
            score = new
        if score < best[0]:
            best = (score, (z, t))
    if best[1] is None:
        return None
    return Transform.from_complex(*best[1])


# -- one trial --------------------------------------------------------------------------------
def run_methods(trial, strategy: int, methods=METHODS):
    model, scene, pairs = trial.for_strategy(strategy)
    uses_vertex_attrs = STRATEGIES[strategy]["vertex_attributes"]
    out = {}
    for name in methods:
        if name == "descr" and not uses_vertex_attrs:
            continue
        t0 = time.perf_counter()
        try:
            if name == "mrm":
                m = match(model, scene)
                T, found = m.transform, m.pairs
            elif name == "mse":
                m = match(model, scene, criterion="mse")
                T, found = m.transform, m.pairs
            else:
                T = {"ransac": lambda: run_ransac(model, scene, trial.seed, False),
                     "ransac+p": lambda: run_ransac(model, scene, trial.seed, True),
                     "descr": lambda: run_descriptor(model, scene, trial.seed),
                     "cpd": lambda: run_cpd(model, scene, trial.seed),
                     "icp": lambda: run_icp(model, scene, trial.seed)}[name]()
                found = None
        except Exception as exc:
            print(f"  trial {trial.seed} {name}: {type(exc).__name__}: {exc}", file=sys.stderr)
            T, found = None, []
        wall = time.perf_counter() - t0
        if T is not None and found is None:
            if T.s > 0 and math.isfinite(T.s):
                found = representation_size(model, scene, T).pairs
            else:
                found = []
        ok = T is not None and is_correct(trial, T, found or [], pairs)
        err = transform_error(trial, T) / trial.sigma_model if T is not None else math.inf
        out[name] = (bool(ok), wall, err)
    return out


#: Methods that see positions and kinds only: strategies 2 and 4 give them the same input as
#: 1 and 3, so they run once per feature set and their result is shared.
POSITION_ONLY = ("ransac", "ransac+p", "cpd", "icp")


def run_block(seeds, strategies, label, methods=METHODS, **trial_kw):
    results = {s: {m: [] for m in methods} for s in strategies}
    t_start = time.perf_counter()
    for n, seed in enumerate(seeds):
        trial = make_trial(seed, **trial_kw)
        done = {}
        for s in strategies:
            twin = {2: 1, 4: 3}.get(s)
            todo = [m for m in methods if not (twin in done and m in POSITION_ONLY)]
            # the least-squares criterion runs on positions only (strategies 1 and 3): with
            # attributes its bound prunes too little to finish 200 trials in reasonable time
            if STRATEGIES[s]["vertex_attributes"] or STRATEGIES[s]["segment_attributes"]:
                todo = [m for m in todo if m != "mse"]
            out = run_methods(trial, s, todo)
            if twin in done:
                out.update({m: done[twin][m] for m in POSITION_ONLY if m in done[twin]})
            done[s] = out
            for name, r in out.items():
                results[s][name].append(r)
        if (n + 1) % 10 == 0 or n + 1 == len(seeds):
            el = time.perf_counter() - t_start
            acc = " ".join(f"s{s}:{100 * np.mean([r[0] for r in results[s]['mrm']]):.0f}%"
                           for s in strategies)
            print(f"[{label}] {n + 1}/{len(seeds)} trials, {el:.0f} s, mrm {acc}",
                  file=sys.stderr, flush=True)
    return results


def summarise(rs):
    if not rs:
        return None
    return {"correct": 100.0 * float(np.mean([r[0] for r in rs])),
            "mean_s": float(np.mean([r[1] for r in rs])),
            "median_err_sigmas": float(np.median([r[2] for r in rs])), "n": len(rs)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200,
                    help="trials per strategy, seeds 0.. (default %(default)s)")
    ap.add_argument("--sweep-trials", type=int, default=50,
                    help="trials per sweep row, seeds 10000.. (default %(default)s)")
    ap.add_argument("--no-sweep", action="store_true",
                    help="skip the sweeps (default: run them)")
    ap.add_argument("--json", help="write all figures to this JSON file "
                    "(default: not written)")
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS,
                    help="run only these methods (default all)")
    args = ap.parse_args(argv)
    methods = tuple(args.methods)
    warm = make_trial(0).for_strategy(4)
    match(warm[0], warm[1])                 # compile the numba kernel outside the timings

    table = run_block(range(args.trials), list(STRATEGIES), "fig7", methods=methods)
    summary = {"fig7": {s: {m: summarise(r) for m, r in table[s].items()} for s in table}}
    print(f"## Fig. 7: {args.trials} trials per strategy (seeds 0..{args.trials - 1}), "
          "42 % real, 10-35 % missing\n")
    print("% correct (mean seconds per trial)\n")
    print("| strategy | paper | " + " | ".join(methods) + " |")
    print("|---|---|" + "---|" * len(methods))
    for s, st in STRATEGIES.items():
        cells = []
        for m in methods:
            v = summary["fig7"][s][m]
            cells.append("n/a" if v is None else f"{v['correct']:.1f} ({v['mean_s']:.3f})")
        print(f"| {s} | {st['paper']} | " + " | ".join(cells) + " |")

    if not args.no_sweep:
        seeds = range(10000, 10000 + args.sweep_trials)
        sweep = {}
        for frac in (0.5, 0.4, 0.3, 0.2):
            r = run_block(seeds, [3, 4], f"real {frac:.0%}", methods=methods,
                          real_fraction=frac)
            sweep[f"real {frac:.0%}"] = r
        for miss in ((0.0, 0.1), (0.3, 0.4), (0.5, 0.6), (0.7, 0.75)):
            r = run_block(seeds, [3, 4], f"missing {miss[0]:.0%}-{miss[1]:.0%}",
                          methods=methods, missing=miss)
            sweep[f"missing {miss[0]:.0%}-{miss[1]:.0%}"] = r
        summary["sweep"] = {k: {s: {m: summarise(rr) for m, rr in v[s].items()} for s in v}
                            for k, v in sweep.items()}
        for s in (3, 4):
            print(f"\n## Sweep, strategy {s}: % correct, {args.sweep_trials} trials per row "
                  f"(seeds 10000..{10000 + args.sweep_trials - 1})\n")
            print("| scene | " + " | ".join(methods) + " |")
            print("|---|" + "---|" * len(methods))
            for k, v in summary["sweep"].items():
                cells = ["n/a" if v[s][m] is None else f"{v[s][m]['correct']:.0f}"
                         for m in methods]
                print(f"| {k} | " + " | ".join(cells) + " |")
    if args.json:
        from host.files import atomic_write_json

        atomic_write_json(args.json, summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
