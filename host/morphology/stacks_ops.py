"""The stack form of every :mod:`host.morphology` operation (see :mod:`host.morphology.stacks`
for the packing and why it is exact).

The public functions (``erode(stack, ...)``, ``binary_erosion(stack, ...)``, ...) call
these when given a stack; each checks every image, packs them with the operation's guards
and runs the single-image operation on every canvas.

Examples
--------
>>> import numpy as np
>>> imgs = [np.ones((3, 3), bool), np.ones((2, 6), bool)]
>>> [o.astype(int).sum() for o in binary("erode", imgs, "cross:3", 64, False)]
[np.int64(1), np.int64(0)]
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from host.errors import UserError
from host.morphology import stacks as hs
from host.morphology.stacks import Stack


def _checked(stack, check, what: str) -> list[np.ndarray]:
    return [check(a, f"{what}[{k}]") for k, a in enumerate(hs.items(stack, what))]


def _miss_reach(miss) -> int:
    from host.morphology.footprints import Footprint, as_footprint

    if miss is None:
        return 0
    if isinstance(miss, (str, Footprint)):
        return as_footprint(miss).radius[1]
    return int(np.asarray(miss).shape[-1]) // 2


def per_image(fn: Callable, stack: Stack, return_stats: bool) -> Any:
    """One call per image (where packing cannot be exact), the statistics summed.

    Parameters
    ----------
    fn : ``fn(image) -> (result, stats)``.
    stack : the images.
    return_stats : also return the statistics.

    Returns
    -------
    the results in the stack's form, or ``(results, stats)``.

    Examples
    --------
    >>> per_image(lambda a: (a + 1, {"runs": 1}), [np.zeros((1, 1))], True)
    ([array([[1.]])], {'runs': 1, 'packed_runs': 1, 'images': 1})
    """
    total: dict | None = None
    outs = []
    for a in hs.items(stack):
        o, st = fn(a)
        outs.append(o)
        total = hs.add_stats(total, st)
    assert total is not None
    total["images"] = len(outs)
    result = hs.like(stack, outs)
    return (result, total) if return_stats else result


# --- host.morphology.operations ------------------------------------------------------------
def binary(operation: str, stack: Stack, footprint: Any, pes: int, return_stats: bool,
           miss: Any = None) -> Any:
    """erode, dilate, opening, closing, hit_or_miss of a stack (border value 0).

    Parameters
    ----------
    operation : the name of the :mod:`host.morphology.operations` function.
    stack : a 3-D array or a list of 2-D arrays (bool or 0/1).
    footprint, miss : as the single-image function.
    pes, return_stats : as the single-image function.

    Returns
    -------
    the results in the stack's form, or ``(results, stats)``.

    See Also
    --------
    host.morphology.erode : and dilate, opening, closing, hit_or_miss, one image.

    Examples
    --------
    >>> s = np.zeros((2, 3, 3), bool); s[:, 1, 1] = True
    >>> binary("dilate", s, "square:3", 16, False).sum(axis=(1, 2)).tolist()
    [9, 9]
    """
    from host.morphology import operations as ops
    from host.morphology.footprints import as_footprint

    t0 = time.perf_counter()
    images = _checked(stack, ops.binary_image, "image")
    fp = as_footprint(footprint)
    if operation in ("opening", "closing"):
        # two packed runs: the guards hold the border value 0 again before the second
        # stage (SciPy's second stage sees the border 0, not the first stage's spill)
        first, second = ("erode", "dilate") if operation == "opening" else ("dilate", "erode")
        mid, s1 = binary(first, images, fp, pes, True)
        outs, s2 = binary(second, mid, fp, pes, True)
        stats = hs.add_stats(hs.add_stats(None, s1), s2)
        stats.update(images=len(images), packed_runs=s1["packed_runs"] + s2["packed_runs"],
                     cycles_formula=None)
        return hs.finish(stack, outs, stats, return_stats, t0)
    gap = max(fp.radius[1], _miss_reach(miss))

    def call(canvas):
        if operation == "hit_or_miss":
            return ops.hit_or_miss(canvas, fp, miss, pes=pes, return_stats=True)
        return getattr(ops, operation)(canvas, fp, pes=pes, return_stats=True)

    outs, stats = hs.run_packed([(a,) for a in images], (False,), gap, pes, call)
    return hs.finish(stack, outs, stats, return_stats, t0)


def grey(op: str, stack: Stack, footprint: Any, pes: int, return_stats: bool) -> Any:
    """grey_erode (``op`` 'min') and grey_dilate ('max') of a stack, SciPy's 'reflect'.

    A symmetric, orthogonally convex footprint packs with guards of the neutral value
    (255 for the minimum, 0 for the maximum); any other footprint packs the images
    extended by 'reflect' (:func:`host.morphology.stacks.extend`).

    Parameters
    ----------
    op : 'min' or 'max'.
    stack : uint8 (or bool) images.
    footprint, pes, return_stats : as :func:`host.morphology.grey_erode`.

    Returns
    -------
    uint8 results in the stack's form, or ``(results, stats)`` with the cycles of every
    packed run summed.

    See Also
    --------
    host.morphology.grey_erode : and grey_dilate, one image.

    Examples
    --------
    >>> s = np.array([[[5, 1, 7]], [[9, 4, 3]]], np.uint8)
    >>> grey("min", s, "square:3", 16, False).tolist()
    [[[1, 1, 1]], [[4, 3, 3]]]
    """
    from host.morphology import operations as ops
    from host.morphology.footprints import as_footprint
    from host.morphology.grey_programs import ignores_reflected_border

    t0 = time.perf_counter()
    images = _checked(stack, ops.grey_image, "image")
    fp = as_footprint(footprint)
    fn = ops.grey_erode if op == "min" else ops.grey_dilate

    def call(canvas):
        return fn(canvas, fp, pes=pes, return_stats=True)

    ry, rx = fp.radius
    if ignores_reflected_border(fp):
        outs, stats = hs.run_packed([(a,) for a in images], (255 if op == "min" else 0,),
                                    rx, pes, call)
    else:
        outs, stats = hs.run_extended([hs.extend(a, ry, rx) for a in images], ry, rx, pes,
                                      call)
    return hs.finish(stack, outs, stats, return_stats, t0)


def reconstruct(markers: Stack, masks: Any, footprint: Any, pes: int,
                return_stats: bool) -> Any:
    """Binary reconstruction of a stack of markers under a stack of masks: one guard
    column of mask 0, where nothing can grow.

    Parameters
    ----------
    markers, masks : stacks of one form and shapes.
    footprint, pes, return_stats : as :func:`host.morphology.reconstruct`.

    Returns
    -------
    the results in the stack's form, or ``(results, stats)``.

    Raises
    ------
    UserError
        for stacks of other lengths or shapes.

    See Also
    --------
    host.morphology.reconstruct : one marker under one mask.

    Examples
    --------
    >>> mask = np.ones((2, 2, 3), bool); mark = np.zeros_like(mask); mark[0, 0, 0] = True
    >>> reconstruct(mark, mask, "square:3", 16, False).sum(axis=(1, 2)).tolist()
    [6, 0]
    """
    from host.morphology import operations as ops

    t0 = time.perf_counter()
    mk = _checked(markers, ops.binary_image, "marker")
    ms = _checked(masks, ops.binary_image, "mask") if hs.is_stack(masks) else []
    if len(ms) != len(mk) or any(a.shape != b.shape for a, b in zip(mk, ms)):
        raise UserError(f"reconstruct: the {len(mk)} markers and the mask stack differ in "
                        "length or shapes (a stack of markers needs a stack of masks)")

    def call(cm, cmask):
        return ops.reconstruct(cm, cmask, footprint, pes=pes, return_stats=True)

    outs, stats = hs.run_packed(list(zip(mk, ms)), (False, False), 1, pes, call)
    return hs.finish(markers, outs, stats, return_stats, t0)


def distance(stack: Stack, metric: str, pes: int, return_stats: bool) -> Any:
    """The distance transform of a stack: guards of foreground ``g`` columns wide; an
    image's result is kept where its largest distance is at most ``g`` (every other
    image's background is more than ``g`` away), the rest run again with ``2 g``, up to
    the image's diameter ``h + w - 2`` (exact by construction). An image without a 0
    pixel gives -1 everywhere, as a single call does.

    Parameters
    ----------
    stack : binary images.
    metric, pes, return_stats : as :func:`host.morphology.distance`.

    Returns
    -------
    int32 results in the stack's form, or ``(results, stats)``.

    See Also
    --------
    host.morphology.distance : one image, in strips when wide.

    Examples
    --------
    >>> s = np.ones((2, 1, 4), bool); s[0, 0, 0] = False
    >>> distance(s, "taxicab", 16, False).tolist()
    [[[0, 1, 2, 3]], [[-1, -1, -1, -1]]]
    """
    from host.morphology import operations as ops

    t0 = time.perf_counter()
    images = _checked(stack, ops.binary_image, "image")
    outs: list[np.ndarray] = [np.full(a.shape, -1, np.int32) for a in images]
    todo = [k for k, a in enumerate(images) if not a.all()]
    total: dict | None = None
    gap = 8
    while todo:
        bound = max(max(1, sum(images[k].shape) - 2) for k in todo)
        g = min(gap, bound)
        done, stats = _distance_pass([images[k] for k in todo], metric, pes, g, g >= bound)
        for s in stats:
            total = hs.add_stats(total, s)
        for k, out in zip(list(todo), done):
            if out is not None:
                outs[k] = out
                todo.remove(k)
        gap *= 2
    total = total or {"cycles": 0, "runs": 0, "packed_runs": 0}
    total["images"] = len(images)
    return hs.finish(stack, outs, total, return_stats, t0)


def _distance_pass(images, metric, pes, gap, exact):
    from host.morphology import generator as morphgen
    from host.morphology import operations as ops

    # no canvas pixel is farther from a 0 pixel than the canvas' rows plus a guard plus an
    # image's width: the counter needs that many bits (fewer programs than the canvas'
    # own h + w, which a single call would use)
    rows = max(a.shape[0] for a in images)
    bits = (rows + gap + max(a.shape[1] for a in images) + 2).bit_length()
    src = morphgen.distance_program(ops._METRIC_STEPS[metric], bits).text()
    results: list[np.ndarray | None] = [None] * len(images)
    all_stats = []
    for group in hs.plan([a.shape[1] for a in images], gap, pes):
        if len(group) == 1:              # alone: the single call (strips when wide)
            out, stats = ops.distance(images[group[0]], metric, pes=pes, return_stats=True)
            results[group[0]] = out
            all_stats.append(stats)
            continue
        canvas, xs = hs.pack([images[k] for k in group], gap, True)
        (out,), stats = ops._run_strips(src, {"SRC": canvas}, ["DIST"], pes, 0,
                                        pad_value={"SRC": True})
        all_stats.append(stats)
        for k, x in zip(group, xs):
            h, w = images[k].shape
            part = out[:h, x:x + w].astype(np.int32)
            if exact or part.max() <= gap:
                results[k] = part
    return results, all_stats


def thinning(name: str, stack: Stack, pes: int, return_stats: bool) -> Any:
    """thin / skeletonize of a stack: one guard column of 0, which thinning (it only
    removes pixels, reading the 3 x 3 neighbourhood) keeps 0, exactly the border 0.

    Parameters
    ----------
    name : 'thin' or 'skeletonize'.
    stack, pes, return_stats : as :func:`host.morphology.thin`.

    Returns
    -------
    bool results, thinned or skeletonised, in the stack's form (a 3-D array for a 3-D
    stack, else a list), or ``(results, stats)``.

    See Also
    --------
    host.morphology.skeletonize : and thin, one image.

    Examples
    --------
    >>> s = np.zeros((2, 5, 7), bool); s[:, 1:4, 1:6] = True
    >>> thinning("thin", s, 32, False).sum(axis=(1, 2)).tolist()
    [3, 3]
    """
    from host.morphology import operations as ops
    from host.morphology import thin_ops

    t0 = time.perf_counter()
    images = _checked(stack, ops.binary_image, "image")
    fn = getattr(thin_ops, name)
    outs, stats = hs.run_packed([(a,) for a in images], (False,), 1, pes,
                                lambda c: fn(c, pes=pes, return_stats=True))
    return hs.finish(stack, outs, stats, return_stats, t0)


# --- host.morphology.ndimage / ndimage_grey -----------------------------------------------
def binary_iterate(op: str, stack: Stack, structure: Any, iterations: int, mask: Any,
                   border_value: int, origin: Any, pes: int) -> tuple[Any, dict, int]:
    """SciPy's binary_erosion ('and') / binary_dilation ('or') of a stack: guards of
    ``border_value`` as wide as the structure's sideways reach; with more than one
    iteration they are frozen by a mask clear only there (so each iteration sees the
    border value again), a given mask stack is clear there too.

    Parameters
    ----------
    op : 'and' or 'or'.
    stack : images (non-zero is True).
    structure, iterations, mask, border_value, origin, pes : as SciPy's (``mask`` a stack).

    Returns
    -------
    (results, stats, iterations) : results in the stack's form, the summed statistics and
    the iterations of the longest run.

    Raises
    ------
    UserError
        for a mask stack of another length or shapes, or what a single call refuses.

    See Also
    --------
    host.morphology.binary_erosion : and binary_dilation, one image.

    Examples
    --------
    >>> s = np.ones((2, 3, 3), bool)
    >>> out, stats, n = binary_iterate("and", s, None, 1, None, 1, 0, 16)
    >>> out.all(), stats["images"], n
    (np.True_, 2, 1)
    """
    from host.morphology import ndimage as nd

    images = [nd._input2d(a, f"input[{k}]") != 0 for k, a in enumerate(hs.items(stack))]
    s = nd._structure(structure)
    offs = nd.offsets(s, nd._origin(origin, s.shape), op)
    gap = max((abs(dx) for _, dx in offs), default=0)
    if mask is not None:
        masks = [nd._input2d(m, f"mask[{k}]") != 0 for k, m in enumerate(hs.items(mask))]
        if len(masks) != len(images) or any(a.shape != m.shape
                                            for a, m in zip(images, masks)):
            raise UserError(f"mask: a stack of {len(images)} images needs a mask stack of "
                            "the same length and shapes")
    elif iterations != 1:
        masks = [np.ones(a.shape, bool) for a in images]
    fn = nd.binary_erosion if op == "and" else nd.binary_dilation
    fill = bool(border_value)
    if mask is None and iterations == 1:
        outs, stats = hs.run_packed(
            [(a,) for a in images], (fill,), gap, pes,
            lambda c: fn(c, s, 1, None, None, border_value, origin, pes=pes,
                         return_stats=True))
    else:
        outs, stats = hs.run_packed(
            list(zip(images, masks)), (fill, False), gap, pes,
            lambda c, m: fn(c, s, iterations, m, None, border_value, origin, pes=pes,
                            return_stats=True))
    return hs.like(stack, outs), stats, stats.get("iterations", 1)


def hit_or_miss_nd(stack: Stack, structure1: Any, structure2: Any, origin1: Any,
                   origin2: Any, pes: int) -> tuple[Any, dict]:
    """SciPy's binary_hit_or_miss of a stack: guards of 0 (the outside is clear) as wide
    as the reach of both structures.

    Parameters
    ----------
    stack : images (non-zero is True).
    structure1, structure2, origin1, origin2, pes : as SciPy's.

    Returns
    -------
    (results, stats) : results in the stack's form and the summed statistics.

    See Also
    --------
    host.morphology.binary_hit_or_miss : one image.

    Examples
    --------
    >>> s = np.zeros((2, 3, 3), bool); s[0, 1, 1] = True
    >>> hit_or_miss_nd(s, [[1]], [[1, 0, 1]], 0, None, 16)[0].sum(axis=(1, 2)).tolist()
    [1, 0]
    """
    from host.morphology import ndimage as nd

    images = [nd._input2d(a, f"input[{k}]") != 0 for k, a in enumerate(hs.items(stack))]
    s1 = nd._structure(structure1, "structure1")
    s2 = ~s1 if structure2 is None else nd._structure(structure2, "structure2")
    o1 = nd._origin(origin1, s1.shape, "origin1")
    o2 = o1 if origin2 is None else nd._origin(origin2, s2.shape, "origin2")
    offs = nd.offsets(s1, o1, "and") + nd.offsets(s2, o2, "and")
    gap = max((abs(dx) for _, dx in offs), default=0)
    outs, stats = hs.run_packed(
        [(a,) for a in images], (False,), gap, pes,
        lambda c: nd.binary_hit_or_miss(c, structure1, structure2, None, origin1, origin2,
                                        pes=pes, return_stats=True))
    return hs.like(stack, outs), stats


def grey_nd(op: str, stack: Stack, size: Any, footprint: Any, structure: Any, mode: str,
            cval: Any, origin: Any, pes: int) -> tuple[Any, dict]:
    """SciPy's grey_erosion ('min') / grey_dilation ('max') of a stack: each image is
    extended by ``mode`` on the host (:func:`host.morphology.stacks.extend`), the extended
    images run side by side (constant mode, nothing of the canvas' own border is read).
    Images of different dtypes, or more than 256 distinct values in the whole stack (the
    array computes on their ranks), run one at a time.

    Parameters
    ----------
    op : 'min' or 'max'.
    stack : real-valued images.
    size, footprint, structure, mode, cval, origin, pes : as SciPy's.

    Returns
    -------
    (results, stats) : results in the stack's form and the summed statistics.

    See Also
    --------
    host.morphology.grey_erosion : and grey_dilation, one image.

    Examples
    --------
    >>> out, stats = grey_nd("max", np.array([[[5, 1, 7]], [[9, 4, 3]]], np.uint8), (1, 3),
    ...                      None, None, "nearest", 0, 0, 16)
    >>> out.tolist(), stats["images"]
    ([[[5, 7, 7]], [[9, 9, 4]]], 2)
    """
    from host.morphology import ndimage as nd
    from host.morphology import ndimage_grey as ng

    raws = [nd._input2d(a, f"input[{k}]") for k, a in enumerate(hs.items(stack))]
    fn = ng.grey_erosion if op == "min" else ng.grey_dilation
    fp = ng._flat_footprint(size, footprint, structure)
    org = nd._origin(origin, fp.shape)
    if mode not in nd.PAD_MODES:
        raise UserError(f"mode: {mode!r} is not one of {', '.join(nd.PAD_MODES)}")
    pad = nd.PAD_MODES[mode]
    offs = nd.offsets(fp, org, "and" if op == "min" else "or")
    ry, rx = max(abs(a) for a, _ in offs), max(abs(b) for _, b in offs)
    dtype = raws[0].dtype
    cv = ng._cast_cval(cval, dtype) if pad == "constant" else 0
    distinct = np.unique(np.concatenate([a.ravel() for a in raws] + [np.zeros(2, dtype)]))
    if any(a.dtype != dtype for a in raws) or distinct.size > 256:
        return per_image(lambda a: fn(a, size, footprint, structure, None, mode, cval,
                                      origin, pes=pes, return_stats=True), stack, True)
    blocks = [hs.extend(a, ry, rx, pad, cv) for a in raws]
    outs, stats = hs.run_extended(
        blocks, ry, rx, pes,
        lambda c: fn(c, None, fp, None, None, "constant", 0, org, pes=pes, return_stats=True))
    return hs.like(stack, outs), stats


def nonzero(stack: Stack) -> Stack:
    """The stack's images as bool (non-zero is True), for the distance transform.

    Parameters
    ----------
    stack : images.

    Returns
    -------
    bool stack in the stack's form.

    Examples
    --------
    >>> nonzero(np.array([[[0, 2]]])).tolist()
    [[[False, True]]]
    """
    from host.morphology import ndimage as nd

    return hs.like(stack, [nd._input2d(a, f"input[{k}]") != 0
                           for k, a in enumerate(hs.items(stack))])


def stack_or_image(input: Any) -> np.ndarray:
    """A 3-D stack as one array (for the host's differences of gradient and top-hats),
    a 2-D image checked as SciPy's drop-in does.

    Parameters
    ----------
    input : a 3-D array or a 2-D image.

    Returns
    -------
    array

    Examples
    --------
    >>> stack_or_image(np.zeros((2, 3, 4))).shape
    (2, 3, 4)
    """
    from host.morphology import ndimage as nd

    if isinstance(input, np.ndarray) and input.ndim == 3:
        for k, a in enumerate(input):
            nd._input2d(a, f"input[{k}]")
        return input
    return nd._input2d(input)
