"""Running array programs on the emulated machine from NumPy arrays."""

from __future__ import annotations

import os
import sys
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ais5000 import CLOCK_HZ, DEFAULT_MAX_CYCLES, Machine, MachineFault, Program, isa
from ais5000.errors import pc_text
from host.errors import UserError, raise_if_interrupted
from host.program_files import (
    MAX_PROGRAM_BYTES,
    SHAPE_PARAMS,
    include_kwargs,
    is_object_text,
    load_program,
    object_from_text,
    read_program_text,
)

__all__ = ["MAX_CYCLES_LIMIT", "MAX_PROGRAM_BYTES", "SHAPE_PARAMS", "TRACED_DEFAULT_MAX_CYCLES",
           "Result", "check_max_cycles", "format_stats", "include_kwargs", "is_object_text",
           "load_program", "object_from_text", "profile_by_line", "read_program_text",
           "run_program"]


@dataclass
class Result:
    """What a run gives back.

    Attributes
    ----------
    outputs : ``.output`` plane name -> array (bool for 1-bit planes, uint8 for 8-bit).
    stats : ``cycles`` (compute cycles), ``instructions``, ``io_cycles`` (host-port cycles),
        ``wall_s`` (emulator wall time), ``hw_s`` (compute cycles at 10 MHz), ``io_hw_s``,
        ``syncs`` (host handshakes), ``executor``.
    program : the assembled :class:`ais5000.Program`.
    machine : the machine after the run (for inspection).
    profile : with ``profile=True``, cycles spent at each instruction (else None).
    """

    outputs: dict[str, np.ndarray]
    stats: dict
    program: Program
    machine: Machine = field(repr=False)
    profile: np.ndarray | None = field(default=None, repr=False)


#: Largest cycle budget a run may be given (1e12 cycles = 27.8 hours at 10 MHz).
MAX_CYCLES_LIMIT = 10**12
#: Default cycle budget of a run with a trace or a profile (the traced executor runs
#: about a million cycles a second and writes a line per instruction).
TRACED_DEFAULT_MAX_CYCLES = 10_000_000
#: The machine runs in slices, so that Ctrl-C (which Python delivers between slices) stops a
#: fast run within a fraction of a second: the first slice is :data:`SLICE_CYCLES` cycles,
#: then each slice is sized from the last one's speed to take about :data:`SLICE_SECONDS`
#: (between :data:`MIN_SLICE_CYCLES` and :data:`MAX_SLICE_CYCLES`).  Slicing changes no
#: result and no cycle count.
SLICE_CYCLES = 1_000_000
SLICE_SECONDS = 0.1
MIN_SLICE_CYCLES = 10_000
MAX_SLICE_CYCLES = 100_000_000


def _input_shape(inputs: Mapping[str, np.ndarray]) -> tuple[int, int] | None:
    for value in inputs.values():
        arr = np.asarray(value)
        if arr.ndim == 2:
            return (int(arr.shape[0]), int(arr.shape[1]))
    return None


def _check_plane_input(name: str, value: Any, bits: int, rows: int, pes: int) -> np.ndarray:
    arr = np.asarray(value)
    if arr.ndim != 2:
        raise UserError(f"input {name}: expected a 2-D image, got shape {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise UserError(f"input {name}: the image is empty (shape {arr.shape})")
    if arr.shape[0] != rows:
        raise UserError(f"input {name}: the image has {arr.shape[0]} rows but the program's "
                        f"plane {name} has {rows} (set ROWS={arr.shape[0]}: --param "
                        f"ROWS={arr.shape[0]})")
    if arr.shape[1] > pes:
        raise UserError(f"input {name}: the image is {arr.shape[1]} columns wide but the "
                        f"machine has {pes} PEs (use a machine with more PEs, run it as "
                        "subsections with subsections='auto' / --subsections auto, or the "
                        "strip wrappers of host.morphology)")
    if bits == 1:
        return _binary_input(name, arr)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        raise UserError(f"input {name}: a {bits}-bit plane needs an unsigned integer image "
                        f"(uint8 for 8 bits), not {arr.dtype}")
    if arr.size and (arr.min() < 0 or arr.max() >= 1 << bits):
        raise UserError(f"input {name}: values {arr.min()}..{arr.max()} do not fit "
                        f"{bits} bits")
    return arr


def _binary_input(name: str, arr: np.ndarray) -> np.ndarray:
    if arr.dtype == bool:
        return arr
    if not (np.issubdtype(arr.dtype, np.integer)):
        raise UserError(f"input {name}: a binary plane needs a bool or integer array, "
                        f"not {arr.dtype}")
    if arr.size and (arr.min() < 0 or arr.max() > 1):
        raise UserError(f"input {name}: a binary plane is expected but the image has "
                        f"values {arr.min()}..{arr.max()}; threshold it first "
                        f"(e.g. image > 127)")
    return arr.astype(bool)


def check_max_cycles(max_cycles: int | None) -> None:
    """Refuse a cycle budget outside 1..:data:`MAX_CYCLES_LIMIT`.

    Parameters
    ----------
    max_cycles : int or None
        The budget (None: the default).

    Raises
    ------
    host.errors.UserError
        If it is not an integer in the range.

    Examples
    --------
    >>> check_max_cycles(1000)
    >>> check_max_cycles(-5)
    Traceback (most recent call last):
    ...
    host.errors.UserError: max_cycles -5 is outside 1..1000000000000
    """
    if max_cycles is None:
        return
    if isinstance(max_cycles, bool) or not isinstance(max_cycles, (int, np.integer)) \
            or not 1 <= max_cycles <= MAX_CYCLES_LIMIT:
        raise UserError(f"max_cycles {max_cycles!r} is outside 1..{MAX_CYCLES_LIMIT}")


def _check_inputs_named(prog: Program, inputs: Mapping[str, Any]) -> None:
    unknown = [n for n in inputs if n not in prog.inputs]
    if unknown:
        raise UserError(f"unknown input {unknown[0]!r} (the program's inputs are: "
                        f"{', '.join(prog.inputs) or 'none'})")
    missing = [n for n in prog.inputs if n not in inputs]
    if missing:
        raise UserError(f"input {missing[0]!r} is not supplied (the program's inputs are: "
                        f"{', '.join(prog.inputs)})")


def _subsections(value: int | str, pes: int, shape: tuple[int, int] | None) -> int:
    """The number of subsections: ``value``, or for ``"auto"`` as many as the inputs need."""
    if value == "auto":
        width = shape[1] if shape is not None else pes
        k = max(1, -(-width // pes))
        if k > isa.MAX_SUBSECTIONS:
            raise UserError(f"the image is {width} columns wide: {k} subsections of {pes} PEs "
                            f"would be needed, at most {isa.MAX_SUBSECTIONS} are modelled")
        return k
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise UserError(f"subsections must be 'auto' or an int from 1 to "
                        f"{isa.MAX_SUBSECTIONS}, not {value!r}")
    return int(value)


#: Machines kept for reuse, by (pes, mem_bits, subsections); see :func:`_pooled_machine`.
_POOL: OrderedDict[tuple[int, int, int], list[Machine]] = OrderedDict()
_POOL_LOCK = threading.Lock()
#: Machines kept per size, sizes kept, the largest PE memory pooled and the most PE memory
#: all pooled machines may hold together (bytes; a kept machine keeps the pages it wrote).
POOL_PER_SIZE = 2
POOL_SIZES = 8
POOL_MAX_BYTES = 64 << 20
POOL_TOTAL_BYTES = 256 << 20
#: sys.getrefcount of a pooled machine that nothing else holds: the pool's list and the
#: call's own argument.
_FREE_REFS = 2


def _pooled_machine(pes: int, mem_bits: int, subsections: int) -> Machine:
    """A machine in its reset state: a pooled one nothing else holds, or a new one.

    A run's :class:`Result` keeps its machine; while a caller (or a traceback, or an
    ``on_sync`` callback) still holds it, its reference count says so and it is not
    reused.  A free one is reset in place (:meth:`ais5000.Machine.reset_in_place`), which
    gives the same state as a new machine without building its memory again.
    """
    key = (int(pes), int(mem_bits), int(subsections))
    if isinstance(pes, bool) or _machine_bytes(key) > POOL_MAX_BYTES:
        return Machine(pes=pes, mem_bits=mem_bits, subsections=subsections)
    with _POOL_LOCK:
        kept = _POOL.get(key)
        if kept is not None:
            _POOL.move_to_end(key)
            for i in range(len(kept)):
                if sys.getrefcount(kept[i]) <= _FREE_REFS:
                    machine = kept[i]
                    st = machine.state
                    if (st.pes, st.mem_bits, st.subsections) == (pes * subsections, mem_bits,
                                                                 subsections):
                        machine.reset_in_place()
                        return machine
                    kept.pop(i)  # its state was replaced by one of another size
                    break
    machine = Machine(pes=pes, mem_bits=mem_bits, subsections=subsections)
    with _POOL_LOCK:
        kept = _POOL.setdefault(key, [])
        _POOL.move_to_end(key)
        if len(kept) >= POOL_PER_SIZE:
            kept.pop(0)
        kept.append(machine)
        while len(_POOL) > POOL_SIZES or (len(_POOL) > 1 and sum(
                _machine_bytes(k) * len(v) for k, v in _POOL.items()) > POOL_TOTAL_BYTES):
            _POOL.popitem(last=False)
    return machine


def _machine_bytes(key: tuple[int, int, int]) -> int:
    pes, mem_bits, subsections = key
    return mem_bits * (-(-pes * subsections // 64)) * 8


def _make_machine(prog: Program, pes: int, mem_bits: int | None,
                  subsections: int = 1) -> Machine:
    if mem_bits is None:
        mem_bits = max(32768, prog.mem_required)
    try:
        machine = _pooled_machine(pes, mem_bits, subsections)
    except (ValueError, TypeError) as exc:
        raise UserError(str(exc)) from None
    if prog.mem_required > mem_bits:
        raise UserError(f"the program needs {prog.mem_required} bits of PE memory but the "
                        f"machine has {mem_bits}")
    machine.load(prog)
    return machine


def _write_inputs(machine: Machine, prog: Program, inputs: Mapping[str, Any],
                  width: int | None) -> int:
    """Write the inputs through the host port; the outputs' width."""
    out_width = width
    for name in prog.inputs:
        plane = prog.planes[name]
        arr = _check_plane_input(name, inputs[name], plane.bits, plane.rows, machine.pes)
        if out_width is None:
            out_width = arr.shape[1]
        if plane.bits == 1:
            machine.write_plane(plane.address, arr)
        else:
            machine.write_planes(plane.address, plane.rows + 2, arr, plane.bits)
    return machine.pes if out_width is None else out_width


@dataclass
class _Totals:
    cycles: int = 0
    instructions: int = 0
    syncs: int = 0
    wall: float = 0.0
    executor: str | None = None


def _run_slice(machine: Machine, budget: int, totals: _Totals, **kw: Any) -> str | None:
    """One slice of at most ``budget`` cycles: "halt", "sync", or None (budget reached)."""
    raise_if_interrupted()          # a Ctrl-C swallowed while starting still stops the run
    c0, i0, t0 = machine.cycles, machine.instructions, time.perf_counter()
    try:
        st = machine.run(max_cycles=budget, **kw)
    except MachineFault as exc:
        if exc.kind != "budget":
            raise
        stop = None
    else:
        stop = st.stop
        totals.executor = st.executor
    totals.cycles += machine.cycles - c0
    totals.instructions += machine.instructions - i0
    totals.wall += time.perf_counter() - t0
    return stop


def _budget_fault(machine: Machine, prog: Program, budget: int) -> MachineFault:
    pc = machine.pc
    loc = prog.locations[pc] if 0 <= pc < len(prog) else None
    return MachineFault("budget", f"cycle budget of {budget} cycles exceeded (the program "
                                  "did not halt)", pc, loc, machine.cycles)


def _next_slice(cycles: int, seconds: float, size: int) -> int:
    """The next slice's size: about :data:`SLICE_SECONDS` at the last slice's speed."""
    if cycles < size // 2:  # stopped early at a sync: keep the size
        return size
    rate = cycles / max(seconds, 1e-6)
    target = int(rate * SLICE_SECONDS)
    return max(MIN_SLICE_CYCLES, min(MAX_SLICE_CYCLES, target, 4 * size))


def _run_to_halt(machine: Machine, prog: Program, budget: int,
                 on_sync: Callable[[Machine], None] | None, **kw: Any) -> _Totals:
    """Run in slices (see :data:`SLICE_CYCLES`) until ``halt``, handing over at every sync."""
    totals = _Totals()
    size = SLICE_CYCLES
    while True:
        left = budget - totals.cycles
        chunk = min(size, left)
        c0, t0 = totals.cycles, time.perf_counter()
        stop = _run_slice(machine, chunk, totals, **kw)
        size = _next_slice(totals.cycles - c0, time.perf_counter() - t0, size)
        if stop == "halt":
            break
        if stop is None:
            if chunk >= left:
                raise _budget_fault(machine, prog, budget)
            continue
        totals.syncs += 1
        if on_sync is not None:
            on_sync(machine)
    totals.executor = totals.executor or kw.get("executor") or "fast"
    return totals


def jumps_to(prog: Program, pc: int) -> list[int]:
    """The instructions that can send control to ``pc``: branches, loops and calls whose
    target it is, and the last instruction when ``pc`` is just past the end (falling off).

    Parameters
    ----------
    prog : ais5000.Program
        The program.
    pc : int
        A program address.

    Returns
    -------
    list of int
        Their addresses.

    Examples
    --------
    >>> import asm
    >>> jumps_to(asm.assemble("li r1, 3\\nb 7\\nhalt"), 7)
    [1]
    """
    found = []
    for i, word in enumerate(prog.words):
        try:
            fields = isa.decode(int(word))
        except isa.EncodingError:
            continue
        spec = isa.BY_OPCODE[fields["opcode"]]
        if "target" in spec.operand_fields and fields["target"] == pc:
            found.append(i)
    if not found and pc == len(prog) and len(prog):
        found.append(len(prog) - 1)
    return found


def _explained(fault: MachineFault, prog: Program) -> MachineFault:
    """A fault of a pc outside the program, naming the instruction that went there."""
    if fault.kind != "pc" or fault.pc is None:
        return fault
    origins = jumps_to(prog, fault.pc)
    if not origins:
        return fault
    k = origins[0]
    loc = prog.locations[k] if k < len(prog.locations) else None
    where = f"{loc.file}:{loc.line}: {loc.text.strip()}" if loc is not None else ""
    how = "fell off the end after" if fault.pc == len(prog) and k == len(prog) - 1 and \
        "target" not in isa.BY_OPCODE[isa.decode(int(prog.words[k]))["opcode"]].operand_fields \
        else "jumped there from"
    more = f" (and {len(origins) - 1} more)" if len(origins) > 1 else ""
    return MachineFault(fault.kind, f"{pc_text(fault.pc, len(prog))}; {how} pc {k}"
                        f"{' (' + where + ')' if where else ''}{more}", fault.pc, None,
                        fault.cycle)


def _read_outputs(machine: Machine, prog: Program, width: int) -> dict[str, np.ndarray]:
    outputs = {}
    for name in prog.outputs:
        plane = prog.planes[name]
        if plane.bits == 1:
            outputs[name] = machine.read_plane(plane.address, plane.rows, width)
        else:
            outputs[name] = machine.read_planes(plane.address, plane.rows + 2, plane.rows,
                                                width, plane.bits)
    return outputs


def run_program(program: Program | str | os.PathLike,
                inputs: Mapping[str, np.ndarray] | None = None, *,
                params: Mapping[str, int] | None = None, pes: int = 1024,
                mem_bits: int | None = None, max_cycles: int | None = None,
                width: int | None = None, trace: Any = None, executor: str | None = None,
                on_sync: Callable[[Machine], None] | None = None,
                profile: bool = False,
                include_path: Sequence[str | os.PathLike] | None = None,
                subsections: int | str = 1) -> Result:
    """Assemble (if needed), load inputs, run to ``halt`` and read the outputs.

    Parameters
    ----------
    program : a path, a bundled program name, source text, or an assembled Program.
    inputs : ``.input`` plane name -> NumPy array (bool for 1-bit planes, uint8 for 8-bit).
    params : values for ``.param`` names; ``ROWS`` and ``COLS`` default to the inputs' shape.
    pes : number of PEs (a multiple of 8, 8..8192).
    mem_bits : bits of memory per PE (default: 32768, or more if the program needs it).
    max_cycles : cycle budget, 1..:data:`MAX_CYCLES_LIMIT` (default
        :data:`ais5000.DEFAULT_MAX_CYCLES`, or :data:`TRACED_DEFAULT_MAX_CYCLES` with a
        trace or a profile).  The machine runs in slices of :data:`SLICE_CYCLES` cycles, so
        Ctrl-C stops a run quickly; the cycle counts are the same as in one call.
    width : columns of the outputs (default: the inputs' width, else ``pes``).
    trace : text file or callable for one trace line per instruction (traced executor).
    executor : "fast" or "traced".
    on_sync : called with the machine at every ``sync``; without it a ``sync`` just resumes.
    profile : count the cycles spent at every instruction (traced executor); the counts are
        in ``Result.profile`` (one entry per instruction) and :func:`profile_by_line`.
    include_path : folders searched for ``.include`` files (passed on only if given).
    subsections : run the image as this many subsections of ``pes`` PEs whose edge columns
        the machine exchanges through its co-memories (model version 2), so an image up to
        ``subsections * pes`` columns wide runs with no host strips; ``"auto"`` picks as
        many as the inputs need.  Each array instruction then costs its cycles once per
        subsection, plus the exchanges (docs/machine.md).

    Returns
    -------
    Result

    Raises
    ------
    host.errors.UserError
        For bad inputs, parameters or machine sizes.
    ais5000.MachineFault
        If the program faults or runs past the budget.

    Examples
    --------
    >>> import numpy as np
    >>> from host import run_program
    >>> img = np.eye(4, dtype=bool)
    >>> r = run_program("invert", {"SRC": img}, pes=8)
    >>> bool((r.outputs["DST"] == ~img).all())
    True
    """
    check_max_cycles(max_cycles)
    inputs = dict(inputs or {})
    prog = load_program(program, params=params, shape=_input_shape(inputs),
                        include_path=include_path)
    _check_inputs_named(prog, inputs)
    machine = _make_machine(prog, pes, mem_bits,
                            _subsections(subsections, pes, _input_shape(inputs)))
    t0 = time.perf_counter()
    out_width = _write_inputs(machine, prog, inputs, width)
    counts = np.zeros(len(prog), dtype=np.int64) if profile else None
    if max_cycles is None:
        traced = trace is not None or profile or executor == "traced"
        max_cycles = TRACED_DEFAULT_MAX_CYCLES if traced else DEFAULT_MAX_CYCLES
    try:
        totals = _run_to_halt(machine, prog, int(max_cycles), on_sync, trace=trace,
                              executor=executor, profile=counts)
    except MachineFault as fault:
        raise _explained(fault, prog) from None
    outputs = _read_outputs(machine, prog, out_width)
    stats = _run_stats(machine, totals, time.perf_counter() - t0, pes)
    return Result(outputs=outputs, stats=stats, program=prog, machine=machine, profile=counts)


def _run_stats(machine: Machine, totals: _Totals, wall: float, pes: int) -> dict[str, Any]:
    """The ``Result.stats`` of a run: cycles, wall and hardware times, syncs, sizes."""
    return {
        "cycles": totals.cycles,
        "instructions": totals.instructions,
        "io_cycles": machine.io_cycles,
        "wall_s": wall,
        "run_wall_s": totals.wall,
        "hw_s": totals.cycles / CLOCK_HZ,
        "io_hw_s": machine.io_cycles / CLOCK_HZ,
        "syncs": totals.syncs,
        "executor": totals.executor,
        "pes": pes,
        "subsections": machine.subsections,
    }


def profile_by_line(program: Program, counts: np.ndarray) -> list[tuple[str, int, str, int]]:
    """Cycles per source line: (file, line, text, cycles), in program order, lines that ran.

    Parameters
    ----------
    program : ais5000.Program
        The program that ran.
    counts : numpy.ndarray
        Cycles per instruction (``Result.profile``).

    Returns
    -------
    list of (str, int, str, int)
        One entry per source line that spent cycles.

    Examples
    --------
    >>> import numpy as np
    >>> r = run_program("invert", {"SRC": np.eye(2, dtype=bool)}, pes=8, profile=True)
    >>> sum(c for *_, c in profile_by_line(r.program, r.profile)) == r.stats["cycles"]
    True
    """
    totals: dict[tuple[str, int], list] = {}
    for pc, cycles in enumerate(counts):
        loc = program.locations[pc]
        entry = totals.setdefault((loc.file, loc.line), [loc.text, 0])
        entry[1] += int(cycles)
    return [(f, ln, text, c) for (f, ln), (text, c) in totals.items() if c]


def format_stats(stats: dict) -> str:
    """One line of run statistics (cycles, instructions, I/O, hardware and emulator time).

    Parameters
    ----------
    stats : dict
        ``Result.stats``.

    Returns
    -------
    str
        The line.

    Examples
    --------
    >>> import numpy as np
    >>> r = run_program("invert", {"SRC": np.eye(2, dtype=bool)}, pes=8)
    >>> format_stats(r.stats).startswith("cycles ")
    True
    """
    return (f"cycles {stats['cycles']}  instructions {stats['instructions']}  "
            f"io_cycles {stats['io_cycles']}  hardware {stats['hw_s'] * 1e3:.3f} ms at 10 MHz "
            f"(+{stats['io_hw_s'] * 1e3:.3f} ms I/O)  emulator {stats['wall_s'] * 1e3:.1f} ms")
