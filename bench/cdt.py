"""Cycles of scipy.ndimage.distance_transform_cdt on the array: erosions counted vs chamfer.

Erosion counting beside the two chamfer passes.

Run: ``python bench/cdt.py [--size N ...] [--pes P] [--seed S] [--camera]``

For random N x N images (seed drawn at run time unless given, and printed) with background
densities 0.5, 0.05 and 0.005 and with a single background pixel in a corner, runs
``host.morphology.distance`` (counting erosions, data-dependent: one step per distance
value) and ``host.morphology.chamfer.run_chamfer`` without and with indices (fixed cost:
log2(N) doubling steps a row), for the chessboard and taxicab metrics; prints modelled
cycles side by side, the ratio erosions / chamfer, and whether each result equals SciPy's.
``--camera`` adds scikit-image's camera (512 x 512, > 127), the image of docs/programs.md's
cycle table.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, nargs="+", default=[64, 256],
                    help="image rows and columns (default 64 256)")
    ap.add_argument("--pes", type=int, default=1024, help="PEs (default %(default)s)")
    ap.add_argument("--seed", type=int, default=None, help="image seed (default: random)")
    ap.add_argument("--camera", action="store_true",
                    help="also the 512 x 512 camera (default: random images only)")
    args = ap.parse_args()
    import scipy.ndimage as ndi
    from tqdm import tqdm

    from host import morphology as morph
    from host.morphology import chamfer

    seed = args.seed if args.seed is not None else int(np.random.SeedSequence().entropy % 2**32)
    print(f"seed {seed}, pes {args.pes}")
    rng = np.random.default_rng(seed)
    cases = []
    for n in args.size:
        for bg in (0.5, 0.05, 0.005, "corner"):
            if bg == "corner":
                img = np.ones((n, n), bool)
                img[0, 0] = False
            else:
                img = rng.random((n, n)) >= bg
            for metric in ("chessboard", "taxicab"):
                cases.append((n, bg, metric, img))
    if args.camera:
        from skimage import data

        for metric in ("chessboard", "taxicab"):
            cases.append((512, "camera", metric, data.camera() > 127))
    rows = []
    for n, bg, metric, img in tqdm(cases, desc="cases"):
        elements = chamfer.metric_elements(morph.ndimage_cdt.metric_structure(metric))
        want_d, want_i = ndi.distance_transform_cdt(img, metric, return_indices=True)
        t0 = time.perf_counter()
        ed, es = morph.distance(img, metric, pes=args.pes, return_stats=True)
        t1 = time.perf_counter()
        cd, _, cs = chamfer.run_chamfer(img, elements, pes=args.pes, indices=False)
        t2 = time.perf_counter()
        id_, feats, is_ = chamfer.run_chamfer(img, elements, pes=args.pes, indices=True)
        ok = (np.array_equal(ed, want_d) and np.array_equal(cd, want_d)
              and np.array_equal(id_, want_d) and np.array_equal(np.stack(feats), want_i))
        rows.append((n, bg, metric, int(want_d.max()), es["cycles"], cs["cycles"],
                     es["cycles"] / cs["cycles"], is_["cycles"], t1 - t0, t2 - t1, ok))
    print(f"{'N':>5} {'background':>10} {'metric':>10} {'max d':>6} {'erosions':>11} "
          f"{'chamfer':>11} {'eros/cham':>9} {'cham+ind':>11} {'wall e/c s':>12} equal")
    for n, bg, metric, mx, e, c, r, ci, we, wc, ok in rows:
        print(f"{n:>5} {bg!s:>10} {metric:>10} {mx:>6} {e:>11,} {c:>11,} {r:>9.2f} {ci:>11,} "
              f"{we:>5.2f}/{wc:<5.2f} {ok}")
    return 0 if all(r[-1] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
