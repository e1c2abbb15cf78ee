"""Binary array programs: erosion, dilation, opening, closing, hit-or-miss, reconstruction,
distance transforms (the generators behind :mod:`host.morphology.operations`)."""

from __future__ import annotations

import numpy as np

from asm.source_text import count_tokens  # noqa: F401 - the examples use it
from host.errors import UserError
from host.morphology.footprints import Footprint
from host.morphology.source import (
    TOKEN_LIMIT,
    TT_AND3,
    TT_MUX,
    TT_OR3,
    Source,
    at,
    copy_pass,
    worst_tokens,
)


# --- binary 3x3 steps -------------------------------------------------------------------
def _tt(op: str) -> int:
    return TT_AND3 if op == "and" else TT_OR3


def step(src: Source, kind: str, inp: str, out: str, op: str, border: int = 0) -> None:
    """One pass: ``out`` = the erosion (op "and") or dilation (op "or") of ``inp`` by a
    centrally symmetric 3x3 step of :data:`footprints.STEPS`. ``border`` is the value of
    the guard rows (and of the edge value, which the caller sets)."""
    tt = _tt(op)
    if kind == "square3":
        # H(y) = row y's left op centre op right; out(y) = H(y-1) op H(y) op H(y+1);
        # B, C, D hold three H rows and rotate roles.  5 cycles a row.
        regs = ["b", "c", "d"]
        rots = []
        for k in range(3):
            x, y, z = regs[k % 3], regs[(k + 1) % 3], regs[(k + 2) % 3]
            rots.append([f"ld   a, {at(inp, -1)}",
                         f"lut  {z}, {tt:#04x}, left, a, right",
                         f"lut  a, {tt:#04x}, {x}, {y}, {z}",
                         f"st   {at(out)}, a"])
        src.row_loop(rots, prologue=(f"ld   b, {border}", f"ld   a, [{inp} + ROWS - 1]",
                                     f"lut  c, {tt:#04x}, left, a, right"))
    elif kind == "cross3":
        # out(y) = H(y) op S(y-1) op S(y+1); A holds S(y) when a row starts.  5 a row.
        src.row_loop([[f"lut  b, {tt:#04x}, left, a, right",
                       f"ld   a, {at(inp, -1)}",
                       f"lut  b, {tt:#04x}, b, a, {at(inp, 1)}",
                       f"st   {at(out)}, b"]],
                     prologue=(f"ld   a, [{inp} + ROWS - 1]",))
    elif kind == "hline3":
        src.row_loop([[f"ld   a, {at(inp)}",
                       f"lut  a, {tt:#04x}, left, a, right",
                       f"st   {at(out)}, a"]])
    elif kind == "vline3":
        # B, C, D hold S(y+1), S(y), S(y-1) and rotate.  4 cycles a row.
        regs = ["b", "c", "d"]
        rots = []
        for k in range(3):
            x, y, z = regs[k % 3], regs[(k + 1) % 3], regs[(k + 2) % 3]
            rots.append([f"ld   {z}, {at(inp, -1)}",
                         f"lut  a, {tt:#04x}, {x}, {y}, {z}",
                         f"st   {at(out)}, a"])
        src.row_loop(rots, prologue=(f"ld   b, {border}", f"ld   c, [{inp} + ROWS - 1]"))
    elif kind in ("diag3", "antidiag3"):
        # diag3: S(y-1, x+1), S(y, x), S(y+1, x-1); antidiag3 mirrors the columns.  6 a row.
        up, down = ("right", "left") if kind == "diag3" else ("left", "right")
        src.row_loop([[f"ld   a, {at(inp, -1)}",
                       f"ld   b, {up}",
                       f"ld   a, {at(inp, 1)}",
                       f"lut  b, {tt:#04x}, b, {down}, {at(inp)}",
                       f"st   {at(out)}, b"]])
    else:
        raise ValueError(f"unknown step {kind!r}")


def combine_pass(src: Source, planes: list[tuple[str, bool]], out: str, op: str) -> None:
    """out = op over planes (each possibly complemented): 1 cycle per plane + 2 a row."""
    (first, neg), rest = planes[0], planes[1:]
    body = [f"{'not' if neg else 'ld '}  a, {at(first)}"]
    for p, n in rest:
        fn = {("and", False): "and", ("and", True): "andn",
              ("or", False): "or", ("or", True): "orn"}[(op, n)]
        body.append(f"{fn:4s} a, a, {at(p)}")
    body.append(f"st   {at(out)}, a")
    src.row_loop([body])


# --- what lies outside the image --------------------------------------------------------
def enable(src: Source, which: str) -> None:
    """Set the write enable E: "all" PEs, the image's columns ("valid", from the one-row
    input VALID) or the columns beyond the image ("outside"). Emits nothing when E
    already is so."""
    if src.state.get("E") == which:
        return
    src.emit({"all": "ld   e, 1", "valid": "ld   e, [VALID]",
              "outside": "not  e, [VALID]"}[which])
    src.state["E"] = which


def set_edge(src: Source, value: int) -> None:
    """Set the value the end PEs read through ``left`` / ``right``."""
    if src.state.get("edge") != value:
        src.emit(f"edge {value}")
        src.state["edge"] = value


def set_guard(src: Source, plane: str, value: int) -> None:
    """Make the guard rows (and the margin rows) of ``plane`` hold ``value`` on every PE."""
    key = ("guard", plane)
    if src.state.get(key, 0) == value:
        return
    enable(src, "all")
    m = src.margins.get(plane, 0)
    src.emit(*[f"st   [{plane} - {k}], {value}" for k in range(1, m + 2)],
             *[f"st   [{plane} + ROWS + {k}], {value}" for k in range(m + 1)])
    src.state[key] = value


def set_columns(src: Source, plane: str, value: int) -> None:
    """Make the columns of ``plane`` beyond the image hold ``value`` (2 cycles a row)."""
    key = ("cols", plane)
    if src.state.get(key, 0) == value:
        return
    enable(src, "outside")
    src.row_loop([[f"st   {at(plane)}, {value}"]])
    src.state[key] = value


def prepare(src: Source, plane: str, border: int, *, columns: bool) -> None:
    """Make everything of ``plane`` outside the image read ``border``: the guard and margin
    rows and, with ``columns``, the PEs beyond the image (an intermediate plane computed on
    every PE holds there the exact values of the image extended by the border instead)."""
    set_guard(src, plane, border)
    if columns:
        set_columns(src, plane, border)


def runs_of(offsets) -> list[tuple[int, int, int]]:
    """The offsets as maximal horizontal runs ``(dy, a, b)``: dx = a..b in row dy."""
    rows: dict[int, set[int]] = {}
    for dy, dx in offsets:
        rows.setdefault(int(dy), set()).add(int(dx))
    out = []
    for dy in sorted(rows):
        xs = sorted(rows[dy])
        a = prev = xs[0]
        for x in xs[1:]:
            if x != prev + 1:
                out.append((dy, a, prev))
                a = x
            prev = x
        out.append((dy, a, prev))
    return out


def _window_code(op: str, a: int, b: int, source: str, j: int) -> list[str]:
    """Instructions leaving in A the op over dx = a..b of the input row, from ``source``
    (the operand of the input row, j = 0, or of the centred window H_j).

    Every neighbour read is exact at the ends of the machine as well as inside it: a window
    containing dx = 0 only ever grows (what the end PE misses through ``edge`` is already in
    its own value, or is the border value), and a window beyond dx = 0 is shifted and grown
    only away from the centre (what lies past the end of the machine is all border).
    """
    code = [f"ld   a, {source}"]
    if a <= 0 <= b:
        lo, hi = -j, j
    elif a > 0:
        code += ["ld   a, right"] * a
        lo = hi = a
    else:
        code += ["ld   a, left"] * -b
        lo = hi = b
    code += [f"{op:4s} a, a, left"] * (lo - a)
    code += [f"{op:4s} a, a, right"] * (b - hi)
    return code


def translates(src: Source, inp: str, out: str, offsets: list[tuple[int, int]], op: str,
               tmp_prefix: str, border: int = 0) -> None:
    """out(p) = op over d in offsets of inp(p + d), the image extended by ``border``.

    The offsets are split into maximal horizontal runs dx = a..b per row dy. Pass 1 computes
    on every PE, row by row, one plane per distinct window: the centred windows H_w (op over
    2w + 1 neighbours) with one lut per w, the others grown from the largest centred window
    inside them (or shifted from the input row when they do not contain dx = 0); pass 2
    folds, for every run, its window's plane at row y + dy (one instruction a run). Planes
    read more than one row away get margins holding the border value.
    """
    runs = runs_of(offsets)
    ry = max(abs(dy) for dy, _, _ in runs)
    margin = ry if ry > 1 else 0
    tt = _tt(op)
    windows = sorted({(a, b) for _, a, b in runs})
    centred = {b for a, b in windows if a == -b}
    sources = {min(-a, b) for a, b in windows if a != -b and a <= 0 <= b}
    level: dict[int, str] = {}
    plane_of: dict[tuple[int, int], str] = {}

    def new_plane(name: str) -> str:
        p = src.plane(f"{tmp_prefix}_{name}", margin=margin)
        set_guard(src, p, border)
        return p

    need = centred | sources
    if margin and 0 in need:
        level[0] = new_plane("H0")
    for w in sorted(need - {0}):
        level[w] = new_plane(f"H{w}")
    for a, b in windows:
        if a == -b:
            plane_of[(a, b)] = level.get(b, inp)
        else:
            plane_of[(a, b)] = new_plane(f"W{a}_{b}".replace("-", "m"))
    body = [f"ld   a, {at(inp)}"]
    if 0 in level:
        body.append(f"st   {at(level[0])}, a")
    for w in range(1, max(need | {0}) + 1):
        body.append(f"lut  a, {tt:#04x}, left, a, right")
        if w in level:
            body.append(f"st   {at(level[w])}, a")
    for a, b in windows:
        if a == -b:
            continue
        j = min(-a, b) if a <= 0 <= b else 0
        body += _window_code(op, a, b, at(level.get(j, inp)) if j else at(inp), j)
        body.append(f"st   {at(plane_of[(a, b)])}, a")
    if len(body) > 1:
        enable(src, "all")
        src.row_loop([body])
    fold = []
    for k, (dy, a, b) in enumerate(runs):
        value = at(plane_of[(a, b)], dy)
        fold.append(f"ld   b, {value}" if k == 0 else f"{op:4s} b, b, {value}")
    fold.append(f"st   {at(out)}, b")
    enable(src, "valid")
    src.row_loop([fold])


def valid_columns(src: Source) -> None:
    """Declare the one-row input VALID (1 in the image's columns): stores of a result
    plane are enabled there only, so its PEs beyond the image keep their border value."""
    src.decls += [".plane VALID, 1", ".input VALID"]


# --- whole operations ---------------------------------------------------------------------
def stage(src: Source, inp: str, out: str, op: str, offsets, decomposition, border: int,
          prefix: str) -> None:
    """out = op over the offsets of inp (the image extended by ``border``), written in the
    image's columns only; intermediate planes are computed on every PE.

    ``offsets`` are (dy, dx) with out(p) = op over d of inp(p + d); ``decomposition`` (or
    None) is a list of terms of centred 3x3 steps whose union of Minkowski sums is the
    offsets (then they run as steps, 4 to 6 cycles a row each).
    """
    set_edge(src, border)
    prepare(src, inp, border, columns=True)
    if decomposition is None:
        translates(src, inp, out, list(offsets), op, prefix, border)
        return
    results = []
    for t, term in enumerate(decomposition):
        target = out if len(decomposition) == 1 else src.plane(f"{prefix}_T{t}")
        cur = inp
        if not term:
            enable(src, "valid" if target == out else "all")
            copy_pass(src, inp, target)
        for k, kind in enumerate(term):
            last = k == len(term) - 1
            nxt = target if last else src.plane(f"{prefix}_S{t}_{k % 2}")
            if nxt != out:
                set_guard(src, nxt, border)
            enable(src, "valid" if nxt == out else "all")
            step(src, kind, cur, nxt, op, border)
            cur = nxt
        results.append((target, False))
    if len(decomposition) > 1:
        enable(src, "valid")
        combine_pass(src, results, out, op)


def footprint_offsets(fp: Footprint, op: str) -> list[tuple[int, int]]:
    """The offsets d of out(p) = op over d of in(p + d): the footprint's offsets for
    erosion ("and"), the reflected ones for dilation ("or")."""
    sign = 1 if op == "and" else -1
    return [(sign * dy, sign * dx) for dy, dx in fp.offsets()]


def _fp_stage(src: Source, fp: Footprint, inp: str, out: str, op: str, prefix: str,
              border: int = 0) -> None:
    stage(src, inp, out, op, footprint_offsets(fp, op), fp.decomposition, border, prefix)


def binary_program(operation: str, fp: Footprint, miss: Footprint | None = None) -> Source:
    """The program of a binary operation: erode, dilate, opening, closing, hit_or_miss,
    with SciPy's default border (the image extended by 0).

    Input plane SRC, output plane DST.

    Examples
    --------
    >>> from host.morphology.footprints import as_footprint
    >>> src = binary_program("dilate", as_footprint([[1, 1, 1, 0, 0]]))
    >>> src.cost[1]
    9
    """
    src = Source(f"{operation} by {fp.name} ({fp.array.shape[0]}x{fp.array.shape[1]})")
    src.input("SRC")
    src.output("DST")
    valid_columns(src)
    if operation == "erode":
        _fp_stage(src, fp, "SRC", "DST", "and", "E")
    elif operation == "dilate":
        _fp_stage(src, fp, "SRC", "DST", "or", "D")
    elif operation == "opening":
        mid = src.plane("MID")
        _fp_stage(src, fp, "SRC", mid, "and", "E")
        _fp_stage(src, fp, mid, "DST", "or", "D")
    elif operation == "closing":
        mid = src.plane("MID")
        _fp_stage(src, fp, "SRC", mid, "or", "D")
        _fp_stage(src, fp, mid, "DST", "and", "E")
    elif operation == "hit_or_miss":
        # scipy: erosion of X by hit (border 0) and of not X by miss with the outside clear
        # in X, i.e. not (dilation of X by the reflected miss, border 0)
        if miss is None or not miss.array.any():
            _fp_stage(src, fp, "SRC", "DST", "and", "E")
        else:
            hit = src.plane("HIT")
            _fp_stage(src, fp, "SRC", hit, "and", "E")
            grown = src.plane("MISS")
            _fp_stage(src, miss.reflected(), "SRC", grown, "or", "D")
            enable(src, "valid")
            combine_pass(src, [(hit, False), (grown, True)], "DST", "and")
    else:
        raise ValueError(operation)
    return src


def reconstruct_program(connectivity: str = "square3") -> Source:
    """Binary reconstruction by dilation of MARKER under MASK, iterated until a pass adds
    nothing (the global OR of the pass's growth is 0). Output DST.

    The first pass goes MARKER -> DST; the others update DST in place, alternately upwards
    and downwards, so growth runs the length of the image in one pass along the scan (and
    one column a pass sideways, by the neighbour links). A pass: 3 reads for the vertical
    OR, the horizontal OR on the neighbour links, AND with the mask, growth = new and not
    old, OR into D, store: 8 cycles, plus the row loop (1 cycle upwards, where ``loop``
    indexes; 2 downwards: ``addi`` and ``blt``), plus 4 cycles of test a pass.
    """
    src = Source(f"reconstruction by dilation ({connectivity})")
    src.input("MARKER")
    src.input("MASK")
    src.output("DST")
    done = "recon_done"

    def body(old: str, new: str) -> list[str]:
        if connectivity == "square3":
            b = [f"ld   a, {at(old, -1)}", f"or   a, a, {at(old)}", f"or   a, a, {at(old, 1)}",
                 f"lut  a, {TT_OR3:#04x}, left, a, right"]
        else:
            b = [f"ld   a, {at(old)}", f"lut  a, {TT_OR3:#04x}, left, a, right",
                 f"or   a, a, {at(old, -1)}", f"or   a, a, {at(old, 1)}"]
        return [*b, f"and  a, a, {at('MASK')}", f"andn b, a, {at(old)}", "or   d, d, b",
                f"st   {at(new)}, a"]

    def test() -> None:
        src.emit("ld   a, d", "gor", f"bnf  {done}")

    src.row_loop([body("MARKER", "DST")], prologue=("ld   d, 0",))
    test()
    top = src.label("recon_top")
    down = src.label("recon_down")
    src.code.append(f"{top}:")
    # downwards (y increasing), in place
    src.emit("ld   d, 0", "li   r1, 1")
    src.code.append(f"{down}:")
    src.code += [f"        {ln}" for ln in body("DST", "DST")]
    src.code += ["        addi r1, r1, 1", f"        blt  r1, ROWS + 1, {down}"]
    test()
    # upwards, in place
    src.row_loop([body("DST", "DST")], prologue=("ld   d, 0",))
    test()
    src.emit(f"b    {top}")
    src.code.append(f"{done}:")
    return src


def distance_program(steps: list[str], bits: int) -> Source:
    """Distance to the nearest 0 pixel by successive erosions with border value 1.

    DIST (``bits`` planes) counts, bit-serially, how many of X, e(X), e(e(X)), ... hold each
    pixel; ``steps`` is the cycle of 3x3 erosion steps (["square3"] chessboard, ["cross3"]
    taxicab, ["square3", "cross3"] octagonal). The host supplies X padded with 1 on the
    columns beyond the image and VALID marking the image's columns; the program sets the
    edge value and the guard rows to 1. Stops when the eroded set is empty (global OR).

    After k counts no pixel exceeds k, so the counter uses only bit_length(k + 1) bit
    planes: the program runs one block of steps per counter width (r5 = counts so far).
    A step costs the erosion (5 cycles a row) and the count (3 + 2 per counter bit a row).
    """
    src = Source(f"distance transform, steps {'/'.join(steps)}, {bits}-bit counter")
    src.input("SRC")
    src.output("DIST", bits=bits)
    src.plane("WORK")
    src.plane("WORK2")
    src.decls += [".plane VALID, 1", ".input VALID"]
    done = "dist_done"
    src.emit("edge 1")
    for p in ("SRC", "WORK", "WORK2"):
        src.emit(f"st   [{p} - 1], 1", f"st   [{p} + ROWS], 1")

    def count(plane: str, width: int) -> None:
        # B = VALID: the padding beyond the image (1, never eroded) is not counted
        body = [f"and  c, b, {at(plane)}", "or   d, d, c"]
        for j in range(width):
            body += [f"fadd [DIST + {j}*(ROWS+2) - 1 + r1], 0",
                     f"st   [DIST + {j}*(ROWS+2) - 1 + r1], a"]
        src.row_loop([body], prologue=("ld   d, 0", "ld   b, [VALID]"))
        src.emit("ld   a, d", "gor", f"bnf  {done}", "addi r5, r5, 1")

    period = len(steps) if len(steps) % 2 == 0 else 2 * len(steps)
    seq = [steps[k % len(steps)] for k in range(period)]
    assert period == 2
    src.emit("li   r5, 0")
    count("SRC", 1)
    step(src, seq[0], "SRC", "WORK", "and", border=1)
    count("WORK", min(2, bits))
    # pairs of steps WORK -> WORK2 -> WORK keep the phase of the step sequence
    for width in range(2, bits + 1):
        top = src.label(f"dist_{width}bit")
        nxt = f"dist_after_{width}bit"
        src.code.append(f"{top}:")
        if width < bits:
            src.emit(f"bge  r5, {(1 << width) - 2}, {nxt}")
        step(src, seq[1], "WORK", "WORK2", "and", border=1)
        count("WORK2", width)
        step(src, seq[0], "WORK2", "WORK", "and", border=1)
        count("WORK", width)
        src.emit(f"b    {top}")
        src.code.append(f"{nxt}:")
    src.code.append(f"{done}:")
    return src




def offsets_program(op: str, offsets: tuple, border: int = 0, *, masked: bool = False,
                    miss: tuple | None = None, acc: bool = False) -> Source:
    """One step of SciPy's binary morphology on the array: DST = op ("and" erosion, "or"
    dilation) over the offsets d of SRC(p + d), the image extended by ``border``.

    With ``masked`` the one-plane input MASK selects the pixels that change: DST = MASK ?
    result : SRC (one more pass, 4 cycles a row). With ``miss`` (offsets, op "and") it is
    SciPy's hit-or-miss: DST = the erosion by the offsets (border 0) and not the OR over
    the miss offsets (the outside counts as clear). With ``acc`` the one-plane input ACC
    (op over other offsets, from an earlier program) joins the result before the mask or
    the miss: one step by many offsets as several programs (:func:`offsets_programs`).

    Examples
    --------
    >>> src = offsets_program("and", ((0, -1), (0, 0), (0, 1)), border=1)
    >>> src.cost[1]
    9
    """
    src = Source(f"{'erosion' if op == 'and' else 'dilation'} by {len(offsets)} offsets, "
                 f"border {border}{', masked' if masked else ''}"
                 f"{', hit-or-miss' if miss else ''}")
    src.input("SRC")
    src.output("DST")
    valid_columns(src)
    target = src.plane("T") if (masked or miss or acc) else "DST"
    stage(src, "SRC", target, op, offsets, None, border, "X")
    if acc:
        src.input("ACC")
        joined = src.plane("T2") if (masked or miss) else "DST"
        enable(src, "valid")
        combine_pass(src, [(target, False), ("ACC", False)], joined, op)
        target = joined
    if miss:
        grown = src.plane("MISS")
        stage(src, "SRC", grown, "or", miss, None, 0, "M")
        enable(src, "valid")
        combine_pass(src, [(target, False), (grown, True)], "DST", "and")
    elif masked:
        src.input("MASK")
        enable(src, "valid")
        src.row_loop([[f"ld   b, {at(target)}", f"ld   c, {at('SRC')}",
                       f"lut  a, {TT_MUX:#04x}, {at('MASK')}, b, c", f"st   {at('DST')}, a"]])
    return src


def offsets_programs(op: str, offsets: tuple, border: int = 0, *, masked: bool = False,
                     miss: tuple | None = None) -> list[Source]:
    """:func:`offsets_program` as one program, or, where that would pass the assembler's
    token limit, as several over groups of the offsets: each after the first takes the
    one before's ``DST`` as ``ACC`` (op is associative), the mask and the miss only in
    the last.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> offs = tuple((int(y), int(x)) for y, x in np.argwhere(rng.random((63, 63)) < 0.5) - 31)
    >>> parts = offsets_programs("or", offs)
    >>> len(parts) > 1, all(count_tokens(p.text()) <= TOKEN_LIMIT for p in parts)
    (True, True)
    """
    whole = offsets_program(op, offsets, border, masked=masked, miss=miss)
    worst = worst_tokens([whole])
    k = 1
    while worst > TOKEN_LIMIT:
        k = max(k + 1, -(-k * worst // TOKEN_LIMIT))
        if k > len(offsets):
            raise UserError(f"a structure of {len(offsets)} offsets needs programs of more "
                            f"than {TOKEN_LIMIT} assembler tokens even one offset a program")
        groups = [tuple((int(a), int(b)) for a, b in g)
                  for g in np.array_split(np.array(offsets), k)]
        parts = [offsets_program(op, g, border,
                                 masked=masked and i == k - 1,
                                 miss=miss if i == k - 1 else None, acc=i > 0)
                 for i, g in enumerate(groups)]
        worst = worst_tokens(parts)
        if worst <= TOKEN_LIMIT:
            return parts
    return [whole]
