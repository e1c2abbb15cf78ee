"""Subcommands ``run``, ``trace`` and ``demo``."""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from typing import TYPE_CHECKING, Any

from host.cli import (
    add_include_dir,
    check_machine_size,
    check_outputs,
    count_type,
    include_path,
    pes_count,
)
from host.cli._help import DEFAULT_MAX_CYCLES, MAX_CYCLES_LIMIT, TRACED_DEFAULT_MAX_CYCLES
from host.errors import UserError

if TYPE_CHECKING:
    import numpy as np

#: Largest trace file ``run --trace`` writes by default (1 GiB).
DEFAULT_MAX_TRACE_BYTES = 1 << 30
#: PEs of a run without ``--pes``.
DEFAULT_PES = 1024


def parse_assignments(items: list[str] | None, what: str, *,
                      integer: bool = False) -> dict[str, Any]:
    """Parse ``NAME=VALUE`` items; a malformed one is a UserError naming it.

    Parameters
    ----------
    items : list of str or None
        The items as given.
    what : str
        The flag, for the messages.
    integer : bool
        Parse the values as integers (decimal, ``0x`` hex, ``0b`` binary).

    Returns
    -------
    dict
        Name -> value.

    Raises
    ------
    host.errors.UserError
        For an item without ``=``, an empty name or value, a name given twice, or a value
        that is not an integer when ``integer`` is set.

    Examples
    --------
    >>> parse_assignments(["ROWS=0x10"], "--param", integer=True)
    {'ROWS': 16}
    """
    out: dict[str, Any] = {}
    for item in items or []:
        name, sep, text = item.partition("=")
        if not sep or not name or not text:
            raise UserError(f"{what} {item!r} is malformed: write NAME=VALUE")
        value: Any = text
        if integer:
            try:
                value = int(text, 0)
            except ValueError:
                raise UserError(f"{what} {item!r}: {text!r} is not an integer") from None
        if name in out:
            raise UserError(f"{what} {name} is given twice")
        out[name] = value
    return out


def _add_program_args(p: argparse.ArgumentParser, traced: bool) -> None:
    default_budget = TRACED_DEFAULT_MAX_CYCLES if traced else DEFAULT_MAX_CYCLES
    p.add_argument("program", metavar="FILE",
                   help="an .asm source, an object file from 'ais5000 asm' (the content "
                        "decides), or a bundled program name")
    p.add_argument("--input", "-i", action="append", metavar="NAME=PATH",
                   help="load the .input plane NAME from a PNG or .npy file (repeatable; "
                        "default: none)")
    p.add_argument("--param", "-p", action="append", metavar="K=V",
                   help="value of a .param (repeatable; default: ROWS and COLS come from "
                        "the input's shape)")
    p.add_argument("--pes", type=pes_count, default=None, metavar="N",
                   help=f"number of PEs, a multiple of 8 from 8 to 8192 (default "
                        f"{DEFAULT_PES})")
    p.add_argument("--mem-bits", type=int, default=None, metavar="BITS",
                   help="bits of memory per PE (default: 32768, or what the program needs)")
    p.add_argument("--subsections", default="1", metavar="K|auto",
                   help="run an image wider than the PEs as K subsections exchanging edge "
                        "columns through co-memories; auto: as many as needed (default 1)")
    p.add_argument("--max-cycles", type=count_type(1, MAX_CYCLES_LIMIT), default=None, metavar="N",
                   help=f"cycle budget, 1..{MAX_CYCLES_LIMIT}; running past it is an error "
                        f"(default {default_budget:.0e}"
                        + (f", {TRACED_DEFAULT_MAX_CYCLES:.0e} with --trace or --profile)"
                           if not traced else ")"))
    p.add_argument("--threshold", type=int, default=None, metavar="T",
                   help="turn grey images given for binary planes into planes: pixel > T "
                        "(default: no threshold, inputs must be 0/1 or 0/255)")
    add_include_dir(p)


def register(sub: Any) -> None:
    """Add ``run``, ``trace`` and ``demo`` to the ``ais5000`` command line.

    Parameters
    ----------
    sub : argparse subparsers action
        From ``parser.add_subparsers()``.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="ais5000")
    >>> register(parser.add_subparsers())
    >>> parser.parse_args(["run", "invert", "--max-cycles", "1e6"]).max_cycles
    1000000
    """
    p = sub.add_parser("run", help="run a program on the emulated machine",
                       description="Assemble (if needed) and run a program; inputs and outputs "
                                   "are PNG or .npy files.")
    _add_program_args(p, traced=False)
    p.add_argument("--output", "-o", action="append", metavar="NAME=PATH",
                   help="write the .output plane NAME to a .png or .npy file (repeatable; "
                        "default: none)")
    p.add_argument("--stats", action="store_true",
                   help="print cycles and hardware time (default: not printed)")
    p.add_argument("--json", action="store_true",
                   help="print the statistics as JSON (default: text)")
    p.add_argument("--trace", metavar="PATH", default=None,
                   help="write one trace line per instruction to PATH (traced executor; "
                        "default: no trace)")
    p.add_argument("--max-trace-bytes", type=count_type(1, 1 << 40),
                   default=DEFAULT_MAX_TRACE_BYTES, metavar="N",
                   help="largest --trace file (default %(default)s bytes)")
    p.add_argument("--profile", action="store_true",
                   help="print the cycles spent on every source line (traced executor; "
                        "default: no profile)")
    p.set_defaults(func=cmd_run)

    t = sub.add_parser("trace", help="run a program and print one line per instruction",
                       description="Run with the traced executor: one greppable line per "
                                   "instruction (cycle, pc, file:line, disassembly, what it "
                                   "wrote).")
    _add_program_args(t, traced=True)
    t.add_argument("--limit", type=count_type(0, MAX_CYCLES_LIMIT), default=None, metavar="N",
                   help="stop after N instructions (default: no limit)")
    t.add_argument("--json", action="store_true",
                   help='print JSON Lines: {"trace": LINE} per instruction, then '
                        '{"program": ..., "stats": ...} (default: text lines)')
    t.set_defaults(func=cmd_trace)

    from host.cli.demo import DEMOS

    d = sub.add_parser("demo", help="run a demo on built-in data",
                       description="Run a demo on built-in data. Demos: " + ", ".join(DEMOS))
    d.add_argument("name", nargs="?", default=next(iter(DEMOS)), metavar="NAME",
                   help=f"which demo: {', '.join(DEMOS)} (default %(default)s)")
    d.add_argument("--out", default=".", metavar="DIR",
                   help="folder for the PNG (default %(default)s)")
    d.add_argument("--pes", type=pes_count, default=DEFAULT_PES, metavar="N",
                   help="number of PEs (default %(default)s)")
    d.add_argument("--json", action="store_true",
                   help="print the result as JSON (default: text)")
    d.set_defaults(func=cmd_demo)


def _check_widths(arrays: dict[str, np.ndarray], files: dict[str, str],
                  pes: int | None, subsections: str = "1") -> None:
    if subsections != "1":
        return  # the runner sizes the subsections and says what is too wide
    for name, arr in arrays.items():
        width = arr.shape[1]
        where = f"input {name} ({files[name]})"
        if width > 8192:
            raise UserError(f"{where}: the image is {width} columns wide, more than the 8192 "
                            "PEs a machine can have (cut it into strips; morph does)")
        if pes is None and width > DEFAULT_PES:
            raise UserError(f"{where}: the image is {width} columns wide, more than the "
                            f"default {DEFAULT_PES} PEs: give --pes N (a multiple of 8 from "
                            f"{-(-width // 8) * 8} to 8192)")
        if pes is not None and width > pes:
            raise UserError(f"{where}: the image is {width} columns wide but --pes is {pes} "
                            f"(give --pes {-(-width // 8) * 8} or more, at most 8192, or "
                            "--subsections auto)")


def _prepare_inputs(args: argparse.Namespace) -> tuple[dict[str, np.ndarray], Any]:
    import numpy as np

    from host import images as hio
    from host.runner import load_program

    files = parse_assignments(args.input, "--input")
    params = parse_assignments(args.param, "--param", integer=True)
    arrays = {name: hio.load_array(path) for name, path in files.items()}
    _check_widths(arrays, files, args.pes, getattr(args, "subsections", "1"))
    shape = next((a.shape for a in arrays.values() if a.ndim == 2), None)
    program = load_program(args.program, params=params, shape=shape,
                           include_path=include_path(args))
    for name, arr in list(arrays.items()):
        plane = program.planes.get(name)
        if plane is None or plane.bits != 1 or arr.dtype == bool:
            continue
        if not np.issubdtype(arr.dtype, np.integer) and args.threshold is None:
            continue  # the runner refuses it with a message naming the dtype
        try:
            arrays[name] = hio.to_plane(arr, args.threshold, f"input {name} ({files[name]})")
        except UserError as exc:
            raise UserError(str(exc).replace("not a binary image",
                                             "a binary plane is expected but it is not")) from None
    return arrays, program


def _subsections_flag(text: str) -> int | str:
    """``--subsections``: ``auto`` or a whole number."""
    if text == "auto":
        return "auto"
    try:
        return int(text)
    except ValueError:
        raise UserError(f"--subsections {text!r}: expected auto or a whole number") from None


def _run(args: argparse.Namespace, program: Any, arrays: dict[str, np.ndarray],
         **kw: Any) -> Any:
    """run_program with the command line's options; a budget fault names --max-cycles."""
    from ais5000 import MachineFault
    from host.runner import run_program

    pes = DEFAULT_PES if args.pes is None else args.pes
    check_machine_size(pes, args.mem_bits)
    try:
        return run_program(program, arrays, pes=pes, mem_bits=args.mem_bits,
                           max_cycles=args.max_cycles,
                           subsections=_subsections_flag(getattr(args, "subsections", "1")),
                           **kw)
    except MachineFault as exc:
        if exc.kind != "budget":
            raise
        default = "" if args.max_cycles is not None else \
            " (the default budget" + (" with a trace or profile" if kw.get("trace") is not None
                                      or kw.get("profile") else "") + ")"
        raise UserError(f"{exc}{default}; raise it with --max-cycles N (at most "
                        f"{MAX_CYCLES_LIMIT})") from None


def _print_run_report(args: argparse.Namespace, program: Any, result: Any,
                      outputs: dict[str, str]) -> None:
    from host.runner import format_stats, profile_by_line

    stats = dict(result.stats)
    lines = profile_by_line(program, result.profile) if args.profile else None
    if args.json:
        report: dict[str, Any] = {"program": program.name, "stats": stats, "outputs": outputs}
        if args.trace:
            report["trace"] = args.trace
        if lines is not None:
            report["profile"] = [{"file": f, "line": ln, "cycles": c} for f, ln, _, c in lines]
        print(json.dumps(report, indent=2))
        return
    if lines is not None:
        total = max(1, stats["cycles"])
        print(f"{'cycles':>10s} {'share':>6s}  line")
        for f, ln, text, c in lines:
            print(f"{c:10d} {100 * c / total:5.1f}%  {f}:{ln}  {text.strip()}")
    if args.stats or not outputs or lines is not None:
        print(format_stats(stats))


def cmd_run(args: argparse.Namespace) -> int:
    """``ais5000 run``: check every output path, run, then write the outputs.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0.

    Raises
    ------
    host.errors.UserError
        For any bad input; nothing is written then.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from host.cli import main
    >>> folder = tempfile.mkdtemp()
    >>> np.save(os.path.join(folder, "a.npy"), np.eye(2, dtype=bool))
    >>> out = os.path.join(folder, "b.npy")
    >>> main(["run", "invert", "-i", f"SRC={folder}/a.npy", "-o", f"DST={out}"])
    0
    >>> np.load(out).tolist()
    [[False, True], [True, False]]
    """
    from host import images as hio
    from host.files import atomic_open_text

    outputs = parse_assignments(args.output, "--output")
    check_outputs({f"--output {n}": p for n, p in outputs.items()},
                  {"--trace": args.trace} if args.trace else {})
    arrays, program = _prepare_inputs(args)
    for name in outputs:
        if name not in program.outputs:
            raise UserError(f"--output {name}: the program has no such output (outputs: "
                            f"{', '.join(program.outputs) or 'none'})")
    if args.trace:
        with atomic_open_text(args.trace, what="--trace", max_bytes=args.max_trace_bytes,
                              limit_flag="--max-trace-bytes") as f:
            result = _run(args, program, arrays, trace=lambda line: f.write(line + "\n"),
                          profile=args.profile)
    else:
        result = _run(args, program, arrays, profile=args.profile)
    for name, path in outputs.items():
        hio.save_array(path, result.outputs[name], what=f"--output {name}")
    _print_run_report(args, program, result, outputs)
    return 0


class _TraceLimit(Exception):
    pass


def cmd_trace(args: argparse.Namespace) -> int:
    """``ais5000 trace``: one line per instruction on stdout, the statistics on stderr.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0.

    Raises
    ------
    host.errors.UserError
        For any bad input, or a run past the budget (default 1e7 cycles).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from host.cli import main
    >>> src = os.path.join(tempfile.mkdtemp(), "a.npy")
    >>> np.save(src, np.eye(2, dtype=bool))
    >>> main(["trace", "invert", "-i", f"SRC={src}", "--limit", "1"])  # doctest: +ELLIPSIS
    cycle=0 ...
    0
    """
    from host.runner import format_stats

    arrays, program = _prepare_inputs(args)
    count = 0
    out = sys.stdout

    def emit(line: str) -> None:
        nonlocal count
        if args.limit is not None and count >= args.limit:
            raise _TraceLimit()
        out.write((json.dumps({"trace": line}) if args.json else line) + "\n")
        count += 1

    try:
        result = _run(args, program, arrays, trace=emit)
    except _TraceLimit:
        if args.json:
            print(json.dumps({"program": program.name, "stopped": "limit",
                              "instructions": count}))
        else:
            print(f"trace stopped after {count} instructions (--limit)", file=sys.stderr)
        return 0
    if args.json:
        print(json.dumps({"program": program.name, "stats": result.stats}))
    else:
        print(format_stats(result.stats), file=sys.stderr)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """``ais5000 demo [NAME]``: check the output folder, then run the demo.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The demo's exit status.

    Raises
    ------
    host.errors.UserError
        For an unknown demo or an output folder that is missing or not writable.

    Examples
    --------
    >>> from host.cli import main
    >>> main(["demo", "nope"])
    2
    """
    from host.cli.demo import DEMOS

    if args.name not in DEMOS:
        raise UserError(f"no demo named {args.name!r} (demos: {', '.join(DEMOS)})")
    if not os.path.isdir(args.out):
        raise UserError(f"--out {args.out}: no such folder")
    if not os.access(args.out, os.W_OK | os.X_OK):
        raise UserError(f"--out {args.out}: the folder is not writable (permission denied)")
    module, _, func = DEMOS[args.name].partition(":")
    return int(getattr(importlib.import_module(module), func)(args) or 0)
