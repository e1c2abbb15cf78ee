"""Cycles of SciPy's boundary modes done by the array program, beside the operation's.

Run: ``python bench/grey_modes.py [--size N] [--pes P] [--footprint SPEC ...] [--seed S]``

For a random N x N 8-bit image (seed drawn at run time unless given, and printed) and each
footprint (default ``square:5`` and ``line:5,0`` shifted one column, a footprint the neutral
border does not cover), runs ``host.morphology.grey_erosion`` in every mode on the emulator
and prints: the run's cycles, the extension's part (``stats["extension_cycles"]``), the
extension alone measured on the emulator (an extension-only program, same layout), the
ratio extension / operation side by side, and whether the result equals SciPy's.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def _measured_extension(h, w, ry, rx, mode, fill, pes):
    """The cycles of the extension alone, run on the emulator in the same runs (one, strips
    or a session) as the operation (halt not counted)."""
    from host.morphology import grey_modes
    from host.morphology.source import Source
    from host.morphology.strips import run_once, run_session

    plane = grey_modes.lay_out(np.zeros((h, w), np.uint8), ry, rx)
    parts = grey_modes._parts(plane.shape[1], pes, rx,
                              grey_modes.plan(h, w, ry, rx, mode, fill, 8).cols)
    total = 0
    for i0, i1, _, _, k in parts:
        src = Source("extension only")
        src.input("SRC", bits=8)
        src.output("SRC", bits=8)
        text = grey_modes.plan(h, w, ry, rx, mode, fill, 8, i0, i1).apply(src).text()
        part = {"SRC": np.ascontiguousarray(plane[:, i0:i1])}
        run = run_session if k > 1 else run_once
        _, st = run(text, part, ["SRC"], pes)
        total += st["cycles"] - 1
    return total


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=512, help="image rows and columns (default "
                    "%(default)s)")
    ap.add_argument("--pes", type=int, default=512, help="PEs (default %(default)s)")
    ap.add_argument("--footprint", nargs="+", default=["square:5", "line5-offcentre"],
                    help="footprint specs (host.morphology.footprints), or line5-offcentre "
                    "(a 1 x 5 line one column off centre) (default: square:5 "
                    "line5-offcentre)")
    ap.add_argument("--modes", nargs="+", default=None, help="modes (default: all)")
    ap.add_argument("--seed", type=int, default=None, help="image seed (default: random)")
    args = ap.parse_args()
    from scipy import ndimage as ndi
    from tqdm import tqdm

    from host import morphology as morph
    from host.morphology.footprints import as_footprint
    from host.morphology.ndimage import PAD_MODES, offsets
    from host.morphology.ndimage_grey import _centred

    seed = args.seed if args.seed is not None else int(np.random.SeedSequence().entropy % 2**32)
    print(f"seed {seed}, image {args.size} x {args.size}, {args.pes} PEs")
    img = np.random.default_rng(seed).integers(0, 256, (args.size, args.size)).astype(np.uint8)
    modes = args.modes or list(PAD_MODES)
    print(f"{'footprint':<16} {'mode':<14} {'cycles':>10} {'extension':>10} "
          f"{'measured':>10} {'ext/op':>8} {'runs':>5} {'sub':>4}  equal")
    for spec in args.footprint:
        if spec == "line5-offcentre":
            fp = np.zeros((1, 7), bool)
            fp[0, 2:7] = True
        else:
            fp = as_footprint(spec).array
        _, ry, rx = _centred(offsets(fp, (0, 0), "and"))
        for mode in tqdm(modes, desc=spec, leave=False):
            out, st = morph.grey_erosion(img, footprint=fp, mode=mode, cval=9, pes=args.pes,
                                         return_stats=True)
            equal = bool((out == ndi.grey_erosion(img, footprint=fp, mode=mode,
                                                  cval=9)).all())
            ext = st["extension_cycles"]
            k = st.get("subsections", 1)
            fill = None
            if PAD_MODES[mode] == "constant":
                fill = int(np.searchsorted(np.unique(np.append(img, 9)), 9))
            meas = _measured_extension(args.size, args.size, ry, rx, mode, fill, args.pes)
            op = st["cycles"] - ext
            print(f"{spec:<16} {mode:<14} {st['cycles']:>10} {ext:>10} {meas:>10} "
                  f"{ext / op:>8.3f} {st['runs']:>5} {k:>4}  {equal}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
