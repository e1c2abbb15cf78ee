"""Footprints (structuring elements) for the morphology programs, and their decompositions.

A footprint is an odd-sized boolean array of at most 99 x 99 pixels (:data:`MAX_SIZE`)
whose centre is the middle pixel. Named footprints follow scikit-image's shapes:

=================  ==========================================================================
``square:k``       k x k ones (``skimage.morphology.footprint_rectangle((k, k))``), k odd
``rectangle:h,w``  h x w ones, h and w odd
``diamond:r``      ``skimage.morphology.diamond(r)``: r 3x3 crosses
``cross:k``        a plus sign k pixels wide with one-pixel arms (``cross:3`` is the 3x3 cross)
``octagon:a,b``    a 3x3 squares and b 3x3 crosses, which is exactly
                   ``skimage.morphology.octagon(2a+1, b)`` (the convention of Pebble_Pond)
``disk:r``         ``skimage.morphology.disk(r)`` (radius r, size 2r+1)
``line:L,angle``   a digital line of L pixels (L odd) through the centre at ``angle`` degrees
                   counter-clockwise from the horizontal (0, 45, 90, 135 decompose into
                   3-pixel lines; other angles are a union of translates)
a file name        ``.npy`` or a text file of rows of ``0``/``1`` (or ``.``/``#``)
=================  ==========================================================================

Each footprint carries a *decomposition*: a list of terms, each a sequence of 3x3 steps
(``square3``, ``cross3``, ``hline3``, ``vline3``, ``diag3``, ``antidiag3``); the footprint is
the union over the terms of the Minkowski sum of each term's steps. Erosion by it is the AND
over terms of the successive erosions by the steps; dilation the OR of successive
dilations. A footprint with no decomposition (``None``) runs as a union of translates.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass, field

import numpy as np

from host.errors import UserError

#: The largest footprint the programs support (rows, columns). Footprints without a 3x3
#: decomposition run as unions of translates, whose cost grows with the number of row runs.
MAX_SIZE = 99

#: The 3x3 steps a decomposition is made of.
STEPS: dict[str, np.ndarray] = {
    "square3": np.ones((3, 3), bool),
    "cross3": np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool),
    "hline3": np.array([[0, 0, 0], [1, 1, 1], [0, 0, 0]], bool),
    "vline3": np.array([[0, 1, 0], [0, 1, 0], [0, 1, 0]], bool),
    # 45 degrees: lower left to upper right
    "diag3": np.array([[0, 0, 1], [0, 1, 0], [1, 0, 0]], bool),
    "antidiag3": np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1]], bool),
}


@dataclass
class Footprint:
    """A footprint: its pixels, a name, and a decomposition into 3x3 steps (or None).

    Attributes
    ----------
    array : (h, w) bool ndarray, h and w odd, centre at (h // 2, w // 2).
    name : the spec it came from (``"square:5"``) or ``"array"``.
    decomposition : list of terms, each a list of step names from :data:`STEPS`; the
        footprint is the union of the terms' Minkowski sums. None: a union of translates.
    """

    array: np.ndarray
    name: str = "array"
    decomposition: list[list[str]] | None = field(default=None)

    @property
    def radius(self) -> tuple[int, int]:
        """Half the height and half the width."""
        return self.array.shape[0] // 2, self.array.shape[1] // 2

    def offsets(self) -> list[tuple[int, int]]:
        """The (dy, dx) offsets from the centre of every pixel of the footprint."""
        ry, rx = self.radius
        return [(int(y) - ry, int(x) - rx) for y, x in zip(*np.nonzero(self.array))]

    def reflected(self) -> Footprint:
        """The footprint mirrored through its centre (dilation uses it)."""
        dec = None
        if self.decomposition is not None:  # every step is centrally symmetric
            dec = [list(t) for t in self.decomposition]
        return Footprint(self.array[::-1, ::-1].copy(), self.name + "^", dec)


def minkowski_sum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Minkowski sum of two centred odd-sized footprints (its size is the sum - 1)."""
    h, w = a.shape[0] + b.shape[0] - 1, a.shape[1] + b.shape[1] - 1
    out = np.zeros((h, w), bool)
    for y, x in zip(*np.nonzero(b)):
        out[y:y + a.shape[0], x:x + a.shape[1]] |= a
    return out


def _centre_pad(a: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    out = np.zeros(shape, bool)
    oy, ox = (shape[0] - a.shape[0]) // 2, (shape[1] - a.shape[1]) // 2
    out[oy:oy + a.shape[0], ox:ox + a.shape[1]] = a
    return out


def compose(decomposition: list[list[str]]) -> np.ndarray:
    """The footprint a decomposition stands for: the union of its terms' Minkowski sums."""
    terms = []
    for term in decomposition:
        acc = np.ones((1, 1), bool)
        for step in term:
            acc = minkowski_sum(acc, STEPS[step])
        terms.append(acc)
    h = max(t.shape[0] for t in terms)
    w = max(t.shape[1] for t in terms)
    out = np.zeros((h, w), bool)
    for t in terms:
        out |= _centre_pad(t, (h, w))
    return trim(out)


def trim(a: np.ndarray) -> np.ndarray:
    """Remove all-zero outer rows and columns in pairs, keeping the centre in the middle."""
    while a.shape[0] > 1 and not a[0].any() and not a[-1].any():
        a = a[1:-1]
    while a.shape[1] > 1 and not a[:, 0].any() and not a[:, -1].any():
        a = a[:, 1:-1]
    return a


def _odd(value: int, what: str, spec: str) -> int:
    if value < 1 or value % 2 == 0:
        raise UserError(f"footprint {spec!r}: {what} must be an odd number >= 1, not {value} "
                        "(an even size has no centre pixel)")
    return value


def _ints(args: list[str], n: int, spec: str) -> list[int]:
    if len(args) != n:
        raise UserError(f"footprint {spec!r}: expected {n} number(s) after the colon")
    try:
        return [int(a) for a in args]
    except ValueError:
        raise UserError(f"footprint {spec!r}: {','.join(args)!r} is not a list of integers") \
            from None


def _line(length: int, angle: float) -> np.ndarray:
    h = length // 2
    t = np.arange(-h, h + 1)
    rad = math.radians(angle)
    c, s = math.cos(rad), math.sin(rad)
    if abs(c) >= abs(s):
        dx = t
        dy = np.round(-t * s / c).astype(int)
    else:
        dy = -t
        dx = np.round(t * c / s).astype(int)
    ry, rx = int(np.abs(dy).max()), int(np.abs(dx).max())
    out = np.zeros((2 * ry + 1, 2 * rx + 1), bool)
    out[dy + ry, dx + rx] = True
    return out


def _size_of_named(kind: str, args: list[str], spec: str) -> int | None:
    """The larger side of a named footprint, from its arguments alone (None: unknown kind,
    or arguments :func:`named` rejects with its own message)."""
    try:
        nums = [int(a) for a in args]
    except ValueError:
        if kind == "line" and len(args) == 2:
            try:
                nums = [int(args[0])]
            except ValueError:
                return None
        else:
            return None
    if not nums:
        return None
    if kind == "line":
        return nums[0]
    if kind in ("square", "cross", "rectangle"):
        return max(nums)
    if kind in ("disk", "diamond"):
        return 2 * nums[0] + 1
    if kind == "octagon" and len(nums) == 2:
        return 2 * nums[0] + 1 + 2 * nums[1]
    return None


def _check_named_size(kind: str, args: list[str], spec: str) -> None:
    """Refuse a named footprint larger than :data:`MAX_SIZE` before building its array."""
    size = _size_of_named(kind, args, spec)
    if size is not None and size > MAX_SIZE:
        raise UserError(f"footprint {spec!r} is {size} pixels across, larger than the "
                        f"supported {MAX_SIZE}x{MAX_SIZE}")


def named(spec: str) -> Footprint:
    """Build a named footprint from a spec such as ``"disk:3"``; UserError if malformed."""
    from skimage import morphology as skm

    if ":" not in spec:
        raise UserError(f"footprint {spec!r}: expected NAME:ARGS such as square:5, disk:3, "
                        "cross:3, octagon:2,1, line:9,45, or a file name")
    kind, _, rest = spec.partition(":")
    kind = kind.strip().lower()
    args = [a.strip() for a in rest.split(",")]
    _check_named_size(kind, args, spec)
    if kind == "square":
        (k,) = _ints(args, 1, spec)
        _odd(k, "the size", spec)
        r = k // 2
        return _checked(Footprint(np.ones((k, k), bool), spec, [["square3"] * r]), spec)
    if kind == "rectangle":
        h, w = _ints(args, 2, spec)
        _odd(h, "the height", spec)
        _odd(w, "the width", spec)
        dec = [["hline3"] * (w // 2) + ["vline3"] * (h // 2)]
        return _checked(Footprint(np.ones((h, w), bool), spec, dec), spec)
    if kind == "diamond":
        (r,) = _ints(args, 1, spec)
        if r < 0:
            raise UserError(f"footprint {spec!r}: the radius must be >= 0")
        return _checked(Footprint(skm.diamond(r).astype(bool), spec, [["cross3"] * r]), spec)
    if kind == "cross":
        (k,) = _ints(args, 1, spec)
        _odd(k, "the size", spec)
        r = k // 2
        arr = np.zeros((k, k), bool)
        arr[r, :] = True
        arr[:, r] = True
        dec = [["cross3"]] if r == 1 else [["hline3"] * r, ["vline3"] * r]
        if r == 0:
            dec = [[]]
        return _checked(Footprint(arr, spec, dec), spec)
    if kind == "octagon":
        a, b = _ints(args, 2, spec)
        if a < 0 or b < 0 or a + b == 0:
            raise UserError(f"footprint {spec!r}: needs a >= 0 squares and b >= 0 crosses, "
                            "not both 0")
        arr = skm.octagon(2 * a + 1, b).astype(bool)
        return _checked(Footprint(arr, spec, [["square3"] * a + ["cross3"] * b]), spec)
    if kind == "disk":
        (r,) = _ints(args, 1, spec)
        if r < 0:
            raise UserError(f"footprint {spec!r}: the radius must be >= 0")
        return _checked(Footprint(skm.disk(r).astype(bool), spec, None), spec)
    if kind == "line":
        if len(args) != 2:
            raise UserError(f"footprint {spec!r}: expected line:LENGTH,ANGLE")
        try:
            length, angle = int(args[0]), float(args[1])
        except ValueError:
            raise UserError(f"footprint {spec!r}: expected line:LENGTH,ANGLE with an integer "
                            "length and an angle in degrees") from None
        if not math.isfinite(angle):
            raise UserError(f"footprint {spec!r}: the angle must be a finite number of "
                            f"degrees, not {args[1]!r}")
        _odd(length, "the length", spec)
        arr = _line(length, angle)
        folded = angle % 180
        step = {0.0: "hline3", 45.0: "diag3", 90.0: "vline3", 135.0: "antidiag3"}.get(folded)
        line_dec = [[step] * (length // 2)] if step is not None else None
        return _checked(Footprint(arr, spec, line_dec), spec)
    raise UserError(f"footprint {spec!r}: unknown shape {kind!r} (known: square, rectangle, "
                    "diamond, cross, octagon, disk, line)")


def from_file(path: str) -> Footprint:
    """Read a footprint from a ``.npy`` file or a text file of 0/1 (or ./#) rows."""
    if not os.path.exists(path):
        raise UserError(f"footprint {path!r}: no such file (and not a NAME:ARGS spec)")
    if path.lower().endswith(".npy"):
        try:
            arr = np.load(path, allow_pickle=False)
        except Exception as exc:
            raise UserError(f"footprint {path!r}: cannot read it as .npy ({exc})") from None
        return as_footprint(arr, name=path)
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = [ln.strip().replace(" ", "") for ln in f if ln.strip()]
    table = {"0": False, "1": True, ".": False, "#": True}
    rows = []
    for n, ln in enumerate(lines, 1):
        bad = set(ln) - set(table)
        if bad:
            raise UserError(f"footprint {path}:{n}: unexpected character {sorted(bad)[0]!r} "
                            "(use 0/1 or ./#)")
        rows.append([table[ch] for ch in ln])
    if not rows or len({len(r) for r in rows}) != 1:
        raise UserError(f"footprint {path!r}: rows must be non-empty and of equal length")
    return as_footprint(np.array(rows, bool), name=path)


def _checked(fp: Footprint, spec: str) -> Footprint:
    arr = fp.array
    if arr.ndim != 2 or arr.size == 0 or not arr.any():
        raise UserError(f"footprint {spec!r} is empty")
    h, w = arr.shape
    if h % 2 == 0 or w % 2 == 0:
        raise UserError(f"footprint {spec!r} is {h}x{w}: an even size has no centre pixel; "
                        "use odd sizes")
    if h > MAX_SIZE or w > MAX_SIZE:
        raise UserError(f"footprint {spec!r} is {h}x{w}, larger than the supported "
                        f"{MAX_SIZE}x{MAX_SIZE}")
    return fp


def as_footprint(value, *, name: str | None = None) -> Footprint:
    """A :class:`Footprint` from a spec string, a file name, an array or a Footprint.

    Raises
    ------
    UserError
        if the footprint is empty, even-sized, larger than :data:`MAX_SIZE` on a side, not
        2-D or not 0/1.
    """
    if isinstance(value, Footprint):
        return _checked(value, value.name)
    if isinstance(value, str):
        if ":" in value and not os.path.exists(value):
            return named(value)
        return from_file(value)
    arr = np.asarray(value)
    label = name or "array"
    if arr.ndim != 2:
        raise UserError(f"footprint {label!r} must be 2-D, not {arr.ndim}-D")
    if arr.dtype != bool:
        if not np.issubdtype(arr.dtype, np.number) or not np.isin(arr, (0, 1)).all():
            raise UserError(f"footprint {label!r} must hold only 0 and 1")
        arr = arr.astype(bool)
    fp = Footprint(arr.copy(), label, None)
    fp = _checked(fp, label)
    fp.decomposition = _find_decomposition(fp.array)
    return fp


def _find_decomposition(arr: np.ndarray) -> list[list[str]] | None:
    """A decomposition for an array footprint when it is one of the 3x3 steps repeated."""
    found = _repeated_step(arr.shape, np.packbits(arr).tobytes())
    return None if found is None else [list(t) for t in found]


@functools.lru_cache(maxsize=1024)
def _repeated_step(shape: tuple[int, int], packed: bytes):
    arr = np.unpackbits(np.frombuffer(packed, np.uint8))[:shape[0] * shape[1]]
    arr = arr.reshape(shape).astype(bool)
    if shape == (1, 1):
        return ((),)
    for step in STEPS:
        k = max(shape) // 2
        if k < 1:
            continue
        c = compose([[step] * k])
        if c.shape == arr.shape and (c == arr).all():
            return ((step,) * k,)
    return None


def row_runs(fp: Footprint) -> list[tuple[int, int, int]]:
    """The footprint as a union of centred horizontal runs: (dy, half_width, dx_centre).

    Every maximal run of a row of odd length L becomes one run of half-width (L-1)/2; a run
    of even length becomes two overlapping runs of length L-1.
    """
    ry, rx = fp.radius
    out = []
    for y in range(fp.array.shape[0]):
        row = fp.array[y]
        x = 0
        while x < row.size:
            if not row[x]:
                x += 1
                continue
            a = x
            while x < row.size and row[x]:
                x += 1
            b = x - 1
            length = b - a + 1
            if length % 2:
                out.append((y - ry, (length - 1) // 2, (a + b) // 2 - rx))
            else:
                w = (length - 2) // 2
                out.append((y - ry, w, (a + b - 1) // 2 - rx))
                out.append((y - ry, w, (a + b + 1) // 2 - rx))
    return out
