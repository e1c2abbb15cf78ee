"""Mathematical morphology on the emulated AIS-5000: the public wrappers.

Every function takes NumPy images, runs an array program on the emulated machine (one PE
per image column) and returns the array it computed; ``return_stats=True`` returns
``(array, stats)``: ``cycles`` (compute cycles, summed over strips), ``instructions``,
``io_cycles`` (host-port cycles), ``hw_s`` (cycles at 10 MHz), ``wall_s`` (the call's wall
time), ``strips`` and ``runs`` (column strips and programs run), ``cycles_formula``
(``(constant, per_row)``: one run costs ``constant + 1 + per_row * rows`` cycles for the
non-iterating programs; for the iterating ones ``per_row`` is per pass, step or
iteration), ``sweeps`` (reconstruct) and ``halo`` (distance, when in strips).

Results equal SciPy's / scikit-image's (see :mod:`host.reference`); the border rule in
brackets:

- ``erode``, ``dilate``: ``scipy.ndimage.binary_erosion`` / ``binary_dilation`` (value 0).
- ``opening``, ``closing``: ``scipy.ndimage.binary_opening`` / ``binary_closing`` (value 0,
  SciPy's, not scikit-image's ``mode='ignore'``).
- ``hit_or_miss``: ``scipy.ndimage.binary_hit_or_miss`` (SciPy's).
- ``reconstruct``: ``skimage.morphology.reconstruction``, dilation (none needed).
- ``distance``: ``scipy.ndimage.distance_transform_cdt`` (the border is not background).
- ``grey_erode``, ``grey_dilate``: ``scipy.ndimage.grey_erosion`` / ``grey_dilation``
  (mode 'reflect').
- ``thin``: ``skimage.morphology.thin`` (value 0); ``skeletonize``:
  ``skimage.morphology.skeletonize``, 2-D, Zhang-Suen (value 0); both in
  :mod:`host.morphology.thin_ops`.

Images wider than the machine are processed in column strips with overlapping halos as
wide as the operation's reach, so the result is the same as one pass on a wide machine;
the distance transform (like thinning) runs them in one machine session of subsections
(:mod:`host.morphology.strips`).
A stack (an ``(n, h, w)`` array, or a list of 2-D images) runs packed side by side across
the PEs, with guards that make the result equal to one call per image
(:mod:`host.morphology.stacks`); its stats add ``images`` and ``packed_runs``.

Examples
--------
>>> import numpy as np
>>> from host import morphology
>>> img = np.zeros((7, 7), bool); img[1:6, 1:6] = True
>>> int(morphology.erode(img, "square:3", pes=8).sum())
9
>>> morphology.erode(np.stack([img, ~img]), "square:3", pes=16).sum(axis=(1, 2)).tolist()
[9, 0]
"""

from __future__ import annotations

import functools
import time

import numpy as np

from host.errors import UserError
from host.morphology import generator as morphgen
from host.morphology import stacks_ops
from host.morphology.footprints import STEPS, Footprint, as_footprint
from host.morphology.source import TOKEN_LIMIT, worst_tokens
from host.morphology.stacks import is_stack as _is_stack
from host.morphology.strips import SUM_STATS as _SUM_STATS
from host.morphology.strips import (
    assembled,
    merge,
    run_once,
    run_session,
    run_strips,
    session_subsections,
    strip_bounds,
)

DEFAULT_PES = 1024


# --- input checks -------------------------------------------------------------------------
def _image2d(image, what: str) -> np.ndarray:
    if not isinstance(image, np.ndarray):
        try:
            image = np.asarray(image)
        except Exception:
            raise UserError(f"{what}: expected a 2-D NumPy array") from None
    if image.ndim != 2:
        raise UserError(f"{what}: expected a 2-D image, got {image.ndim} dimension(s) "
                        f"(shape {image.shape})")
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise UserError(f"{what}: the image is empty (shape {image.shape})")
    return image


def binary_image(image, what: str = "image") -> np.ndarray:
    """Check a binary image (bool, or integers that are all 0 or 1) and return it as bool."""
    image = _image2d(image, what)
    if image.dtype == bool:
        return image
    if not (np.issubdtype(image.dtype, np.integer) or np.issubdtype(image.dtype, np.floating)):
        raise UserError(f"{what}: dtype {image.dtype} is not an image type; pass bool or 0/1 "
                        "integers")
    values = np.unique(image)
    if not np.isin(values, (0, 1)).all():
        bad = values[~np.isin(values, (0, 1))][0]
        raise UserError(f"{what}: the image has values other than 0 and 1 (e.g. {bad}); "
                        "threshold it first, e.g. image > 127")
    return image.astype(bool)


def grey_image(image, what: str = "image") -> np.ndarray:
    """Check an 8-bit grey image (uint8, or bool) and return it as uint8."""
    image = _image2d(image, what)
    if image.dtype == np.uint8:
        return image
    if image.dtype == bool:
        return image.astype(np.uint8)
    raise UserError(f"{what}: grey operations take uint8 images, not {image.dtype}; convert "
                    "first, e.g. np.clip(image, 0, 255).astype(np.uint8)")


def _pes(pes) -> int:
    if not isinstance(pes, (int, np.integer)) or pes < 8 or pes > 8192 or pes % 8:
        raise UserError(f"pes must be a multiple of 8 from 8 to 8192, not {pes!r}")
    return int(pes)


# --- running, with strips: host.morphology.strips ---------------------------------------
_assembled = assembled
_merge = merge
_run = run_once
_run_strips = run_strips


def _finish(array, stats, return_stats: bool, t0: float):
    stats["wall_s"] = time.perf_counter() - t0
    return (array, stats) if return_stats else array


def _footprint(footprint) -> Footprint:
    return as_footprint(footprint)


# --- binary operations -------------------------------------------------------------------
def _binary(operation: str, image, footprint, pes, return_stats, miss=None):
    if _is_stack(image):
        return stacks_ops.binary(operation, image, footprint, pes, return_stats, miss)
    t0 = time.perf_counter()
    image = binary_image(image)
    pes = _pes(pes)
    fp = _footprint(footprint)
    mfp = None
    if operation == "hit_or_miss":
        if miss is None:
            miss_arr = ~fp.array
            mfp = as_footprint(miss_arr, name=f"not {fp.name}") if miss_arr.any() else None
        elif isinstance(miss, (str, Footprint)):
            mfp = as_footprint(miss)
        else:
            # an all-zero miss is no condition: SciPy then returns the erosion by hit
            marr = np.asarray(miss)
            all_zero = marr.ndim == 2 and marr.size and np.isin(marr, (0, 1)).all() \
                and not marr.any()
            mfp = None if all_zero else as_footprint(marr, name="miss")
    if operation in ("opening", "closing") and image.shape[1] > pes:
        # in strips, the two halves run apart so each needs a halo of one radius only
        first, second = ("erode", "dilate") if operation == "opening" else ("dilate", "erode")
        mid, s1 = _binary(first, image, fp, pes, True)
        out, s2 = _binary(second, mid, fp, pes, True)
        stats = _merge(_merge(None, s1), s2)
        stats["strips"] = s1["strips"] + s2["strips"]
        stats["runs"] = s1["runs"] + s2["runs"]
        stats["cycles_formula"] = None
        return _finish(out, stats, return_stats, t0)
    src = morphgen.binary_program(operation, fp, mfp)
    if worst_tokens([src]) > TOKEN_LIMIT:
        # too many translates for one program: the SciPy-named function of the same
        # result runs each step as several programs
        out, stats = _binary_in_parts(operation, image, fp, mfp, pes)
        return _finish(out, stats, return_stats, t0)
    reach = fp.radius[1] * (2 if operation in ("opening", "closing") else 1)
    if mfp is not None:
        reach = max(reach, mfp.radius[1])
    (out,), stats = _run_strips(src.text(), {"SRC": image}, ["DST"], pes, reach)
    stats["cycles_formula"] = tuple(src.cost)
    return _finish(out, stats, return_stats, t0)


def _binary_in_parts(operation: str, image: np.ndarray, fp: Footprint, mfp: Footprint | None,
                     pes: int) -> tuple[np.ndarray, dict]:
    """``operation`` by the SciPy-named function that gives the same result (centred odd
    footprints, border 0), whose steps run as several programs where one is too long."""
    from host.morphology import ndimage as nd  # it builds on this module

    if operation == "hit_or_miss":
        miss = np.zeros_like(fp.array) if mfp is None else mfp.array
        return nd.binary_hit_or_miss(image, fp.array, miss, pes=pes, return_stats=True)
    fn = {"erode": nd.binary_erosion, "dilate": nd.binary_dilation,
          "opening": nd.binary_opening, "closing": nd.binary_closing}[operation]
    return fn(image, fp.array, pes=pes, return_stats=True)


def erode(image, footprint="square:3", *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """Binary erosion, equal to ``scipy.ndimage.binary_erosion(image, fp, border_value=0)``.

    Parameters
    ----------
    image : (H, W) bool or 0/1 integer array.
    footprint : a spec (``"square:5"``, ``"disk:3"``, ...), a file name, a 0/1 array with
        odd sides up to 15 x 15, or a :class:`host.footprints.Footprint`.
    pes : PEs of the emulated machine; wider images run in strips.
    return_stats : also return the run's statistics.

    Returns
    -------
    out : (H, W) bool array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.ones((5, 5), bool)
    >>> int(erode(img, "cross:3", pes=8).sum())
    9
    """
    return _binary("erode", image, footprint, pes, return_stats)


def dilate(image, footprint="square:3", *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """Binary dilation, equal to ``scipy.ndimage.binary_dilation(image, fp)``.

    Parameters and returns as :func:`erode`.

    Returns
    -------
    out : bool array (uint8 for grey), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((5, 5), bool); img[2, 2] = True
    >>> int(dilate(img, "square:3", pes=8).sum())
    9
    """
    return _binary("dilate", image, footprint, pes, return_stats)


def opening(image, footprint="square:3", *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """Binary opening (dilation of the erosion), equal to ``scipy.ndimage.binary_opening``.

    Returns
    -------
    out : bool array (uint8 for grey), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((6, 6), bool); img[1:5, 1:5] = True; img[0, 0] = True
    >>> int(opening(img, "square:3", pes=8).sum())
    16
    """
    return _binary("opening", image, footprint, pes, return_stats)


def closing(image, footprint="square:3", *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """Binary closing (erosion of the dilation), equal to ``scipy.ndimage.binary_closing``
    with border_value 0: next to the image border it is not extensive (scikit-image's
    ``binary_closing`` uses ``mode='ignore'`` and differs there).

    Returns
    -------
    out : bool array (uint8 for grey), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((7, 7), bool); img[2:5, 2:5] = True; img[3, 3] = False
    >>> bool(closing(img, "square:3", pes=8)[3, 3])
    True
    """
    return _binary("closing", image, footprint, pes, return_stats)


def hit_or_miss(image, hit="cross:3", miss=None, *, pes: int = DEFAULT_PES,
                return_stats: bool = False):
    """Hit-or-miss transform, equal to ``scipy.ndimage.binary_hit_or_miss(image, hit, miss)``.

    ``hit`` must be set in the image and ``miss`` clear (``miss`` defaults to the
    complement of ``hit`` in its bounding box, as in SciPy). Pixels outside the image count
    as clear for ``miss`` and as clear (so no hit) for ``hit``.

    Returns
    -------
    out : bool array (uint8 for grey), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((5, 5), bool); img[2, 2] = True
    >>> int(hit_or_miss(img, [[1]], [[0, 1, 0], [1, 0, 1], [0, 1, 0]], pes=8).sum())
    1
    """
    return _binary("hit_or_miss", image, hit, pes, return_stats, miss=miss)


# --- reconstruction ---------------------------------------------------------------------
# --- shipped programs ---------------------------------------------------------------------
@functools.lru_cache(maxsize=4)
def _shipped(name: str) -> tuple[str, tuple[int, int]]:
    """A generated program shipped in programs/ (kept current by a test) and its cost."""
    import programs

    text = programs.path(name).read_text(encoding="utf-8")  # type: ignore[union-attr]
    return text, morphgen.cost_model(text)


def _connectivity(footprint) -> str:
    fp = _footprint(footprint)
    for name in ("square3", "cross3"):
        if fp.array.shape == (3, 3) and (fp.array == STEPS[name]).all():
            return name
    raise UserError(f"reconstruct: footprint {fp.name!r} is not supported; use square:3 "
                    "(8-connected) or cross:3 (4-connected)")


def reconstruct(marker, mask, footprint="square:3", *, pes: int = DEFAULT_PES,
                return_stats: bool = False):
    """Binary reconstruction by dilation of ``marker`` under ``mask``, equal to
    ``skimage.morphology.reconstruction(marker, mask, method='dilation', footprint=fp)``.

    The array dilates the marker by the 3x3 footprint and ANDs it with the mask, pass after
    pass, until the global OR of what a pass added is 0. Wider images run in strips; the
    strips are swept again until a sweep changes nothing, which gives the same fixed point.

    Returns
    -------
    out : bool array (uint8 for grey), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((5, 8), bool); mask[1:4, 1:3] = True; mask[1:4, 5:7] = True
    >>> marker = np.zeros_like(mask); marker[2, 1] = True
    >>> int(reconstruct(marker, mask, pes=8).sum())
    6
    """
    if _is_stack(marker):
        return stacks_ops.reconstruct(marker, mask, footprint, pes, return_stats)
    t0 = time.perf_counter()
    marker = binary_image(marker, "marker")
    mask = binary_image(mask, "mask")
    pes = _pes(pes)
    if marker.shape != mask.shape:
        raise UserError(f"reconstruct: marker {marker.shape} and mask {mask.shape} differ in "
                        "shape")
    if (marker & ~mask).any():
        raise UserError("reconstruct: the marker must lie under the mask (marker <= mask), "
                        "as skimage.morphology.reconstruction requires; use marker & mask")
    src = _shipped({"square3": "reconstruct8", "cross3": "reconstruct4"}[
        _connectivity(footprint)])[0]
    width = marker.shape[1]
    strips = strip_bounds(width, pes, 1)
    total = None
    current = marker.copy()
    sweeps = 0
    while True:
        sweeps += 1
        before = current.copy()
        for i0, i1, _, _ in strips:
            (out,), stats = _run(src, {"MARKER": np.ascontiguousarray(current[:, i0:i1]),
                                       "MASK": np.ascontiguousarray(mask[:, i0:i1])},
                                 ["DST"], pes)
            total = _merge(total, stats)
            total["strips"] += 1
            # the whole strip's result is valid: reconstruction inside a strip never adds
            # a pixel the full reconstruction lacks
            current[:, i0:i1] |= out
        if len(strips) == 1 or (current == before).all():
            break
    assert total is not None
    total["sweeps"] = sweeps
    return _finish(current, total, return_stats, t0)


# --- distance transforms ----------------------------------------------------------------
_METRIC_STEPS = {"chessboard": ["square3"], "taxicab": ["cross3"],
                 "octagonal": ["square3", "cross3"]}


def distance(image, metric: str = "chessboard", *, pes: int = DEFAULT_PES,
             return_stats: bool = False):
    """Distance of every foreground pixel to the nearest background (0) pixel.

    ``chessboard`` and ``taxicab`` equal ``scipy.ndimage.distance_transform_cdt``;
    ``octagonal`` alternates 3x3 square and cross steps, square first (Pebble_Pond's
    convention). As in SciPy the image border is not background, and an image with no 0
    pixel gives -1 everywhere. The array counts bit-serially how many successive erosions
    (border value 1) keep each pixel, stopping when the global OR says the set is empty.

    Returns
    -------
    out : (H, W) int32 array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.ones((5, 5), bool); img[0, 0] = False
    >>> int(distance(img, "taxicab", pes=8)[4, 4])
    8
    """
    if _is_stack(image):
        return stacks_ops.distance(image, metric, pes, return_stats)
    t0 = time.perf_counter()
    image = binary_image(image)
    pes = _pes(pes)
    if metric not in _METRIC_STEPS:
        raise UserError(f"distance: unknown metric {metric!r} (chessboard, taxicab, "
                        "octagonal)")
    h, w = image.shape
    if image.all():
        stats = {k: 0 for k in _SUM_STATS}
        stats.update(strips=0, runs=0, pes=pes)
        return _finish(np.full(image.shape, -1, np.int32), stats, return_stats, t0)
    # a distance never exceeds the longest path inside the image
    bits = max(1, int(h + w).bit_length())
    src = morphgen.distance_program(_METRIC_STEPS[metric], bits).text()
    if w <= pes:
        (out,), stats = _run_strips(src, {"SRC": image}, ["DIST"], pes, 0,
                                    pad_value={"SRC": True})
        result = out.astype(np.int32)
    elif session_subsections(w, pes) is not None:
        # one machine session of subsections: no halo to guess, one pass
        (out,), stats = run_session(src, {"SRC": image}, ["DIST"], pes,
                                    pad_value={"SRC": True})
        result = out.astype(np.int32)
    else:
        # a strip with halo h is exact where its value is <= h: the strip's own edges
        # (treated as background) are h + 1 or more columns away from its core
        max_halo = max(1, (pes - 8) // 2)
        halo = min(16, max_halo)
        while True:
            # a strip without a 0 pixel would erode for ever: its distances exceed the halo
            if all(not image[:, i0:i1].all() for i0, i1, _, _ in strip_bounds(w, pes, halo)):
                parts, stats = _run_strips(src, {"SRC": image}, ["DIST"], pes, halo,
                                           pad_value={"SRC": True})
                result = parts[0].astype(np.int32)
                if result.max() <= halo:
                    break
            if halo == max_halo:
                raise UserError(f"distance: the image is too wide for exact strips on {pes} "
                                f"PEs (distances reach more than the widest halo, {halo}); "
                                "use more PEs")
            halo = min(2 * halo, max_halo)
        stats["halo"] = halo
    return _finish(result, stats, return_stats, t0)


# --- grey erosion and dilation ------------------------------------------------------------
def _grey(op: str, image, footprint, pes, return_stats):
    if _is_stack(image):
        return stacks_ops.grey(op, image, footprint, pes, return_stats)
    t0 = time.perf_counter()
    image = grey_image(image)
    pes = _pes(pes)
    fp = _footprint(footprint)
    if morphgen.ignores_reflected_border(fp):
        # symmetric, orthogonally convex footprints: 'reflect' equals leaving the outside
        # out, which the program does with a neutral border (255 for min, 0 for max)
        src = morphgen.grey_program(fp, op, border=True)
        (out,), stats = _run_strips(src.text(), {"SRC": image}, ["DST"], pes, fp.radius[1],
                                    pad_value={"SRC": 255 if op == "min" else 0},
                                    valid=False)
        stats["cycles_formula"] = tuple(src.cost)
        return _finish(out, stats, return_stats, t0)
    from host.morphology.grey_modes import extension_tokens, run_extended  # it builds on this

    ry, rx = fp.radius
    # scipy.ndimage's default mode 'reflect' (d c b a | a b c d | d c b a): the program
    # fills the guard rows and columns itself before the minimum or maximum (a footprint
    # whose program would be too long runs as several, over bands of its rows)
    h, w = image.shape
    sources = morphgen.grey_programs(
        fp, op, reserve=extension_tokens(h, w, ry, rx, "reflect", None, 8, pes))
    out, stats = run_extended(sources, image, ry, rx, "reflect", None, 8, pes)
    stats["cycles_formula"] = (sum(s.cost[0] + 1 for s in sources) - 1,
                               sum(s.cost[1] for s in sources))
    return _finish(np.ascontiguousarray(out), stats, return_stats, t0)


def grey_erode(image, footprint="square:3", *, pes: int = DEFAULT_PES,
               return_stats: bool = False):
    """Grey-level erosion by a flat footprint, equal to
    ``scipy.ndimage.grey_erosion(image, footprint=fp)`` (mode 'reflect').

    The array program extends the image by the footprint's radius with SciPy's 'reflect'
    rule (or, for symmetric orthogonally convex footprints, uses a neutral border), then
    computes the minimum with bit-serial compare-and-select passes; an image wider than
    the machine runs in strips.

    Parameters
    ----------
    image : (H, W) uint8 array.
    footprint : as in :func:`erode`.

    Returns
    -------
    out : (H, W) uint8 array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.array([[5, 1, 7], [9, 4, 3]], np.uint8)
    >>> grey_erode(img, "square:3", pes=8).tolist()
    [[1, 1, 1], [1, 1, 1]]
    """
    return _grey("min", image, footprint, pes, return_stats)


def grey_dilate(image, footprint="square:3", *, pes: int = DEFAULT_PES,
                return_stats: bool = False):
    """Grey-level dilation by a flat footprint, equal to
    ``scipy.ndimage.grey_dilation(image, footprint=fp)`` (mode 'reflect').

    Returns
    -------
    out : bool array (uint8 for grey), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.array([[5, 1, 7], [9, 4, 3]], np.uint8)
    >>> grey_dilate(img, "cross:3", pes=8).tolist()
    [[9, 7, 7], [9, 9, 7]]
    """
    return _grey("max", image, footprint, pes, return_stats)
