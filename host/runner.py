"""Running array programs on the emulated machine from NumPy arrays."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import asm
import programs as bundled
from ais5000 import CLOCK_HZ, Machine, Program
from host.errors import UserError

#: Parameters the runner fills from the inputs' shape when a program declares them.
SHAPE_PARAMS = ("ROWS", "COLS")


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


def load_program(program, *, params: Mapping[str, int] | None = None,
                 shape: tuple[int, int] | None = None) -> Program:
    """Resolve ``program`` to an assembled :class:`Program`.

    ``program`` is a Program, a path to an ``.asm`` source or an ``ais5000 asm`` object
    file, the name of a bundled program (``programs/``), or source text (anything with a
    newline).  ``ROWS`` / ``COLS`` are filled from ``shape`` where the source declares them
    and ``params`` does not give them.
    """
    params = dict(params or {})
    if isinstance(program, Program):
        if params:
            raise UserError("params can only be given with a program's source, not an "
                            "assembled Program")
        return program
    if not isinstance(program, (str, os.PathLike)):
        raise UserError(f"program must be a path, a bundled program name, source text or a "
                        f"Program, not {type(program).__name__}")
    text = str(program)
    path: str | None = None
    if isinstance(program, os.PathLike) or ("\n" not in text and (
            text.endswith((".asm", ".aso", ".json", ".inc")) or os.path.sep in text)):
        p = Path(text)
        if not p.is_file():
            raise UserError(f"{p}: no such program file")
        if p.suffix in (".aso", ".json"):
            return _load_object(p, params)
        path = str(p)
        source = p.read_text(encoding="utf-8", errors="replace")
    elif "\n" not in text:
        ref = bundled.path(text)
        if ref is None:
            raise UserError(f"no program file or bundled program named {text!r} "
                            f"(bundled: {', '.join(bundled.names()) or 'none'})")
        path = str(ref)
        source = ref.read_text(encoding="utf-8")
    else:
        source = text
    declared = asm.declared_params(source, path=path)
    if shape is not None:
        for name, value in zip(SHAPE_PARAMS, shape):
            if name in declared and name not in params:
                params[name] = int(value)
    else:
        for name in SHAPE_PARAMS:
            if declared.get(name, 0) is None and name not in params:
                raise UserError(f"{name} comes from the input images' shape and no input image "
                                f"was given: supply the program's inputs, or set {name} "
                                f"(--param {name}=N, params={{'{name}': N}})")
    return asm.assemble(source, params=params, path=path)


def _load_object(path: Path, params) -> Program:
    if params:
        raise UserError(f"{path}: an object file is already assembled; --param does not apply")
    try:
        return Program.from_dict(json.loads(path.read_text(encoding="utf-8")))
    except (ValueError, UnicodeDecodeError) as exc:
        raise UserError(f"{path}: {exc}") from None


def _input_shape(inputs: Mapping[str, np.ndarray]) -> tuple[int, int] | None:
    for value in inputs.values():
        arr = np.asarray(value)
        if arr.ndim == 2:
            return arr.shape
    return None


def _check_plane_input(name: str, value, bits: int, rows: int, pes: int) -> np.ndarray:
    arr = np.asarray(value)
    if arr.ndim != 2:
        raise UserError(f"input {name}: expected a 2-D image, got shape {arr.shape}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise UserError(f"input {name}: the image is empty (shape {arr.shape})")
    if arr.shape[0] != rows:
        raise UserError(f"input {name}: the image has {arr.shape[0]} rows but the program's "
                        f"plane {name} has {rows} (pass params={{'ROWS': {arr.shape[0]}}})")
    if arr.shape[1] > pes:
        raise UserError(f"input {name}: the image is {arr.shape[1]} columns wide but the "
                        f"machine has {pes} PEs (use a machine with more PEs, or the strip "
                        "wrappers of host.morphology)")
    if bits == 1:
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
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        raise UserError(f"input {name}: a {bits}-bit plane needs an unsigned integer image "
                        f"(uint8 for 8 bits), not {arr.dtype}")
    if arr.size and (arr.min() < 0 or arr.max() >= 1 << bits):
        raise UserError(f"input {name}: values {arr.min()}..{arr.max()} do not fit "
                        f"{bits} bits")
    return arr


def run_program(program, inputs: Mapping[str, np.ndarray] | None = None, *,
                params: Mapping[str, int] | None = None, pes: int = 1024,
                mem_bits: int | None = None, max_cycles: int | None = None,
                width: int | None = None, trace=None, executor: str | None = None,
                on_sync: Callable[[Machine], None] | None = None,
                profile: bool = False) -> Result:
    """Assemble (if needed), load inputs, run to ``halt`` and read the outputs.

    Parameters
    ----------
    program : a path, a bundled program name, source text, or an assembled Program.
    inputs : ``.input`` plane name -> NumPy array (bool for 1-bit planes, uint8 for 8-bit).
    params : values for ``.param`` names; ``ROWS`` and ``COLS`` default to the inputs' shape.
    pes : number of PEs (a multiple of 8, 8..8192).
    mem_bits : bits of memory per PE (default: 32768, or more if the program needs it).
    max_cycles : cycle budget (default :data:`ais5000.DEFAULT_MAX_CYCLES`).
    width : columns of the outputs (default: the inputs' width, else ``pes``).
    trace : text file or callable for one trace line per instruction (traced executor).
    executor : "fast" or "traced".
    on_sync : called with the machine at every ``sync``; without it a ``sync`` just resumes.
    profile : count the cycles spent at every instruction (traced executor); the counts are
        in ``Result.profile`` (one entry per instruction) and :func:`profile_by_line`.

    Returns
    -------
    Result

    Examples
    --------
    >>> import numpy as np
    >>> from host import run_program
    >>> img = np.eye(4, dtype=bool)
    >>> r = run_program("invert", {"SRC": img}, pes=8)
    >>> (r.outputs["DST"] == ~img).all()
    True
    """
    inputs = dict(inputs or {})
    shape = _input_shape(inputs)
    prog = load_program(program, params=params, shape=shape)
    unknown = [n for n in inputs if n not in prog.inputs]
    if unknown:
        raise UserError(f"unknown input {unknown[0]!r} (the program's inputs are: "
                        f"{', '.join(prog.inputs) or 'none'})")
    missing = [n for n in prog.inputs if n not in inputs]
    if missing:
        raise UserError(f"input {missing[0]!r} is not supplied (the program's inputs are: "
                        f"{', '.join(prog.inputs)})")
    if mem_bits is None:
        mem_bits = max(32768, prog.mem_required)
    try:
        machine = Machine(pes=pes, mem_bits=mem_bits)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    if prog.mem_required > mem_bits:
        raise UserError(f"the program needs {prog.mem_required} bits of PE memory but the "
                        f"machine has {mem_bits}")
    machine.load(prog)
    t0 = time.perf_counter()
    out_width = width
    for name in prog.inputs:
        plane = prog.planes[name]
        arr = _check_plane_input(name, inputs[name], plane.bits, plane.rows, pes)
        if out_width is None:
            out_width = arr.shape[1]
        if plane.bits == 1:
            machine.write_plane(plane.address, arr)
        else:
            machine.write_planes(plane.address, plane.rows + 2, arr, plane.bits)
    if out_width is None:
        out_width = pes
    counts = np.zeros(len(prog), dtype=np.int64) if profile else None
    cycles = 0
    instructions = 0
    syncs = 0
    run_wall = 0.0
    used = None
    while True:
        st = machine.run(max_cycles=None if max_cycles is None else max_cycles - cycles,
                         trace=trace, executor=executor, profile=counts)
        cycles += st.cycles
        instructions += st.instructions
        run_wall += st.wall_s
        used = st.executor
        if st.stop == "halt":
            break
        syncs += 1
        if on_sync is not None:
            on_sync(machine)
    outputs = {}
    for name in prog.outputs:
        plane = prog.planes[name]
        if plane.bits == 1:
            outputs[name] = machine.read_plane(plane.address, plane.rows, out_width)
        else:
            outputs[name] = machine.read_planes(plane.address, plane.rows + 2, plane.rows,
                                                out_width, plane.bits)
    wall = time.perf_counter() - t0
    stats = {
        "cycles": cycles,
        "instructions": instructions,
        "io_cycles": machine.io_cycles,
        "wall_s": wall,
        "run_wall_s": run_wall,
        "hw_s": cycles / CLOCK_HZ,
        "io_hw_s": machine.io_cycles / CLOCK_HZ,
        "syncs": syncs,
        "executor": used,
        "pes": pes,
    }
    return Result(outputs=outputs, stats=stats, program=prog, machine=machine, profile=counts)


def profile_by_line(program: Program, counts: np.ndarray) -> list[tuple[str, int, str, int]]:
    """Cycles per source line: (file, line, text, cycles), in program order, lines that ran."""
    totals: dict[tuple[str, int], list] = {}
    for pc, cycles in enumerate(counts):
        loc = program.locations[pc]
        entry = totals.setdefault((loc.file, loc.line), [loc.text, 0])
        entry[1] += int(cycles)
    return [(f, ln, text, c) for (f, ln), (text, c) in totals.items() if c]


def format_stats(stats: dict) -> str:
    return (f"cycles {stats['cycles']}  instructions {stats['instructions']}  "
            f"io_cycles {stats['io_cycles']}  hardware {stats['hw_s'] * 1e3:.3f} ms at 10 MHz "
            f"(+{stats['io_hw_s'] * 1e3:.3f} ms I/O)  emulator {stats['wall_s'] * 1e3:.1f} ms")
