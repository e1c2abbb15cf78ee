"""Morphology on the emulated AIS-5000 beside SciPy / scikit-image and OpenCV, in one run.

For every operation on the same 512 x 512 image (scikit-image's camera, thresholded at 127
for binary operations) this prints: the emulated machine's compute cycles, the hardware
time at 10 MHz, the emulator's wall time (best of --repeat runs after a warm-up that
assembles the program and compiles the executor), SciPy's (or scikit-image's) wall time,
OpenCV's wall time for the same operation where it has one, and the ratios.

    PYTHONPATH=. python bench/morphology.py [--pes 512] [--repeat 3] [--quick]
    PYTHONPATH=. python bench/morphology.py --drop-in   # the drop-in's cycles by option

Every result is also checked for equality with the reference (column ``equal``).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def best_of(fn, repeat: int) -> tuple[float, object]:
    out = fn()  # warm-up
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def drop_in_table() -> int:
    """Cycles of the SciPy-named functions by option (64 x 64 image, 64 PEs, seed 0)."""
    from host import morphology as m

    rng = np.random.default_rng(0)
    img = rng.random((64, 64)) < 0.5
    g = rng.integers(0, 256, (64, 64)).astype(np.uint8)
    mask = rng.random((64, 64)) < 0.7
    sq = np.ones((3, 3), bool)
    calls = [
        ("binary_erosion(img)  (cross, border 0)", m.binary_erosion, (img,), {}),
        ("binary_erosion(img, S)", m.binary_erosion, (img, sq), {}),
        ("binary_erosion(img, S, border_value=1)", m.binary_erosion, (img, sq),
         {"border_value": 1}),
        ("binary_erosion(img, S, origin=(1, -1))", m.binary_erosion, (img, sq),
         {"origin": (1, -1)}),
        ("binary_erosion(img, S, mask=mask)", m.binary_erosion, (img, sq), {"mask": mask}),
        ("binary_erosion(img, np.ones((2, 4)))", m.binary_erosion, (img, np.ones((2, 4))), {}),
        ("binary_erosion(img, S, iterations=3)", m.binary_erosion, (img, sq),
         {"iterations": 3}),
        ("binary_dilation(img, S, iterations=-1, mask=mask)", m.binary_dilation, (img, sq),
         {"iterations": -1, "mask": mask}),
        ("binary_hit_or_miss(img, S)", m.binary_hit_or_miss, (img, sq), {}),
        ("binary_opening(img, S)", m.binary_opening, (img, sq), {}),
        ("grey_erosion(g, size=3)  (mode reflect)", m.grey_erosion, (g,), {"size": 3}),
        ("grey_erosion(g, size=3, mode='constant', cval=9)", m.grey_erosion, (g,),
         {"size": 3, "mode": "constant", "cval": 9}),
        ("grey_erosion(g.astype(float), size=3)", m.grey_erosion, (g.astype(float),),
         {"size": 3}),
        ("white_tophat(g, size=3)", m.white_tophat, (g,), {"size": 3}),
        ("distance_transform_cdt(img, 'taxicab')", m.distance_transform_cdt,
         (img, "taxicab"), {}),
    ]
    print("| call (64 x 64 image, 64 PEs) | cycles | runs | iterations |")
    print("|---|---|---|---|")
    for name, fn, args, kw in calls:
        _, st = fn(*args, pes=64, return_stats=True, **kw)
        print(f"| `{name}` | {st['cycles']} | {st.get('runs', '')} | "
              f"{st.get('iterations', '')} |")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pes", type=int, default=512,
                    help="PEs of the emulated machine (default %(default)s)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="timed runs per operation, best taken (default %(default)s)")
    ap.add_argument("--quick", action="store_true", help="a few operations only (default: "
                    "all)")
    ap.add_argument("--cycles", action="store_true",
                    help="print the cycle table of docs/programs.md instead (no timing; "
                         "default: time)")
    ap.add_argument("--drop-in", action="store_true",
                    help="print the SciPy-named drop-in's cycles by option (docs/programs.md; "
                         "default: time)")
    args = ap.parse_args(argv)
    if args.cycles:
        return cycle_table(args.pes)
    if args.drop_in:
        return drop_in_table()

    import cv2
    from skimage import data

    import asm
    import programs
    from host import morphology as M
    from host import reference as R
    from host.morphology.footprints import as_footprint
    from host.runner import run_program

    cv2.setNumThreads(1)
    assembled = {n: asm.assemble_file(str(programs.path(n)), params={"ROWS": 512})
                 for n in ("copy", "add8_sat", "min8")}
    grey = data.camera()
    binary = grey > 127
    u8 = binary.astype(np.uint8)
    marker = np.zeros_like(binary)
    marker[0] = binary[0]
    pes = args.pes

    def k(spec):
        return as_footprint(spec).array.astype(np.uint8)

    def cv_bin(fn, spec):
        return lambda: fn(u8, k(spec), borderType=cv2.BORDER_CONSTANT, borderValue=0)

    cases = [
        # name, machine call, reference call, opencv call (or None)
        ("copy (program)", lambda: run_program(assembled["copy"], {"SRC": binary}, pes=pes),
         lambda: binary.copy(), lambda: u8.copy()),
        ("add8_sat (program)",
         lambda: run_program(assembled["add8_sat"], {"X": grey, "Y": grey}, pes=pes),
         lambda: R.add8_sat(grey, grey), lambda: cv2.add(grey, grey)),
        ("min8 (program)",
         lambda: run_program(assembled["min8"], {"X": grey, "Y": grey.T.copy()}, pes=pes),
         lambda: R.min8(grey, grey.T), lambda: cv2.min(grey, grey.T.copy())),
        ("erode square:3", lambda: M.erode(binary, "square:3", pes=pes, return_stats=True),
         lambda: R.erode(binary, "square:3"), cv_bin(cv2.erode, "square:3")),
        ("dilate square:3", lambda: M.dilate(binary, "square:3", pes=pes, return_stats=True),
         lambda: R.dilate(binary, "square:3"), cv_bin(cv2.dilate, "square:3")),
        ("erode cross:3", lambda: M.erode(binary, "cross:3", pes=pes, return_stats=True),
         lambda: R.erode(binary, "cross:3"), cv_bin(cv2.erode, "cross:3")),
        ("erode square:15", lambda: M.erode(binary, "square:15", pes=pes, return_stats=True),
         lambda: R.erode(binary, "square:15"), cv_bin(cv2.erode, "square:15")),
        ("erode octagon:2,1", lambda: M.erode(binary, "octagon:2,1", pes=pes, return_stats=True),
         lambda: R.erode(binary, "octagon:2,1"), cv_bin(cv2.erode, "octagon:2,1")),
        ("erode disk:7", lambda: M.erode(binary, "disk:7", pes=pes, return_stats=True),
         lambda: R.erode(binary, "disk:7"), cv_bin(cv2.erode, "disk:7")),
        ("erode line:9,45", lambda: M.erode(binary, "line:9,45", pes=pes, return_stats=True),
         lambda: R.erode(binary, "line:9,45"), cv_bin(cv2.erode, "line:9,45")),
        ("opening square:5", lambda: M.opening(binary, "square:5", pes=pes, return_stats=True),
         lambda: R.opening(binary, "square:5"),
         lambda: cv2.morphologyEx(u8, cv2.MORPH_OPEN, k("square:5"),
                                  borderType=cv2.BORDER_CONSTANT, borderValue=0)),
        ("closing square:5", lambda: M.closing(binary, "square:5", pes=pes, return_stats=True),
         lambda: R.closing(binary, "square:5"),
         lambda: cv2.morphologyEx(u8, cv2.MORPH_CLOSE, k("square:5"),
                                  borderType=cv2.BORDER_CONSTANT, borderValue=0)),
        ("hit_or_miss cross:3", lambda: M.hit_or_miss(binary, "cross:3", pes=pes,
                                                      return_stats=True),
         lambda: R.hit_or_miss(binary, "cross:3"),
         lambda: cv2.morphologyEx(u8, cv2.MORPH_HITMISS,
                                  np.where(k("cross:3") > 0, 1, -1).astype(np.int32))),
        ("reconstruct square:3", lambda: M.reconstruct(marker, binary, pes=pes,
                                                       return_stats=True),
         lambda: R.reconstruct(marker, binary), None),
        ("distance chessboard", lambda: M.distance(binary, "chessboard", pes=pes,
                                                   return_stats=True),
         lambda: R.distance(binary, "chessboard"),
         lambda: cv2.distanceTransform(u8, cv2.DIST_C, 3)),
        ("distance taxicab", lambda: M.distance(binary, "taxicab", pes=pes, return_stats=True),
         lambda: R.distance(binary, "taxicab"),
         lambda: cv2.distanceTransform(u8, cv2.DIST_L1, 3)),
        ("distance octagonal", lambda: M.distance(binary, "octagonal", pes=pes,
                                                  return_stats=True),
         lambda: R.distance(binary, "octagonal"), None),
        ("thin", lambda: M.thin(binary, pes=pes, return_stats=True),
         lambda: R.thin(binary), None),
        ("skeletonize", lambda: M.skeletonize(binary, pes=pes, return_stats=True),
         lambda: R.skeletonize(binary), None),
        ("grey_erode square:3", lambda: M.grey_erode(grey, "square:3", pes=pes,
                                                     return_stats=True),
         lambda: R.grey_erode(grey, "square:3"),
         lambda: cv2.erode(grey, k("square:3"), borderType=cv2.BORDER_REFLECT)),
        ("grey_dilate square:5", lambda: M.grey_dilate(grey, "square:5", pes=pes,
                                                       return_stats=True),
         lambda: R.grey_dilate(grey, "square:5"),
         lambda: cv2.dilate(grey, k("square:5"), borderType=cv2.BORDER_REFLECT)),
        ("grey_erode disk:3", lambda: M.grey_erode(grey, "disk:3", pes=pes, return_stats=True),
         lambda: R.grey_erode(grey, "disk:3"),
         lambda: cv2.erode(grey, k("disk:3"), borderType=cv2.BORDER_REFLECT)),
    ]
    if args.quick:
        cases = cases[3:5] + cases[-3:-2]
    print(f"# 512 x 512 images (skimage camera; > 127 for binary), {pes} PEs, best of "
          f"{args.repeat} after a warm-up; times in ms", flush=True)
    head = ("operation", "cycles", "hw@10MHz", "emulator", "scipy/skimage", "opencv",
            "emu/hw", "hw/scipy", "emu/scipy", "equal")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for name, machine, ref, cv in cases:
        print(f"  running {name} ...", file=sys.stderr, flush=True)
        t_emu, out = best_of(machine, args.repeat)
        if hasattr(out, "outputs"):
            arr, stats = next(iter(out.outputs.values())), out.stats
        else:
            arr, stats = out
        t_ref, expected = best_of(ref, args.repeat)
        t_cv = best_of(cv, args.repeat)[0] if cv is not None else None
        hw = stats["cycles"] / 1e7
        equal = bool(np.array_equal(np.asarray(arr), np.asarray(expected)))
        cells = [name, f"{stats['cycles']:,}", f"{hw * 1e3:.3f}", f"{t_emu * 1e3:.2f}",
                 f"{t_ref * 1e3:.2f}", "n/a" if t_cv is None else f"{t_cv * 1e3:.3f}",
                 f"{t_emu / hw:.2f}", f"{hw / t_ref:.2f}", f"{t_emu / t_ref:.2f}",
                 "yes" if equal else "NO"]
        print("| " + " | ".join(cells) + " |", flush=True)
    return 0


def cycle_table(pes: int) -> int:
    """The table of docs/programs.md: cycles for the 512 x 512 camera image on ``pes`` PEs."""
    from skimage import data

    import asm
    import programs
    from host import morphology as M
    from host.runner import run_program

    grey = data.camera()
    binary = grey > 127
    marker = np.zeros_like(binary)
    marker[0] = binary[0]
    print(f"# 512 x 512 camera image (> 127 for binary operations), {pes} PEs")
    print("| operation | cycles per row | cycles (512 x 512) | ms at 10 MHz | note |")
    print("|---|---|---|---|---|")
    first = {"copy": "3", "invert": "3", "shift_left": "3", "shift_right": "3",
             "shift_up": "3", "shift_down": "3", "erode3_square": "5",
             "erode3_square_unrolled": "4", "dilate3_square": "5",
             "dilate3_square_unrolled": "4", "erode3_cross": "5", "dilate3_cross": "5",
             "add8_wrap": "26", "add8_sat": "36", "min8": "43", "max8": "43"}
    for name, per_row in first.items():
        prog = asm.assemble_file(str(programs.path(name)), params={"ROWS": 512})
        inputs = ({"SRC": binary} if "X" not in prog.inputs else {"X": grey, "Y": grey})
        st = run_program(prog, inputs, pes=pes).stats
        print(f"| `{name}` (program) | {per_row} | {st['cycles']:,} | {st['hw_s'] * 1e3:.3f} "
              f"| |", flush=True)
    ops = [("erode", "square:3"), ("erode", "cross:3"), ("erode", "square:5"),
           ("erode", "square:15"), ("erode", "diamond:3"), ("erode", "octagon:2,1"),
           ("erode", "line:9,0"), ("erode", "line:9,90"), ("erode", "line:9,45"),
           ("erode", "line:9,30"), ("erode", "disk:3"), ("erode", "disk:7"),
           ("dilate", "disk:7"), ("erode", "cross:7"),
           ("opening", "square:5"), ("closing", "disk:3")]
    for op, fp in ops:
        _, st = getattr(M, op)(binary, fp, pes=pes, return_stats=True)
        print(f"| {op} `{fp}` | {st['cycles_formula'][1]} | {st['cycles']:,} | "
              f"{st['hw_s'] * 1e3:.3f} | |", flush=True)
    _, st = M.hit_or_miss(binary, "cross:3", pes=pes, return_stats=True)
    print(f"| hit_or_miss `cross:3` | {st['cycles_formula'][1]} | {st['cycles']:,} | "
          f"{st['hw_s'] * 1e3:.3f} | miss = complement |")
    for op, fp in [("grey_erode", "square:3"), ("grey_erode", "square:5"),
                   ("grey_dilate", "disk:3"), ("grey_dilate", "line:9,45")]:
        from host.morphology import generator as morphgen
        from host.morphology.footprints import as_footprint

        _, st = getattr(M, op)(grey, fp, pes=pes, return_stats=True)
        how = ("unpadded, neutral border" if morphgen.ignores_reflected_border(as_footprint(fp))
               else "padded by the radius (reflect)")
        print(f"| {op} `{fp}` | {st['cycles_formula'][1]} | {st['cycles']:,} | "
              f"{st['hw_s'] * 1e3:.3f} | {how}, {st['strips']} strip(s) |", flush=True)
    _, st = M.reconstruct(marker, binary, pes=pes, return_stats=True)
    print(f"| reconstruct `square:3` | 9 (up) or 10 (down) a pass | {st['cycles']:,} | "
          f"{st['hw_s'] * 1e3:.3f} | about {st['cycles'] / (9.5 * 512):.0f} passes; marker: "
          f"the top row |")
    for metric in ("chessboard", "taxicab", "octagonal"):
        out, st = M.distance(binary, metric, pes=pes, return_stats=True)
        print(f"| distance `{metric}` | 8 + 2 x counter bits a step | {st['cycles']:,} | "
              f"{st['hw_s'] * 1e3:.3f} | {out.max()} steps |")
    for op in ("thin", "skeletonize"):
        _, st = getattr(M, op)(binary, pes=pes, return_stats=True)
        per = st["cycles_formula"][1]
        its = (st["cycles"] - (3 * 512 + 3)) // ((per - 3) * 512 + 8)
        print(f"| {op} | {per - 3} an iteration | {st['cycles']:,} | {st['hw_s'] * 1e3:.3f} "
              f"| {its} iterations |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
