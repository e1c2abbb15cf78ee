"""Pebble_Pond on the emulated AIS-5000: ``programs/pebble_pond.asm`` and its host side.

The host validates the sources, writes one pixel per source wave plane and the packed
tables (row my and column mx of every pair, row y of every source, a bit per pair still to
meet), runs the program, and at every ``sync`` of a meeting reads the controller registers:
the two plane bases (the ids i, j), the step t and the waves count.  The message fields x,
y and theta are arithmetic on the two sources' coordinates; t and waves come from the array.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

import asm
import programs
from ais5000 import CLOCK_HZ, Machine, Program

from ..errors import UserError
from .reference import Message, arrival_order, as_points, check_metric, theta_degrees

#: The METRIC parameter of the program for each schedule.
METRIC_CODES = {"octagonal": 0, "octagonal-cross-first": 1, "chessboard": 2, "city-block": 3}
#: The program's label-address limit (16-bit branch targets) is far away: the program is
#: fixed, about 300 words, whatever the number of sources.
PROGRAM = "pebble_pond"


def _bits(v: int) -> int:
    return max(1, int(v).bit_length())


def _layout(n: int, shape) -> dict:
    rows, cols = shape
    npairs = n * (n - 1) // 2
    return {"ROWS": rows, "COLS": cols, "NSRC": max(n, 1), "NPAIRS": npairs,
            "MYBITS": _bits(rows - 1), "MXBITS": _bits(cols - 1),
            "PROWS": max(1, -(-npairs // cols)), "SROWS": max(1, -(-max(n, 1) // cols))}


def memory_needed(n: int, shape) -> int:
    """Bits of PE memory the program needs for ``n`` sources on a ``shape`` image."""
    p = _layout(n, shape)
    waves = p["NSRC"] * (p["ROWS"] + 1) - 1 + 2
    tables = (p["COLS"] + 2) + (p["PROWS"] + 2) + (p["PROWS"] * p["MYBITS"] + 2) + \
        (p["PROWS"] * p["MXBITS"] + 2) + (p["SROWS"] * p["MYBITS"] + 2)
    return waves + tables


def max_sources(shape, mem_bits: int = 32768) -> int:
    """The most sources whose waves fit in ``mem_bits`` bits of PE memory on ``shape``."""
    lo, hi = 0, mem_bits
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if memory_needed(mid, shape) <= mem_bits:
            lo = mid
        else:
            hi = mid - 1
    return lo


@lru_cache(maxsize=64)
def _assemble(params: tuple) -> Program:
    ref = programs.path(PROGRAM)
    return asm.assemble(ref.read_text(encoding="utf-8"), params=dict(params), path=str(ref))


def program_for(n: int, shape, *, metric: str = "octagonal", horizon: int | None = None,
                step_sync: bool = False, run_out: bool = False) -> Program:
    """The assembled program for ``n`` sources on ``shape`` (cached by its parameters)."""
    p = _layout(n, shape)
    p["METRIC"] = METRIC_CODES[check_metric(metric)]
    p["HORIZON"] = -1 if horizon is None else int(horizon)
    p["STEPSYNC"] = int(step_sync)
    p["RUNOUT"] = int(run_out and horizon is not None)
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
        wall_s (emulator wall time of the runs), hw_s (cycles at 10 MHz), io_hw_s.
    frames : with ``frames=True``, a (steps, n, rows, cols) bool array of the waves read
        from the array: frame t holds the waves of step t (frame 0 the sources), up to the
        step before the last (the last step only tests pairs, it does not dilate).
    """

    messages: list[Message]
    points: np.ndarray
    shape: tuple[int, int]
    metric: str
    stats: dict
    frames: np.ndarray | None = field(default=None, repr=False)


def run(points, shape=None, *, metric: str = "octagonal", horizon: int | None = None,
        pes: int = 1024, mem_bits: int = 32768, frames: bool = False,
        max_cycles: int | None = None) -> PondResult:
    """Compute the Pebble_Pond messages on the emulated AIS-5000.

    Parameters
    ----------
    points : array_like
        (n, 2) integer (x, y) sources, or a binary image.
    shape : (rows, cols)
        The image shape (optional for an image).
    metric : str
        ``"octagonal"`` (square first, default), ``"octagonal-cross-first"``,
        ``"chessboard"`` or ``"city-block"``.
    horizon : int, optional
        The last step to run; default: until every pair has met.
    pes, mem_bits : int
        The machine: PEs (one per image column) and bits of memory per PE.
    frames : bool
        Also read every wave plane after every step through the host port (costs I/O
        cycles; for pictures).  With a horizon, the waves then spread up to the horizon
        even after every pair has met.
    max_cycles : int, optional
        Cycle budget of each run between two host handshakes.

    Returns
    -------
    PondResult
        ``.messages`` equal :func:`host.pebble_pond.reference_messages` field by field.

    Raises
    ------
    UserError
        For bad points (see :func:`as_points`), an image wider than the array, or more
        sources than PE memory holds (the message says how many fit).

    Examples
    --------
    >>> r = run([(5, 5), (9, 5), (8, 4)], (16, 16), pes=16)
    >>> [(m.t, m.i, m.j, m.waves, m.theta) for m in r.messages]
    [(1, 0, 2, 0, 45), (2, 0, 1, 0, 108), (2, 1, 2, 1, 90)]
    """
    check_metric(metric)
    xy, (rows, cols) = as_points(points, shape)
    n = len(xy)
    if cols > pes:
        raise UserError(f"the image is {cols} columns wide but the array has {pes} PEs "
                        f"(one PE per column)")
    if horizon is not None and int(horizon) < 1:
        raise UserError(f"the horizon must be at least 1 step, not {horizon}")
    need = memory_needed(n, (rows, cols))
    if need > mem_bits:
        raise UserError(f"{n} sources on a {rows}x{cols} image need {need} bits of PE memory "
                        f"but a PE has {mem_bits}: at most {max_sources((rows, cols), mem_bits)}"
                        f" sources fit (one wave plane of {rows + 1} bits each)")
    prog = program_for(n, (rows, cols), metric=metric, horizon=horizon, step_sync=frames,
                       run_out=frames)
    lay = _layout(n, (rows, cols))
    stride = rows + 1
    planes = prog.planes
    waves0 = planes["WAVES"].address
    machine = Machine(pes=pes, mem_bits=mem_bits)
    machine.load(prog)

    # the sources: one pixel in each wave plane (one I/O cycle each)
    for k, (x, y) in enumerate(xy):
        row = np.zeros((1, cols), dtype=bool)
        row[0, x] = True
        machine.write_plane(waves0 + k * stride + int(y), row)
    ii, jj = np.triu_indices(n, k=1)
    my = (xy[ii, 1] + xy[jj, 1]) // 2
    mx = (xy[ii, 0] + xy[jj, 0]) // 2
    _write_packed(machine, planes["ACTIVE"].address, np.ones(len(ii), dtype=np.int64), 1,
                  lay["PROWS"], cols)
    _write_packed(machine, planes["PMY"].address, my, lay["MYBITS"], lay["PROWS"], cols)
    _write_packed(machine, planes["PMX"].address, mx, lay["MXBITS"], lay["PROWS"], cols)
    _write_packed(machine, planes["SRCY"].address, xy[:, 1] if n else np.zeros(1, np.int64),
                  lay["MYBITS"], lay["SROWS"], cols)

    messages: list[Message] = []
    frame_list = []
    if frames:
        frame_list.append(_read_waves(machine, waves0, stride, n, rows, cols))
    syncs = 0
    wall = 0.0
    while True:
        st = machine.run(max_cycles)
        wall += st.wall_s
        if st.stop == "halt":
            break
        syncs += 1
        if _is_step_sync(prog, machine.pc):
            frame_list.append(_read_waves(machine, waves0, stride, n, rows, cols))
            continue
        i = (machine.get_register(5) - waves0) // stride
        j = (machine.get_register(6) - waves0) // stride
        t = machine.get_register(12)
        dx = int(xy[j, 0] - xy[i, 0])
        dy = int(xy[j, 1] - xy[i, 1])
        messages.append(Message(t, i, j, int(xy[i, 0] + xy[j, 0]) // 2,
                                int(xy[i, 1] + xy[j, 1]) // 2, machine.get_register(9),
                                theta_degrees(dx, dy)))
    cycles = machine.cycles
    stats = {"cycles": int(cycles), "instructions": int(machine.instructions),
             "io_cycles": int(machine.io_cycles), "syncs": syncs,
             "steps": int(machine.get_register(12)), "wall_s": wall,
             "hw_s": cycles / CLOCK_HZ, "io_hw_s": machine.io_cycles / CLOCK_HZ,
             "sources": n, "pairs": len(ii), "pes": pes, "mem_bits_used": need,
             "program_words": len(prog)}
    out = PondResult(arrival_order(messages), xy, (rows, cols), metric, stats)
    if frames:
        out.frames = np.stack(frame_list) if frame_list else None
    return out


def _is_step_sync(prog: Program, pc: int) -> bool:
    """True when the machine stopped at the per-step sync (not at a meeting's)."""
    return prog.labels.get("step_sync_done") == pc


def _write_packed(machine: Machine, address: int, values, bits: int, prows: int,
                  cols: int) -> None:
    """Write a packed table: bit b of entry p in PE p % cols of row address + b*prows + p // cols."""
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
