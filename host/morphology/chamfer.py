"""SciPy's chamfer distance transform, distances and nearest-background indices, on the array.

``scipy.ndimage.distance_transform_cdt`` runs one raster pass of its C routine
(``NI_DistanceTransformOnePass``) over the image, then the same pass over the image
reversed on both axes.  A pass visits the pixels in raster order; at a pixel whose value is
not 0 it starts the minimum at the pixel's own value (-1: not reached yet) and tries, in
raster order, the elements of the 3x3 metric that come before the centre: up-left, up,
up-right, left.  An element whose pixel is inside the image and reached (value ``t >= 0``)
replaces the minimum when the minimum is -1 or ``t + 1`` is strictly smaller, and then the
pixel takes that element's nearest-background index.  :func:`reference_cdt` is that
algorithm in plain Python; the tests check it against SciPy.

On the array (:func:`chamfer_source`, :func:`run_chamfer`), -1 is infinity (all ones in
``bits`` bit planes, read back as a two's-complement -1).  Rows are processed one after the
other (pass 1 top-down, pass 2 bottom-up); the row above (below) is final, so the three
vertical elements are three compare-and-select steps done by every PE at once, ``left`` /
``right`` bringing the diagonal neighbours.  The left element chains along the row: the
result is the prefix minimum ``d(c) = min over j <= c of v(j) + (c - j)``, ties kept by the
nearer ``j`` (SciPy's strict ``<``).  A doubling scan computes it: for s = 1, 2, 4, ... below
the width, every PE compares its value with its neighbour's s columns away plus s and takes
it only when strictly smaller, carrying the feature's row and column planes in the same
select; a level that selects no PE (``gor``) ends the row's scan, and a vertical step that
selects none skips its select, so the cycles depend on the image (:func:`predicted_cycles`
models them).  Pass 2 mirrors the links (shifts from the right).  The column of every PE is made
on the array by the same scan over a row that is 0 at PE 0 only; the row number comes from
a counter the array increments.  The host writes the image and a ``VALID`` row (the image's
columns) and reads the planes back; it computes no part of the result.

Examples
--------
>>> import numpy as np
>>> img = np.ones((3, 4), bool); img[1, 1] = False
>>> dist, (rows, cols), stats = run_chamfer(img, (True, True, True, True), pes=8)
>>> dist.tolist()
[[1, 1, 1, 2], [1, 0, 1, 2], [1, 1, 1, 2]]
>>> rows.tolist() == [[1] * 4] * 3 and cols.tolist() == [[1] * 4] * 3
True
"""

from __future__ import annotations

import functools
import re
import threading
import time
from dataclasses import dataclass

import numpy as np

from host.errors import UserError
from host.morphology.chamfer_reference import (  # noqa: F401  (re-exported)
    ELEMENTS,
    metric_elements,
    reference_cdt,
    reference_pass,
)
from host.morphology.source import truth_table
from host.morphology.strips import assembled, run_session, run_strips, session_subsections

#: lut truth table of the bit-serial "x < y" (s1 = bit of x, s2 = bit of y, s3 = x < y so
#: far, least significant bit first).
TT_LT = truth_table(lambda x, y, lt: (not x and y) or (x == y and lt))

#: Bits a counted loop does per iteration (the loop costs 2 cycles an iteration), tried in
#: this order: the first program under the assembler's token limit is used.
UNROLLS = (4, 2, 1)
#: Images with fewer rows get loops of one bit an iteration (a smaller program, assembled
#: about three times faster).
UNROLL_MIN_ROWS = 32
_GENERATING = threading.Lock()
#: Longest run of ``ld a, bleft`` in the shift subroutines (the longer shifts loop on it).
_CHAIN = 64


# --- the program -------------------------------------------------------------------------
@dataclass(frozen=True)
class Layout:
    """Bit widths of a chamfer program for an ``h`` x ``w`` image.

    ``bits`` distance planes (two's complement: a finite value never exceeds ``2 * (2 (h -
    1) + (w - 1))``, the longest chain two passes can build); ``row_bits`` and ``col_bits``
    for the feature's row and column (0 and 0 without indices); ``count_bits`` for the
    array's column scan (``2 ** count_bits - 1`` is its infinity, above ``w - 1``).

    Parameters
    ----------
    h, w : int
        The image's size.
    indices : bool
        Whether the program computes the nearest background pixel's row and column.

    Examples
    --------
    >>> lay = Layout(512, 512, True)
    >>> lay.bits, lay.row_bits, lay.col_bits, lay.count_bits
    (13, 9, 9, 10)
    """

    h: int
    w: int
    indices: bool

    @property
    def bits(self) -> int:
        return (2 * (2 * (self.h - 1) + (self.w - 1))).bit_length() + 1

    @property
    def row_bits(self) -> int:
        return max(1, (self.h - 1).bit_length()) if self.indices else 0

    @property
    def col_bits(self) -> int:
        return max(1, (self.w - 1).bit_length()) if self.indices else 0

    @property
    def count_bits(self) -> int:
        return max(1, self.w.bit_length())


class _Code:
    """Lines of assembly with the cycles they take when run once."""

    #: labels made so far in the program being generated (reset by chamfer_source)
    labels = 0
    #: bits per iteration of the counted bit loops of that program
    unroll = 1

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.cycles = 0

    def op(self, *lines: str) -> None:
        """Straight-line instructions, one cycle each."""
        self.lines += lines
        self.cycles += len(lines)

    def label(self, stem: str) -> str:
        _Code.labels += 1
        return f"{stem}_{_Code.labels}"

    def add(self, other: _Code) -> None:
        self.lines += other.lines
        self.cycles += other.cycles


def _shift(code: _Code, s: int, from_left: bool) -> None:
    """A <- A of the PE ``s`` columns to the left (``from_left``) or right; edge PEs read
    the edge value (1: infinity)."""
    if s < 8:
        code.op(*([f"ld   a, {'left' if from_left else 'right'}"] * s))
        return
    m, side = s // 8, ("bleft" if from_left else "bright")
    if m <= 8:
        code.op(*([f"ld   a, {side}"] * m))
    elif m <= _CHAIN:
        code.op(f"call shift_{side}_{m}")
        code.cycles += m + 1
    else:
        loop = code.label("shift")
        code.op(f"li   r5, {m // _CHAIN}")
        code.lines += [f"{loop}:", f"call shift_{side}_{_CHAIN}", f"loop r5, {loop}"]
        code.cycles += (m // _CHAIN) * (_CHAIN + 3)


def _chains() -> _Code:
    """The shift subroutines: 64 ``ld a, bleft`` (``bright``) then ``ret``, entered at
    16, 32 or 64 from the end."""
    code = _Code()
    for side in ("bleft", "bright"):
        for k in range(_CHAIN):
            n = _CHAIN - k
            if n in (16, 32, 64):
                code.lines.append(f"shift_{side}_{n}:")
            code.lines.append(f"ld   a, {side}")
        code.lines.append("ret")
    return code


def _bit_loop(code: _Code, n: int, make_body, stride: str, start: int = 0) -> int:
    """Run the body for ``n`` bits, from the bit at ``r3 + start * stride`` (r3 set by the
    caller): unrolled :attr:`_Code.unroll` times in a counted loop that steps r3, the rest
    straight; ``make_body(off)`` makes the body of the bit at ``r3 + off``.  Returns the
    ``start`` of the bit after the last (r3 has moved past the looped bits)."""
    if n == 0:
        return start
    unroll = _Code.unroll
    reps, rest = divmod(n, unroll) if n > unroll else (0, n)
    if reps:
        loop = code.label("bits")
        code.op(f"li   r4, {reps}")
        copies = [make_body(_offset(start + j, stride)) for j in range(unroll)]
        code.lines.append(f"{loop}:")
        for c in copies:
            code.lines += c.lines
        code.lines += [f"addi r3, r3, {unroll} * {stride}", f"loop r4, {loop}"]
        code.cycles += reps * (sum(c.cycles for c in copies) + 2)
    for j in range(rest):
        code.add(make_body(_offset(start + j, stride)))
    return start + rest


def _offset(j: int, stride: str) -> str:
    return "" if j == 0 else f" + {j} * {stride}"


def _candidate(code: _Code, p: dict, src: str, shift: int, from_left: bool, k: int) -> None:
    """The compare half of a step: T <- (value at ``src``, shifted, + 2**k), B <- T < the
    current value (strict, saturated at infinity), E <- B and VALID."""
    code.op("ld   b, 0", p["r3"])
    start = 0
    for lo, hi, add in ((0, k, False), (k, p["bits"], True)):
        def body(off: str, add: bool = add) -> _Code:
            b = _Code()
            b.op(f"ld   a, [{src}{off} + r3]")
            _shift(b, shift, from_left)
            if add:
                b.op("fadd a, 0")
            b.op(f"st   [{p['tmp']}{off} + r3], a",
                 f"lut  b, {TT_LT}, a, [{p['cur']}{off} + r3], b")
            return b

        if add:
            code.op("ld   c, 1")
        start = _bit_loop(code, hi - lo, body, p["stride"], start)
    code.op("andn b, b, c", "and  e, b, [VALID]")


def _select(code: _Code, p: dict, feat_dy: int, shift: int, from_left: bool) -> None:
    """The select half: where E, the value <- T and the features <- those of the source."""
    code.op(f"call {p['select']}")
    code.cycles += 2 * p["bits"] + 1
    if p.get("fbits"):
        dy = f" + {feat_dy}" if feat_dy > 0 else (f" - {-feat_dy}" if feat_dy else "")

        def body(off: str) -> _Code:
            b = _Code()
            b.op(f"ld   a, [FR{dy}{off} + r3]")
            _shift(b, shift, from_left)
            b.op(f"st   [FR{off} + r3], a")
            return b

        code.op(p["r3"])
        _bit_loop(code, p["fbits"], body, p["stride"])


def _step(code: _Code, p: dict, dy: int, shift: int, from_left: bool, k: int,
          skip: str | None = None) -> tuple[int, int]:
    """One compare-and-select step from the pixel ``dy`` rows away, ``shift`` PEs away;
    with ``skip``, a step that selects no PE branches there instead of selecting.  Returns
    the cycles of the compare (with the branch) and of the select."""
    off = f" + {dy}" if dy > 0 else (f" - {-dy}" if dy else "")
    c0 = code.cycles
    _candidate(code, p, f"{p['cur']}{off}", shift, from_left, k)
    if skip:
        code.op("ld   a, e", "gor", f"bnf  {skip}")
    c1 = code.cycles
    _select(code, p, dy, shift, from_left)
    return c1 - c0, code.cycles - c1


def _scan(code: _Code, p: dict, width: int, from_left: bool, plan: list | None = None
          ) -> None:
    """The doubling scan along the row: s = 1, 2, 4, ... < width.  With ``plan`` (a list
    the steps' costs go into), a level that selects no PE ends the scan: no later level
    can (if no d(c) beats d(c - s) + s anywhere, d(c - 2s) + 2s >= d(c - s) + s >= d(c))."""
    end = code.label("scan_done") if plan is not None else None
    s, k = 1, 0
    while s < width:
        cmp_cycles, sel_cycles = _step(code, p, 0, s, from_left, k, end)
        code.op("ld   e, 1")
        if plan is not None:
            plan.append(("scan", s, cmp_cycles, sel_cycles + 1))
        s, k = 2 * s, k + 1
    if end is not None:
        code.lines.append(f"{end}:")
        code.op("ld   e, 1")


def _select_routine(name: str, cur: str, tmp: str, bits: int, stride: str, reg: str) -> _Code:
    """``name``: ``cur`` <- ``tmp`` (where E), bit by bit, then ``ret``."""
    code = _Code()
    code.lines.append(f"{name}:")
    ix = f" + {reg}" if reg else ""
    for j in range(bits):
        code.lines += [f"ld   a, [{tmp} + {j} * {stride}{ix}]",
                       f"st   [{cur} + {j} * {stride}{ix}], a"]
    code.lines.append("ret")
    return code


def _row_body(lay: Layout, p: dict, elements: tuple[bool, ...], first: bool
              ) -> tuple[_Code, list]:
    """One row of a pass (r2 = its row; pass 1, ``first``, also starts the row) and its
    steps' costs: ("up", (dy, dx), compare, select) or ("scan", s, compare, select)."""
    code, plan = _Code(), []
    bits = lay.bits
    if first:
        code.op("ld   a, [SRC + r2]", *[f"st   [DIST + {j} * STRIDE + r2], a" for j in range(bits)])
        if lay.indices:
            for j in range(lay.row_bits):
                code.op(f"ld   a, [RC + {3 * j}]", f"st   [FR + {j} * STRIDE + r2], a")
            for j in range(lay.col_bits):
                code.op(f"ld   a, [COL + {3 * j}]", f"st   [FC + {j} * STRIDE + r2], a")
            code.op("ld   c, 1")
            for j in range(lay.row_bits):
                code.op(f"ld   a, [RC + {3 * j}]", "fadd a, 0", f"st   [RC + {3 * j}], a")
    dy = -1 if first else 1
    # SciPy's order; on the reversed image (pass 2) up-left is down-right, and so on
    for (_, edx), on in zip(ELEMENTS[:3], elements[:3]):
        if on and lay.h > 1:
            dx = edx if first else -edx
            skip = code.label("kept")
            cmp_cycles, sel_cycles = _step(code, p, dy, abs(dx), dx < 0, 0, skip)
            code.lines.append(f"{skip}:")
            code.op("ld   e, 1")
            plan.append(("up", (dy, dx), cmp_cycles, sel_cycles))
    if elements[3]:
        _scan(code, p, lay.w, first, plan)
    return code, plan


def _pass(main: _Code, lay: Layout, p: dict, elements: tuple[bool, ...], first: bool
          ) -> tuple[int, int, list]:
    """A pass over the rows; returns its (constant, per row) cycles when every step
    selects, and the row's steps."""
    body, plan = _row_body(lay, p, elements, first)
    loop = main.label("row")
    main.lines += ["li   r1, ROWS", "li   r2, 0" if first else "li   r2, ROWS - 1",
                   f"{loop}:", *body.lines, f"addi r2, r2, {1 if first else -1}",
                   f"loop r1, {loop}"]
    return 2, body.cycles + 2, plan


def chamfer_source(h: int, w: int, elements: tuple[bool, ...], indices: bool
                   ) -> tuple[str, tuple[int, int]]:
    """The array program of SciPy's chamfer transform for an ``h`` x ``w`` image.

    Parameters
    ----------
    h, w : int
        The image's size (the program takes ``ROWS``; its bit widths come from h and w).
    elements : tuple of 4 bool
        :func:`metric_elements`.
    indices : bool
        Whether to compute the nearest background pixel's row and column.

    Returns
    -------
    (str, (int, int))
        The source and its most cycles, ``constant + per_row * ROWS`` (the ``halt``
        included), taken when every step selects some PE (:func:`predicted_cycles`).

    Examples
    --------
    >>> text, (const, per_row) = chamfer_source(4, 8, (True, True, True, True), False)
    >>> text.count(".output"), const > 0 and per_row > 0
    (1, True)
    """
    text, cost, _ = _program(h, w, tuple(bool(e) for e in elements), bool(indices))
    return text, cost


@functools.lru_cache(maxsize=64)
def _program(h: int, w: int, elements: tuple[bool, ...], indices: bool
             ) -> tuple[str, tuple[int, int], list]:
    """:func:`chamfer_source` and the steps of each pass: (per row, steps)."""
    from asm.source_text import MAX_TOKENS

    # below UNROLL_MIN_ROWS rows the loop cycles saved are fewer than the assembly time spent
    for unroll in UNROLLS if h >= UNROLL_MIN_ROWS else (1,):
        with _GENERATING:   # _Code's label counter and unroll are per program
            text, cost, plans = _generate(h, w, elements, indices, unroll)
        if _tokens(text) < MAX_TOKENS - 500:
            return text, cost, plans
    raise UserError(f"distance_transform_cdt: the program for a {h} x {w} image is larger "
                    "than the assembler takes")


def predicted_cycles(image: np.ndarray, elements: tuple[bool, ...], indices: bool) -> int:
    """The cycles :func:`run_chamfer` takes on one subsection, from a model of its steps.

    A step costs its compare, plus its select when some PE selects; a scan ends at the
    first level that selects no PE.  The model runs the same steps on the host (for the
    tests; the program is not told).

    Parameters
    ----------
    image : (H, W) bool array
        Foreground True (W at most the PEs).
    elements : tuple of 4 bool
        :func:`metric_elements`.
    indices : bool
        As for :func:`run_chamfer`.

    Returns
    -------
    int
        The cycles.

    Examples
    --------
    >>> img = np.array([[1, 0, 1, 1]], bool)
    >>> predicted_cycles(img, (0, 0, 0, 1), False) == run_chamfer(
    ...     img, (0, 0, 0, 1), pes=8, indices=False)[2]["cycles"]
    True
    """
    h, w = image.shape
    _, (total, _), plans = _program(h, w, tuple(bool(e) for e in elements), bool(indices))
    inf = 1 << 62
    d = np.where(np.asarray(image, bool), inf, 0).astype(np.int64)
    for first, (per_row, plan) in zip((True, False), plans):
        fixed = per_row - sum(c + s for _, _, c, s in plan)
        for r in range(h) if first else range(h - 1, -1, -1):
            cur, total = d[r].copy(), total + fixed
            for kind, arg, cmp_cycles, sel_cycles in plan:
                if kind == "up":
                    (dy, dx), add = arg, 1
                    src = _moved(d[r + dy], dx) if 0 <= r + dy < h else np.full(w, inf)
                else:
                    add = arg
                    src = _moved(cur, -arg if first else arg)
                cand = np.where(src >= inf, inf, src + add)
                sel = cand < cur
                total += cmp_cycles
                if not sel.any():
                    if kind == "scan":
                        break
                    continue
                total += sel_cycles
                cur = np.where(sel, cand, cur)
            d[r] = cur
    return int(total)


def _moved(row: np.ndarray, dx: int) -> np.ndarray:
    """``out[c] = row[c + dx]``, infinity outside."""
    out = np.full_like(row, 1 << 62)
    if dx >= 0:
        out[:len(row) - dx] = row[dx:]
    else:
        out[-dx:] = row[:dx]
    return out


_MEM = re.compile(r"\[([^\]]*?)(\s*\+\s*r\d+)?\]")
_TOKEN = re.compile(r"0x[0-9a-fA-F]+|\d+|[A-Za-z_.][\w.]*|[^\s\w]")


def _tokens(text: str) -> int:
    """About the tokens the assembler counts: names, numbers, signs, one per line end."""
    return sum(len(_TOKEN.findall(line.split(";")[0])) + 1 for line in text.splitlines())


def _named(lines: list[str]) -> tuple[list[str], list[str]]:
    """Memory addresses that are expressions become ``.equ`` names (fewer tokens)."""
    names: dict[str, str] = {}

    def sub(m: re.Match) -> str:
        expr, reg = m.group(1).strip(), m.group(2) or ""
        if re.fullmatch(r"[\w.]+", expr):
            return m.group(0)
        if expr not in names:
            names[expr] = f"Q{len(names)}"
        return f"[{names[expr]}{reg}]"

    out = [_MEM.sub(sub, ln) for ln in lines]
    return [f".equ {n}, {e}" for e, n in names.items()], out


def _generate(h: int, w: int, elements: tuple[bool, ...], indices: bool, unroll: int
              ) -> tuple[str, tuple[int, int], list]:
    """:func:`chamfer_source` with bit loops unrolled ``unroll`` times."""
    _Code.labels, _Code.unroll = 0, unroll
    lay = Layout(h, w, indices)
    bits, cb = lay.bits, lay.count_bits
    decls = ["; SciPy's distance_transform_cdt (two chamfer passes) on the array",
             "; generated by host.morphology.chamfer; do not edit", ".param ROWS",
             ".equ STRIDE, ROWS + 2", ".plane SRC, ROWS", ".input SRC", ".plane VALID, 1",
             ".input VALID", f".plane DIST, ROWS, {bits}", ".output DIST",
             f".plane TMP, ROWS, {bits}"]
    if indices:
        decls += [f".plane FR, ROWS, {lay.row_bits}", f".plane FC, ROWS, {lay.col_bits}",
                  ".output FR", ".output FC", f".plane COL, 1, {cb}", f".plane TC, 1, {cb}",
                  f".plane RC, 1, {lay.row_bits}"]
    p = {"bits": bits, "cur": "DIST", "tmp": "TMP", "stride": "STRIDE", "r3": "mov  r3, r2",
         "select": "select_d", "fbits": lay.row_bits + lay.col_bits}
    main, const, per_row = _Code(), 0, 0
    main.op("edge 1", *[f"st   [DIST + {j} * STRIDE - 1], 1" for j in range(bits)],
            *[f"st   [DIST + {j} * STRIDE + ROWS], 1" for j in range(bits)])
    if indices:
        # the column of every PE: a scan over a row that is 0 at PE 0 only, infinity elsewhere
        main.op(*[f"st   [RC + {3 * j}], 0" for j in range(lay.row_bits)],
                "edge 0", "ld   a, 1", "ld   a, left", "edge 1",
                *[f"st   [COL + {3 * j}], a" for j in range(cb)])
        q = {"bits": cb, "cur": "COL", "tmp": "TC", "stride": "3", "r3": "li   r3, 0",
             "select": "select_col"}
        _scan(main, q, w, True)
    const = main.cycles
    plans = []
    for first in (True, False):
        c, r, plan = _pass(main, lay, p, elements, first)
        const, per_row = const + c, per_row + r
        plans.append((r, plan))
    main.op("halt")
    const += 1
    subs = _select_routine("select_d", "DIST", "TMP", bits, "STRIDE", "r2")
    if indices:
        subs.add(_select_routine("select_col", "COL", "TC", cb, "3", ""))
    equs, code = _named([*main.lines, *subs.lines, *_chains().lines])
    return "\n".join([*decls, *equs, *code, ""]), (const, per_row), plans


# --- running it --------------------------------------------------------------------------
def run_chamfer(image: np.ndarray, elements: tuple[bool, ...], *, pes: int,
                indices: bool = True) -> tuple[np.ndarray, tuple | None, dict]:
    """Run SciPy's chamfer transform of a 2-D boolean image on the array.

    Images wider than ``pes`` run in one machine session of ``ceil(w / pes)`` subsections
    (:func:`host.morphology.strips.run_session`); wider than any machine is refused.

    Parameters
    ----------
    image : (H, W) bool array
        Foreground True.
    elements : tuple of 4 bool
        :func:`metric_elements`.
    pes : int
        PEs of the machine (per subsection).
    indices : bool
        Also compute the nearest background pixel's (row, column).

    Returns
    -------
    (ndarray, (ndarray, ndarray) or None, dict)
        int32 distances (-1: unreached), the int32 rows and columns (or None), and the
        run's statistics (``cycles``, ``cycles_formula`` = (constant, per row) of the
        most cycles, ...).

    Raises
    ------
    UserError
        For an image too wide for one machine session.

    Examples
    --------
    >>> d, _, st = run_chamfer(np.array([[1, 0, 1, 1]], bool), (0, 0, 0, 1), pes=8,
    ...                        indices=False)
    >>> d.tolist(), st["cycles"] <= st["cycles_formula"][0] + st["cycles_formula"][1]
    ([[1, 0, 1, 2]], True)
    """
    t0 = time.perf_counter()
    h, w = image.shape
    text, formula = chamfer_source(h, w, tuple(bool(e) for e in elements), indices)
    outs = ["DIST", "FR", "FC"] if indices else ["DIST"]
    img = np.ascontiguousarray(image, dtype=bool)
    if w <= pes:
        got, stats = run_strips(text, {"SRC": img}, outs, pes, 0, pad_value={"SRC": True})
    elif session_subsections(w, pes) is not None:
        got, stats = run_session(text, {"SRC": img}, outs, pes, pad_value={"SRC": True})
    else:
        raise UserError(f"distance_transform_cdt: an image {w} columns wide does not fit one "
                        f"machine session of {pes} PEs; use more PEs")
    prog = assembled(text, h)
    if indices:
        fr, fc = prog.planes["FR"], prog.planes["FC"]
        assert fc.address == fr.address + fr.bits * (h + 2), "FR and FC must be adjacent"
    bits = Layout(h, w, indices).bits
    raw = got[0].astype(np.int64)
    dist = np.where(raw >> (bits - 1), raw - (1 << bits), raw).astype(np.int32)
    feats = (got[1].astype(np.int32), got[2].astype(np.int32)) if indices else None
    stats["cycles_formula"] = formula
    stats["wall_s"] = time.perf_counter() - t0
    return dist, feats, stats
