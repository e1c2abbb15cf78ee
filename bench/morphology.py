"""Morphology on the emulated AIS-5000 beside SciPy / scikit-image and OpenCV, in one run.

For every operation on the same 512 x 512 image (scikit-image's camera, thresholded at 127
for binary operations) this prints: the emulated machine's compute cycles, the hardware
time at 10 MHz, the emulator's wall time (best of --repeat runs after a warm-up that
assembles the program and compiles the executor), SciPy's (or scikit-image's) wall time,
OpenCV's wall time for the same operation where it has one, and the ratios.

    PYTHONPATH=. python bench/morphology.py [--pes 512] [--repeat 3] [--quick]
    PYTHONPATH=. python bench/morphology.py --drop-in   # the drop-in's cycles by option
    PYTHONPATH=. python bench/morphology.py --strips [--size 2048] [--pes 1024]
    PYTHONPATH=. python bench/morphology.py --vs-scipy [--sizes 512 2048]
    PYTHONPATH=. python bench/morphology.py --threads [--size 2048]

``--strips``: wide images on a narrow machine beside one pass on a machine as wide as the
image (thin, skeletonize, distance in one machine session of subsections; erosion in
column strips on 1 and 2 threads), side by side, with the ratios.  ``--vs-scipy``: the
distance transform, grey erosion 3x3 and skeletonize beside SciPy / scikit-image.  Both
print the load average (the machine is shared), the image seed (drawn at run time unless
--seed), and check every result against the reference.

Every result is also checked for equality with the reference (column ``equal``).
"""

from __future__ import annotations

import argparse
import os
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


def _load() -> str:
    return (f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} on "
            f"{os.cpu_count()} shared cores")


def _images(size: int, seed: int) -> dict[str, np.ndarray]:
    """The camera scaled to size x size (> 127) and a random image of blobs (seeded)."""
    from scipy import ndimage as ndi
    from skimage import data, transform

    cam = transform.resize(data.camera(), (size, size), order=0, preserve_range=True) > 127
    rng = np.random.default_rng(seed)
    blobs = ndi.binary_dilation(rng.random((size, size)) < 0.002, np.ones((9, 9), bool))
    return {"camera": cam, f"blobs(seed {seed})": ~blobs}


def strips_table(size: int, pes: int, seed: int, repeat: int) -> int:
    """Wide images on ``pes`` PEs beside one pass on ``size`` PEs (target: within 1.3x)."""
    from host import morphology as M
    from host import reference as R
    from host.morphology import strips

    print(f"# {size} x {size} images; {pes} PEs beside one pass on {size} PEs; best of "
          f"{repeat}; {_load()}", flush=True)
    print("| operation | image | one pass (s) | narrow (s) | ratio | how | equal |")
    print("|---|---|---|---|---|---|---|")
    for name, img in _images(size, seed).items():
        for op, call, ref in (("thin", lambda p, x: M.thin(x, pes=p, return_stats=True),
                               R.thin),
                              ("skeletonize",
                               lambda p, x: M.skeletonize(x, pes=p, return_stats=True),
                               R.skeletonize),
                              ("distance chessboard",
                               lambda p, x: M.distance(x, "chessboard", pes=p,
                                                       return_stats=True),
                               lambda x: R.distance(x, "chessboard"))):
            print(f"  running {op} on {name} ...", file=sys.stderr, flush=True)
            t_one, (one, _) = best_of(lambda c=call, x=img: c(size, x), repeat)
            t_narrow, (narrow, st) = best_of(lambda c=call, x=img: c(pes, x), repeat)
            equal = np.array_equal(one, narrow) and np.array_equal(narrow, ref(img))
            how = (f"{st['subsections']} subsections" if "subsections" in st
                   else f"{st['strips']} strips")
            print(f"| {op} | {name} | {t_one:.3f} | {t_narrow:.3f} | {t_narrow / t_one:.2f} | "
                  f"{how} | {'yes' if equal else 'NO'} |", flush=True)
    print(f"\n# erosion disk:3 in column strips on {pes} PEs: 1 against 2 threads; {_load()}")
    print("| image | 1 thread (s) | 2 threads (s) | speed-up | strips | identical |")
    print("|---|---|---|---|---|---|")
    for name, img in _images(size, seed).items():
        got = {}
        for w in (1, 2):
            old = strips.set_workers(w)
            try:
                got[w] = best_of(lambda x=img: M.erode(x, "disk:3", pes=pes,
                                                       return_stats=True), repeat)
            finally:
                strips.set_workers(old)
        (t1, (o1, s1)), (t2, (o2, s2)) = got[1], got[2]
        same = np.array_equal(o1, o2) and s1["cycles"] == s2["cycles"]
        print(f"| {name} | {t1:.3f} | {t2:.3f} | {t1 / t2:.2f} | {s1['strips']} | "
              f"{'yes' if same else 'NO'} |", flush=True)
    return 0


def threads_table(size: int, pes_list: list[int], seed: int) -> int:
    """Local operations in column strips on 1 and 2 threads, best of two each, one run."""
    from host import morphology as M
    from host.morphology import strips

    rng = np.random.default_rng(seed)
    images = {"erode disk:3": (rng.random((size, size)) < 0.5, M.erode, "disk:3"),
              "grey_erode square:3": (rng.integers(0, 256, (size, size), dtype=np.uint8),
                                      M.grey_erode, "square:3")}
    print(f"# {size} x {size} random images (seed {seed}), 1 against 2 threads, best of 2; "
          f"{_load()}")
    print("| operation | pes | strips | 1 thread (s) | 2 threads (s) | speed-up | cpu/wall "
          "(2 threads) | identical |")
    print("|---|---|---|---|---|---|---|---|")
    for name, (img, fn, fp) in images.items():
        for pes in pes_list:
            fn(img, fp, pes=pes)  # warm-up
            got: dict[int, list] = {1: [], 2: []}
            for w in (1, 2, 1, 2):
                old = strips.set_workers(w)
                try:
                    c0, t0 = time.process_time(), time.perf_counter()
                    out, st = fn(img, fp, pes=pes, return_stats=True)
                    wall = time.perf_counter() - t0
                    got[w].append((wall, time.process_time() - c0, out, st["cycles"]))
                finally:
                    strips.set_workers(old)
            first = got[1][0]
            same = all(np.array_equal(g[2], first[2]) and g[3] == first[3]
                       for g in got[1] + got[2])
            t1, t2 = min(g[0] for g in got[1]), min(g[0] for g in got[2])
            cpu = max(g[1] / g[0] for g in got[2])
            print(f"| {name} | {pes} | {st['strips']} | {t1:.3f} | {t2:.3f} | {t1 / t2:.2f} | "
                  f"{cpu:.2f} | {'yes' if same else 'NO'} |", flush=True)
    print(_load())
    return 0


def scipy_table(sizes: list[int], pes: int, seed: int, repeat: int) -> int:
    """Distance, grey erosion 3x3 and skeletonize beside SciPy / scikit-image."""
    from scipy import ndimage as ndi
    from skimage import data, transform
    from skimage import morphology as skm

    from host import morphology as M
    from host import reference as R

    print(f"# the machine beside SciPy / scikit-image, {pes} PEs; best of {repeat}; "
          f"{_load()}", flush=True)
    print("| operation | size | image | machine (s) | scipy/skimage (s) | ratio | how | equal |")
    print("|---|---|---|---|---|---|---|---|")
    for size in sizes:
        grey = (transform.resize(data.camera(), (size, size), preserve_range=True)
                .astype(np.uint8))
        for name, img in _images(size, seed).items():
            # (name, machine, the library timed, the reference the result must equal)
            cases = [("distance chessboard", lambda x=img: M.distance(x, "chessboard", pes=pes,
                                                                      return_stats=True),
                      lambda x=img: ndi.distance_transform_cdt(x, "chessboard"),
                      lambda x=img: R.distance(x, "chessboard")),
                     ("skeletonize", lambda x=img: M.skeletonize(x, pes=pes,
                                                                 return_stats=True),
                      lambda x=img: skm.skeletonize(x), lambda x=img: R.skeletonize(x))]
            if name == "camera":
                cases.append(("grey_erode square:3",
                              lambda g=grey: M.grey_erode(g, "square:3", pes=pes,
                                                          return_stats=True),
                              lambda g=grey: skm.erosion(g, np.ones((3, 3), bool)),
                              lambda g=grey: R.grey_erode(g, "square:3")))
            for op, mine, theirs, expected in cases:
                print(f"  running {op} {size} {name} ...", file=sys.stderr, flush=True)
                t_m, (out, st) = best_of(mine, repeat)
                t_r, _ = best_of(theirs, repeat)
                ref = expected()
                how = (f"{st['subsections']} subsections" if "subsections" in st
                       else f"{st.get('strips', 1)} strips")
                label = "camera (grey)" if op.startswith("grey") else name
                print(f"| {op} | {size} | {label} | {t_m:.3f} | {t_r:.4f} | {t_m / t_r:.1f} | "
                      f"{how} | {'yes' if np.array_equal(out, ref) else 'NO'} |", flush=True)
    return 0


def _kernel(spec: str) -> np.ndarray:
    """A footprint as OpenCV's uint8 kernel."""
    from host.morphology.footprints import as_footprint

    return as_footprint(spec).array.astype(np.uint8)


def _program_cases(pes: int, binary: np.ndarray, grey: np.ndarray) -> list:
    """The bundled programs' rows of the 512 x 512 table."""
    import cv2

    import asm
    import programs
    from host import reference as R
    from host.runner import run_program

    assembled = {n: asm.assemble_file(str(programs.path(n)), params={"ROWS": 512})
                 for n in ("copy", "add8_sat", "min8")}
    u8 = binary.astype(np.uint8)
    return [
        ("copy (program)", lambda: run_program(assembled["copy"], {"SRC": binary}, pes=pes),
         lambda: binary.copy(), lambda: u8.copy()),
        ("add8_sat (program)",
         lambda: run_program(assembled["add8_sat"], {"X": grey, "Y": grey}, pes=pes),
         lambda: R.add8_sat(grey, grey), lambda: cv2.add(grey, grey)),
        ("min8 (program)",
         lambda: run_program(assembled["min8"], {"X": grey, "Y": grey.T.copy()}, pes=pes),
         lambda: R.min8(grey, grey.T), lambda: cv2.min(grey, grey.T.copy())),
    ]


def _cases(pes: int) -> list:
    """(name, machine call, reference call, OpenCV call or None) for the 512 x 512 table."""
    import cv2
    from skimage import data

    from host import morphology as M
    from host import reference as R

    cv2.setNumThreads(1)
    grey = data.camera()
    binary = grey > 127
    u8 = binary.astype(np.uint8)
    marker = np.zeros_like(binary)
    marker[0] = binary[0]

    k = _kernel

    def cv_bin(fn, spec):
        return lambda: fn(u8, k(spec), borderType=cv2.BORDER_CONSTANT, borderValue=0)

    cases = [
        # name, machine call, reference call, opencv call (or None)
        *_program_cases(pes, binary, grey),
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
    return cases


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
    ap.add_argument("--strips", action="store_true",
                    help="wide images on --pes PEs beside one pass on a wide machine, and "
                         "strips on 1 and 2 threads (default: the 512 x 512 table)")
    ap.add_argument("--vs-scipy", action="store_true",
                    help="distance, grey erosion 3x3 and skeletonize beside SciPy / "
                         "scikit-image at --sizes (default: the 512 x 512 table)")
    ap.add_argument("--threads", action="store_true",
                    help="local operations in strips on 1 and 2 threads, pes 256 512 1024 "
                         "(default: the 512 x 512 table)")
    ap.add_argument("--size", type=int, default=2048,
                    help="--strips / --threads: image side (default %(default)s)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[512, 2048],
                    help="--vs-scipy: image sides (default 512 2048)")
    ap.add_argument("--seed", type=int, default=None,
                    help="seed of the random image (default: drawn at run time, printed)")
    args = ap.parse_args(argv)
    seed = int(np.random.SeedSequence().entropy % 2**31) if args.seed is None else args.seed
    if args.strips:
        return strips_table(args.size, args.pes, seed, args.repeat)
    if args.threads:
        return threads_table(args.size, [256, 512, 1024], seed)
    if args.vs_scipy:
        return scipy_table(args.sizes, args.pes, seed, args.repeat)
    if args.cycles:
        return cycle_table(args.pes)
    if args.drop_in:
        return drop_in_table()

    pes = args.pes
    cases = _cases(pes)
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
