"""Subcommands ``run``, ``trace`` and ``demo``."""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

import numpy as np

from host import images as hio
from host.errors import UserError
from host.runner import format_stats, load_program, profile_by_line, run_program


def parse_assignments(items: list[str] | None, what: str, *, integer: bool = False) -> dict:
    """Parse ``NAME=VALUE`` items; a malformed one is a UserError naming it."""
    out: dict = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name or not value:
            raise UserError(f"{what} {item!r} is malformed: write NAME=VALUE")
        if integer:
            try:
                value = int(value, 0)
            except ValueError:
                raise UserError(f"{what} {item!r}: {value!r} is not an integer") from None
        if name in out:
            raise UserError(f"{what} {name} is given twice")
        out[name] = value
    return out


def _add_program_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("program", metavar="FILE",
                   help="an .asm source, an object file from 'ais5000 asm', or a bundled "
                        "program name")
    p.add_argument("--input", "-i", action="append", metavar="NAME=PATH",
                   help="load the .input plane NAME from a PNG or .npy file")
    p.add_argument("--param", "-p", action="append", metavar="K=V",
                   help="value of a .param (ROWS and COLS default to the input's shape)")
    p.add_argument("--pes", type=int, default=1024, help="number of PEs (default 1024)")
    p.add_argument("--mem-bits", type=int, default=None, help="bits of memory per PE")
    p.add_argument("--max-cycles", type=int, default=None,
                   help="cycle budget (default 2e9); running past it is a fault")
    p.add_argument("--threshold", type=int, default=None, metavar="T",
                   help="turn grey images given for binary planes into planes: pixel > T (as for morph)")


def register(sub) -> None:
    p = sub.add_parser("run", help="run a program on the emulated machine",
                       description="Assemble (if needed) and run a program; inputs and outputs "
                                   "are PNG or .npy files.")
    _add_program_args(p)
    p.add_argument("--output", "-o", action="append", metavar="NAME=PATH",
                   help="write the .output plane NAME to a PNG or .npy file")
    p.add_argument("--stats", action="store_true", help="print cycles and hardware time")
    p.add_argument("--json", action="store_true", help="print the statistics as JSON")
    p.add_argument("--trace", metavar="PATH", default=None,
                   help="write one trace line per instruction to PATH (traced executor)")
    p.add_argument("--profile", action="store_true",
                   help="print the cycles spent on every source line (traced executor)")
    p.set_defaults(func=cmd_run)

    t = sub.add_parser("trace", help="run a program and print one line per instruction",
                       description="Run with the traced executor: one greppable line per "
                                   "instruction (cycle, pc, file:line, disassembly, what it "
                                   "wrote).")
    _add_program_args(t)
    t.add_argument("--limit", type=int, default=None, metavar="N",
                   help="stop after N instructions")
    t.set_defaults(func=cmd_trace)

    from host.cli.demo import DEMOS

    d = sub.add_parser("demo", help="run a demo on built-in data",
                       description="Run a demo on built-in data. Demos: " + ", ".join(DEMOS))
    d.add_argument("name", nargs="?", default=next(iter(DEMOS)), metavar="NAME",
                   help=f"which demo (default {next(iter(DEMOS))}): {', '.join(DEMOS)}")
    d.add_argument("--out", default=".", metavar="DIR", help="folder for the PNG (default .)")
    d.add_argument("--pes", type=int, default=1024, help="number of PEs (default 1024)")
    d.add_argument("--json", action="store_true", help="print the result as JSON")
    d.set_defaults(func=cmd_demo)


def _prepare_inputs(args) -> tuple[dict, object]:
    files = parse_assignments(args.input, "--input")
    params = parse_assignments(args.param, "--param", integer=True)
    arrays = {name: hio.load_array(path) for name, path in files.items()}
    shape = next((a.shape for a in arrays.values() if a.ndim == 2), None)
    program = load_program(args.program, params=params, shape=shape)
    for name, arr in list(arrays.items()):
        plane = program.planes.get(name)
        if plane is None or plane.bits != 1 or arr.dtype == bool:
            continue
        if not np.issubdtype(arr.dtype, np.integer):
            continue  # the runner refuses it with a message naming the dtype
        try:
            arrays[name] = hio.to_plane(arr, args.threshold, f"input {name} ({files[name]})")
        except UserError as exc:
            raise UserError(str(exc).replace("not a binary image",
                                             "a binary plane is expected but it is not")) from None
    return arrays, program


def cmd_run(args) -> int:
    outputs = parse_assignments(args.output, "--output")
    arrays, program = _prepare_inputs(args)
    for name in outputs:
        if name not in program.outputs:
            raise UserError(f"--output {name}: the program has no such output (outputs: "
                            f"{', '.join(program.outputs) or 'none'})")
    trace_file = None
    if args.trace:
        trace_file = open(args.trace + ".tmp", "w", encoding="utf-8")
    try:
        result = run_program(program, arrays, pes=args.pes, mem_bits=args.mem_bits,
                             max_cycles=args.max_cycles, trace=trace_file,
                             profile=args.profile)
    finally:
        if trace_file is not None:
            trace_file.close()
    if trace_file is not None:
        Path(args.trace + ".tmp").replace(args.trace)
    for name, path in outputs.items():
        hio.save_array(path, result.outputs[name])
    stats = {k: v for k, v in result.stats.items()}
    lines = profile_by_line(program, result.profile) if args.profile else None
    if args.json:
        report = {"program": program.name, "stats": stats, "outputs": outputs}
        if lines is not None:
            report["profile"] = [{"file": f, "line": ln, "cycles": c} for f, ln, _, c in lines]
        print(json.dumps(report, indent=2))
        return 0
    if lines is not None:
        total = max(1, stats["cycles"])
        print(f"{'cycles':>10s} {'share':>6s}  line")
        for f, ln, text, c in lines:
            print(f"{c:10d} {100 * c / total:5.1f}%  {f}:{ln}  {text.strip()}")
    if args.stats or not outputs or lines is not None:
        print(format_stats(stats))
    return 0


class _TraceLimit(Exception):
    pass


def cmd_trace(args) -> int:
    arrays, program = _prepare_inputs(args)
    count = 0
    out = sys.stdout

    def emit(line: str) -> None:
        nonlocal count
        if args.limit is not None and count >= args.limit:
            raise _TraceLimit()
        out.write(line + "\n")
        count += 1

    try:
        result = run_program(program, arrays, pes=args.pes, mem_bits=args.mem_bits,
                             max_cycles=args.max_cycles, trace=emit)
    except _TraceLimit:
        print(f"trace stopped after {count} instructions (--limit)", file=sys.stderr)
        return 0
    print(format_stats(result.stats), file=sys.stderr)
    return 0


def cmd_demo(args) -> int:
    from host.cli.demo import DEMOS

    if args.name not in DEMOS:
        raise UserError(f"no demo named {args.name!r} (demos: {', '.join(DEMOS)})")
    module, _, func = DEMOS[args.name].partition(":")
    return int(getattr(importlib.import_module(module), func)(args) or 0)



