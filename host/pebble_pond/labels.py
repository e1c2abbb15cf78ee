"""Pebble_Pond by order-K label propagation: the first K waves of every pixel, in one pass.

Instead of one wave plane per source (:mod:`host.pebble_pond.array`), every pixel keeps a
list of the first ``K`` waves to reach it, ordered by (arrival step, id), with the step each
arrived at: ``K * (W + S + 1)`` bits a pixel for ``W``-bit ids and ``S``-bit steps, whatever
the number of sources.  Step t rebuilds every list that is not full from the lists of step
t - 1 in the pixel's neighbourhood: the new arrivals are the waves in a neighbour's list that
are not in the pixel's own, taken in increasing id until the list is full.

This is exact for the *fixed* neighbourhoods (``chessboard``, ``city-block``): a wave r ahead
of s at a neighbour q (earlier, or as early with a lower id) is ahead of it at every pixel s
reaches from q, so a wave that belongs to a pixel's first K is in the first K of a
neighbour it comes through.  The octagonal schedules alternate two neighbourhoods and lose
this (docs/pebble_pond.md, "Scale"), so they are refused here.

From the lists the host reads off, exactly:

- VT(k) for every k <= K (the first k entries);
- the messages of every pair of order <= K - 3: the pair's meeting step t is the closed form
  (:func:`host.pebble_pond.meeting_step`), its #-wave field is the number of other waves in
  the list of the floor midpoint that arrived by step t - 1.  When that list holds K waves
  of step t - 1 or earlier, at least K - 2 of them are other waves, so the pair's order is
  above K - 3.

The array program is generated for each (K, W, S, metric) and assembled once (cached);
:func:`program_text` prints it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

import asm
from ais5000 import CLOCK_HZ, Machine, Program
from host.errors import UserError
from host.pebble_pond.array import MAX_HORIZON, PondResult
from host.pebble_pond.reference import (
    Message,
    arrival_order,
    as_points,
    meeting_step,
    theta_degrees,
)

#: Metrics the label program runs exactly (fixed neighbourhoods), with their neighbours
#: as (row offset, column offset), the pixel itself left out.
NEIGHBOURS = {
    "chessboard": [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)],
    "city-block": [(-1, 0), (0, -1), (0, 1), (1, 0)],
}
#: The truth table of ``alive and not (bit and z)`` as lut(bit, z, alive).
_KEEP = 0x2A


def _bits(v: int) -> int:
    return max(1, int(v).bit_length())


@dataclass(frozen=True)
class Layout:
    """Where everything lives in PE memory (bit addresses).

    Every list plane has ``rows + 4`` addresses: index 0 and ``rows + 1`` are zero guard rows,
    1..rows the image rows, ``rows + 2`` and ``rows + 3`` two row buffers (the old values of a
    row being rebuilt).  Then one-row scratch: the image-column mask, the step counter, the
    gathered neighbour candidates, their flags and the extracted minimum.
    """

    rows: int
    k: int
    w: int
    s: int
    metric: str

    @property
    def stride(self) -> int:
        return self.rows + 4

    def ident(self, slot: int, bit: int) -> int:
        """Bit ``bit`` of the id in list slot ``slot``: a slot's w id planes, its valid
        plane and its fresh plane (filled in the last step the row was rebuilt) are
        consecutive."""
        return (slot * (self.w + 2) + bit) * self.stride

    def valid(self, slot: int) -> int:
        return self.ident(slot, self.w)

    def fresh(self, slot: int) -> int:
        return self.ident(slot, self.w + 1)

    def step(self, slot: int, bit: int) -> int:
        return (self.k * (self.w + 2) + slot * self.s + bit) * self.stride

    @property
    def scratch(self) -> int:
        return self.k * (self.w + 2 + self.s) * self.stride

    @property
    def blocks(self) -> list[tuple[int, int]]:
        """The neighbours whose fresh entries are the candidates."""
        return NEIGHBOURS[self.metric]

    @property
    def candidates(self) -> int:
        return len(self.blocks) * self.k

    def named(self) -> dict[str, int]:
        """Scratch addresses: INIMG, TB (s rows), NEED, INS, MINB (w), CAND (the gathered
        candidates: w id bits and a valid bit each), AVAIL, ALIVE (a row per candidate)."""
        base = self.scratch
        out = {"INIMG": base, "TB": base + 1, "NEED": base + 1 + self.s,
               "INS": base + 2 + self.s, "MINB": base + 3 + self.s}
        out["CAND"] = out["MINB"] + self.w
        out["AVAIL"] = out["CAND"] + self.candidates * (self.w + 1)
        out["ALIVE"] = out["AVAIL"] + self.candidates
        out["END"] = out["ALIVE"] + self.candidates
        return out

    @property
    def mem_bits(self) -> int:
        return self.named()["END"]


class _Emitter:
    """The program text, one instruction a line; labels made unique by a counter."""

    def __init__(self, lay: Layout):
        self.lay = lay
        self.lines: list[str] = []
        self.sc = lay.named()

    def __call__(self, *lines: str) -> None:
        self.lines.extend(f"        {ln}" if not ln.endswith(":") else ln for ln in lines)



def _gather(e: _Emitter) -> None:
    """Copy the row's old lists to the free buffer (r3); gather the neighbours' lists
    (through a shift where they are left or right) into CAND, each entry's fresh bit as its
    flag; AVAIL = those flags; clear the row's fresh bits (they now mark this step's)."""
    lay, cand = e.lay, e.sc["CAND"]
    e(f"li   r3, {lay.rows + 2}", f"bne  r2, {lay.rows + 2}, buf_ok", f"li   r3, {lay.rows + 3}")
    e.lines.append("buf_ok:")
    for q in range(lay.k):
        for b in range(lay.w + 2):
            p = lay.ident(q, b)
            e(f"ld   a, [{p} + r1]", f"st   [{p} + r3], a")
    slot = (lay.w + 2) * lay.stride
    for nb, (dr, dc) in enumerate(lay.blocks):
        reg = {-1: "r2", 0: "r1", 1: "r4"}[dr]
        e(f"mov  r13, {reg}", f"li   r14, {nb * lay.k * (lay.w + 1)}", f"li   r12, {lay.k}")
        e.lines.append(f"gather_{nb}:")
        for b in [*range(lay.w), lay.w + 1]:      # the id bits, then the fresh bit
            dst = f"[{cand + min(b, lay.w)} + r14]"
            if dc == 0:
                e(f"ld   a, [{b * lay.stride} + r13]", f"st   {dst}, a")
            else:
                e(f"ld   a, [{b * lay.stride} + r13]", f"ld   b, {'left' if dc < 0 else 'right'}",
                  f"st   {dst}, b")
        e(f"addi r13, r13, {slot}", f"addi r14, r14, {lay.w + 1}", f"loop r12, gather_{nb}")
    for c in range(lay.candidates):
        e(f"ld   a, [{cand + c * (lay.w + 1) + lay.w}]", f"st   [{e.sc['AVAIL'] + c}], a")
    for q in range(lay.k):
        e(f"st   [{lay.fresh(q)} + r1], 0")


def _over_candidates(e: _Emitter, label: str, body) -> None:
    """Emit ``body(q)`` for the k slots of one block, looped over the blocks: r10 = the
    block's first candidate, r11 = its first CAND row."""
    lay = e.lay
    e("li   r10, 0", "li   r11, 0", f"li   r12, {len(lay.blocks)}")
    e.lines.append(f"{label}:")
    for q in range(lay.k):
        body(q)
    e(f"addi r10, r10, {lay.k}", f"addi r11, r11, {lay.k * (lay.w + 1)}", f"loop r12, {label}")


def _min_find(e: _Emitter) -> None:
    """ALIVE = the available candidates equal to the least available id; MINB = that id.

    Most significant bit first: z = some alive candidate has a 0 there; where z, the alive
    ones with a 1 drop out.  The next bit's z is summed while this bit's drop-outs are
    stored (registers d and c take turns)."""
    lay, alive, avail, cand = e.lay, e.sc["ALIVE"], e.sc["AVAIL"], e.sc["CAND"]
    top = lay.w - 1

    def bit_op(q: int, b: int) -> str:
        return f"[{cand + q * (lay.w + 1) + b} + r11]"

    e("ld   d, 0")
    _over_candidates(e, "mf_top", lambda q: e(
        f"ld   b, [{avail + q} + r10]", f"st   [{alive + q} + r10], b",
        f"andn b, b, {bit_op(q, top)}", "or   d, d, b"))
    z, nz = "d", "c"
    for bit in range(top, -1, -1):
        e(f"not  a, {z}", f"st   [{e.sc['MINB'] + bit}], a")
        if bit:
            e(f"ld   {nz}, 0")

        def body(q: int, bit=bit, z=z, nz=nz) -> None:
            e(f"ld   b, [{alive + q} + r10]", f"lut  b, {_KEEP:#x}, {bit_op(q, bit)}, {z}, b",
              f"st   [{alive + q} + r10], b")
            if bit:
                e(f"andn b, b, {bit_op(q, bit - 1)}", f"or   {nz}, {nz}, b")
        _over_candidates(e, f"mf_{bit}", body)
        z, nz = nz, z


def _insert(e: _Emitter) -> None:
    """INS = NEED and the least id is not the pixel's own; consume the extracted
    candidates; write the id and the step into the first free slot where INS."""
    lay, alive, avail = e.lay, e.sc["ALIVE"], e.sc["AVAIL"]
    e("ld   d, 0")
    for j in range(lay.k):              # d = the least id is in the row's old list
        e(f"ld   c, [{lay.valid(j)} + r3]")
        for b in range(lay.w):
            e(f"ld   b, [{e.sc['MINB'] + b}]", f"xnor b, b, [{lay.ident(j, b)} + r3]",
              "and  c, c, b")
        e("or   d, d, c")
    e(f"andn a, [{e.sc['NEED']}], d", f"st   [{e.sc['INS']}], a")
    _over_candidates(e, "consume", lambda q: e(
        f"ld   a, [{avail + q} + r10]", f"andn a, a, [{alive + q} + r10]",
        f"st   [{avail + q} + r10], a"))
    for slot in range(lay.k - 1, -1, -1):   # last slot first: one slot a pixel
        e(f"ld   a, [{e.sc['INS']}]", f"andn a, a, [{lay.valid(slot)} + r1]")
        if slot:
            e(f"and  a, a, [{lay.valid(slot - 1)} + r1]")
        e("ld   e, a")
        for b in range(lay.w):
            e(f"ld   b, [{e.sc['MINB'] + b}]", f"st   [{lay.ident(slot, b)} + r1], b")
        for b in range(lay.s):
            e(f"ld   b, [{e.sc['TB'] + b}]", f"st   [{lay.step(slot, b)} + r1], b")
        e(f"st   [{lay.valid(slot)} + r1], 1", f"st   [{lay.fresh(slot)} + r1], 1", "ld   e, 1")


def program_text(k: int, w: int, s: int, rows: int, metric: str) -> str:
    """The label-propagation program for lists of ``k`` entries of ``w``-bit ids and
    ``s``-bit steps on ``rows`` rows; it runs at most r6 steps (the host sets r6), and
    syncs after each.

    Registers: r1 the row (1..rows), r2 / r4 where the old rows above and below are (r2 a
    buffer when the row above was rebuilt), r3 the buffer of this row's old lists, r5 the
    step, r7 "a list changed in this step", r8 the extraction budget, r9 the rows left.
    """
    lay = Layout(rows, k, w, s, metric)
    e = _Emitter(lay)
    sc = e.sc
    e.lines += [f"; order-K label propagation: K={k} ids of {w} bits, steps of {s} bits, "
                f"{metric}, {rows} rows", "; generated by host.pebble_pond.labels; do not edit"]
    e("li   r5, 0")
    e.lines.append("step:")
    e("beq  r5, r6, done", "addi r5, r5, 1", "ld   c, 1")
    for b in range(s):
        e(f"fadd [{sc['TB'] + b}], 0", f"st   [{sc['TB'] + b}], a")
    e("li   r7, 0", "li   r1, 1", "li   r2, 0", "li   r4, 2", f"li   r9, {rows}")
    e.lines.append("row:")
    e(f"ld   a, [{lay.valid(k - 1)} + r1]", f"andn a, [{sc['INIMG']}], a", "gor",
      "bnf  skip")
    _gather(e)
    e(f"li   r8, {lay.candidates + 1}")
    e.lines.append("iter:")
    e(f"ld   a, [{sc['AVAIL']}]")
    for c in range(1, lay.candidates):
        e(f"or   a, a, [{sc['AVAIL'] + c}]")
    e(f"andn a, a, [{lay.valid(k - 1)} + r1]", f"and  a, a, [{sc['INIMG']}]",
      f"st   [{sc['NEED']}], a", "gor", "bnf  row_done")
    _min_find(e)
    _insert(e)
    e(f"ld   a, [{sc['INS']}]", "gor", "bnf  no_change", "li   r7, 1")
    e.lines.append("no_change:")
    e("loop r8, iter")
    e.lines.append("row_done:")
    e("mov  r2, r3", "b    row_next")
    e.lines.append("skip:")
    e("mov  r2, r1")
    e.lines.append("row_next:")
    e("addi r1, r1, 1", "addi r4, r4, 1", "loop r9, row", "sync", "bne  r7, 0, step")
    e.lines.append("done:")
    e("halt")
    return "\n".join(e.lines) + "\n"


@lru_cache(maxsize=16)
def _program(k: int, w: int, s: int, rows: int, metric: str) -> Program:
    return asm.assemble(program_text(k, w, s, rows, metric))


@dataclass
class LabelLists:
    """The lists the array left: ``ids[y, x, q]`` the q-th wave to reach (x, y) in (step,
    id) order and ``steps[y, x, q]`` the step it arrived at (-1 where a list is shorter),
    every wave that arrived by step ``last``."""

    ids: np.ndarray
    steps: np.ndarray
    last: int

    @property
    def k(self) -> int:
        return int(self.ids.shape[-1])

    def voronoi(self, k: int) -> np.ndarray:
        """VT(k) as :func:`host.pebble_pond.higher_order_voronoi` gives it (the first k
        waves, ascending ids, -1 padded), for k <= K."""
        if not 1 <= k <= self.k:
            raise UserError(f"these lists hold {self.k} waves a pixel: VT(k) for k = 1.."
                            f"{self.k}, not {k}")
        ids = self.ids[:, :, :k]
        big = np.iinfo(np.int64).max
        out = np.sort(np.where(ids < 0, big, ids), axis=-1)
        out[out == big] = -1
        return out


def check_metric(metric: str) -> None:
    """UserError unless the label program runs ``metric`` exactly."""
    if metric not in NEIGHBOURS:
        raise UserError(f"algorithm 'labels' runs the fixed neighbourhoods "
                        f"{', '.join(NEIGHBOURS)} exactly, not {metric!r}: with a schedule "
                        f"that alternates neighbourhoods a wave ahead at a neighbour can fall "
                        f"behind on ties, so a first-K list is not exact (use "
                        f"algorithm='planes')")


def plan(n: int, shape, *, max_order: int = 2, horizon: int | None = None,
         metric: str = "chessboard") -> tuple[Layout, int]:
    """The layout and the step limit of a run: lists of ``max_order + 3`` waves."""
    rows, cols = shape
    # every wave has reached every pixel by step rows + cols - 2 (the farthest offset)
    steps_max = rows + cols - 2 if horizon is None else max(0, int(horizon) - 1)
    return Layout(rows, int(max_order) + 3, _bits(max(n - 1, 1)), _bits(steps_max),
                  metric), steps_max


def memory_needed(n: int, shape, *, max_order: int = 2, horizon: int | None = None,
                  metric: str = "chessboard") -> int:
    """Bits of PE memory the label program needs (it grows as log2 n, not n).

    >>> memory_needed(1000, (1024, 1024))
    118764
    """
    return plan(n, shape, max_order=max_order, horizon=horizon, metric=metric)[0].mem_bits


def _load(m: Machine, lay: Layout, xy: np.ndarray, cols: int) -> None:
    rows = lay.rows
    ids = np.zeros((rows, cols), dtype=np.int64)
    valid = np.zeros((rows, cols), dtype=bool)
    ids[xy[:, 1], xy[:, 0]] = np.arange(len(xy))
    valid[xy[:, 1], xy[:, 0]] = True
    used = np.flatnonzero(valid.any(axis=1))        # rows with a source: 1 I/O cycle a plane
    for y in used:
        for b in range(lay.w):
            m.write_plane(lay.ident(0, b) + 1 + int(y), (((ids[y] >> b) & 1) > 0)[None, :])
        m.write_plane(lay.valid(0) + 1 + int(y), valid[y][None, :])
        m.write_plane(lay.fresh(0) + 1 + int(y), valid[y][None, :])
    m.write_plane(lay.named()["INIMG"], np.ones((1, cols), dtype=bool))


def _read(m: Machine, lay: Layout, cols: int, last: int) -> LabelLists:
    rows = lay.rows
    ids = np.full((rows, cols, lay.k), -1, dtype=np.int64)
    steps = np.full((rows, cols, lay.k), -1, dtype=np.int64)
    for q in range(lay.k):
        v = m.read_plane(lay.valid(q) + 1, rows, cols)
        i = m.read_planes(lay.ident(q, 0) + 1, lay.stride, rows, cols, lay.w).astype(np.int64)
        t = m.read_planes(lay.step(q, 0) + 1, lay.stride, rows, cols, lay.s).astype(np.int64)
        ids[:, :, q] = np.where(v, i, -1)
        steps[:, :, q] = np.where(v, t, -1)
    return LabelLists(ids, steps, last)


def propagate(xy: np.ndarray, shape, *, metric: str = "chessboard", max_order: int = 2,
              horizon: int | None = None, pes: int = 1024, mem_bits: int = 32768,
              max_cycles: int | None = None, progress=None) -> tuple[LabelLists, dict]:
    """Run the label program on sources ``xy`` (ids = row order of ``xy``); the lists and
    the run's statistics.  UserError when the lists do not fit in ``mem_bits``."""
    check_metric(metric)
    rows, cols = shape
    n = len(xy)
    lay, steps_max = plan(n, shape, max_order=max_order, horizon=horizon, metric=metric)
    if lay.mem_bits > mem_bits:
        raise UserError(f"algorithm 'labels': {n} sources on a {rows}x{cols} image need "
                        f"{lay.mem_bits} bits of PE memory ({lay.k} waves of {lay.w + lay.s + 2}"
                        f" bits a pixel) but a PE has {mem_bits}: give mem_bits={lay.mem_bits}"
                        f" (--mem-bits {lay.mem_bits}) or more")
    prog = _program(lay.k, lay.w, lay.s, rows, metric)
    try:
        m = Machine(pes=pes, mem_bits=mem_bits)
        m.load(prog)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    _load(m, lay, xy, cols)
    m.set_register(6, steps_max)
    wall, syncs = 0.0, 0
    while True:
        st = m.run(max_cycles)
        wall += st.wall_s
        if st.stop == "halt":
            break
        syncs += 1
        if progress is not None:
            progress(f"labels: step {m.get_register(5)}, {m.cycles:,} cycles")
    last = int(m.get_register(5))
    lists = _read(m, lay, cols, last)
    stats = {"cycles": int(m.cycles), "instructions": int(m.instructions),
             "io_cycles": int(m.io_cycles), "syncs": syncs, "steps": last, "wall_s": wall,
             "hw_s": m.cycles / CLOCK_HZ, "io_hw_s": m.io_cycles / CLOCK_HZ,
             "program_words": len(prog), "mem_bits_used": lay.mem_bits, "sources": n,
             "list_length": lay.k, "id_bits": lay.w, "step_bits": lay.s}
    return lists, stats


def _candidate_pairs(xy: np.ndarray, lists: LabelLists, metric: str,
                     horizon: int | None) -> tuple[np.ndarray, np.ndarray]:
    """The pairs that can have an order below K - 2: all of them, or (when every list is
    full) those meeting by the latest step a list was filled at + 1."""
    n = len(xy)
    full = bool((lists.steps[:, :, -1] >= 0).all())
    reach = None if not full else int(lists.steps[:, :, -1].max()) + 1
    if horizon is not None:
        reach = int(horizon) if reach is None else min(reach, int(horizon))
    if reach is None or n < 2:
        ii, jj = np.triu_indices(n, k=1)
        return ii, jj
    from scipy.spatial import cKDTree

    pairs = cKDTree(xy).query_pairs(r=2 * reach, p=np.inf if metric == "chessboard" else 1,
                                    output_type="ndarray")
    if not len(pairs):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    pairs = np.sort(pairs, axis=1)
    return pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)


def messages(xy: np.ndarray, lists: LabelLists, metric: str, max_order: int,
             horizon: int | None = None) -> list[Message]:
    """The messages of every pair of order <= ``max_order`` (<= K - 3) from the lists, in
    arrival order: t by the closed form, #-wave counted in the midpoint's list."""
    if max_order > lists.k - 3:
        raise UserError(f"lists of {lists.k} waves give the pairs of order <= {lists.k - 3}, "
                        f"not {max_order}")
    ii, jj = _candidate_pairs(xy, lists, metric, horizon)
    dx, dy = xy[jj, 0] - xy[ii, 0], xy[jj, 1] - xy[ii, 1]
    t = np.asarray(meeting_step(dx, dy, metric), dtype=np.int64)
    keep = np.ones(len(t), bool) if horizon is None else t <= int(horizon)
    ii, jj, dx, dy, t = ii[keep], jj[keep], dx[keep], dy[keep], t[keep]
    mx, my = (xy[ii, 0] + xy[jj, 0]) // 2, (xy[ii, 1] + xy[jj, 1]) // 2
    ids, steps = lists.ids[my, mx], lists.steps[my, mx]           # (pairs, K)
    early = (steps >= 0) & (steps <= (t - 1)[:, None])
    own = early & ((ids == ii[:, None]) | (ids == jj[:, None]))
    waves = early.sum(axis=1) - own.sum(axis=1)
    sel = np.flatnonzero(waves <= max_order)
    out = [Message(int(t[p]), int(ii[p]), int(jj[p]), int(mx[p]), int(my[p]), int(waves[p]),
                   theta_degrees(int(dx[p]), int(dy[p]))) for p in sel]
    return arrival_order(out)


def takes_labels(points, shape, metric, algorithm, max_order, horizon, mem_bits,
                 planes_only) -> bool:
    """Whether :func:`host.pebble_pond.run` takes the label algorithm: when asked for
    (UserError with options it does not have), or with ``algorithm="auto"`` when
    ``max_order`` is given, the metric is chessboard or city-block, neither frames nor
    arrival nor multipass is asked for and the lists fit in ``mem_bits``."""
    if algorithm == "labels":
        check_metric(metric)
        if planes_only:
            raise UserError("algorithm 'labels' gives the messages and the lists, not frames, "
                            "arrival or multipass runs (those are algorithm 'planes')")
        return True
    if algorithm != "auto" or max_order is None or metric not in NEIGHBOURS or \
            planes_only:
        return False
    xy, dims = as_points(points, shape)
    return memory_needed(len(xy), dims, max_order=max_order, horizon=horizon,
                                metric=metric) <= mem_bits


def run_labels(points, shape, metric, max_order, horizon, pes, mem_bits, max_cycles,
               progress) -> PondResult:
    """:func:`host.pebble_pond.run` by label propagation: the messages of every pair of
    order <= ``max_order``, exactly those of the planes algorithm, and ``.labels``, the
    first ``max_order + 3`` waves of every pixel (VT(k) for k <= max_order + 3)."""
    xy, (rows, cols) = as_points(points, shape)
    if cols > pes:
        raise UserError(f"the image is {cols} columns wide but the array has {pes} PEs "
                        f"(one PE per column)")
    if horizon is not None and not 1 <= int(horizon) <= MAX_HORIZON:
        raise UserError(f"the horizon must be 1..{MAX_HORIZON} steps, not {horizon}")
    lists, stats = propagate(xy, (rows, cols), metric=metric, max_order=max_order,
                             horizon=horizon, pes=pes, mem_bits=mem_bits,
                             max_cycles=max_cycles, progress=progress)
    msgs = messages(xy, lists, metric, max_order, horizon)
    stats.update(algorithm="labels", max_order=int(max_order), passes=1, pes=pes)
    return PondResult(msgs, xy, (rows, cols), metric, stats, labels=lists)
