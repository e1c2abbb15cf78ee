"""Differential verification: every host.morphology operation against SciPy / scikit-image
on random cases, with a minimised reproducer for every mismatch.

Cases are small (images up to 8 x 24, footprints up to 7 x 7) and drawn with NumPy from
one seed. Most operations run several cases (one footprint, one set of keywords) in one
machine run, where that is exact by construction:

- erode, dilate, hit_or_miss, opening: the images sit side by side, separated by zero
  columns and followed by zero rows at least as wide as the footprint's reach, which is
  exactly their border 0 (an opening's first stage, an erosion by a footprint holding
  its centre, leaves the gaps 0; openings by footprints without their centre run one
  case per run).
  Closing is not batched: its dilation spills into the gaps, where SciPy's erosion sees
  the border 0.
- binary_erosion, binary_dilation with a mask: the gaps hold ``border_value`` and are
  outside the mask, so no iteration changes them; without a mask, one iteration only.
- grey_erosion, grey_dilation: each image is extended by its ``mode`` on the host first,
  then the extended images sit side by side; the array reads no pixel outside a case's
  extension (the first case of each group also runs alone, through the function's own
  extension).
- thin, skeletonize, distance_transform_cdt: see :func:`_whole_group`.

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

#: zero gaps between cases are exactly their border 0 (closing's dilation would spill)
BATCHED = ("erode", "dilate", "hit_or_miss", "opening")
#: batched with shared keywords (see the module docstring)
GROUPED = ("binary_erosion", "binary_dilation", "grey_erosion", "grey_dilation")
#: batched with gaps of the right value (see :func:`_whole_group`)
WHOLE = ("thin", "skeletonize", "distance_transform_cdt")
OPS = (*BATCHED, "closing", *GROUPED, *WHOLE)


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
    """Run cases with one footprint in one machine run; True where a case matches."""
    fp, miss = cases[0][1], cases[0][2]
    if op == "opening" and not fp[fp.shape[0] // 2, fp.shape[1] // 2]:
        # without its centre the erosion sets gap pixels next to the following case,
        # which its dilation would read where SciPy reads the border 0: one run each
        return [bool((hm.opening(im, fp, pes=pes) == _reference(op)(im, fp)).all())
                for im, _, _ in cases]
    reach = max(fp.shape[0], fp.shape[1], *(miss.shape if miss is not None else (0,)))
    gap = reach
    rows = max(im.shape[0] for im, _, _ in cases) + gap
    big = np.zeros((rows, sum(im.shape[1] + gap for im, _, _ in cases)), bool)
    x = 0
    spans = []
    for im, _, _ in cases:
        big[:im.shape[0], x:x + im.shape[1]] = im
        spans.append((x, im.shape))
        x += im.shape[1] + gap
    if op == "hit_or_miss":
        out = hm.hit_or_miss(big, fp, miss, pes=pes)
    else:
        out = getattr(hm, op)(big, fp, pes=pes)
    ref = _reference(op)
    return [bool((out[:s[0], x0:x0 + s[1]] == ref(im, fp, miss)).all())
            for (x0, s), (im, _, _) in zip(spans, cases)]


def _single(op: str, case: dict, pes: int) -> bool:
    from scipy import ndimage as ndi

    im = case["image"]
    if op in ("thin", "skeletonize"):
        return bool((getattr(hm, op)(im, pes=pes) == _reference(op)(im)).all())
    if op in ("opening", "closing"):
        fp = case["structure"]
        if not (getattr(hm, op)(im, fp, pes=pes) == _reference(op)(im, fp)).all():
            case["repro"] = reproducer(op, *shrink(op, im, fp, None, pes))
            return False
        return True
    if op == "distance_transform_cdt":
        m = case["metric"]
        return bool((hm.distance_transform_cdt(im, m, pes=pes)
                     == ndi.distance_transform_cdt(im, m)).all())
    kw = {k: case[k] for k in case if k not in ("image", "grey")}
    if op.startswith("grey"):
        return bool((getattr(hm, op)(case["grey"], pes=pes, **kw)
                     == getattr(ndi, op)(case["grey"], **kw)).all())
    return bool((getattr(hm, op)(im, pes=pes, **kw) == getattr(ndi, op)(im, **kw,
                **_scipy_safe(kw))).all())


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
    if op in ("opening", "closing"):
        return {"image": im, "structure": _footprint(rng)}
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


def _side_by_side(blocks: list[np.ndarray], gap: int, fill, dtype) -> tuple[np.ndarray, list]:
    """The blocks in one image, ``gap`` columns apart and ``gap`` rows above the bottom."""
    rows = max(b.shape[0] for b in blocks) + gap
    big = np.full((rows, sum(b.shape[1] + gap for b in blocks)), fill, dtype)
    x, where = 0, []
    for b in blocks:
        big[:b.shape[0], x:x + b.shape[1]] = b
        where.append(x)
        x += b.shape[1] + gap
    return big, where


def _binary_group(op: str, cases: list[dict], pes: int) -> list[bool]:
    """binary_erosion / binary_dilation cases in one run: gaps of ``border_value``,
    frozen by the mask (or one iteration only)."""
    from scipy import ndimage as ndi

    kw = {k: cases[0][k] for k in ("structure", "origin", "border_value", "iterations")}
    masked = cases[0]["mask"] is not None
    if not masked and kw["iterations"] != 1:
        return [_single(op, c, pes) for c in cases]
    offs = hm.ndimage.offsets(kw["structure"], kw["origin"], "and" if "erosion" in op
                              else "or")
    gap = max(max(abs(a), abs(b)) for a, b in offs) + 1
    big, where = _side_by_side([c["image"] for c in cases], gap, bool(kw["border_value"]),
                               bool)
    mask = None
    if masked:
        mask, _ = _side_by_side([c["mask"] for c in cases], gap, False, bool)
    try:
        out = getattr(hm, op)(big, mask=mask, pes=pes, **kw)
    except UserError:                     # e.g. an oscillating mask-free structure
        return [_single(op, c, pes) for c in cases]
    return [bool((out[:h, x:x + w] == getattr(ndi, op)(c["image"], mask=c["mask"], **kw,
                                                               **_scipy_safe(kw))
                  ).all()) for c, x, (h, w) in zip(cases, where,
                                                   (c["image"].shape for c in cases))]


def _grey_group(op: str, cases: list[dict], pes: int) -> list[bool]:
    """grey cases in one run: each extended by its mode on the host, then side by side;
    the first case also runs alone through the public function (its own extension)."""
    from scipy import ndimage as ndi

    kw = {k: cases[0][k] for k in ("footprint", "origin", "mode", "cval")}
    offs = hm.ndimage.offsets(kw["footprint"] != 0, kw["origin"],
                              "and" if "erosion" in op else "or")
    ry = max(abs(a) for a, _ in offs)
    rx = max(abs(b) for _, b in offs)
    pad = hm.ndimage.PAD_MODES[kw["mode"]]
    extra = {"constant_values": kw["cval"]} if pad == "constant" else {}
    blocks = [np.pad(c["grey"], ((ry, ry), (rx, rx)), mode=pad, **extra)  # type: ignore
              for c in cases]
    big, where = _side_by_side(blocks, 0, 0, np.uint8)
    out = getattr(hm, op)(big, footprint=kw["footprint"], origin=kw["origin"],
                          mode="constant", cval=0, pes=pes)
    ok = [bool((out[ry:ry + h, x + rx:x + rx + w] == getattr(ndi, op)(c["grey"], **kw)).all())
          for c, x, (h, w) in zip(cases, where, (c["grey"].shape for c in cases))]
    ok[0] = ok[0] and _single(op, cases[0], pes)
    return ok


def _whole_group(op: str, cases: list[dict], pes: int) -> list[bool]:
    """thin / skeletonize / distance_transform_cdt cases in one run.

    Thinning only removes pixels and reads the 3 x 3 neighbourhood: a zero column between
    cases stays zero, exactly their border 0. The chamfer distance's border is not
    background: the gaps are ones, wider than any distance inside a case, and cases
    without a zero pixel run alone.
    """
    from scipy import ndimage as ndi

    if op in ("thin", "skeletonize"):
        big, where = _side_by_side([c["image"] for c in cases], 1, False, bool)
        out = getattr(hm, op)(big, pes=pes)
        ref = [_reference(op)(c["image"]) for c in cases]
    else:
        alone = [c for c in cases if c["image"].all()]
        rest = [c for c in cases if not c["image"].all()]
        if not rest:
            return [_single(op, c, pes) for c in alone]
        ref = [ndi.distance_transform_cdt(c["image"], cases[0]["metric"]) for c in rest]
        # another case's 0 pixels are farther than the gap, every own distance is nearer
        gap = max(int(r.max()) for r in ref) + 1
        big, where = _side_by_side([c["image"] for c in rest], gap, True, bool)
        try:
            out = hm.distance_transform_cdt(big, cases[0]["metric"], pes=pes)
        except UserError:                 # distances beyond a strip's halo: one by one
            return [_single(op, c, pes) for c in cases]
        return [_single(op, c, pes) for c in alone] + [
            bool((out[:r.shape[0], x:x + r.shape[1]] == r).all()) for r, x in zip(ref, where)]
    return [bool((out[:r.shape[0], x:x + r.shape[1]] == r).all()) for r, x in zip(ref, where)]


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


def verify(cases: int = 300, seed: int | None = None, ops=None, pes: int = 64,
           progress: bool = True, batch: int = 16) -> dict:
    """Run ``cases`` random cases per operation; returns the report (rows, mismatches).

    Parameters
    ----------
    cases : cases per operation.
    seed : the NumPy seed (None: drawn at random; the report holds it).
    ops : operation names (default :data:`OPS`).
    pes : PEs of the emulated machine.
    progress : show a tqdm bar.
    batch : cases per machine run for the batched operations.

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
        seed = int(np.random.SeedSequence().entropy) % (2**31)  # type: ignore[arg-type]
    ops = list(ops or OPS)
    unknown = [o for o in ops if o not in OPS]
    if unknown:
        raise UserError(f"verify: unknown operation {unknown[0]!r} (known: {', '.join(OPS)})")
    if cases < 1:
        raise UserError(f"verify: --cases must be at least 1, not {cases}")
    rng = np.random.default_rng(seed)
    rows: list[dict] = []
    repros: list[str] = []
    bar = tqdm(total=cases * len(ops), disable=not progress, unit="case")
    for op in ops:
        t0, bad, done = time.perf_counter(), 0, 0
        while done < cases:
            if op in BATCHED:
                fp = _footprint(rng)
                miss = None
                if op == "hit_or_miss" and rng.random() < 0.7:
                    miss = (rng.random(fp.shape) < 0.3) & ~fp
                n = min(batch, cases - done)
                trios = [(_image(rng), fp, miss) for _ in range(n)]
                for ok, (im, f, m) in zip(_batched(op, trios, pes), trios):
                    if not ok:
                        bad += 1
                        if len(repros) < 10:
                            repros.append(reproducer(op, *shrink(op, im, f, m, pes)))
            elif op in GROUPED or op in WHOLE:
                n = min(batch, cases - done)
                group = _draw_group(op, rng, n)
                runner = (_whole_group if op in WHOLE else _grey_group
                          if op.startswith("grey") else _binary_group)
                bad += sum(not ok for ok in runner(op, group, pes))
            else:
                n = 1
                case = _draw_single(op, rng)
                try:
                    ok = _single(op, case, pes)
                except UserError as err:      # a refusal where SciPy answers is a mismatch
                    ok, case["repro"] = False, f"# {op} refused: {err}"
                if not ok:
                    bad += 1
                    if "repro" in case and len(repros) < 10:
                        repros.append(case["repro"])
            done += n
            bar.update(n)
        rows.append({"op": op, "cases": done, "mismatches": bad,
                     "seconds": round(time.perf_counter() - t0, 2)})
    bar.close()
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
