"""Differential verification: every host.morphology operation against SciPy / scikit-image
on random cases, with a minimised reproducer for every mismatch.

Cases are small (images up to 8 x 24, footprints up to 7 x 7) and drawn with NumPy from
one seed. The cases of one group share a footprint and keywords and run as one stack
(:mod:`host.morphology.stacks`): the images sit side by side across the PEs, as many per
machine run as fit, with guards that make the result exactly one call per image. Each
case is compared with its own SciPy / scikit-image call. Grey groups also run one case
alone (the tallest, so its program is usually the stack's), through the function's own
boundary extension, since the stack extends the images on the host before packing.
Binary erosion / dilation groups whose iterations oscillate (a structure without its
centre) run case by case, where SciPy loops for ever and the array refuses.

Examples
--------
>>> report = verify(cases=8, seed=1, ops=["dilate"], pes=64, progress=False)
>>> report["rows"][0]["cases"], report["rows"][0]["mismatches"]
(8, 0)
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from host import morphology as hm
from host.errors import UserError
from host.morphology.stacks import each
from host.verify_executors import check_executors

#: one footprint (and miss) per group, SciPy's border 0
BATCHED = ("erode", "dilate", "hit_or_miss", "opening", "closing")
#: one footprint and set of keywords per group
GROUPED = ("binary_erosion", "binary_dilation", "grey_erosion", "grey_dilation")
#: no footprint (distance: one metric per group)
WHOLE = ("thin", "skeletonize", "distance_transform_cdt")
#: random programs on the fast and the traced executor (host.verify_executors)
EXECUTORS = "executors"
#: distance_transform_cdt cases of a group (its first ones) also checked with
#: ``return_indices=True``: each is a chamfer run of its own
INDEX_SAMPLE = 20
OPS = (*BATCHED, *GROUPED, *WHOLE, EXECUTORS)


def _footprint(rng: np.random.Generator, odd: bool = True, size: int = 7) -> np.ndarray:
    h, w = (int(rng.integers(0, size // 2 + 1)) * 2 + 1 if odd else int(rng.integers(1, size))
            for _ in range(2))
    fp = rng.random((h, w)) < rng.choice([0.2, 0.5, 1.0])
    if not fp.any():
        fp[h // 2, int(rng.integers(0, w))] = True
    return fp


def _image(rng: np.random.Generator, rows: int = 8, cols: int = 24) -> np.ndarray:
    h, w = int(rng.integers(1, rows + 1)), int(rng.integers(1, cols + 1))
    return rng.random((h, w)) < rng.choice([0.1, 0.5, 0.9])


def _reference(op: str) -> Callable:
    from scipy import ndimage as ndi
    from skimage import morphology as skm

    table: dict[str, Callable] = {
        "erode": lambda im, fp, miss=None: ndi.binary_erosion(im, fp),
        "dilate": lambda im, fp, miss=None: ndi.binary_dilation(im, fp),
        "opening": lambda im, fp, miss=None: ndi.binary_opening(im, fp),
        "closing": lambda im, fp, miss=None: ndi.binary_closing(im, fp),
        "hit_or_miss": lambda im, fp, miss=None: ndi.binary_hit_or_miss(im, fp, miss),
        "thin": lambda im: skm.thin(im), "skeletonize": lambda im: skm.skeletonize(im),
    }
    return table[op]


def _batched(op: str, cases: list, pes: int) -> list[bool]:
    """Run cases with one footprint as one stack; True where a case matches."""
    fp, miss = cases[0][1], cases[0][2]
    images = [im for im, _, _ in cases]
    if op == "hit_or_miss":
        outs = hm.hit_or_miss(images, fp, miss, pes=pes)
    else:
        outs = getattr(hm, op)(images, fp, pes=pes)
    ref = _reference(op)
    return [bool((out == ref(im, fp, miss)).all()) for out, im in zip(outs, images)]


def _single(op: str, case: dict, pes: int) -> bool:
    """One grouped case through the public single-image function."""
    from scipy import ndimage as ndi

    kw = {k: case[k] for k in case if k not in ("image", "grey")}
    if op.startswith("grey"):
        return bool((getattr(hm, op)(case["grey"], pes=pes, **kw)
                     == getattr(ndi, op)(case["grey"], **kw)).all())
    im = case["image"]
    try:
        out = getattr(hm, op)(im, pes=pes, **kw)
    except UserError as err:           # a refusal where SciPy answers is a mismatch
        return "oscillates" in str(err) and _scipy_oscillates(op, im, kw)
    return bool((out == getattr(ndi, op)(im, **kw, **_scipy_safe(kw))).all())


def _scipy_oscillates(op: str, im: np.ndarray, kw: dict, limit: int = 10_000) -> bool:
    """True when SciPy's iteration of ``op`` (one step at a time, as its loop until
    nothing changes does) comes back to an earlier image without settling: then SciPy
    loops for ever, and the array's refusal is the right answer.

    Examples
    --------
    >>> im = np.array([[1, 0, 1, 0]], bool)
    >>> _scipy_oscillates("binary_erosion", im, {"structure": np.array([[1, 0, 1]]),
    ...                   "origin": 0, "border_value": 1, "iterations": -1, "mask": None})
    True
    """
    from scipy import ndimage as ndi

    one = dict(kw, iterations=1)
    seen = {im.tobytes()}
    x = im
    for _ in range(limit):
        y = getattr(ndi, op)(x, brute_force=True, **one)
        if (y == x).all():
            return False
        if y.tobytes() in seen:
            return True
        seen.add(y.tobytes())
        x = y
    return False


def _scipy_safe(kw: dict) -> dict:
    """SciPy 1.17's iterated binary_dilation without brute force can corrupt the heap
    (even structure, origin, iterations 2: ``double free or corruption`` at exit); the
    brute-force path gives the same result and does not."""
    return {"brute_force": True} if kw.get("iterations", 1) != 1 else {}


def _draw_single(op: str, rng: np.random.Generator) -> dict:
    im = _image(rng)
    if op in ("thin", "skeletonize"):
        return {"image": im}
    if op == "distance_transform_cdt":
        return {"image": im, "metric": str(rng.choice(["chessboard", "taxicab"]))}
    fp = _footprint(rng, odd=False, size=5)
    origin = tuple(int(rng.integers(-(n // 2), (n - 1) // 2 + 1)) for n in fp.shape)
    if op.startswith("grey"):
        grey = rng.integers(0, 256, im.shape).astype(np.uint8)
        return {"image": im, "grey": grey, "footprint": fp, "origin": origin,
                "mode": str(rng.choice(["reflect", "mirror", "nearest", "wrap", "constant"])),
                "cval": int(rng.integers(0, 256))}
    return {"image": im, "structure": fp, "origin": origin,
            "border_value": int(rng.integers(0, 2)), "iterations": int(rng.integers(-1, 3)) or 1,
            "mask": (rng.random(im.shape) < 0.7) if rng.random() < 0.4 else None}


def _draw_group(op: str, rng: np.random.Generator, n: int) -> list[dict]:
    """n cases of ``op`` sharing the first one's footprint and keywords."""
    base = _draw_single(op, rng)
    cases = [base]
    for _ in range(n - 1):
        im = _image(rng)
        case = dict(base, image=im)
        if op.startswith("grey"):
            case["grey"] = rng.integers(0, 256, im.shape).astype(np.uint8)
        elif base.get("mask") is not None:
            case["mask"] = rng.random(im.shape) < 0.7
        cases.append(case)
    return cases


def _binary_group(op: str, cases: list[dict], pes: int) -> list[bool]:
    """binary_erosion / binary_dilation cases as one stack (a mask stack where masked)."""
    from scipy import ndimage as ndi

    kw = {k: cases[0][k] for k in ("structure", "origin", "border_value", "iterations")}
    masks = [c["mask"] for c in cases] if cases[0]["mask"] is not None else None
    try:
        outs = each(getattr(hm, op), [c["image"] for c in cases], mask=masks, pes=pes, **kw)
    except UserError:                     # e.g. an oscillating mask-free structure
        return [_single(op, c, pes) for c in cases]
    return [bool((out == getattr(ndi, op)(c["image"], mask=c["mask"], **kw,
                                          **_scipy_safe(kw))).all())
            for out, c in zip(outs, cases)]


def _grey_group(op: str, cases: list[dict], pes: int) -> list[bool]:
    """grey cases as one stack; the tallest case also runs alone through the public
    function's own boundary extension."""
    from scipy import ndimage as ndi

    kw = {k: cases[0][k] for k in ("footprint", "origin", "mode", "cval")}
    outs = each(getattr(hm, op), [c["grey"] for c in cases], pes=pes, **kw)
    ok = [bool((out == getattr(ndi, op)(c["grey"], **kw)).all())
          for out, c in zip(outs, cases)]
    tall = max(range(len(cases)), key=lambda k: cases[k]["grey"].shape[0])
    ok[tall] = ok[tall] and _single(op, cases[tall], pes)
    return ok


def _whole_group(op: str, cases: list[dict], pes: int) -> list[bool]:
    """thin / skeletonize / distance_transform_cdt cases as one stack."""
    from scipy import ndimage as ndi

    images = [c["image"] for c in cases]
    if op in ("thin", "skeletonize"):
        outs = getattr(hm, op)(images, pes=pes)
        ref = [_reference(op)(im) for im in images]
    else:
        metric = cases[0]["metric"]
        outs = each(hm.distance_transform_cdt, images, metric, pes=pes)
        ref = [ndi.distance_transform_cdt(im, metric) for im in images]
        ok = [bool((o == r).all()) for o, r in zip(outs, ref)]
        # with the nearest background pixel too (SciPy's tie order): one chamfer run per
        # image, which cannot share a run with another, so on the group's first cases only
        for k, im in enumerate(images[:INDEX_SAMPLE]):
            mine = hm.distance_transform_cdt(im, metric, return_indices=True, pes=pes)
            theirs = ndi.distance_transform_cdt(im, metric, return_indices=True)
            ok[k] = ok[k] and all(np.array_equal(x, y) for x, y in zip(mine, theirs))
        return ok
    return [bool((o == r).all()) for o, r in zip(outs, ref)]


def shrink(op: str, image: np.ndarray, fp: np.ndarray, miss, pes: int):
    """The smallest image found by deleting rows and columns that still mismatches (a
    greedy pass over the image's rows and columns).

    Returns
    -------
    (image, fp, miss)
        The shrunk image with the footprint and miss unchanged.

    Examples
    --------
    >>> im = np.ones((3, 3), bool)
    >>> shrink("erode", im, np.ones((3, 3), bool), None, 64)[0].shape   # no mismatch
    (3, 3)
    """
    def bad(im, f, m) -> bool:
        try:
            args = (im, f, m) if op == "hit_or_miss" else (im, f)
            return not (getattr(hm, op)(*args, pes=pes) == _reference(op)(im, f, m)).all()
        except UserError:
            return False

    changed = True
    while changed:
        changed = False
        for axis in (0, 1):
            k = 0
            while image.shape[axis] > 1 and k < image.shape[axis]:
                trial = np.delete(image, k, axis)
                if bad(trial, fp, miss):
                    image, changed = trial, True
                else:
                    k += 1
    return image, fp, miss


def reproducer(op: str, image, fp, miss) -> str:
    """Runnable Python that shows a mismatch.

    Returns
    -------
    str
        Four lines of Python printing both results.

    Examples
    --------
    >>> print(reproducer("erode", np.ones((1, 2), bool), np.ones((1, 1), bool), None))
    ... # doctest: +NORMALIZE_WHITESPACE
    import numpy as np; from scipy import ndimage; from host import morphology
    img = np.array([[1, 1]], bool)
    print(morphology.erode(img, np.array([[1]])).astype(int))
    print(ndimage.binary_erosion(img, np.array([[1]])).astype(int))
    """
    args = f"np.array({fp.astype(int).tolist()})"
    if op == "hit_or_miss":
        args += ", None" if miss is None else f", np.array({miss.astype(int).tolist()})"
    ref = {"erode": "binary_erosion", "dilate": "binary_dilation", "opening": "binary_opening",
           "closing": "binary_closing", "hit_or_miss": "binary_hit_or_miss"}[op]
    return ("import numpy as np; from scipy import ndimage; from host import morphology\n"
            f"img = np.array({image.astype(int).tolist()}, bool)\n"
            f"print(morphology.{op}(img, {args}).astype(int))\n"
            f"print(ndimage.{ref}(img, {args}).astype(int))")


#: PEs of the machine verify runs on by default (the largest: the most cases per run)
DEFAULT_PES = 8192


def default_batch(cases: int) -> int:
    """Cases per group (one footprint and set of keywords, one stack) by default: a
    fiftieth of the cases, from 16 to 2048, so a short run still draws many footprints
    and a long one shares each program (whose assembly dominates) among many cases.

    Parameters
    ----------
    cases : cases per operation.

    Returns
    -------
    int

    Examples
    --------
    >>> default_batch(300), default_batch(100000), default_batch(10**7)
    (16, 2000, 2048)
    """
    return int(min(2048, max(16, cases // 50)))


def draw_seed() -> int:
    """A seed drawn at random from the operating system's entropy.

    Returns
    -------
    int from 0 to 2**31 - 1.

    Examples
    --------
    >>> 0 <= draw_seed() < 2**31
    True
    """
    return int(np.random.SeedSequence().entropy) % (2**31)  # type: ignore[arg-type]


def _batched_cases(op: str, rng: np.random.Generator, n: int, pes: int,
                   repros: list[str]) -> int:
    """``n`` cases of a footprint operation sharing one footprint; the mismatches."""
    fp = _footprint(rng)
    miss = None
    if op == "hit_or_miss" and rng.random() < 0.7:
        miss = (rng.random(fp.shape) < 0.3) & ~fp
    trios = [(_image(rng), fp, miss) for _ in range(n)]
    bad = 0
    for ok, (im, f, m) in zip(_batched(op, trios, pes), trios):
        if not ok:
            bad += 1
            if len(repros) < 10:
                repros.append(reproducer(op, *shrink(op, im, f, m, pes)))
    return bad


def _group_cases(op: str, rng: np.random.Generator, n: int, pes: int,
                 repros: list[str]) -> int:
    """``n`` cases of a keyword operation as one group; the mismatches."""
    group = _draw_group(op, rng, n)
    runner = (_whole_group if op in WHOLE else _grey_group
              if op.startswith("grey") else _binary_group)
    try:
        oks = runner(op, group, pes)
    except UserError as err:  # a refusal where SciPy answers is a mismatch
        oks = [False] * n
        if len(repros) < 10:
            repros.append(f"# {op} refused a group of {n}: {err}")
    return sum(not ok for ok in oks)


def _run_op(op: str, cases: int, seed: int, pes: int, batch: int, update) -> tuple[dict, list]:
    """One operation's ``cases`` cases, drawn from its own stream ``(seed, op's index)``:
    its row and reproducers (so operations run in any order or in parallel, and ``--ops``
    with a subset draws the same cases as the full run)."""
    rng = np.random.default_rng([seed, OPS.index(op)])
    repros: list[str] = []
    t0, bad, done = time.perf_counter(), 0, 0
    if op == EXECUTORS:
        bad = check_executors(cases, int(rng.integers(2**31)), None, repros,
                              update)["mismatches"]
        done = cases
    while done < cases:
        n = min(batch, cases - done)
        bad += (_batched_cases if op in BATCHED else _group_cases)(op, rng, n, pes, repros)
        done += n
        update(n)
    return ({"op": op, "cases": done, "mismatches": bad,
             "seconds": round(time.perf_counter() - t0, 2)}, repros)


def _run_op_quiet(args: tuple) -> tuple[dict, list]:
    """:func:`_run_op` in a worker process (no progress of its own)."""
    op, cases, seed, pes, batch = args
    return _run_op(op, cases, seed, pes, batch, lambda n: None)


def verify(cases: int = 300, seed: int | None = None, ops=None, pes: int = DEFAULT_PES,
           progress: bool = True, batch: int | None = None, jobs: int = 1) -> dict:
    """Run ``cases`` random cases per operation; returns the report (rows, mismatches).

    Parameters
    ----------
    cases : cases per operation.
    seed : the NumPy seed (None: drawn at random; the report holds it).
    ops : operation names (default :data:`OPS`).
    pes : PEs of the emulated machine.
    progress : show a tqdm bar.
    batch : cases per group (one footprint, one stack); default :func:`default_batch`.
    jobs : worker processes running operations side by side (1: in this process). Each
        operation draws from its own stream, so the cases and the report's counts do not
        depend on ``jobs``; with more than one, the bar moves as operations finish.

    Returns
    -------
    dict with ``seed``, ``rows`` (op, cases, mismatches, seconds) and ``reproducers``.

    Raises
    ------
    UserError
        for an unknown operation or a bad count.

    Examples
    --------
    >>> verify(cases=4, seed=2, ops=["erode"], pes=64, progress=False)["seed"]
    2
    """
    from tqdm import tqdm

    if seed is None:
        seed = draw_seed()
    ops = list(ops or OPS)
    unknown = [o for o in ops if o not in OPS]
    if unknown:
        raise UserError(f"verify: unknown operation {unknown[0]!r} (known: {', '.join(OPS)})")
    if cases < 1:
        raise UserError(f"verify: --cases must be at least 1, not {cases}")
    batch = default_batch(cases) if batch is None else batch
    if batch < 1:
        raise UserError(f"verify: --batch must be at least 1, not {batch}")
    if jobs < 1:
        raise UserError(f"verify: --jobs must be at least 1, not {jobs}")
    bar = tqdm(total=cases * len(ops), disable=not progress, unit="case")
    results: dict[str, tuple[dict, list]] = {}
    if jobs == 1 or len(ops) == 1:
        for op in ops:
            results[op] = _run_op(op, cases, seed, pes, batch, bar.update)
    else:
        import concurrent.futures as cf
        import multiprocessing

        # the executors row is the longest: start it first
        order = sorted(ops, key=lambda o: o != EXECUTORS)
        ctx = multiprocessing.get_context("spawn")
        with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futures = {pool.submit(_run_op_quiet, (op, cases, seed, pes, batch)): op
                       for op in order}
            for fut in cf.as_completed(futures):
                results[futures[fut]] = fut.result()
                bar.update(cases)
    bar.close()
    rows = [results[op][0] for op in ops]
    repros = [r for op in ops for r in results[op][1]][:10]
    return {"seed": seed, "pes": pes, "rows": rows, "reproducers": repros}


def table(report: dict) -> str:
    """The summary table of a report.

    Returns
    -------
    str
        One line per operation: cases, mismatches, seconds.

    Examples
    --------
    >>> print(table({"seed": 1, "pes": 8, "rows": [{"op": "erode", "cases": 2,
    ...       "mismatches": 0, "seconds": 0.1}]}).splitlines()[-1])
    erode                           2          0      0.1
    """
    lines = [f"seed {report['seed']}, {report['pes']} PEs",
             f"{'operation':24s} {'cases':>8s} {'mismatches':>10s} {'time s':>8s}"]
    for r in report["rows"]:
        lines.append(f"{r['op']:24s} {r['cases']:8d} {r['mismatches']:10d} {r['seconds']:8.1f}")
    return "\n".join(lines)
