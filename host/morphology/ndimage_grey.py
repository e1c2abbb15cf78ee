"""The grey-level half of the ``scipy.ndimage`` drop-in (:mod:`host.morphology.ndimage`):
flat grey erosion, dilation, opening, closing, gradient, top-hats, and the chamfer
distance transform, on the emulated array.

Boundary modes: the host writes the image (as ranks) into the interior of a zero plane one
reach larger on each side; the array program first fills that guard region with SciPy's
rule for ``mode`` ('reflect', 'mirror', 'nearest', 'wrap', 'constant' with ``cval``, the
'grid-' ones; :mod:`host.morphology.grey_modes`), then computes the minimum / maximum over
the footprint by bit-serial compare-and-select passes; the host keeps the image's part.
The differences of gradient and top-hats are taken on the host (uint8, as SciPy does for
uint8 images, where they never wrap).

Examples
--------
>>> import numpy as np
>>> a = np.array([[5, 1, 7], [9, 4, 3]], np.uint8)
>>> grey_erosion(a, size=(3, 3), pes=8).tolist()
[[1, 1, 1], [1, 1, 1]]
"""

from __future__ import annotations

import time

import numpy as np

from host.errors import UserError
from host.morphology import generator as morphgen
from host.morphology import grey_modes, stacks_ops
from host.morphology.footprints import MAX_SIZE, Footprint
from host.morphology.ndimage import PAD_MODES, _input2d, _origin, _put, _stats, offsets
from host.morphology.ndimage_cdt import distance_transform_cdt  # noqa: F401  (re-exported)
from host.morphology.nonflat import grey_nonflat
from host.morphology.operations import DEFAULT_PES, _merge, _pes
from host.morphology.stacks import nd_stack


def _ranks(input, cval=None) -> tuple[np.ndarray, np.ndarray]:
    """The image as ranks 0..k-1 (uint8) of its sorted distinct values, and those values.

    Minimum and maximum commute with any increasing map, so the array computes on the
    ranks and the host maps the result back: exact for every real dtype with at most 256
    distinct values (``cval``, cast to the image's type as SciPy does, counted among them).
    """
    arr = _input2d(input)
    if not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise UserError(f"input: grey morphology needs a real-valued image, not {arr.dtype}")
    flat = arr.ravel()
    if cval is not None:
        flat = np.concatenate([flat, np.asarray([cval], dtype=arr.dtype)])
    if arr.dtype.kind == "f" and np.isnan(flat).any():
        raise UserError("input: NaN in a grey image (its order is undefined)")
    values, inverse = np.unique(flat, return_inverse=True)
    if values.size > 256:
        raise UserError(f"input: {values.size} distinct grey values; the array's 8-bit "
                        "planes hold at most 256")
    return inverse[:arr.size].reshape(arr.shape).astype(np.uint8), values


def _cast_cval(cval, dtype: np.dtype):
    """SciPy's constant border value, cast to the image's type as its C filter does."""
    if not np.isfinite(cval):
        raise UserError(f"cval: {cval!r} is not a finite number")
    if np.issubdtype(dtype, np.integer):
        info = np.iinfo(dtype)
        if not info.min <= cval <= info.max:
            raise UserError(f"cval: {cval!r} does not fit the image's type {dtype}")
    return np.asarray(cval).astype(dtype)[()]


def _flat_footprint(size, footprint, structure) -> np.ndarray:
    if structure is not None:
        s = np.asarray(structure)
        if s.size and s.any():
            raise UserError("structure: non-flat grey structures are not supported on the "
                            "array (only flat footprints: size= or footprint=)")
        if footprint is None and size is None:
            return np.ones(s.shape, bool)
    if footprint is not None:
        fp = np.asarray(footprint)
        if fp.ndim != 2:
            raise UserError(f"footprint: a 2-D footprint is needed, not {fp.ndim}-D")
        fp = fp != 0
    elif size is not None:
        shape = tuple(int(v) for v in np.broadcast_to(np.asarray(size), (2,)))
        if min(shape) < 1:
            raise UserError(f"size: {size!r} must be positive")
        if max(shape) > MAX_SIZE:
            raise UserError(f"size: {shape} is larger than the supported {MAX_SIZE}x{MAX_SIZE}")
        fp = np.ones(shape, bool)
    else:
        raise UserError("size, footprint or structure must be given")
    if max(fp.shape) > MAX_SIZE:
        raise UserError(f"footprint: {fp.shape} is larger than the supported "
                        f"{MAX_SIZE}x{MAX_SIZE}")
    if not fp.any():
        raise UserError("footprint: the footprint has no set element")
    return fp


def _non_flat(structure) -> bool:
    return structure is not None and bool(np.asarray(structure).size) and \
        bool(np.asarray(structure).any())


def _structure_footprint(footprint, structure) -> tuple[np.ndarray, np.ndarray]:
    """SciPy's footprint (ones of the structure's shape unless given) and the structure
    as float64, checked: 2-D, the same shape, at most MAX_SIZE a side, finite."""
    s = np.asarray(structure)
    if s.ndim != 2:
        raise UserError(f"structure: a 2-D structure is needed, not {s.ndim}-D")
    if not (np.issubdtype(s.dtype, np.number) or s.dtype == bool) or \
            np.iscomplexobj(s):
        raise UserError(f"structure: real values are needed, not {s.dtype}")
    s = s.astype(np.float64)
    if not np.all(np.isfinite(s)):
        raise UserError("structure: NaN or infinity in the structure")
    fp = np.ones(s.shape, bool) if footprint is None else np.asarray(footprint) != 0
    if fp.shape != s.shape:
        raise UserError(f"footprint: its shape {fp.shape} differs from the structure's "
                        f"{s.shape}")
    if max(fp.shape) > MAX_SIZE:
        raise UserError(f"structure: {fp.shape} is larger than the supported "
                        f"{MAX_SIZE}x{MAX_SIZE}")
    if not fp.any():
        raise UserError("footprint: the footprint has no set element")
    return fp, s


def _centred(offs: tuple) -> tuple[Footprint, int, int]:
    """A centred odd footprint holding the offsets, and its reach (rows, columns)."""
    ry = max(abs(dy) for dy, _ in offs)
    rx = max(abs(dx) for _, dx in offs)
    arr = np.zeros((2 * ry + 1, 2 * rx + 1), bool)
    for dy, dx in offs:
        arr[dy + ry, dx + rx] = True
    return Footprint(arr, "array", None), ry, rx


def _grey(op, input, size, footprint, structure, output, mode, cval, origin, pes):
    t0 = time.perf_counter()
    if nd_stack(input, {"min": "grey_erosion", "max": "grey_dilation"}.get(op, op)):
        out, st = stacks_ops.grey_nd(op, input, size, footprint, structure, mode, cval,
                                     origin, pes)
        return _put(out, output), _stats(st, t0, 1)
    pes = _pes(pes)
    if mode not in PAD_MODES:
        raise UserError(f"mode: {mode!r} is not one of {', '.join(PAD_MODES)}")
    if _non_flat(structure):
        fp, s = _structure_footprint(footprint, structure)
        out, st = grey_nonflat(op, _input2d(input), fp, s, output, mode, cval,
                               _origin(origin, fp.shape), pes)
        return _put(out, output), _stats(st, t0, 1)
    fp = _flat_footprint(size, footprint, structure)
    org = _origin(origin, fp.shape)
    offs = offsets(fp, org, "and" if op == "min" else "or")
    # the min program reads the footprint's offsets, the max program their reflection
    cfp, ry, rx = _centred(offs if op == "min" else tuple((-a, -b) for a, b in offs))
    raw = _input2d(input)
    cv = _cast_cval(cval, raw.dtype) if PAD_MODES[mode] == "constant" else None
    img, values = _ranks(raw, cv)
    # cval's rank: its place among the image's distinct values (it is counted in them)
    fill = int(np.searchsorted(values, cv)) if cv is not None else None
    reserve = grey_modes.extension_tokens(img.shape[0], img.shape[1], ry, rx, mode, fill, 8, pes)
    sources = morphgen.grey_programs(cfp, op, reserve=reserve)
    # the host lays the ranks out in a zero plane; the program fills the guard region
    out, stats = grey_modes.run_extended(sources, img, ry, rx, mode, fill, 8, pes)
    return _put(values[out], output), _stats(stats, t0, 1)


def grey_erosion(input, size=None, footprint=None, structure=None, output=None,
                 mode="reflect", cval=0.0, origin=0, *, pes: int = DEFAULT_PES,
                 return_stats: bool = False):
    """``scipy.ndimage.grey_erosion`` with a flat footprint, on the emulated array.

    Parameters
    ----------
    input : 2-D uint8 (or bool, or integers 0..255) image.
    size, footprint : the flat footprint (a shape of ones, or a 2-D array), up to 99 x 99.
    structure : SciPy's additive structure; a non-flat one runs as the sums of
        :mod:`host.morphology.nonflat` (refused where they are not exact).
    mode, cval : SciPy's boundary modes, done by the array program (the guard rows and
        columns it fills); ``cval`` is cast to the image's type and ranked among its values.
    origin : as in SciPy.

    Returns
    -------
    out : uint8 array, or ``(out, stats)``.

    Raises
    ------
    UserError
        for non-flat structures whose sums are not exact on the array, more than 256
        distinct values with a flat footprint, unknown modes.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[5, 1, 7], [9, 4, 3]], np.uint8)
    >>> grey_erosion(a, size=3, mode="constant", cval=0, pes=8).tolist()
    [[0, 0, 0], [0, 0, 0]]
    """
    out, stats = _grey("min", input, size, footprint, structure, output, mode, cval, origin,
                       pes)
    return (out, stats) if return_stats else out


def grey_dilation(input, size=None, footprint=None, structure=None, output=None,
                  mode="reflect", cval=0.0, origin=0, *, pes: int = DEFAULT_PES,
                  return_stats: bool = False):
    """``scipy.ndimage.grey_dilation`` with a flat footprint, on the emulated array.

    Parameters, returns and errors as :func:`grey_erosion`.

    Returns
    -------
    out : array of the input's dtype (or ``output``), or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[5, 1, 7], [9, 4, 3]], np.uint8)
    >>> grey_dilation(a, footprint=[[0, 1, 0], [1, 1, 1], [0, 1, 0]], pes=8).tolist()
    [[9, 7, 7], [9, 9, 7]]
    """
    out, stats = _grey("max", input, size, footprint, structure, output, mode, cval, origin,
                       pes)
    return (out, stats) if return_stats else out


def _two(first, second, input, size, footprint, structure, output, mode, cval, origin,
         pes):
    """SciPy's order: the first pass into the input's type, the second into ``output``."""
    a, s1 = first(input, size, footprint, structure, None, mode, cval, origin, pes=pes,
                  return_stats=True)
    b, s2 = second(a, size, footprint, structure, output, mode, cval, origin, pes=pes,
                   return_stats=True)
    return b, _merge(_merge(None, s1), s2)


def grey_opening(input, size=None, footprint=None, structure=None, output=None,
                 mode="reflect", cval=0.0, origin=0, *, pes: int = DEFAULT_PES,
                 return_stats: bool = False):
    """``scipy.ndimage.grey_opening``: grey erosion then dilation.

    Returns
    -------
    out : uint8 array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[0, 9, 0], [0, 0, 0]], np.uint8)
    >>> grey_opening(a, size=(1, 3), pes=8).tolist()
    [[0, 0, 0], [0, 0, 0]]
    """
    nd_stack(input, "grey_opening")          # a volume is refused by this name
    out, stats = _two(grey_erosion, grey_dilation, input, size, footprint, structure, output,
                      mode, cval, origin, pes)
    return (out, stats) if return_stats else out


def grey_closing(input, size=None, footprint=None, structure=None, output=None,
                 mode="reflect", cval=0.0, origin=0, *, pes: int = DEFAULT_PES,
                 return_stats: bool = False):
    """``scipy.ndimage.grey_closing``: grey dilation then erosion.

    Returns
    -------
    out : uint8 array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[9, 0, 9], [9, 9, 9]], np.uint8)
    >>> grey_closing(a, size=(1, 3), pes=8).tolist()
    [[9, 9, 9], [9, 9, 9]]
    """
    nd_stack(input, "grey_closing")          # a volume is refused by this name
    out, stats = _two(grey_dilation, grey_erosion, input, size, footprint, structure, output,
                      mode, cval, origin, pes)
    return (out, stats) if return_stats else out


def _difference(kind, input, size, footprint, structure, output, mode, cval, origin, pes,
                return_stats):
    """Gradient and top-hats: the array's grey passes, the difference on the host, in
    SciPy's order and types (``np.subtract`` in the input's or ``output``'s dtype)."""
    name = {"gradient": "morphological_gradient", "white": "white_tophat",
            "black": "black_tophat"}[kind]
    if nd_stack(input, name) and isinstance(input, (list, tuple)):  # a list: image by image
        return stacks_ops.per_image(lambda a: _difference(
            kind, a, size, footprint, structure, output, mode, cval, origin, pes, True),
            input, return_stats)
    img = stacks_ops.stack_or_image(input)
    args = (size, footprint, structure)
    rest = dict(mode=mode, cval=cval, origin=origin, pes=pes, return_stats=True)
    if kind == "gradient":
        hi, s1 = grey_dilation(img, *args, None, **rest)
        if isinstance(output, np.ndarray):
            _, s2 = grey_erosion(img, *args, output, **rest)
            out = np.subtract(hi, output, output)
        else:
            lo, s2 = grey_erosion(img, *args, None, **rest)
            out = hi - lo
        stats = _merge(_merge(None, s1), s2)
        return (out, stats) if return_stats else out
    if kind == "white":
        tmp, stats = grey_opening(img, *args, output, **rest)
    else:
        tmp, stats = grey_closing(img, *args, output, **rest)
    if img.dtype == bool and tmp.dtype == bool:
        np.bitwise_xor(img, tmp, out=tmp)
    elif kind == "white":
        np.subtract(img, tmp, out=tmp)
    else:
        np.subtract(tmp, img, out=tmp)
    return (tmp, stats) if return_stats else tmp


def morphological_gradient(input, size=None, footprint=None, structure=None, output=None,
                           mode="reflect", cval=0.0, origin=0, *, pes: int = DEFAULT_PES,
                           return_stats: bool = False):
    """``scipy.ndimage.morphological_gradient``: grey dilation minus grey erosion.

    Returns
    -------
    out : uint8 array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[0, 0, 9, 9]], np.uint8)
    >>> morphological_gradient(a, size=(1, 3), pes=8).tolist()
    [[0, 9, 9, 0]]
    """
    return _difference("gradient", input, size, footprint, structure, output, mode, cval,
                       origin, pes, return_stats)


def white_tophat(input, size=None, footprint=None, structure=None, output=None,
                 mode="reflect", cval=0.0, origin=0, *, pes: int = DEFAULT_PES,
                 return_stats: bool = False):
    """``scipy.ndimage.white_tophat``: the image minus its grey opening.

    Returns
    -------
    out : uint8 array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[1, 9, 1, 1]], np.uint8)
    >>> white_tophat(a, size=(1, 3), pes=8).tolist()
    [[0, 8, 0, 0]]
    """
    return _difference("white", input, size, footprint, structure, output, mode, cval,
                       origin, pes, return_stats)


def black_tophat(input, size=None, footprint=None, structure=None, output=None,
                 mode="reflect", cval=0.0, origin=0, *, pes: int = DEFAULT_PES,
                 return_stats: bool = False):
    """``scipy.ndimage.black_tophat``: the grey closing minus the image.

    Returns
    -------
    out : uint8 array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[9, 1, 9, 9]], np.uint8)
    >>> black_tophat(a, size=(1, 3), pes=8).tolist()
    [[0, 8, 0, 0]]
    """
    return _difference("black", input, size, footprint, structure, output, mode, cval,
                       origin, pes, return_stats)
