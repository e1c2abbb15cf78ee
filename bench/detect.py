"""Photointerpretation on generated scenes: this pipeline against OpenCV/scikit-image baselines.

Side by side on the same held-out scenes (seeds drawn at random unless --seed-start is
given; printed): the MRM pipeline with skeleton, edge (the Popeye steps; and Canny/Hough)
and both features; ORB and AKAZE keypoints + BFMatcher + cv2.estimateAffinePartial2D
(RANSAC) per model; rotated and scaled cv2.matchTemplate; chamfer matching on
cv2.distanceTransform of edges; skimage.measure.ransac with a similarity model over ORB
putative pairs.  Precision, recall, pose (outline) error, false alarms on empty scenes and
time per scene, per method and difficulty.

    PYTHONPATH=. python bench/detect.py --scenes 200
    PYTHONPATH=. python bench/detect.py --scenes 20 --methods skeleton,edges,both --per-scene
"""

from __future__ import annotations

import argparse
import math
import time
from collections import defaultdict

import numpy as np

from host.photointerp import detect, prepare_library, score
from host.photointerp.pipeline import MIN_FIT
from host.scenes import Pose, generate, load_library

ANGLES = np.arange(0, 360, 20)
GRID_SCALES = (0.65, 0.85, 1.1, 1.45)


def _template(model, scale=1.0):
    from scipy import ndimage

    mask, off = model.mask(scale=scale, margin=6)
    img = ndimage.gaussian_filter(np.where(mask, 220.0, 100.0), 0.8)
    return img.astype(np.uint8), mask, off


def keypoint_baseline(kind):
    import cv2

    if kind == "orb":
        det, norm = cv2.ORB_create(1500), cv2.NORM_HAMMING
    elif hasattr(cv2, "AKAZE_create"):
        det, norm = cv2.AKAZE_create(threshold=0.0005), cv2.NORM_HAMMING
    else:       # OpenCV 5 moved AKAZE out of the main module: SIFT stands in for it
        det, norm = cv2.SIFT_create(), cv2.NORM_L2
    cache = {}

    def run(image, lib, use_skimage=False):
        kp, des = det.detectAndCompute(image, None)
        out = []
        if des is None:
            return out
        bf = cv2.BFMatcher(norm)
        for name, m in lib.items():
            if name not in cache:
                t, _, off = _template(m, 1.0)
                cache[name] = (det.detectAndCompute(t, None), off)
            (tk, td), off = cache[name]
            if td is None or len(tk) < 4:
                continue
            pairs = [p[0] for p in bf.knnMatch(td, des, k=2)
                     if len(p) == 2 and p[0].distance < 0.8 * p[1].distance]
            if len(pairs) < 6:
                continue
            src = np.float32([tk[p.queryIdx].pt for p in pairs])
            dst = np.float32([kp[p.trainIdx].pt for p in pairs])
            if use_skimage:
                from skimage.measure import ransac
                from skimage.transform import SimilarityTransform

                model, inl = ransac((src, dst), SimilarityTransform, min_samples=2,
                                    residual_threshold=3, max_trials=500, rng=0)
                if model is None or inl is None:
                    continue
                M, n = model.params, int(inl.sum())
            else:
                M, inl = cv2.estimateAffinePartial2D(src, dst, method=cv2.RANSAC,
                                                     ransacReprojThreshold=3)
                if M is None:
                    continue
                n = int(inl.sum())
            if n >= 8:
                p = Pose.from_matrix(M)
                t = p.apply([off])[0]
                out.append(_Det(name, Pose(float(t[0]), float(t[1]), p.theta, p.scale)))
        return out

    return run


class _Det:
    def __init__(self, model, pose, score=0.0):
        self.model, self.pose, self.score = model, pose, score


def grid_baselines(image, lib, *, chamfer=False, threshold=None):
    """matchTemplate (normalised correlation) or chamfer over angles and scales, NMS."""
    import cv2

    img = image.astype(np.float32)
    if chamfer:
        edges = cv2.Canny(image, 50, 120)
        dt = cv2.distanceTransform(255 - edges, cv2.DIST_L2, 3)
    cands = []
    for name, m in lib.items():
        for s in GRID_SCALES:
            for a in ANGLES:
                pose0 = Pose(0.0, 0.0, math.radians(a), s)
                t, _mask, off = _rotated_template(m, pose0)
                if t.shape[0] >= img.shape[0] or t.shape[1] >= img.shape[1]:
                    continue
                if chamfer:
                    e = cv2.Canny(t, 50, 120).astype(np.float32)
                    n = e.sum() / 255
                    if n < 10:
                        continue
                    r = cv2.filter2D(dt, -1, e / 255 / n, anchor=(0, 0),
                                     borderType=cv2.BORDER_REPLICATE)
                    r = r[:img.shape[0] - t.shape[0], :img.shape[1] - t.shape[1]]
                    y, x = np.unravel_index(np.argmin(r), r.shape)
                    sc = -float(r[y, x])
                    ok = -sc < (threshold or 1.2)
                else:
                    r = cv2.matchTemplate(img, t.astype(np.float32), cv2.TM_CCOEFF_NORMED)
                    y, x = np.unravel_index(np.argmax(r), r.shape)
                    sc = float(r[y, x])
                    ok = sc > (threshold or 0.75)
                if ok:
                    cands.append(_Det(name, Pose(float(x + off[0]), float(y + off[1]),
                                                 pose0.theta, s), sc))
    cands.sort(key=lambda d: -d.score)
    kept = []
    for d in cands:
        if all(math.hypot(d.pose.x - k.pose.x, d.pose.y - k.pose.y) > 20 for k in kept):
            kept.append(d)
    return kept


_ROT: dict = {}


def _rotated_template(model, pose0):
    key = (model.name, pose0.theta, pose0.scale)
    if key not in _ROT:
        from scipy import ndimage

        from host.scenes import fill_polygons

        r = model.radius() * pose0.scale + 4
        size = int(2 * r) + 1
        p = Pose(r, r, pose0.theta, pose0.scale)
        cov = fill_polygons((size, size), [p.apply(q) for q in model.parts.values()])
        t = ndimage.gaussian_filter(100 + 120 * cov, 0.8).astype(np.uint8)
        _ROT[key] = (t, cov > 0.5, np.array([r, r]))
    return _ROT[key]


def _pipeline(name: str) -> tuple:
    """(features, MRM search, min_fit, edge method) of a pipeline row
    FEATURES[-hough][-SEARCH][-sizeonly]: the search defaults to approximate,
    ``sizeonly`` drops the silhouette check, ``hough`` takes the edge features from Canny
    edges and Hough segments (default: the Popeye steps)."""
    feats, *rest = name.split("-")
    search, fit, edges = "approximate", MIN_FIT, "popeye"
    for tok in rest:
        if tok in ("exact", "approximate", "global"):
            search = tok
        elif tok == "sizeonly":
            fit = None
        elif tok in ("hough", "popeye") and feats != "skeleton":
            edges = tok
        else:
            raise SystemExit(f"unknown pipeline row {name!r}")
    return feats, search, fit, edges


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=20, help="scenes (default 20)")
    ap.add_argument("--seed-start", type=int, default=None,
                    help="first seed (default: drawn at random from [10**6, 2**31))")
    ap.add_argument("--methods", default="skeleton,edges,both,edges-hough,orb,akaze,"
                    "skimage-ransac,template,chamfer", help="comma-separated methods; a "
                    "pipeline row FEATURES[-hough][-global|-exact][-sizeonly] uses the "
                    "Canny/Hough edge features, that MRM search and, with sizeonly, no "
                    "silhouette check (default %(default)s)")
    ap.add_argument("--per-scene", action="store_true",
                    help="print every scene's result per method, the bad runs with the "
                    "good (default: the summary table only)")
    ap.add_argument("--jobs", type=int, default=1,
                    help="worker processes, each taking whole scenes; every method of a "
                    "scene runs in one process, single-threaded (default 1)")
    args = ap.parse_args(argv)
    from tqdm import tqdm

    start = args.seed_start if args.seed_start is not None else int(
        np.random.default_rng().integers(10**6, 2**31 - args.scenes))
    print(f"seeds {start} .. {start + args.scenes - 1}", flush=True)
    methods = args.methods.split(",")
    for m in methods:
        if m.split("-", 1)[0] in ("skeleton", "edges", "both"):
            _pipeline(m)                                    # unknown rows fail here
    import cv2

    if not hasattr(cv2, "AKAZE_create"):
        print(f"OpenCV {cv2.__version__} has no AKAZE: the 'akaze' rows use SIFT")
    seeds = range(start, start + args.scenes)
    tab = defaultdict(lambda: defaultdict(list))
    if args.jobs > 1:
        import multiprocessing as mp

        pool = mp.get_context("fork").Pool(args.jobs, _init_worker, (methods,))
        scenes = pool.imap(_scene_worker, seeds)
    else:
        _init_worker(methods)
        scenes = map(_scene_worker, seeds)
    for seed, rows in tqdm(zip(seeds, scenes), total=len(seeds)):
        for meth, tp, fn, fp, errors, dt, difficulty in rows:
            if args.per_scene:
                tqdm.write(f"seed {seed} {difficulty:11s} {meth:14s} right {tp} "
                           f"missed {fn} false alarms {fp}  {dt:.2f} s")
            for key in ("all", difficulty):
                tab[meth][key].append((tp, fn, fp, errors, dt, difficulty == "empty"))
    _report(tab, methods)
    return 0


_CTX: dict = {}


def _init_worker(methods: list[str]) -> None:
    """Build the library, the pipeline's model renderings and the baselines once a process;
    OpenCV single-threaded so that every method's time is one core's."""
    import cv2

    cv2.setNumThreads(1)
    pipelines = {m: _pipeline(m) for m in methods
                 if m.split("-", 1)[0] in ("skeleton", "edges", "both")}
    _CTX.update(methods=methods, lib=load_library(), pipelines=pipelines,
                preps={(k, e): prepare_library("default", k, edges=e) for k, e in
                       {(p[0], p[3]) for p in pipelines.values()}},
                runners={"orb": keypoint_baseline("orb"), "akaze": keypoint_baseline("akaze")},
                orb_sk=keypoint_baseline("orb"))


def _scene_worker(seed: int) -> list[tuple]:
    """Every method on scene ``seed``: (method, right, missed, false alarms, pose errors,
    seconds, difficulty) each."""
    c = _CTX
    img, truth = generate(seed)
    out = []
    for meth in c["methods"]:
        t0 = time.perf_counter()
        if meth in c["pipelines"]:
            feats, search, fit, edges = c["pipelines"][meth]
            found = detect(img, c["preps"][feats, edges], features=feats, method=search,
                           min_fit=fit, edges=edges)
        elif meth in c["runners"]:
            found = c["runners"][meth](img, c["lib"])
        elif meth == "skimage-ransac":
            found = c["orb_sk"](img, c["lib"], use_skimage=True)
        else:
            found = grid_baselines(img, c["lib"], chamfer=meth == "chamfer")
        dt = time.perf_counter() - t0
        sc = score(found, truth, c["lib"])
        out.append((meth, sc["tp"], sc["fn"], sc["fp"], sc["errors"], dt, truth.difficulty))
    return out


def _report(tab, methods):
    diffs = ["all", "easy", "occlusion", "look-alikes", "clutter", "noise", "empty"]
    print("method          difficulty   scenes  precision  recall  pose err px (median)  "
          "false alarms/empty scene  s/scene (median)")
    for meth in methods:
        for d in diffs:
            rows = tab[meth].get(d)
            if not rows:
                continue
            tp = sum(r[0] for r in rows)
            fn = sum(r[1] for r in rows)
            fp = sum(r[2] for r in rows)
            errs = [e for r in rows for e in r[3]]
            empty = [r[2] for r in rows if r[5]]
            prec = tp / (tp + fp) if tp + fp else float("nan")
            rec = tp / (tp + fn) if tp + fn else float("nan")
            print(f"{meth:15s} {d:12s} {len(rows):6d}  {100 * prec:8.1f}  {100 * rec:6.1f}  "
                  f"{np.median(errs) if errs else float('nan'):20.2f}  "
                  f"{np.mean(empty) if empty else float('nan'):24.2f}  "
                  f"{np.median([r[4] for r in rows]):8.2f}")


if __name__ == "__main__":
    raise SystemExit(main())
