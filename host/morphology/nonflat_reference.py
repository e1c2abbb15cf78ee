"""SciPy's grey morphology with a non-flat ``structure``, as NumPy: the reference the array
path (:mod:`host.morphology.nonflat`) is measured against, and the C conversions both use.

SciPy (``NI_MinOrMaxFilter``) walks the footprint in C order. The first element's value is
``double(f) + s`` (kept in double); every later element's is computed in the image's own
type ``T`` (``tmp = f; tmp += (T) s``: integers wrap around, float32 rounds); the running
minimum (erosion, ``s`` negated) or
maximum (dilation, structure and footprint reflected) is compared in double and finally
converted to the output's type. Those conversions of out-of-range doubles are undefined in
C; :func:`c_cast` gives what SciPy's x86-64 builds do (truncation to a 32- or 64-bit
integer, then the low bits) and refuses them on other machines.

Examples
--------
>>> import numpy as np
>>> a = np.array([[0, 5, 0]], np.uint8)
>>> reference_nonflat("min", a, np.ones((1, 3), bool), np.ones((1, 3)), "reflect", 0.0,
...                   (0, 0), np.dtype(np.uint8)).tolist()
[[255, 255, 4]]
"""

from __future__ import annotations

import platform
from typing import Any

import numpy as np

from host.errors import UserError
from host.morphology.ndimage import PAD_MODES

#: the image types SciPy's C filters take
C_TYPES = tuple(np.dtype(t) for t in (bool, np.int8, np.uint8, np.int16, np.uint16, np.int32,
                                      np.uint32, np.int64, np.uint64, np.float32,
                                      np.float64))
_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686")


def _cvtt(t: np.ndarray, bits: int) -> np.ndarray:
    """x86's cvttsd2si to a ``bits``-bit signed integer (the 'integer indefinite' value,
    the most negative one, when out of range), as int64 bit patterns (Python ints for 64)."""
    lo, hi = -(2.0 ** (bits - 1)), 2.0 ** (bits - 1)
    inside = (t >= lo) & (t < hi)
    return np.where(inside, t, lo).astype(np.int64)


def c_cast(x, dtype) -> np.ndarray:
    """The C conversion ``(T) x`` of doubles to ``dtype`` as SciPy's kernels compile it.

    Parameters
    ----------
    x : array_like
        Values (converted to float64).
    dtype : numpy dtype
        One of :data:`C_TYPES` (bool is C's ``unsigned char``: its bytes may exceed 1).

    Returns
    -------
    numpy.ndarray
        ``x`` converted, of ``dtype``.

    Raises
    ------
    host.errors.UserError
        For a value outside the type's range on a machine that is not x86 (C leaves the
        result undefined there and this module knows only x86's).

    Examples
    --------
    >>> c_cast([-1.0, 260.0, 3.7], np.uint8).tolist()
    [255, 4, 3]
    >>> c_cast([2.0], bool).view(np.uint8).tolist()
    [2]
    """
    x = np.asarray(x, np.float64)
    dt = np.dtype(dtype)
    if dt.kind == "f":
        return x.astype(dt)
    t = np.trunc(x)
    is_bool = dt.kind == "b"
    info = np.iinfo(np.uint8 if is_bool else dt)
    if not _X86 and t.size and (t.min() < info.min or t.max() > info.max):
        raise UserError(f"output: a value outside {dt}'s range, whose C conversion SciPy "
                        "leaves to the machine (known here for x86 only)")
    if is_bool or dt.itemsize <= 2:
        n = 8 if is_bool else 8 * dt.itemsize
        low = _cvtt(t, 32) & ((1 << n) - 1)
        out = low.astype(f"uint{n}")
        return out.view(bool) if is_bool else out.view(dt)
    if dt == np.int32:
        return _cvtt(t, 32).astype(np.int32)
    if dt == np.uint32:
        return (_cvtt(t, 64) & 0xFFFFFFFF).astype(np.uint32)
    if dt == np.int64:
        return _cvtt(t, 64)
    # uint64: below 2**63 one signed conversion, else one of x - 2**63 with the top bit set
    big = t >= 2.0 ** 63
    low = _cvtt(np.where(big, t - 2.0 ** 63, t), 64).view(np.uint64)
    return np.where(big, low | np.uint64(1 << 63), low).astype(np.uint64)


def image_type(arr: np.ndarray) -> np.dtype:
    """The type SciPy's kernel computes in for an image (bool is read as its bytes).

    Parameters
    ----------
    arr : numpy.ndarray
        The image.

    Returns
    -------
    numpy.dtype
        ``uint8`` for bool, else the image's dtype.

    Raises
    ------
    host.errors.UserError
        For types SciPy's C filters do not take (float16, complex, objects).

    Examples
    --------
    >>> image_type(np.zeros(2, bool))
    dtype('uint8')
    """
    if arr.dtype not in C_TYPES:
        raise UserError("input: grey morphology with a structure takes "
                        f"{', '.join(map(str, C_TYPES))} images, not {arr.dtype}")
    return np.dtype(np.uint8) if arr.dtype == bool else arr.dtype


def translates(op: str, footprint: np.ndarray, structure: np.ndarray,
               origin: tuple[int, int]) -> list[tuple[int, int, float]]:
    """SciPy's (dy, dx, s) terms, in its order: ``op`` of ``f(y + dy, x + dx) + s``.

    Erosion ("min") reads the footprint and ``-structure``; dilation ("max") reflects
    footprint, structure and origin (even sides moved by one) and adds the structure.

    Parameters
    ----------
    op : "min" or "max"
    footprint : 2-D bool array
    structure : 2-D float64 array of the footprint's shape
    origin : (int, int)

    Returns
    -------
    list of (int, int, float)
        One term per set footprint element, in C order of the footprint SciPy's kernel
        receives (the first term is the one its kernel keeps in double).

    Examples
    --------
    >>> translates("max", np.array([[1, 1]], bool), np.array([[0.0, 2.0]]), (0, 0))
    [(0, 0, 2.0), (0, 1, 0.0)]
    """
    fp, s, org = footprint, structure, origin
    if op == "max":
        fp, s = fp[::-1, ::-1], s[::-1, ::-1]
        org = tuple(-o - (1 - n % 2) for o, n in zip(origin, fp.shape))
    sign = -1.0 if op == "min" else 1.0
    n0, n1 = fp.shape
    return [(int(y) - n0 // 2 - org[0], int(x) - n1 // 2 - org[1], sign * float(s[y, x]))
            for y, x in zip(*np.nonzero(fp))]


def candidate(values: np.ndarray, s: float, dtype: np.dtype, first: bool) -> np.ndarray:
    """The double SciPy's kernel compares for image values ``values`` and term ``s``.

    The first term is ``double(f) + s``; every other one ``f + (T) s`` in the kernel's
    type ``T`` (integers wrap around, float32 rounds).

    Parameters
    ----------
    values : array
        Image values of the kernel's type :func:`image_type`.
    s : float
        The term's structure value (negated for erosion).
    dtype : numpy.dtype
        The kernel's type.
    first : bool
        The footprint's first element (its sum stays a double).

    Returns
    -------
    float64 array

    Examples
    --------
    >>> candidate(np.array([0, 5], np.uint8), -1.0, np.dtype(np.uint8), False).tolist()
    [255.0, 4.0]
    >>> candidate(np.array([0, 5], np.uint8), -1.5, np.dtype(np.uint8), True).tolist()
    [-1.5, 3.5]
    """
    vals = np.asarray(values).astype(dtype)
    if first:
        return vals.astype(np.float64) + s
    sigma = c_cast(np.full(vals.shape, s), dtype)
    with np.errstate(over="ignore"):
        return (vals + sigma).astype(np.float64)


def padded_values(arr: np.ndarray, reach: tuple[int, int], mode: str, cval) -> np.ndarray:
    """The image (of its kernel type) extended by ``reach`` with SciPy's rule for ``mode``
    (``cval`` converted to the kernel's type as C does).

    Examples
    --------
    >>> padded_values(np.array([[1, 2]], np.uint8), (0, 1), "nearest", 0).tolist()
    [[1, 1, 2, 2]]
    """
    t = image_type(arr)
    vals = arr.view(np.uint8) if arr.dtype == bool else arr
    pad = ((reach[0], reach[0]), (reach[1], reach[1]))
    if PAD_MODES[mode] == "constant":
        cv = c_cast([cval], t)[0]
        return np.pad(vals, pad, mode="constant", constant_values=cv)
    how: Any = PAD_MODES[mode]
    return np.pad(vals, pad, mode=how)


def reference_nonflat(op: str, input, footprint: np.ndarray, structure: np.ndarray,
                      mode: str, cval, origin: tuple[int, int],
                      out_dtype: np.dtype) -> np.ndarray:
    """SciPy's grey erosion ("min") / dilation ("max") with a structure, in NumPy.

    Parameters
    ----------
    op : "min" or "max"
    input : 2-D array of one of :data:`C_TYPES`
    footprint : 2-D bool array; structure : float64 array of its shape
    mode, cval, origin : as SciPy's
    out_dtype : the output's type

    Returns
    -------
    numpy.ndarray of ``out_dtype``

    Examples
    --------
    >>> a = np.array([[250, 1]], np.uint8)
    >>> reference_nonflat("max", a, np.ones((1, 2), bool), np.full((1, 2), 10.0),
    ...                   "nearest", 0, (0, 0), np.dtype(np.uint8)).tolist()
    [[4, 11]]
    """
    arr = np.asarray(input)
    t = image_type(arr)
    terms = translates(op, footprint, structure, origin)
    ry = max(abs(dy) for dy, _, _ in terms)
    rx = max(abs(dx) for _, dx, _ in terms)
    ext = padded_values(arr, (ry, rx), mode, cval)
    h, w = arr.shape
    res = None
    for k, (dy, dx, s) in enumerate(terms):
        window = ext[ry + dy:ry + dy + h, rx + dx:rx + dx + w]
        c = candidate(window, s, t, k == 0)
        res = c if res is None else (np.minimum(res, c) if op == "min"
                                     else np.maximum(res, c))
    assert res is not None
    return c_cast(res, out_dtype)
