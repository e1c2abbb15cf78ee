"""Grey erosion and dilation with a non-flat ``structure`` on the emulated array.

SciPy adds the structure's value to each translate of the image (in the image's type, the
first translate in double: :mod:`host.morphology.nonflat_reference`) and keeps the minimum
(erosion, structure negated) or maximum (dilation). Here the host turns the image's values
into non-negative integer keys (values times ``2**k``, minus an offset), and, for every
translate and every distinct value, checks that SciPy's sum is the key plus one constant
(or, where the image type wraps around, the key plus a constant modulo the type's width,
then plus another): the **tables** it prepares are those constants. The array computes
every sum bit-serially in ``bits``-bit planes and the running minimum / maximum
(:mod:`host.morphology.nonflat_programs`); the host maps the result back
(``(A + LO) / 2**k``) and converts it to the output's type as SciPy's C code does.

Refused, with a one-line reason: sums needing more than :data:`MAX_BITS` bits, values that
are not multiples of ``2**-MAX_SCALE``, sums SciPy's float32 arithmetic rounds, and wrap
arounds of 32- and 64-bit integers.

Examples
--------
>>> import numpy as np
>>> a = np.array([[0, 5, 0, 0]], np.uint8)
>>> grey_nonflat("max", a, np.ones((1, 3), bool), np.array([[0, 1, 0]]), None, "reflect",
...              0.0, (0, 0), 8)[0].tolist()
[[5, 6, 5, 1]]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from host.errors import UserError
from host.morphology.grey_modes import extension_tokens, run_extended
from host.morphology.ndimage import PAD_MODES
from host.morphology.nonflat_programs import Term, chunks, nonflat_program
from host.morphology.nonflat_reference import c_cast, candidate, image_type, translates
from host.morphology.source import TOKEN_LIMIT, Source, worst_tokens

#: the widest keys and sums the array computes (bits of the input and result planes;
#: a 16-bit type whose sums wrap needs 17 and more)
MAX_BITS = 24
#: the finest fraction of the values accepted: multiples of 2**-MAX_SCALE
MAX_SCALE = 16


@dataclass
class Plan:
    """How the array computes a non-flat erosion / dilation exactly.

    ``key(v) = v * 2**scale - k0`` (``nk`` bits); the result ``A`` (``bits`` bits) means
    the value ``(A + lo) / 2**scale``; ``terms`` are the program's.
    """

    scale: int
    k0: int
    nk: int
    lo: int
    bits: int
    terms: list[Term]


def _scale(tables: list[np.ndarray], values: np.ndarray) -> int:
    allv = np.concatenate([values, *tables])
    for k in range(MAX_SCALE + 1):
        scaled = allv * 2.0 ** k
        if np.all(scaled == np.round(scaled)):
            return k
    raise UserError("structure: the image and structure values and their sums are not "
                    f"multiples of 2**-{MAX_SCALE}, which the array's integer planes need")


def _bits(span: int) -> int:
    return max(2, int(span).bit_length())


def plan(op: str, values: np.ndarray, dtype: np.dtype, terms: list) -> Plan:
    """The exact integer plan for image values ``values`` (distinct, of the kernel's
    type ``dtype``) and SciPy's ``terms`` (:func:`translates`).

    Parameters
    ----------
    op : "min" or "max"
    values : 1-D array of the distinct values the kernel reads (cval included)
    dtype : the kernel's type (:func:`image_type`)
    terms : list of (dy, dx, s)

    Returns
    -------
    Plan

    Raises
    ------
    host.errors.UserError
        When no plan within :data:`MAX_BITS` bits reproduces SciPy's sums exactly.

    Examples
    --------
    >>> p = plan("min", np.array([0, 3], np.uint8), np.dtype(np.uint8), [(0, 0, -1.0)])
    >>> p.lo, p.bits, p.terms[0].add
    (-1, 2, 0)
    """
    v = np.asarray(values, np.float64)
    tables = [candidate(values, s, dtype, k == 0) for k, (_, _, s) in enumerate(terms)]
    if not all(np.all(np.isfinite(t)) for t in tables):
        raise UserError("structure: the sums overflow the image's type")
    k = _scale(tables, v)
    f = 2.0 ** k
    u = np.round(v * f).astype(np.int64)
    cands = [np.round(t * f).astype(np.int64) for t in tables]
    shifts = [c - u for c in cands]
    shifting = [bool(np.all(d == d[0])) for d in shifts]
    if all(shifting):
        k0 = int(u.min())
        nk = _bits(int(u.max()) - k0)
    else:
        n = 8 * dtype.itemsize
        if dtype.kind == "f":
            raise UserError(f"structure: SciPy's sums in {dtype} round (values too far "
                            "apart for its mantissa), which the array's integers do not")
        if n > 16:
            raise UserError(f"structure: the sums leave {dtype}'s range, where SciPy's "
                            "result wraps around in a way the array does not reproduce")
        k0 = int(np.iinfo(dtype).min) << k
        nk = n + k
    lo = int(min(c.min() for c in cands))
    hi = int(max(c.max() for c in cands))
    bits = _bits(hi - lo)
    if bits > MAX_BITS or nk > MAX_BITS:
        raise UserError(f"structure: the sums span {hi - lo + 1} values (scaled by "
                        f"2**{k}), more than the array's {MAX_BITS}-bit planes hold")
    key = u - k0
    out = []
    for (dy, dx, _), c, d, same in zip(terms, cands, shifts, shifting):
        if same:
            out.append(Term(dy, dx, (int(d[0]) + k0 - lo) % (1 << bits)))
            continue
        q = c - k0                                 # the wrapped sum's key, 0 .. 2**nk - 1
        w = (q - key) % (1 << nk)
        if not (np.all(w == w[0]) and q.min() >= 0 and q.max() < 1 << nk):
            raise UserError(f"structure: SciPy's sums in {dtype} are not one addition "
                            "modulo the type's range, which the array does not reproduce")
        out.append(Term(dy, dx, (k0 - lo) % (1 << bits), int(w[0])))
    return Plan(k, k0, nk, lo, bits, out)


def _output_dtype(output, input_dtype: np.dtype) -> np.dtype:
    if isinstance(output, np.ndarray):
        return output.dtype
    return np.dtype(output) if output is not None else input_dtype


def grey_nonflat(op: str, arr: np.ndarray, footprint: np.ndarray, structure: np.ndarray,
                 output, mode: str, cval, origin: tuple[int, int],
                 pes: int) -> tuple[np.ndarray, dict]:
    """SciPy's grey erosion ("min") / dilation ("max") with a non-flat structure, on the
    array; returns (result of the output's type, stats).

    Parameters
    ----------
    op : "min" or "max"
    arr : 2-D image of one of SciPy's C types
    footprint : 2-D bool array; structure : float64 array of its shape
    output : None, a dtype, or an array (its dtype is used; the caller writes it)
    mode, cval, origin : as SciPy's (origin checked)
    pes : PEs of the machine

    Returns
    -------
    (numpy.ndarray, dict)

    Raises
    ------
    host.errors.UserError
        When the sums cannot be computed exactly (:func:`plan`).

    Examples
    --------
    >>> a = np.eye(3, dtype=bool)
    >>> out, st = grey_nonflat("min", a, np.ones((3, 3), bool), np.ones((3, 3)), None,
    ...                        "reflect", 0.0, (0, 0), 8)
    >>> out.view(np.uint8).tolist(), st["runs"]
    ([[0, 0, 255], [0, 0, 255], [255, 255, 0]], 1)
    """
    t = image_type(arr)
    vals = arr.view(np.uint8) if arr.dtype == bool else arr
    if vals.dtype.kind == "f" and not np.all(np.isfinite(vals)):
        raise UserError("input: NaN or infinity in a grey image (its order is undefined)")
    terms = translates(op, footprint, structure, origin)
    ry = max(abs(dy) for dy, _, _ in terms)
    rx = max(abs(dx) for _, dx, _ in terms)
    distinct = np.unique(vals)
    cv = None
    if PAD_MODES[mode] == "constant":
        cv = c_cast([cval], t)[0]
        distinct = np.unique(np.append(distinct, cv))
    p = plan(op, distinct, t, terms)
    key = (np.round(vals.astype(np.float64) * 2.0 ** p.scale).astype(np.int64) - p.k0)
    # constant modes: cval's key, which the program stores in the guard region
    fill = None if cv is None else round(float(cv) * 2.0 ** p.scale) - p.k0
    a, stats = _run_chunks(p, op, key, ry, rx, mode, fill, pes)
    value = (a.astype(np.int64) + p.lo) / 2.0 ** p.scale
    return c_cast(value, _output_dtype(output, arr.dtype)), stats


def _dtype(bits: int) -> type:
    return np.uint8 if bits <= 8 else np.uint16 if bits <= 16 else np.uint32


def _programs(p: Plan, op: str, ry: int, reserve: int) -> list[Source]:
    """The plan's terms as programs that each assemble within the token limit (the first
    with ``reserve`` tokens to spare for the extension): split as :func:`chunks`
    estimates, then measured and split finer while one is too long."""
    size = len(chunks(p.terms, p.nk, p.bits)[0])
    while True:
        parts = [p.terms[i:i + size] for i in range(0, len(p.terms), size)]
        sources = [nonflat_program(part, nk=p.nk, bits=p.bits, op=op, rows_reach=ry,
                                   first=k == 0) for k, part in enumerate(parts)]
        worst = worst_tokens(sources, reserve)
        if worst <= TOKEN_LIMIT:
            return sources
        if size == 1:
            raise UserError(f"one translate of the structure needs a program of {worst} "
                            f"assembler tokens, more than the {TOKEN_LIMIT} one run may have")
        size = max(1, min(size - 1, size * TOKEN_LIMIT // worst))


def _run_chunks(p: Plan, op: str, key: np.ndarray, ry: int, rx: int, mode: str,
                fill: int | None, pes: int) -> tuple[np.ndarray, dict]:
    """Run the plan's program on the keys (the first run extends the image by the mode,
    :mod:`host.morphology.grey_modes`; a program too long for one run is several, the
    extended image and the accumulator handed on); returns the accumulator's image part
    and the summed stats."""
    reserve = extension_tokens(key.shape[0], key.shape[1], ry, rx, mode, fill, p.nk, pes)
    sources = _programs(p, op, ry, reserve)
    acc, total = run_extended(sources, key.astype(_dtype(p.nk)), ry, rx, mode, fill, p.nk,
                              pes, (_dtype(p.nk), _dtype(p.bits)))
    formula = [sum(s.cost[0] + 1 for s in sources) - 1, sum(s.cost[1] for s in sources)]
    # cycles_formula: (constant, per row) of the runs together, per strip (halt included
    # in the constant of each run but the last, as the strips formula adds it once), the
    # extension's cycles (stats["extension_cycles"]) apart
    total.update(cycles_formula=tuple(formula), bits=p.bits)
    return acc, total
