"""Stacks of images packed side by side across the PEs: one machine run for many images.

Every public operation of :mod:`host.morphology` with a scikit-image-style name accepts,
besides one 2-D image, a stack: a 3-D array ``(n, h, w)`` (the result is a 3-D array) or a list of
2-D arrays of any shapes (the result is a list). The images are placed side by side along
the PE axis, separated by guard columns, as many per machine run as fit ``pes``; an image
wider than the machine runs alone, in strips, as a single call would. The result equals
one call per image, exactly:

- guards are as wide as the operation's sideways reach and hold the value the image's
  outside has for it: the border value of the binary operations, the neutral value (255 for
  a minimum, 0 for a maximum) of the grey ones with a symmetric, orthogonally convex
  footprint, and the foreground for the distance transform; the rows below a shorter image
  hold the same value;
- grey images under a boundary ``mode`` ('reflect', 'mirror', 'nearest', 'wrap',
  'constant') are first extended on the host by that mode, one image at a time
  (:func:`extend`), then placed side by side without guards: the array reads no pixel
  outside an image's own extension;
- two-stage operations (opening, closing) run their stages as two packed runs, so the
  guards hold the border value again before the second stage (a closing's dilation
  spills into the guards, where SciPy's erosion sees the border 0);
- iterated binary erosion / dilation without a mask freeze the guards with a mask that is
  clear only there;
- the distance transform packs with guards ``g`` columns wide and keeps an image's result
  only where its largest distance is at most ``g`` (another image's background is more
  than ``g`` columns away); the others run again with wider guards, up to the image's
  diameter, where packing is exact by construction;
- Pebble_Pond cannot pack with the single-image program: its meetings are found by a
  global OR over every PE and its waves count covers every source on the array, so the
  sources of two packed images would meet each other and count each other's waves.
  :func:`host.pebble_pond.run` on a stack packs the images with
  :func:`host.pebble_pond.run_many`, whose program variant cuts those tests to one image's
  columns, and runs them one at a time (:func:`pond`) where that variant cannot (frames,
  arrival, multi-pass, other metrics).

The SciPy-named drop-ins (:mod:`host.morphology.ndimage`, :mod:`host.morphology.ndimage_grey`)
take stacks only through :func:`each`: to SciPy a 3-D array (or a list of equal images) is
a volume, whose 3-D morphology the array does not compute, so outside :func:`each` they
refuse it rather than answer image by image where SciPy would answer for the volume.

With ``return_stats=True`` the statistics are summed over the machine runs and give
``images`` (images in the stack) and ``packed_runs`` (packed machine runs).

Examples
--------
>>> import numpy as np
>>> from host import morphology
>>> stack = np.zeros((3, 5, 5), bool); stack[:, 1:4, 1:4] = True
>>> out, stats = morphology.erode(stack, "square:3", pes=32, return_stats=True)
>>> out.shape, [int(o.sum()) for o in out], stats["images"], stats["packed_runs"]
((3, 5, 5), [1, 1, 1], 3, 1)
"""

from __future__ import annotations

import contextvars
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from host.errors import UserError

#: a stack: a 3-D array (n, h, w) or a list of 2-D arrays
Stack = np.ndarray | list[np.ndarray]

#: True inside :func:`each`: the SciPy-named functions then take stacks image by image
_ND_STACKS: contextvars.ContextVar[bool] = contextvars.ContextVar("nd_stacks", default=False)

_SUM = ("cycles", "instructions", "io_cycles", "wall_s", "hw_s", "io_hw_s", "runs", "strips")


# --- what a stack is ---------------------------------------------------------------------
def is_stack(x: Any) -> bool:
    """True for a stack of images: a 3-D array, or a non-empty list or tuple of 2-D arrays.

    Parameters
    ----------
    x : anything passed as an image.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_stack(np.zeros((2, 3, 4))), is_stack([np.zeros((2, 2)), np.ones((3, 1))])
    (True, True)
    >>> is_stack(np.zeros((3, 4))), is_stack([[0, 1], [1, 0]])
    (False, False)
    """
    if isinstance(x, np.ndarray):
        return x.ndim == 3
    return (isinstance(x, (list, tuple)) and len(x) > 0
            and all(isinstance(a, np.ndarray) and a.ndim == 2 for a in x))


def nd_stack(x: Any, function: str) -> bool:
    """For the SciPy-named functions: is ``x`` a stack to run image by image?

    Parameters
    ----------
    x : the input.
    function : the SciPy name, for the message.

    Returns
    -------
    bool
        True for a stack inside :func:`each`, False for one image.

    Raises
    ------
    UserError
        for a stack outside :func:`each` (SciPy would compute on the volume).

    Examples
    --------
    >>> nd_stack(np.zeros((3, 4)), "binary_erosion")
    False
    >>> nd_stack(np.zeros((2, 3, 4)), "binary_erosion")
    Traceback (most recent call last):
    ...
    host.errors.UserError: binary_erosion: a 3-D input is a volume to SciPy, ...
    """
    if not is_stack(x):
        return False
    if _ND_STACKS.get():
        return True
    raise UserError(f"{function}: a 3-D input is a volume to SciPy, and the array computes "
                    "2-D images only; for image-by-image results use "
                    f"host.morphology.stacks.each({function}, images, ...) or a "
                    "scikit-image-style name (erode, dilate, ...)")


def each(function: Callable, images: Stack, *args: Any, **kwargs: Any) -> Any:
    """Run a SciPy-named function on every image of a stack, packed across the PEs.

    Parameters
    ----------
    function : a function of :mod:`host.morphology.ndimage` or
        :mod:`host.morphology.ndimage_grey`.
    images : the stack (an ``(n, h, w)`` array or a list of 2-D images).
    *args, **kwargs : the function's other arguments (a ``mask`` is a stack too).

    Returns
    -------
    The function's result for each image, as a stack (and the summed stats with
    ``return_stats=True``): equal to one call per image.

    Examples
    --------
    >>> from host import morphology as ndi
    >>> a = np.zeros((2, 5, 5), bool); a[:, 1:4, 1:4] = True
    >>> [int(x.sum()) for x in each(ndi.binary_erosion, a, pes=32)]
    [1, 1]
    """
    token = _ND_STACKS.set(True)
    try:
        return function(images, *args, **kwargs)
    finally:
        _ND_STACKS.reset(token)


def items(stack: Stack, what: str = "image") -> list[np.ndarray]:
    """The images of a stack as a list of 2-D arrays.

    Parameters
    ----------
    stack : a 3-D array or a list of 2-D arrays.
    what : the name used in error messages.

    Returns
    -------
    list of 2-D arrays (views of a 3-D stack).

    Raises
    ------
    UserError
        for an empty stack.

    Examples
    --------
    >>> [a.shape for a in items(np.zeros((2, 3, 4)))]
    [(3, 4), (3, 4)]
    """
    seq = list(stack)
    if not seq:
        raise UserError(f"{what}: the stack is empty (no image)")
    return seq


def like(stack: Stack, outs: Sequence[np.ndarray]) -> Stack:
    """Results in the stack's form: a 3-D array for a 3-D stack, else a list.

    Parameters
    ----------
    stack : the input stack.
    outs : one result per image.

    Returns
    -------
    3-D array or list.

    Examples
    --------
    >>> like(np.zeros((2, 1, 1)), [np.ones((1, 1)), np.ones((1, 1))]).shape
    (2, 1, 1)
    """
    return np.stack(outs) if isinstance(stack, np.ndarray) else list(outs)


# --- packing ----------------------------------------------------------------------------
def plan(widths: Sequence[int], gap: int, capacity: int) -> list[list[int]]:
    """Consecutive groups of images whose widths and guards fit ``capacity`` columns.

    An image wider than ``capacity`` forms a group of its own (it runs in strips).

    Parameters
    ----------
    widths : the images' widths.
    gap : guard columns between two images.
    capacity : columns a machine run holds.

    Returns
    -------
    list of lists of image indices.

    Examples
    --------
    >>> plan([10, 10, 10, 40], 2, 32)
    [[0, 1], [2], [3]]
    """
    groups: list[list[int]] = []
    used = 0
    for k, w in enumerate(widths):
        if groups and used + gap + w <= capacity:
            groups[-1].append(k)
            used += gap + w
        else:
            groups.append([k])
            used = w
    return groups


def pack(blocks: Sequence[np.ndarray], gap: int, fill: Any) -> tuple[np.ndarray, list[int]]:
    """The blocks side by side in one canvas, ``gap`` columns of ``fill`` between them and
    ``fill`` below the shorter ones.

    Parameters
    ----------
    blocks : 2-D arrays of one dtype.
    gap : guard columns between two blocks.
    fill : the value of the guards.

    Returns
    -------
    (canvas, columns) : the canvas and each block's first column.

    Examples
    --------
    >>> c, xs = pack([np.ones((1, 2), int), np.ones((2, 1), int)], 1, 0)
    >>> c.tolist(), xs
    ([[1, 1, 0, 1], [0, 0, 0, 1]], [0, 3])
    """
    rows = max(b.shape[0] for b in blocks)
    width = sum(b.shape[1] for b in blocks) + gap * (len(blocks) - 1)
    canvas = np.full((rows, width), fill, dtype=blocks[0].dtype)
    xs, x = [], 0
    for b in blocks:
        canvas[:b.shape[0], x:x + b.shape[1]] = b
        xs.append(x)
        x += b.shape[1] + gap
    return canvas, xs


def add_stats(total: dict | None, stats: dict) -> dict:
    """Sum one call's statistics into a stack's (cycles, instructions, runs, strips ...).

    Parameters
    ----------
    total : the sums so far (None for the first call).
    stats : one call's statistics.

    Returns
    -------
    dict : the sums, with ``packed_runs`` counting the calls.

    Examples
    --------
    >>> add_stats(add_stats(None, {"cycles": 5, "runs": 1}), {"cycles": 7, "runs": 2})
    {'cycles': 12, 'runs': 3, 'packed_runs': 2}
    """
    if total is None:
        total = {k: stats[k] for k in _SUM if k in stats}
        total["packed_runs"] = 0
        for k in ("pes", "cycles_formula"):
            if k in stats:
                total[k] = stats[k]
    else:
        for k in _SUM:
            if k in stats:
                total[k] = total.get(k, 0) + stats[k]
    total["packed_runs"] += 1
    if "iterations" in stats:
        total["iterations"] = max(total.get("iterations", 0), stats["iterations"])
    return total


Call = Callable[..., tuple[np.ndarray, dict]]


def run_packed(parts: Sequence[tuple[np.ndarray, ...]], fills: tuple, gap: int, pes: int,
               call: Call, margin: int = 0) -> tuple[list[np.ndarray], dict]:
    """Pack the images, run ``call`` on each canvas and cut every image's result out.

    Parameters
    ----------
    parts : per image, its input arrays (of one shape; e.g. marker and mask).
    fills : the guard value of each input.
    gap : guard columns between two images.
    pes : PEs of the machine; a canvas is at most ``pes - margin`` columns wide.
    call : ``call(*canvases) -> (result canvas, stats)``, the single-image operation.
    margin : columns the operation adds to the canvas (a host-side extension).

    Returns
    -------
    (results, stats) : one block-sized result per image, the summed statistics.

    Examples
    --------
    >>> outs, st = run_packed([(np.ones((1, 2)),), (np.zeros((1, 1)),)], (5,), 1, 8,
    ...                       lambda c: (c * 2, {"runs": 1}))
    >>> [o.tolist() for o in outs], st["packed_runs"]
    ([[[2.0, 2.0]], [[0.0]]], 1)
    """
    outs: list[np.ndarray] = [np.empty(0)] * len(parts)
    total: dict | None = None
    widths = [p[0].shape[1] for p in parts]
    for group in plan(widths, gap, max(1, pes - margin)):
        canvases, xs = [], [0]
        for j, fill in enumerate(fills):
            canvas, xs = pack([parts[k][j] for k in group], gap, fill)
            canvases.append(canvas)
        out, stats = call(*canvases)
        total = add_stats(total, stats)
        for k, x in zip(group, xs):
            h, w = parts[k][0].shape
            outs[k] = np.ascontiguousarray(out[:h, x:x + w])
    assert total is not None
    total["images"] = len(parts)
    return outs, total


def finish(stack: Stack, outs: Sequence[np.ndarray], stats: dict, return_stats: bool,
           t0: float) -> Any:
    """The stack's result in its form, with the wall time, and the stats if asked.

    Parameters
    ----------
    stack : the input stack.
    outs : one result per image.
    stats : the summed statistics.
    return_stats : also return the statistics.
    t0 : ``time.perf_counter()`` at the call's start.

    Returns
    -------
    the results, or ``(results, stats)``.

    Examples
    --------
    >>> finish([np.ones((1, 1))], [np.zeros((1, 1))], {}, False, 0.0)
    [array([[0.]])]
    """
    stats["wall_s"] = time.perf_counter() - t0
    result = like(stack, outs)
    return (result, stats) if return_stats else result


def extend(image: np.ndarray, ry: int, rx: int, mode: str = "symmetric",
           cval: Any = 0) -> np.ndarray:
    """An image extended by ``ry`` rows and ``rx`` columns each side by NumPy's pad
    ``mode`` (SciPy's grey 'reflect' is NumPy's 'symmetric', see
    :data:`host.morphology.ndimage.PAD_MODES`).

    Parameters
    ----------
    image : 2-D array.
    ry, rx : the extension's rows and columns each side.
    mode : a NumPy pad mode.
    cval : the value for mode 'constant'.

    Returns
    -------
    (h + 2 ry, w + 2 rx) array.

    Examples
    --------
    >>> extend(np.array([[1, 2]]), 0, 1).tolist()
    [[1, 1, 2, 2]]
    """
    extra = {"constant_values": cval} if mode == "constant" else {}
    return np.pad(image, ((ry, ry), (rx, rx)), mode=mode, **extra)  # type: ignore[call-overload]


def run_extended(blocks: Sequence[np.ndarray], ry: int, rx: int, pes: int,
                 call: Call) -> tuple[list[np.ndarray], dict]:
    """Run host-extended images side by side without guards and crop their own part.

    The operation (``call``) reads at most ``ry`` rows and ``rx`` columns away and pads
    the canvas by as much itself, so a canvas is at most ``pes - 2 rx`` columns wide.

    Parameters
    ----------
    blocks : the extended images (:func:`extend`).
    ry, rx : the extension each side.
    pes : PEs of the machine.
    call : the single-image operation, ``call(canvas) -> (result, stats)``.

    Returns
    -------
    (results, stats) : each image's part of the result, the summed statistics.

    Examples
    --------
    >>> blocks = [extend(np.array([[3, 1]]), 0, 1)]
    >>> outs, _ = run_extended(blocks, 0, 1, 8, lambda c: (c + 1, {}))
    >>> outs[0].tolist()
    [[4, 2]]
    """
    outs, stats = run_packed([(b,) for b in blocks], (0,), 0, pes, call, margin=2 * rx)
    return [o[ry:o.shape[0] - ry, rx:o.shape[1] - rx] for o in outs], stats


def is_image_stack(points: Any) -> bool:
    """True for a stack of binary images given to :func:`host.pebble_pond.run`: a 3-D
    array, or a list of 2-D bool arrays (a list of (n, 2) point arrays is not one).

    Parameters
    ----------
    points : what ``run`` was given.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_image_stack(np.zeros((2, 4, 4), bool)), is_image_stack([np.zeros((3, 2), int)])
    (True, False)
    """
    if isinstance(points, np.ndarray):
        return points.ndim == 3
    return is_stack(points) and all(a.dtype == bool for a in points)


def pond(run: Callable, stack: Stack, **kwargs: Any) -> Any:
    """Pebble_Pond on a stack of binary images, one image at a time (what
    :func:`host.pebble_pond.run` does with a stack it cannot pack, see the module
    docstring).

    Parameters
    ----------
    run : :func:`host.pebble_pond.run`.
    stack : (n, h, w) binary images (or a list of them).
    kwargs : passed to ``run`` for every image.

    Returns
    -------
    list of PondResult, one per image; each ``.stats`` also has ``images`` (n) and
    ``packed_runs`` (0: none packed).

    Examples
    --------
    >>> from host.pebble_pond import run
    >>> imgs = np.zeros((2, 8, 8), bool); imgs[:, 2, 2] = imgs[:, 5, 6] = True
    >>> [len(r.messages) for r in run(imgs, pes=8)]
    [1, 1]
    """
    results = []
    for image in items(stack, "points"):
        r = run(image, **kwargs)
        r.stats.update(images=len(stack), packed_runs=0)
        results.append(r)
    return results
