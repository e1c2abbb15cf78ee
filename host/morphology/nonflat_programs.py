"""Array programs for grey morphology with a non-flat structure: per translate, the shifted
image plus a constant (bit-serial, in wider bit planes), then the running minimum / maximum.

The input plane ``SRC`` holds ``nk``-bit keys (non-negative integers the host derived from
the image's values); the accumulator ``DST`` and the candidate ``CAND`` have ``bits`` bits.
A term reads ``SRC`` shifted by (dy, dx) and adds a constant modulo ``2**bits``
(:class:`Term`); a *wrapping* term first adds a constant modulo ``2**nk`` (the image type's
own wrap-around) and then a second one. The first term is written into ``DST``; every
other one is compared with ``DST`` and selected (compare and select fused with the add:
the sum bit goes into ``A`` by ``fadd``, the comparison's borrow chain runs in ``D``).

Examples
--------
>>> src = nonflat_program([Term(0, 0, 1), Term(0, 1, 3)], nk=2, bits=3, op="max", rows_reach=0)
>>> src.cost[1] > 0
True
"""

from __future__ import annotations

from dataclasses import dataclass

from host.morphology.grey_programs import TT_GE, TT_SELECT, at_bit
from host.morphology.source import Source

#: assembly tokens a term costs per bit, at most (a bound to split long programs)
TOKENS_PER_BIT = 60
#: the token budget of one program's first estimate (the assembler takes 25 000; the
#: programs made are measured and split finer where the estimate was short)
TOKEN_BUDGET = 20_000

_NEIGHBOUR = {-1: "left", 1: "right"}


@dataclass(frozen=True)
class Term:
    """One translate: ``SRC(y + dy, x + dx) + add`` (mod ``2**bits``); with ``wrap`` not
    None, first ``(SRC + wrap) mod 2**nk``, then ``+ add``.

    Examples
    --------
    >>> Term(1, -1, 5).wrap is None
    True
    """

    dy: int
    dx: int
    add: int
    wrap: int | None = None


def shift_pass(src: Source, out: str, p: str, dx: int, bits: int) -> None:
    """out(y, x) = p(y, x + dx), abs(dx) = 1, ``bits`` bit planes: 2 * bits cycles + loop.

    Examples
    --------
    >>> s = Source("t"); _ = s.plane("P", bits=2); _ = s.plane("Q", bits=2)
    >>> shift_pass(s, "Q", "P", 1, 2); s.cost[1]
    5
    """
    body = []
    for j in range(bits):
        body += [f"ld   a, {at_bit(p, j)}", f"st   {at_bit(out, j)}, {_NEIGHBOUR[dx]}"]
    src.row_loop([body])


def _add_bits(plane: str, dy: int, nk: int, const: int, bits: int, out: str,
              compare: str | None) -> list[str]:
    """Row body: out = plane(y + dy) + const over ``bits`` bits (plane's bits above ``nk``
    read 0); with ``compare`` (the accumulator) also D = (out >= compare)."""
    body = ["ld   c, 0"] + (["ld   d, 1"] if compare else [])
    for j in range(bits):
        operand = at_bit(plane, j, dy) if j < nk else "0"
        body += [f"fadd {operand}, {(const >> j) & 1}", f"st   {at_bit(out, j)}, a"]
        if compare:
            body.append(f"lut  d, {TT_GE:#04x}, a, {at_bit(compare, j)}, d")
    return body


def term_pass(src: Source, term: Term, plane: str, nk: int, bits: int, op: str,
              first: bool) -> None:
    """One term: its candidate into CAND (or DST for the first), then DST = op(CAND, DST).

    Cycles a row: a wrapping term 1 + 2 nk more; then 1 + 2 bits (first) or
    2 + 3 bits + 3 bits (add, compare, select); plus the loop's one.

    Examples
    --------
    >>> s = Source("t"); _ = s.plane("SRC", bits=2); _ = s.plane("DST", bits=3)
    >>> _ = s.plane("CAND", bits=3)
    >>> term_pass(s, Term(0, 0, 1), "SRC", 2, 3, "min", True); s.cost[1]
    8
    """
    body: list[str] = []
    if term.wrap is not None:
        body += _add_bits(plane, term.dy, nk, term.wrap, nk, "CAND", None)
        plane, dy, width = "CAND", 0, nk
    else:
        dy, width = term.dy, nk
    if first:
        body += _add_bits(plane, dy, width, term.add, bits, "DST", None)
    else:
        body += _add_bits(plane, dy, width, term.add, bits, "CAND", "DST")
        for j in range(bits):
            body += [f"ld   a, {at_bit('CAND', j)}",
                     f"lut  b, {TT_SELECT[op]:#04x}, a, {at_bit('DST', j)}, d",
                     f"st   {at_bit('DST', j)}, b"]
    src.row_loop([body])


def chunks(terms: list[Term], nk: int, bits: int) -> list[list[Term]]:
    """The terms split into runs whose programs stay within :data:`TOKEN_BUDGET`.

    Examples
    --------
    >>> len(chunks([Term(0, 0, 0)] * 100, 8, 16))
    10
    """
    per = TOKENS_PER_BIT * (bits + nk) + 20
    size = max(1, (TOKEN_BUDGET - 40 * nk * 8) // per)
    return [terms[i:i + size] for i in range(0, len(terms), size)]


def nonflat_program(terms: list[Term], *, nk: int, bits: int, op: str,
                    rows_reach: int, first: bool = True) -> Source:
    """The program of a grey erosion ("min") / dilation ("max") by ``terms``.

    Parameters
    ----------
    terms : list of Term
        The translates; the first is written, the others compared and selected.
    nk : int
        Bits of the input keys (plane ``SRC``), at least 2.
    bits : int
        Bits of the candidates and the result (plane ``DST``), at least 2.
    op : "min" or "max"
    rows_reach : int
        The largest ``abs(dy)``: spare rows below and above the planes keep reads of the
        rows the host discards inside memory.
    first : bool
        Whether ``terms[0]`` starts the accumulator; else ``DST`` is an input too (the
        accumulator of an earlier run) and every term is compared with it.

    Returns
    -------
    Source
        The program; its ``cost`` is the closed-form cycle count.

    Examples
    --------
    >>> src = nonflat_program([Term(-1, 0, 0), Term(1, -2, 1)], nk=2, bits=2, op="min",
    ...                       rows_reach=1)
    >>> "SH_m2" in src.text()
    True
    """
    src = Source(f"grey {'erosion' if op == 'min' else 'dilation'} by a non-flat structure "
                 f"({len(terms)} translates, {nk}-bit keys, {bits}-bit sums)")
    src.decls.append(f".plane SPARE_BELOW, {rows_reach + 2}")
    src.input("SRC", bits=nk)
    planes = {0: "SRC"}
    for sign in (1, -1):
        reach = max([abs(t.dx) for t in terms if t.dx * sign > 0], default=0)
        for k in range(1, reach + 1):
            name = f"SH_{'p' if sign > 0 else 'm'}{k}"
            src.plane(name, bits=nk)
            shift_pass(src, name, planes[sign * (k - 1)], sign, nk)
            planes[sign * k] = name
    src.plane("CAND", bits=max(bits, nk))
    src.output("DST", bits=bits)
    if not first:
        src.decls.append(".input DST")
    for k, term in enumerate(terms):
        term_pass(src, term, planes[term.dx], nk, bits, op, first and k == 0)
    src.decls.append(f".plane SPARE_ABOVE, {rows_reach + 2}")
    return src
