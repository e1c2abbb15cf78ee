"""Pebble_Pond on the emulated AIS-5000: ``programs/pebble_pond.asm`` and its host side.

The host validates the sources, writes one pixel per source wave plane and the packed
tables (row my and column mx of every pair, row y of every source, a bit per pair still to
meet), runs the program, and at every ``sync`` of a meeting reads the controller registers:
the two plane bases (the ids i, j), the step t and the waves count.  The message fields x,
y and theta are arithmetic on the two sources' coordinates; t and waves come from the array.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

import asm
import programs
from ais5000 import CLOCK_HZ, Machine, Program
from host.errors import UserError
from host.morphology import stacks
from host.pebble_pond.reference import (
    Message,
    arrival_order,
    as_points,
    check_metric,
    theta_degrees,
)
from host.pebble_pond.schedules import (
    ELEMENT_CODES,
    FINE_METRICS,
    MARGIN,
    PATTERNS,
    fine_shape,
    lattice_of,
)

#: The METRIC parameter of the program for each schedule.
METRIC_CODES = {"octagonal": 0, "octagonal-cross-first": 1, "chessboard": 2, "city-block": 3,
                "octagonal-2of5": 4, "octagonal-5of12": 4}  # 4: the pattern table PAT
#: The program's label-address limit (16-bit branch targets) is far away: the program is
#: fixed, about 300 words, whatever the number of sources.
PROGRAM = "pebble_pond"
#: The largest horizon: the program compares the step with it as a 24-bit immediate.
MAX_HORIZON = 1 << 22


def _pattern(metric: str) -> tuple[str, int, int]:
    """(schedule, METRIC code, SEG) of a schedule the program runs on its lattice: the
    report's four by their codes, any other periodic schedule by its pattern table (SEG 1
    when it has segment elements); UserError for a name that is neither."""
    if metric in METRIC_CODES:
        return metric, METRIC_CODES[metric], 0
    if metric not in PATTERNS:
        check_metric(metric)
        raise UserError(f"the metric {metric!r} spreads on a finer lattice: run() scales it")
    return metric, 4, int(any(e not in ("square", "cross") for e in PATTERNS[metric]))


def _on_lattice(metric: str, shape) -> tuple[str, tuple[int, int]]:
    """A fine-lattice metric's schedule and the shape of its lattice (with the margin);
    any other metric and shape unchanged."""
    base, scale = lattice_of(metric)
    if scale == 1:
        return metric, tuple(shape)
    return base, fine_shape(shape, scale, MARGIN)


def _bits(v: int) -> int:
    return max(1, int(v).bit_length())


def _layout(n: int, shape, entries: int | None = None) -> dict:
    rows, cols = shape
    npairs = n * (n - 1) // 2
    table = npairs if entries is None else entries
    return {"ROWS": rows, "COLS": cols, "NSRC": max(n, 1), "NPAIRS": npairs,
            "MYBITS": _bits(rows - 1), "MXBITS": _bits(cols - 1),
            "PROWS": max(1, -(-table // cols)), "SROWS": max(1, -(-max(n, 1) // cols))}


def _tbits(shape) -> int:
    return _bits(shape[0] + shape[1])


def memory_needed(n: int, shape, *, entries: int | None = None,
                  metric: str = "octagonal") -> int:
    """Bits of PE memory the program needs for ``n`` sources on a ``shape`` image.

    With ``entries``, for a count-only pass of a multi-pass run probing that many midpoints;
    ``metric`` for the rows of its pattern table.

    >>> memory_needed(3, (16, 16))
    100
    """
    metric, shape = _on_lattice(metric, shape)
    seg = _pattern(metric)[2]
    p = _layout(n, shape, entries)
    waves = p["NSRC"] * (p["ROWS"] + 1 + seg) - 1 + 2 + 3 * seg
    tables = (p["COLS"] + 2) + (p["PROWS"] + 2) + (p["PROWS"] * p["MYBITS"] + 2) + \
        (p["PROWS"] * p["MXBITS"] + 2) + (p["SROWS"] * p["MYBITS"] + 2)
    pt = p["PROWS"] * _tbits(shape) if entries is not None else 1
    return waves + tables + pt + 2 + p["SROWS"] + 2 + _pattern_rows(metric, p["COLS"]) + 2


def _pattern_rows(metric: str, cols: int) -> int:
    _, code, seg = _pattern(metric)
    if code != 4:
        return 1
    return -(-len(PATTERNS[metric]) // cols) * (4 if seg else 1)


def max_sources(shape, mem_bits: int = 32768, *, metric: str = "octagonal") -> int:
    """The most sources whose waves fit in ``mem_bits`` bits of PE memory on ``shape``
    in one pass (``run(..., multipass=True)`` handles more).

    >>> max_sources((512, 512))
    62
    """
    lo, hi = 0, mem_bits
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if memory_needed(mid, shape, metric=metric) <= mem_bits:
            lo = mid
        else:
            hi = mid - 1
    return lo


@lru_cache(maxsize=64)
def _assemble(params: tuple) -> Program:
    ref = programs.path(PROGRAM)
    assert ref is not None, PROGRAM
    return asm.assemble(ref.read_text(encoding="utf-8"), params=dict(params), path=str(ref))


def program_for(n: int, shape, *, metric: str = "octagonal", horizon: int | None = None,
                step_sync: bool = False, run_out: bool = False, entries: int | None = None,
                cross: int = 0, count: bool = True) -> Program:
    """The assembled program for ``n`` sources on ``shape`` (cached by its parameters).

    ``entries``: a count-only pass with tables for that many midpoints (MODE 1); ``cross``
    = c > 0: test only the pairs of a source below c with one from c on (the pair tables
    hold those, i-major); ``count=False``: meetings report t only.  The number of meetings
    (or midpoints) to wait for is not a parameter: the host puts it in r13 before the run.

    >>> program_for(3, (16, 16), metric="octagonal-2of5").params["PLEN"]
    5
    """
    metric, shape = _on_lattice(metric, shape)
    p = _layout(n, shape, entries if entries is not None else
                (cross * (n - cross) if cross else None))
    p["CROSS"] = int(cross)
    p["NOCOUNT"] = int(not count)
    metric, p["METRIC"], seg = _pattern(metric)
    if p["METRIC"] == 4:
        p["PLEN"] = len(PATTERNS[metric])
        p["PATROWS"] = -(-p["PLEN"] // p["COLS"])
        if seg:
            p.update(SEG=1, PATBITS=4)
    p["HORIZON"] = -1 if horizon is None else int(horizon)
    p["STEPSYNC"] = int(step_sync)
    p["RUNOUT"] = int(run_out and horizon is not None)
    if entries is not None:
        p.update(MODE=1, TBITS=_tbits(shape))
    return _assemble(tuple(sorted(p.items())))


@dataclass
class PondResult:
    """What :func:`run` gives back.

    Attributes
    ----------
    messages : list of Message, in order of arrival, from the array.
    points : (n, 2) int array of the sources in line-scan order (row k is id k).
    shape : (rows, cols).
    stats : cycles (compute), instructions, io_cycles, syncs, steps (the last step run),
        wall_s (emulator wall time of the runs), hw_s (cycles at 10 MHz), io_hw_s, passes
        (and for a multi-pass run groups and group_size), sources, pairs, mem_bits_used.
    frames : with ``frames=True``, a (steps, n, rows, cols) bool array of the waves read
        from the array: frame t holds the waves of step t (frame 0 the sources), up to the
        step before the last (the last step only tests pairs, it does not dilate).
    arrival : with ``arrival=True``, the (n, rows, cols) int32 arrival array read off the
        same wave planes step by step without keeping them (see
        :func:`host.pebble_pond.arrival_from_frames`; ``stats["frames"]`` is the cut).
    """

    messages: list[Message]
    points: np.ndarray
    shape: tuple[int, int]
    metric: str
    stats: dict
    frames: np.ndarray | None = field(default=None, repr=False)
    arrival: np.ndarray | None = field(default=None, repr=False)
    labels: Any = field(default=None, repr=False)    # labels.LabelLists (algorithm "labels")


def run(points, shape=None, *, metric: str = "octagonal", horizon: int | None = None,
        pes: int = 1024, mem_bits: int = 32768, frames: bool = False,
        max_cycles: int | None = None, multipass: bool = False,
        progress=None, arrival: bool = False, max_order: int | None = None,
        algorithm: str = "auto") -> PondResult:
    """Compute the Pebble_Pond messages on the emulated AIS-5000.

    Parameters
    ----------
    points : array_like
        (n, 2) integer (x, y) sources, or a binary image; a stack of images: a PondResult
        list, packed across the PEs where it can be (``packing.run_stack``).
    shape : (rows, cols)
        The image shape (optional for an image).
    metric : str
        One of ``METRICS``; ``"octagonal"`` (square first) by default.
    horizon : int, optional
        The last step to run; default: until every pair has met.
    pes, mem_bits : int
        The machine: PEs (one per image column) and bits of memory per PE.
    frames : bool
        Also read every wave plane after every step through the host port (I/O cycles;
        for pictures); with a horizon the waves spread up to it.
    max_cycles : int, optional
        Cycle budget of each run between two host handshakes.
    multipass : bool
        When the sources do not fit in PE memory at once, split them into groups and run
        several passes (meetings of two groups at a time, then count-only passes for the
        waves field).  Without it, too many sources is a UserError.
    progress : callable, optional
        Called with a one-line string before each pass (labels: after each step).
    arrival : bool
        Read the wave planes after every step like ``frames`` but keep only the step at
        which each wave first covers each pixel (``.arrival``, 4 bytes a pixel per source
        instead of one a step).
    max_order : int, optional
        Only the messages of pairs of order <= max_order (GG(max_order)); default: all.
    algorithm : str
        ``"planes"``: a wave plane per source, every message; ``"labels"``: order-K label
        propagation in one pass (:func:`host.pebble_pond.labels.run_labels`: pairs of order
        <= ``max_order``, default 2; chessboard and city-block; ``.labels``);
        ``"auto"`` (default) takes labels where they run and fit, else planes.

    Returns
    -------
    PondResult
        ``.messages`` equal :func:`host.pebble_pond.reference_messages` field by field.

    Raises
    ------
    UserError
        For bad points (see :func:`as_points`), an image wider than the array, or more
        sources than PE memory holds in one pass without ``multipass`` (the message says
        how many fit).

    Examples
    --------
    >>> r = run([(5, 5), (9, 5), (8, 4)], (16, 16), pes=16)
    >>> [(m.t, m.i, m.j, m.waves, m.theta) for m in r.messages]
    [(1, 0, 2, 0, 45), (2, 0, 1, 0, 108), (2, 1, 2, 1, 90)]
    """
    if stacks.is_image_stack(points):      # packed across the PEs where run_many can
        options = {k: v for k, v in locals().items() if k != "points"}
        from host.pebble_pond.packing import run_stack

        stacked: Any = run_stack(points, options)     # a list, one PondResult an image
        return stacked
    _check_options(metric, algorithm, max_order)
    from host.pebble_pond import labels
    if labels.takes_labels(points, shape, metric, algorithm, max_order, horizon, mem_bits,
                           frames or arrival or multipass):
        return labels.run_labels(points, shape, metric, 2 if max_order is None else max_order,
                                 horizon, pes, mem_bits, max_cycles, progress)
    out = (_run_fine if metric in FINE_METRICS else _run_planes)(
        points, shape, metric, horizon, pes, mem_bits, frames, max_cycles, multipass,
        progress, arrival)
    return _up_to_order(out, max_order)


def _up_to_order(out: PondResult, max_order: int | None) -> PondResult:
    """A planes run's messages of pairs of order <= max_order (all without one)."""
    if max_order is not None:
        out.messages = [m for m in out.messages if m.waves <= max_order]
        out.stats["max_order"] = int(max_order)
    out.stats["algorithm"] = "planes"
    return out


def _check_options(metric: str, algorithm: str, max_order: int | None) -> None:
    """UserError for a metric, algorithm or max_order that :func:`run` does not take."""
    check_metric(metric)
    if algorithm not in ("auto", "planes", "labels"):
        raise UserError(f"unknown algorithm {algorithm!r}; choose auto, planes or labels")
    if max_order is not None and max_order < 0:
        raise UserError(f"max_order must be 0 or more, not {max_order}")


def _run_planes(points, shape, metric, horizon, pes, mem_bits, frames, max_cycles,
                multipass, progress, arrival, view=None) -> PondResult:
    """``view``: (function, shape) applied to every frame as it is read (a fine lattice's
    frames kept at the image's pixels only)."""
    xy, (rows, cols) = as_points(points, shape)
    n = len(xy)
    if cols > pes:
        raise UserError(f"the image is {cols} columns wide but the array has {pes} PEs "
                        f"(one PE per column)")
    if horizon is not None and not 1 <= int(horizon) <= MAX_HORIZON:
        raise UserError(f"the horizon must be 1..{MAX_HORIZON} steps (a {rows}x{cols} image is "
                        f"covered by step {rows + cols}), not {horizon}")
    need = memory_needed(n, (rows, cols), metric=metric)
    if need <= mem_bits:
        ps = _Pass(xy, (rows, cols), metric, pes, mem_bits, max_cycles)
        acc = _Arrival(n, (rows, cols) if view is None else view[1]) if arrival else None
        if acc is not None:
            ps.on_frame = acc.add
        if view is not None:
            keep, cut = ps.on_frame, view[0]
            ps.on_frame = lambda waves: keep(cut(waves))
        events = ps.meetings(horizon=horizon, frames=frames or arrival)
        messages = [_message(xy, t, i, j, w) for t, i, j, w in events]
        stats = ps.stats(passes=1, mem_bits_used=need, sources=n,
                         pairs=n * (n - 1) // 2, pes=pes)
        out = PondResult(arrival_order(messages), xy, (rows, cols), metric, stats)
        if frames and acc is None:
            out.frames = np.stack(ps.frames) if ps.frames else None
        if acc is not None:
            out.arrival = acc.done()
            out.stats["frames"] = acc.steps
        return out
    fit = max_sources((rows, cols), mem_bits, metric=metric)
    if multipass and (frames or arrival):
        raise UserError(f"{n} sources on a {rows}x{cols} image need {need} bits of PE memory "
                        f"(at most {fit} fit in one pass): frames are only read from a "
                        f"single-pass run")
    if not multipass:
        raise UserError(f"{n} sources on a {rows}x{cols} image need {need} bits of PE memory "
                        f"but a PE has {mem_bits}: at most {fit} sources fit in one pass "
                        f"(one wave plane of {rows + 1} bits each); multipass=True "
                        f"(--multipass) splits them into groups")
    from host.pebble_pond.multipass import run_multipass

    return run_multipass(xy, (rows, cols), metric, horizon, pes, mem_bits, max_cycles, fit,
                         progress or (lambda line: None))


def _run_fine(points, shape, metric, horizon, pes, mem_bits, frames, max_cycles,
              multipass, progress, arrival) -> PondResult:
    """A fine-lattice metric: the sources at ``scale * (x, y)`` plus the margin, the waves
    of its segment schedule on that lattice, the messages back on the image (frames and
    arrival read at the image's pixels)."""
    xy, (rows, cols) = as_points(points, shape)
    base, scale = lattice_of(metric)
    fine = _on_lattice(metric, (rows, cols))[1]
    if fine[1] > pes:
        raise UserError(f"metric {metric} spreads the waves on a lattice {scale} times finer "
                        f"than the image's: a {rows}x{cols} image takes {fine[1]} PEs ({scale} "
                        f"a column and a margin of {MARGIN} on each side) but the array has "
                        f"{pes}")
    ys = slice(MARGIN, MARGIN + scale * rows, scale)
    xs = slice(MARGIN, MARGIN + scale * cols, scale)
    out = _run_planes(xy * scale + MARGIN, fine, base, horizon, pes, mem_bits, frames,
                      max_cycles, multipass, progress, arrival,
                      view=(lambda w: np.ascontiguousarray(w[..., ys, xs]), (rows, cols)))
    out.messages = [_message(xy, m.t, m.i, m.j, m.waves) for m in out.messages]
    out.points, out.shape, out.metric = xy, (rows, cols), metric
    out.stats["lattice"] = {"scale": scale, "margin": MARGIN, "shape": list(fine)}
    return out


def _message(xy, t, i, j, waves) -> Message:
    dx = int(xy[j, 0] - xy[i, 0])
    dy = int(xy[j, 1] - xy[i, 1])
    return Message(int(t), int(i), int(j), int(xy[i, 0] + xy[j, 0]) // 2,
                   int(xy[i, 1] + xy[j, 1]) // 2, int(waves), theta_degrees(dx, dy))


class _Pass:
    """One load-and-run of the program on a subset of the sources (ids local to it)."""

    def __init__(self, xy, shape, metric, pes, mem_bits, max_cycles):
        self.xy, self.shape, self.metric = xy, shape, metric
        self.pes, self.mem_bits, self.max_cycles = pes, mem_bits, max_cycles
        self.cycles = self.io_cycles = self.instructions = self.syncs = self.steps = 0
        self.wall = 0.0
        self.frames: list[np.ndarray] = []
        self.on_frame = self.frames.append

    def _load(self, prog: Program, entries_xy=None):
        rows, cols = self.shape
        xy = self.xy
        n = len(xy)
        self.prog = prog
        self.stride = rows + 1 + prog.params.get("SEG", 0)
        self.waves0 = prog.planes["WAVES"].address
        try:
            m = Machine(pes=self.pes, mem_bits=self.mem_bits)
            m.load(prog)
        except ValueError as exc:  # a machine size out of range
            raise UserError(str(exc)) from None
        for k, (x, y) in enumerate(xy):  # one pixel per wave plane: one I/O cycle each
            row = np.zeros((1, cols), dtype=bool)
            row[0, x] = True
            m.write_plane(self.waves0 + k * self.stride + int(y), row)
        if prog.params["METRIC"] == 4:  # the element code of each step of the period
            _write_packed(m, prog.planes["PAT"].address,
                          [ELEMENT_CODES[e] for e in PATTERNS[self.metric]],
                          prog.params["PATBITS"], prog.params["PATROWS"], cols)
        _write_packed(m, prog.planes["SRCY"].address, xy[:, 1] if n else np.zeros(1, np.int64),
                      prog.params["MYBITS"], prog.params["SROWS"], cols)
        self.machine = m
        return m

    def _run(self):
        st = self.machine.run(self.max_cycles)
        self.wall += st.wall_s
        return st.stop

    def _finish(self):
        m = self.machine
        self.cycles += m.cycles
        self.io_cycles += m.io_cycles
        self.instructions += m.instructions
        self.steps = max(self.steps, m.get_register(12))

    def meetings(self, *, horizon=None, frames=False, active=None, cross: int = 0,
                 count: bool = True):
        """Run MODE 0; returns (t, i, j, waves over this pass's sources) per meeting.

        ``cross`` = c > 0 tests only the pairs (i < c <= j); ``active`` then has one entry
        per such pair (i-major), else one per pair i < j.  Without ``count`` the waves
        field is not counted (None) and the host freezes every wave whose active pairs
        have all met (its dilation is skipped from then on).
        """
        rows, cols = self.shape
        xy = self.xy
        n = len(xy)
        ii, jj = _pairs(n, cross)
        act = np.ones(len(ii), dtype=np.int64) if active is None else \
            np.asarray(active, dtype=np.int64)
        prog = program_for(n, self.shape, metric=self.metric, horizon=horizon,
                           step_sync=frames, run_out=frames, cross=cross, count=count)
        m = self._load(prog)
        m.set_register(13, int(act.sum()))  # meetings to wait for
        pr = prog.params["PROWS"]
        _write_packed(m, prog.planes["ACTIVE"].address, act, 1, pr, cols)
        _write_packed(m, prog.planes["PMY"].address, (xy[ii, 1] + xy[jj, 1]) // 2,
                      prog.params["MYBITS"], pr, cols)
        _write_packed(m, prog.planes["PMX"].address, (xy[ii, 0] + xy[jj, 0]) // 2,
                      prog.params["MXBITS"], pr, cols)
        if frames:
            self.on_frame(_read_waves(m, self.waves0, self.stride, n, rows, cols))
        events = []
        remaining = np.bincount(np.concatenate([ii[act > 0], jj[act > 0]]), minlength=n)
        frozen = np.zeros(prog.params["SROWS"] * cols, dtype=np.int64)
        while self._run() != "halt":
            self.syncs += 1
            if _is_step_sync(prog, m.pc):
                self.on_frame(_read_waves(m, self.waves0, self.stride, n, rows, cols))
                continue
            i = (m.get_register(5) - self.waves0) // self.stride
            j = (m.get_register(6) - self.waves0) // self.stride
            events.append((m.get_register(12), i, j, m.get_register(9) if count else None))
            if not count:
                for k in (i, j):
                    remaining[k] -= 1
                    if remaining[k] == 0:  # no pair of k is left: freeze its wave
                        frozen[k] = 1
                        row = k // cols
                        m.write_plane(prog.planes["FROZEN"].address + row,
                                      frozen[row * cols:(row + 1) * cols][None, :] > 0)
        self._finish()
        return events

    def counts(self, t, my, mx, exclude=None):
        """Run MODE 1: for each entry, how many of this pass's waves cover (mx, my) at
        step t - 1.  Entries must be sorted by t.  ``exclude[e]``: local ids whose waves do
        not count for entry e (the pair's own sources); the host reads their pixel through
        the port at the entry's sync and takes them off."""
        cols = self.shape[1]
        prog = program_for(len(self.xy), self.shape, metric=self.metric, entries=len(t))
        m = self._load(prog)
        m.set_register(13, len(t))  # midpoints to probe
        pr = prog.params["PROWS"]
        _write_packed(m, prog.planes["PT"].address, t, prog.params["TBITS"], pr, cols)
        _write_packed(m, prog.planes["PMY"].address, my, prog.params["MYBITS"], pr, cols)
        _write_packed(m, prog.planes["PMX"].address, mx, prog.params["MXBITS"], pr, cols)
        out = []
        while self._run() != "halt":
            self.syncs += 1
            e = len(out)
            w = m.get_register(9)
            for k in (exclude[e] if exclude is not None else ()):
                row = m.read_plane(self.waves0 + k * self.stride + int(my[e]), 1, cols)
                w -= int(row[0, int(mx[e])])
            out.append(w)
        self._finish()
        if len(out) != len(t):
            raise RuntimeError(f"count pass reported {len(out)} of {len(t)} midpoints")
        return out

    def stats(self, **extra) -> dict:
        d = {"cycles": int(self.cycles), "instructions": int(self.instructions),
             "io_cycles": int(self.io_cycles), "syncs": self.syncs, "steps": int(self.steps),
             "wall_s": self.wall, "hw_s": self.cycles / CLOCK_HZ,
             "io_hw_s": self.io_cycles / CLOCK_HZ, "program_words": len(self.prog)}
        d.update(extra)
        return d


class _Arrival:
    """Accumulates the arrival array from the wave planes of consecutive steps."""

    NEVER = np.iinfo(np.int32).max

    def __init__(self, n: int, shape) -> None:
        self.a = np.full((n, *shape), self.NEVER, dtype=np.int32)
        self.steps = 0

    def add(self, waves: np.ndarray) -> None:
        self.a[waves & (self.a == self.NEVER)] = self.steps
        self.steps += 1

    def done(self) -> np.ndarray:
        self.a[self.a == self.NEVER] = self.steps
        return self.a


def _pairs(n: int, cross: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The pairs a pass tests, in the program's order: all i < j, or (i < c <= j) i-major."""
    if cross:
        ii, jj = np.meshgrid(np.arange(cross), np.arange(cross, n), indexing="ij")
        return ii.ravel(), jj.ravel()
    return np.triu_indices(n, k=1)


def _is_step_sync(prog: Program, pc: int) -> bool:
    """True when the machine stopped at the per-step sync (not at a meeting's)."""
    return prog.labels.get("step_sync_done") == pc


def _write_packed(machine: Machine, address: int, values, bits: int, prows: int,
                  cols: int) -> None:
    """Write a packed table: bit b of entry p in PE p % cols of row
    address + b*prows + p // cols."""
    values = np.asarray(values, dtype=np.int64)
    padded = np.zeros(prows * cols, dtype=np.int64)
    padded[:len(values)] = values
    grid = padded.reshape(prows, cols)
    for b in range(bits):
        machine.write_plane(address + b * prows, ((grid >> b) & 1).astype(bool))


def _read_waves(machine: Machine, waves0: int, stride: int, n: int, rows: int,
                cols: int) -> np.ndarray:
    return np.stack([machine.read_plane(waves0 + k * stride, rows, cols) for k in range(n)]) \
        if n else np.zeros((0, rows, cols), dtype=bool)
