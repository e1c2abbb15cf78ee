"""Grey-level (8-bit) array programs: bit-serial erosion and dilation by flat footprints."""

from __future__ import annotations

import numpy as np

from asm.source_text import count_tokens  # noqa: F401 - the examples use it
from host.errors import UserError
from host.morphology.footprints import Footprint, row_runs
from host.morphology.source import TOKEN_LIMIT, Source, truth_table, worst_tokens

# --- grey (8-bit) erosion and dilation -------------------------------------------------
#: lut: the carry of p + not q + c (after 8 bits from c = 1: p >= q)
TT_GE = truth_table(lambda p, q, c: p + (1 - q) + c >= 2)
#: lut: select q where d (= p >= q) else p: the minimum; and the maximum
TT_SELECT = {"min": truth_table(lambda p, q, d: q if d else p),
             "max": truth_table(lambda p, q, d: p if d else q)}
_NEIGHBOUR = {0: "a", -1: "left", 1: "right"}


def at_bit(plane: str, bit: int, dy: int = 0) -> str:
    """The memory operand of row y + dy of bit plane ``bit`` of an 8-bit plane (declared by
    :meth:`Source.plane`, which defines ``NAME_S``, the distance between bit planes)."""
    off = dy - 1
    return f"[{plane} + {bit}*{plane}_S {'+' if off >= 0 else '-'} {abs(off)} + r1]"


def _neutral_border(src: Source, op: str) -> None:
    """Put the border set-up (see :func:`grey_program`) at the start of the program: for
    the minimum, every row outside the image (guard rows and margins) of every 8-bit plane
    holds 255, and the edge value is 1; for the maximum they are 0 already."""
    lines = []
    if op == "min":
        lines.append("edge 1")
        for name in sorted(src.multibit):
            m = src.margins.get(name, 0)
            for j in range(8):
                for k in range(1, m + 2):
                    lines.append(f"st   [{name} + {j}*{name}_S - {k}], 1")
                for k in range(0, m + 1):
                    lines.append(f"st   [{name} + {j}*{name}_S + ROWS + {k}], 1")
    src.code = [f"        {ln}" for ln in lines] + src.code
    src.cost[0] += len(lines)


def grey_pair(src: Source, out: str, p: str, dy1: int, dx1: int, q: str, dy2: int,
              op: str) -> None:
    """out(y, x) = op(p(y + dy1, x + dx1), q(y + dy2, x)), op "min" or "max", |dx1| <= 1.

    Bit-serial compare and select: D = (p >= q) is the carry out of p + not q + 1, 8 steps
    of 2 cycles (load p's bit into A so the neighbour links carry it, one lut); then each
    output bit is one lut selecting p's or q's bit by D, and a store.  42 cycles + loop.
    """
    ps = _NEIGHBOUR[dx1]
    body = ["ld   c, 1"]
    for j in range(8):
        body += [f"ld   a, {at_bit(p, j, dy1)}",
                 f"lut  c, {TT_GE:#04x}, {ps}, {at_bit(q, j, dy2)}, c"]
    body.append("ld   d, c")
    for j in range(8):
        body += [f"ld   a, {at_bit(p, j, dy1)}",
                 f"lut  b, {TT_SELECT[op]:#04x}, {ps}, {at_bit(q, j, dy2)}, d",
                 f"st   {at_bit(out, j)}, b"]
    src.row_loop([body])


def grey_shift(src: Source, out: str, p: str, dx: int) -> None:
    """out(y, x) = p(y, x + dx), abs(dx) = 1: 16 cycles + loop."""
    body = []
    for j in range(8):
        body += [f"ld   a, {at_bit(p, j)}", f"st   {at_bit(out, j)}, {_NEIGHBOUR[dx]}"]
    src.row_loop([body])


def grey_copy(src: Source, out: str, p: str, dy: int = 0, dx: int = 0) -> None:
    """out(y, x) = p(y + dy, x + dx), abs(dx) <= 1: 16 cycles + loop."""
    body = []
    for j in range(8):
        body += [f"ld   a, {at_bit(p, j, dy)}", f"st   {at_bit(out, j)}, {_NEIGHBOUR[dx]}"]
    src.row_loop([body])


class _Planes:
    """Temporary 8-bit planes by name, allocated on first use."""

    def __init__(self, src: Source, prefix: str):
        self.src, self.prefix, self.n = src, prefix, 0

    def new(self, margin: int = 0) -> str:
        self.n += 1
        return self.src.plane(f"{self.prefix}{self.n}", bits=8, margin=margin)


def grey_step(src: Source, kind: str, inp: str, out: str, op: str, tmp: _Planes) -> None:
    """out = grey erosion (min) or dilation (max) of inp by one symmetric 3x3 step."""
    if kind == "hline3":
        m = tmp.new()
        grey_pair(src, m, inp, 0, -1, inp, 0, op)   # M(x) = op(in(x-1), in(x))
        grey_pair(src, out, m, 0, 1, m, 0, op)      # op(M(x+1), M(x))
    elif kind == "vline3":
        m = tmp.new()
        grey_pair(src, m, inp, -1, 0, inp, 0, op)
        grey_pair(src, out, m, 1, 0, m, 0, op)
    elif kind == "square3":
        h = tmp.new()
        grey_step(src, "hline3", inp, h, op, tmp)
        grey_step(src, "vline3", h, out, op, tmp)
    elif kind == "cross3":
        h, v = tmp.new(), tmp.new()
        grey_step(src, "hline3", inp, h, op, tmp)
        grey_pair(src, v, inp, -1, 0, h, 0, op)
        grey_pair(src, out, inp, 1, 0, v, 0, op)
    elif kind in ("diag3", "antidiag3"):
        s = 1 if kind == "diag3" else -1
        m = tmp.new()
        grey_pair(src, m, inp, -1, s, inp, 0, op)
        grey_pair(src, out, inp, 1, -s, m, 0, op)
    else:
        raise ValueError(f"unknown step {kind!r}")


def ignores_reflected_border(fp: Footprint) -> bool:
    """True when SciPy's 'reflect' border gives the same grey erosion / dilation as
    leaving the outside out of the minimum / maximum.

    A reflected pixel lies, per axis, at a smaller offset of the opposite sign than the
    outside pixel it replaces; so if fp is symmetric under each axis flip and contains,
    with every offset, all offsets of no larger size on each axis, the reflected value is
    already in the window.
    """
    a = fp.array
    if not ((a == a[::-1]).all() and (a == a[:, ::-1]).all()):
        return False
    ry, rx = fp.radius
    for y, x in zip(*np.nonzero(a)):
        dy, dx = abs(int(y) - ry), abs(int(x) - rx)
        if not a[ry - dy:ry + dy + 1, x].all() or not a[y, rx - dx:rx + dx + 1].all():
            return False
    return True


def _grey_decomposed(src: Source, dec: list[list[str]], op: str, tmp: _Planes) -> None:
    """A decomposed footprint: each term's 3x3 steps in turn, the terms combined by op."""
    results = []
    for term in dec:
        target = "DST" if len(dec) == 1 else tmp.new()
        cur = "SRC"
        if not term:
            grey_copy(src, target, "SRC")
        for k, kind in enumerate(term):
            nxt = target if k == len(term) - 1 else tmp.new()
            grey_step(src, kind, cur, nxt, op, tmp)
            cur = nxt
        results.append(target)
    if len(results) > 1:
        acc = results[0]
        for k, r in enumerate(results[1:]):
            dst = "DST" if k == len(results) - 2 else tmp.new()
            grey_pair(src, dst, r, 0, 0, acc, 0, op)
            acc = dst


def _run_terms(src: Source, fp: Footprint, op: str, tmp: _Planes,
               border: bool) -> list[tuple[str, int, int]]:
    """The footprint's runs of rows as terms (plane, dy, dx), |dx| <= 1: H_w planes (op
    over 2w + 1 horizontal neighbours) by repeated horizontal steps, shifted where a run
    is off centre."""
    runs = row_runs(fp)
    wmax = max(w for _, w, _ in runs)
    # with a neutral border, planes read more than one row away get neutral margins
    margin = fp.radius[0] if border and fp.radius[0] > 1 else 0
    level = {0: "SRC"}
    if margin:
        level[0] = tmp.new(margin)
        grey_copy(src, level[0], "SRC")
    for w in range(1, wmax + 1):
        level[w] = tmp.new(margin)
        grey_step(src, "hline3", level[w - 1], level[w], op, tmp)
    terms = []
    shifted: dict[tuple[int, int], str] = {}
    for dy, w, m in runs:
        plane, dx = level[w], m
        if abs(m) > 1:
            sign = 1 if m > 0 else -1
            key = (w, m - sign)
            if key not in shifted:
                cur = level[w]
                for k in range(1, abs(m)):
                    k_key = (w, sign * k)
                    if k_key not in shifted:
                        shifted[k_key] = tmp.new(margin)
                        grey_shift(src, shifted[k_key], cur, sign)
                    cur = shifted[k_key]
            plane, dx = shifted[key], sign
        terms.append((plane, dy, dx))
    return terms


def grey_program(fp: Footprint, op: str, *, border: bool = False,
                 accumulate: bool = False) -> Source:
    """Grey erosion (op "min") or dilation (op "max") of the 8-bit plane SRC by the flat
    footprint fp, into DST.

    With ``border=False`` SRC holds the image extended by the footprint's reach (by the
    program prologue of :mod:`host.morphology.grey_modes`, or padded by the caller), so
    borders never matter.
    With ``border=True`` (only where :func:`ignores_reflected_border`) the outside is the
    neutral value instead: 255 for the minimum (guard rows of every plane set to 1s, edge
    value 1, the host fills the PEs beyond the image with 255), 0 for the maximum. The PEs
    beyond the image compute freely: what they pass back in is the minimum (maximum) over
    image pixels inside the composed footprint, so the result is the minimum over the
    footprint's part inside the image.

    Decomposed footprints run their 3x3 steps (2 to 4 compare-and-select passes each);
    others run as runs of rows: H_w (op over 2w + 1 horizontal neighbours) by repeated
    horizontal steps, then one compare-and-select pass per run.

    With ``accumulate`` (a footprint that is not decomposed, no ``border``) ``DST`` is an
    input too and the result is op(DST, the erosion or dilation): one program of several
    over parts of a footprint (:func:`grey_programs`).
    """
    if accumulate and (border or fp.decomposition is not None):
        raise ValueError("accumulate runs a union of translates without a border")
    src = Source(f"grey {'erosion' if op == 'min' else 'dilation'} by {fp.name}")
    # rows read at |dy| > 1 near the top and bottom fall outside the planes; these spare
    # rows (as many as the footprint reaches, 16 at least) keep the addresses inside
    # memory (the host discards those rows' results)
    spare = max(16, fp.radius[0] + 2)
    src.decls.append(f".plane SPARE_BELOW, {spare}")
    src.input("SRC", bits=8)
    src.output("DST", bits=8)
    tmp = _Planes(src, "G")
    if op == "max":
        fp = fp.reflected()
    if fp.decomposition is not None:
        _grey_decomposed(src, fp.decomposition, op, tmp)
        if border:
            _neutral_border(src, op)
        return src
    terms = _run_terms(src, fp, op, tmp, border)
    src.plane("SPARE_ABOVE", bits=1)
    src.decls[-1] = f".plane SPARE_ABOVE, {spare}"
    acc = "DST"
    if accumulate:
        src.decls.append(f".input {acc}")
        rest = terms
    else:
        first, rest = terms[0], terms[1:]
        grey_copy(src, acc, first[0], first[1], first[2])
    for plane, dy, dx in rest:
        grey_pair(src, acc, plane, dy, dx, acc, 0, op)
    if border:
        _neutral_border(src, op)
    return src




def grey_programs(fp: Footprint, op: str, *, reserve: int = 0) -> list[Source]:
    """:func:`grey_program` of ``fp`` as one program, or, where that one would pass the
    assembler's token limit (``reserve`` tokens kept for a prologue in front of the
    first), as several over groups of the footprint's pixels (consecutive in raster
    order: bands of rows, a long row cut in pieces), every one after the first taking the
    running minimum (maximum) ``DST`` in: the union of the groups is the footprint, so
    the last one's ``DST`` is the whole result.

    Examples
    --------
    >>> rng = np.random.default_rng(3)
    >>> fp = Footprint(rng.random((15, 15)) < 0.5)
    >>> parts = grey_programs(fp, "min")
    >>> len(parts) > 1, all(count_tokens(p.text()) <= TOKEN_LIMIT for p in parts)
    (True, True)
    """
    whole = grey_program(fp, op)
    worst = worst_tokens([whole], reserve)
    if fp.decomposition is not None or worst <= TOKEN_LIMIT:
        return [whole]
    pixels = np.argwhere(fp.array)
    k = 1
    while worst > TOKEN_LIMIT:
        k = max(k + 1, -(-k * worst // TOKEN_LIMIT))
        if k > len(pixels):
            raise UserError(f"footprint {fp.name!r} needs programs of more than "
                            f"{TOKEN_LIMIT} assembler tokens even one pixel a program")
        parts = []
        for i, group in enumerate(np.array_split(pixels, k)):
            arr = np.zeros_like(fp.array)
            arr[group[:, 0], group[:, 1]] = True
            parts.append(grey_program(Footprint(arr, fp.name), op, accumulate=i > 0))
        worst = worst_tokens(parts, reserve)
    return parts
