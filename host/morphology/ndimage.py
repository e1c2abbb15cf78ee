"""A drop-in for ``scipy.ndimage``'s 2-D binary and grey morphology, run on the emulated array.

The functions have SciPy's names, keyword names and defaults, so ``from host import
morphology as ndi`` runs SciPy code on the emulated AIS-5000 (2-D images only). Every
result is computed by array programs; the host only checks arguments, turns the structure
and origin into the offsets the program reads, repeats iterations and, for grey images,
extends the image by the boundary ``mode`` (see :func:`grey_erosion`). Each function also
takes ``pes`` (PEs of the emulated machine) and ``return_stats`` (also return the run's
statistics: ``cycles`` summed over every run, ``runs``, ``iterations``). A 3-D input is
refused (to SciPy it is a volume); ``host.morphology.stacks.each(binary_erosion, images,
...)`` runs a stack of 2-D images (an ``(n, h, w)`` array or a list; ``mask`` then a stack
too) packed across the PEs, each image on its own.

Examples
--------
>>> import numpy as np
>>> from host import morphology as ndi
>>> a = np.zeros((5, 5), bool); a[1:4, 1:4] = True
>>> ndi.binary_erosion(a, pes=8).astype(int).sum()   # SciPy's default cross
np.int64(1)
"""

from __future__ import annotations

import functools
import hashlib
import time

import numpy as np

from host.errors import UserError
from host.morphology import stacks_ops
from host.morphology.binary_programs import offsets_programs
from host.morphology.footprints import MAX_SIZE
from host.morphology.operations import DEFAULT_PES, _merge, _pes, _run_strips
from host.morphology.stacks import nd_stack

CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool)
#: SciPy's grey modes -> NumPy's pad modes (SciPy's 'reflect' repeats the edge pixel)
PAD_MODES = {"reflect": "symmetric", "mirror": "reflect", "nearest": "edge", "wrap": "wrap",
             "constant": "constant", "grid-constant": "constant", "grid-mirror": "symmetric",
             "grid-wrap": "wrap"}


# --- arguments -------------------------------------------------------------------------------
def _input2d(input, what: str = "input") -> np.ndarray:
    arr = np.asarray(input)
    if arr.ndim != 2:
        raise UserError(f"{what}: host.morphology runs 2-D images only, not {arr.ndim}-D "
                        f"(shape {arr.shape})")
    if arr.size == 0:
        raise UserError(f"{what}: the image is empty (shape {arr.shape})")
    if np.iscomplexobj(arr):
        raise UserError(f"{what}: complex images are not supported")
    return arr


def _structure(structure, what: str = "structure") -> np.ndarray:
    if structure is None:
        return CROSS
    s = np.asarray(structure)
    if s.ndim != 2:
        raise UserError(f"{what}: a 2-D structure is needed, not {s.ndim}-D")
    if s.size == 0:
        raise UserError(f"{what}: the structure is empty")
    if max(s.shape) > MAX_SIZE:
        raise UserError(f"{what}: {s.shape[0]}x{s.shape[1]} is larger than the supported "
                        f"{MAX_SIZE}x{MAX_SIZE}")
    return s != 0


def _origin(origin, shape: tuple[int, ...], what: str = "origin") -> tuple[int, int]:
    o = np.broadcast_to(np.asarray(origin, dtype=int), (2,)) if np.ndim(origin) <= 1 \
        else None
    if o is None:
        raise UserError(f"{what}: expected an int or a pair of ints, not {origin!r}")
    for n, v in zip(shape, o):
        if not -(n // 2) <= v <= (n - 1) // 2:
            raise UserError(f"{what}: invalid origin {tuple(int(x) for x in o)} for a "
                            f"structure of shape {shape}")
    return int(o[0]), int(o[1])


def offsets(struct: np.ndarray, origin: tuple[int, int], op: str) -> tuple:
    """The offsets d of out(p) = op over d of in(p + d) for SciPy's structure and origin.

    Erosion ("and") reads ``in(p + s - n // 2 - origin)`` for every set s; dilation ("or")
    reflects the structure and the origin, moving even sides by one, as SciPy does.

    Returns
    -------
    tuple of (dy, dx)
        Sorted offsets.

    Examples
    --------
    >>> offsets(np.array([[1, 1, 0]], bool), (0, 0), "or")
    ((0, 0), (0, 1))
    """
    n = struct.shape
    out = []
    for y, x in zip(*np.nonzero(struct)):
        if op == "and":
            out.append((int(y) - n[0] // 2 - origin[0], int(x) - n[1] // 2 - origin[1]))
        else:
            out.append((n[0] - 1 - int(y) - n[0] // 2 + origin[0] + (1 - n[0] % 2),
                        n[1] - 1 - int(x) - n[1] // 2 + origin[1] + (1 - n[1] % 2)))
    return tuple(sorted(out))


@functools.lru_cache(maxsize=256)
def _programs(op: str, offs: tuple, border: int, masked: bool,
              miss: tuple | None) -> tuple[str, ...]:
    """The step's programs: one, or several where one would be too long for the
    assembler (each after the first takes the one before's result as ACC)."""
    return tuple(s.text() for s in offsets_programs(op, offs, border, masked=masked,
                                                     miss=miss))


def _run_step(programs: tuple[str, ...], inputs: dict, pes: int,
              reach: int) -> tuple[np.ndarray, dict]:
    """One step: the programs in turn on the strips; (DST, summed stats)."""
    total, out = None, None
    for k, src in enumerate(programs):
        ins = dict(inputs) if out is None else dict(inputs, ACC=out)
        if k < len(programs) - 1:
            ins.pop("MASK", None)
        (out,), stats = _run_strips(src, ins, ["DST"], pes, reach)
        total = _merge(total, stats)
        total["strips"] = stats["strips"]
    assert total is not None and out is not None
    return out, total


def _stats(total, t0: float, iterations: int) -> dict:
    total = dict(total or {"cycles": 0, "runs": 0, "strips": 0})
    total["iterations"] = iterations
    total["wall_s"] = time.perf_counter() - t0
    return total


def _put(result: np.ndarray, output):
    if isinstance(output, np.ndarray):
        output[...] = result
        return output
    if output is not None:
        return result.astype(output)
    return result


# --- binary ----------------------------------------------------------------------------------
def _binary_iterate(op, image, struct, iterations, mask, border_value, origin, pes):
    """Iterate one masked step of ``op`` on the array; returns (result, stats, iterations)."""
    if nd_stack(image, {"and": "binary_erosion", "or": "binary_dilation"}.get(op, op)):
        return stacks_ops.binary_iterate(op, image, struct, iterations, mask, border_value,
                                         origin, pes)
    pes = _pes(pes)
    if isinstance(iterations, bool) or not isinstance(iterations, (int, np.integer)):
        raise UserError(f"iterations: an integer is needed, not {iterations!r} "
                        f"({type(iterations).__name__})")
    img = _input2d(image) != 0
    struct = _structure(struct)
    org = _origin(origin, struct.shape)
    offs = offsets(struct, org, op)
    if not offs:
        raise UserError("structure: the structure has no set element")
    msk = None
    if mask is not None:
        msk = _input2d(mask, "mask") != 0
        if msk.shape != img.shape:
            raise UserError(f"mask: shape {msk.shape} differs from the input's {img.shape}")
    src = _programs(op, offs, int(bool(border_value)), msk is not None, None)
    reach = max(abs(dx) for _, dx in offs)
    inputs = {"SRC": img} if msk is None else {"SRC": img, "MASK": msk}
    total, count = None, 0
    limit = int(iterations) if iterations >= 1 else None
    # the step is a fixed map of a finite set of images: the sequence settles, or it comes
    # back to an image it had (structures without their centre can oscillate; SciPy then
    # loops forever); it may settle after more steps than the image has pixels
    seen: set[bytes] = set()
    while limit is None or count < limit:
        out, stats = _run_step(src, inputs, pes, reach)
        total = _merge(total, stats)
        total["strips"] = stats["strips"]
        count += 1
        if (out == inputs["SRC"]).all():
            break
        if limit is None:
            key = hashlib.sha256(np.packbits(out).tobytes()).digest()
            if key in seen:
                raise UserError(f"iterations < 1: the result oscillates (it came back to an "
                                f"earlier image after {count} iterations; a structure "
                                "without its centre can do that, and SciPy then loops for "
                                "ever)")
            seen.add(key)
        inputs["SRC"] = out
    return out, total, count


def binary_erosion(input, structure=None, iterations=1, mask=None, output=None,
                   border_value=0, origin=0, brute_force=False, *, pes: int = DEFAULT_PES,
                   return_stats: bool = False):
    """``scipy.ndimage.binary_erosion`` on the emulated array (2-D).

    Parameters
    ----------
    input : 2-D array; non-zero is True (bool, 0/1, 0/255 ...).
    structure : 2-D array or None (SciPy's cross); any size up to 99 x 99, even sides
        centred at ``size // 2``.
    iterations : int; below 1 repeats until the result no longer changes.
    mask : 2-D array or None; only pixels where it is True change in each iteration.
    output : None, a dtype, or an array to fill.
    border_value : the value of the image outside its border (0 or 1), set by the program
        in the guard rows, the margins and the PEs beyond the image.
    origin : int or (int, int), as in SciPy.
    brute_force : accepted and ignored (the result is the same).
    pes, return_stats : the machine's PEs; also return the statistics.

    Returns
    -------
    out : bool array (or ``output``), or ``(out, stats)``.

    Raises
    ------
    UserError
        for images that are not 2-D, structures larger than 99 x 99 or an invalid origin.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.ones((3, 5), bool)
    >>> binary_erosion(a, border_value=1, pes=8).all()
    np.True_
    """
    t0 = time.perf_counter()
    out, total, n = _binary_iterate("and", input, structure, iterations, mask, border_value,
                                    origin, pes)
    out = _put(out, output)
    return (out, _stats(total, t0, n)) if return_stats else out


def binary_dilation(input, structure=None, iterations=1, mask=None, output=None,
                    border_value=0, origin=0, brute_force=False, *, pes: int = DEFAULT_PES,
                    return_stats: bool = False):
    """``scipy.ndimage.binary_dilation`` on the emulated array (2-D).

    Parameters, returns and errors as :func:`binary_erosion`.

    Returns
    -------
    out : bool array (or ``output``), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((1, 6), bool); a[0, 0] = True
    >>> binary_dilation(a, [[0, 0, 1, 1, 1]], pes=8).astype(int).tolist()
    [[1, 1, 1, 0, 0, 0]]
    """
    t0 = time.perf_counter()
    out, total, n = _binary_iterate("or", input, structure, iterations, mask, border_value,
                                    origin, pes)
    out = _put(out, output)
    return (out, _stats(total, t0, n)) if return_stats else out


def _chain_binary(first, second, input, structure, iterations, output, origin, mask,
                  border_value, pes, return_stats):
    t0 = time.perf_counter()
    if structure is None:
        structure = CROSS
    a, s1 = first(input, structure, iterations, mask, None, border_value, origin, pes=pes,
                  return_stats=True)
    b, s2 = second(a, structure, iterations, mask, None, border_value, origin, pes=pes,
                   return_stats=True)
    stats = _merge(_merge(None, s1), s2)
    out = _put(b, output)
    return (out, _stats(stats, t0, s1["iterations"] + s2["iterations"])) if return_stats \
        else out


def binary_opening(input, structure=None, iterations=1, output=None, origin=0, mask=None,
                   border_value=0, brute_force=False, *, pes: int = DEFAULT_PES,
                   return_stats: bool = False):
    """``scipy.ndimage.binary_opening``: erosion then dilation, each ``iterations`` times.

    Parameters as :func:`binary_erosion`.

    Returns
    -------
    out : bool array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((5, 5), bool); a[1:4, 1:4] = True; a[0, 0] = True
    >>> int(binary_opening(a, np.ones((3, 3)), pes=8).sum())
    9
    """
    nd_stack(input, "binary_opening")          # a volume is refused by this name
    return _chain_binary(binary_erosion, binary_dilation, input, structure, iterations,
                         output, origin, mask, border_value, pes, return_stats)


def binary_closing(input, structure=None, iterations=1, output=None, origin=0, mask=None,
                   border_value=0, brute_force=False, *, pes: int = DEFAULT_PES,
                   return_stats: bool = False):
    """``scipy.ndimage.binary_closing``: dilation then erosion, each ``iterations`` times.

    Parameters as :func:`binary_erosion`.

    Returns
    -------
    out : bool array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((5, 5), bool); a[1:4, 1:4] = True; a[2, 2] = False
    >>> bool(binary_closing(a, pes=8)[2, 2])
    True
    """
    nd_stack(input, "binary_closing")          # a volume is refused by this name
    return _chain_binary(binary_dilation, binary_erosion, input, structure, iterations,
                         output, origin, mask, border_value, pes, return_stats)


def binary_propagation(input, structure=None, mask=None, output=None, border_value=0,
                       origin=0, *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """``scipy.ndimage.binary_propagation``: dilation under ``mask`` until stable.

    Returns
    -------
    out : bool array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((3, 6), bool); m[1, :4] = True
    >>> seed = np.zeros_like(m); seed[1, 0] = True
    >>> binary_propagation(seed, mask=m, pes=8).astype(int)[1].tolist()
    [1, 1, 1, 1, 0, 0]
    """
    nd_stack(input, "binary_propagation")          # a volume is refused by this name
    return binary_dilation(input, structure, -1, mask, output, border_value, origin,
                           pes=pes, return_stats=return_stats)


def binary_hit_or_miss(input, structure1=None, structure2=None, output=None, origin1=0,
                       origin2=None, *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """``scipy.ndimage.binary_hit_or_miss``: ``structure1`` set and ``structure2`` clear
    (default: the complement of ``structure1``), the outside of the image clear.

    Returns
    -------
    out : bool array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((3, 8), bool); a[1, 6:] = True
    >>> binary_hit_or_miss(a, [[1]], [[0, 0, 0, 0, 1, 1, 1]], pes=8).astype(int)[1].tolist()
    [0, 0, 0, 0, 0, 0, 0, 1]
    """
    t0 = time.perf_counter()
    if nd_stack(input, "binary_hit_or_miss"):
        out, st = stacks_ops.hit_or_miss_nd(input, structure1, structure2, origin1, origin2,
                                            pes)
        out = _put(out, output)
        return (out, _stats(st, t0, 1)) if return_stats else out
    pes = _pes(pes)
    img = _input2d(input) != 0
    s1 = _structure(structure1, "structure1")
    s2 = ~s1 if structure2 is None else _structure(structure2, "structure2")
    o1 = _origin(origin1, s1.shape, "origin1")
    o2 = o1 if origin2 is None else _origin(origin2, s2.shape, "origin2")
    hit = offsets(s1, o1, "and")
    miss = offsets(s2, o2, "and") or None
    if not hit:
        raise UserError("structure1: the structure has no set element")
    src = _programs("and", hit, 0, False, miss)
    reach = max(abs(dx) for _, dx in hit + (miss or ()))
    out, stats = _run_step(src, {"SRC": img}, pes, reach)
    out = _put(out, output)
    return (out, _stats(_merge(None, stats), t0, 1)) if return_stats else out
