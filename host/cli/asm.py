"""Subcommands ``ais5000 asm`` (assemble, object file, listing) and ``ais5000 disasm``."""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from typing import TYPE_CHECKING, Any

from host.cli import add_include_dir, include_path
from host.errors import UserError

if TYPE_CHECKING:
    from ais5000.program import Program

#: Suffixes an object file may have.
OBJECT_SUFFIXES = (".aso", ".json")

_PARAM = re.compile(r"([A-Za-z_.][A-Za-z0-9_.]*)=(.*)\Z")


def parse_params(items: list[str] | None) -> dict[str, int]:
    """``["ROWS=64", "K=0x10"]`` -> ``{"ROWS": 64, "K": 16}``; UserError naming a bad one.

    Parameters
    ----------
    items : list of str or None
        The ``--param`` values as given.

    Returns
    -------
    dict
        Name -> integer.

    Raises
    ------
    host.errors.UserError
        For a malformed item, a value that is not an integer, or a name given twice.

    Examples
    --------
    >>> parse_params(["ROWS=64", "K=0x10"])
    {'ROWS': 64, 'K': 16}
    """
    params: dict[str, int] = {}
    for item in items or []:
        m = _PARAM.match(item)
        if not m:
            raise UserError(f"--param {item!r}: expected NAME=INTEGER (e.g. --param ROWS=64)")
        name, text = m.groups()
        try:
            value = int(text.strip(), 0)
        except ValueError:
            raise UserError(f"--param {item!r}: {text!r} is not an integer "
                            "(decimal, 0x hex or 0b binary)") from None
        if name in params:
            raise UserError(f"--param {name} is given twice")
        params[name] = value
    return params


def load_program(path: str, params: dict[str, int] | None = None,
                 include_path: list[str] | None = None) -> Program:
    """An object file (JSON starting with ``{``) or an assembly source, by content.

    The same rule as :func:`host.runner.load_program` for files.

    Parameters
    ----------
    path : str
        The file.
    params : dict, optional
        ``.param`` values (sources only).
    include_path : list of str, optional
        Folders searched for ``.include`` files (passed on only if given).

    Returns
    -------
    ais5000.Program
        The program.

    Raises
    ------
    host.errors.UserError
        For an unreadable file, a bad object file, or params with an object file.
    asm.AsmError
        For an error in a source.

    Examples
    --------
    >>> import os, tempfile
    >>> p = os.path.join(tempfile.mkdtemp(), "h.asm")
    >>> _ = open(p, "w").write("halt\\n")
    >>> len(load_program(p))
    1
    """
    import asm
    from host.runner import include_kwargs, is_object_text, object_from_text, read_program_text

    text = read_program_text(path)
    if is_object_text(text):
        if params:
            raise UserError(f"{path}: --param applies to sources; an object file is "
                            "already assembled")
        return object_from_text(text, path)
    return asm.assemble(text, params=params, path=str(path),
                        **include_kwargs(asm.assemble, include_path))


def _summary(program: Program, out: str | None) -> dict:
    return {
        "program": program.name,
        "instructions": len(program),
        "planes": {n: {"address": p.address, "rows": p.rows, "bits": p.bits}
                   for n, p in program.planes.items()},
        "inputs": list(program.inputs),
        "outputs": list(program.outputs),
        "params": dict(program.params),
        "labels": dict(program.labels),
        "mem_required": program.mem_required,
        "object_file": out,
    }


def cmd_asm(args: argparse.Namespace) -> int:
    """``ais5000 asm``: assemble, then write the object file / print a listing or summary.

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
        For a bad file, parameter or output path (checked before assembling).
    asm.AsmError
        For an error in the source.

    Examples
    --------
    >>> import os, tempfile
    >>> from host.cli import main
    >>> p = os.path.join(tempfile.mkdtemp(), "h.asm")
    >>> _ = open(p, "w").write("halt\\n")
    >>> main(["asm", p])  # doctest: +ELLIPSIS
    h.asm: 1 instructions, no planes
    0
    """
    import asm
    from host.files import atomic_write_json, check_output_path
    from host.runner import include_kwargs, is_object_text, read_program_text

    params = parse_params(args.param)
    if args.output:
        target = check_output_path(args.output, suffixes=OBJECT_SUFFIXES, what="--output")
        if target.exists() and os.path.exists(args.file) and os.path.samefile(target, args.file):
            raise UserError(f"--output {args.output}: the same file as the source {args.file}")
    text = read_program_text(args.file)
    if is_object_text(text):
        raise UserError(f"{args.file}: an object file, not an assembly source (it is already "
                        "assembled; 'ais5000 disasm' prints it)")
    program = asm.assemble(text, params=params, path=str(args.file),
                           **include_kwargs(asm.assemble, include_path(args)))
    if args.output:
        atomic_write_json(args.output, program.to_dict(), what="--output")
    if args.json:
        info = _summary(program, args.output)
        if args.listing:
            info["listing"] = asm.listing(program)
        print(json.dumps(info, indent=2))
        return 0
    if args.listing:
        sys.stdout.write(asm.listing(program))
    else:
        planes = ", ".join(f"{n}@{p.address}" for n, p in program.planes.items()) or "no planes"
        wrote = f"; wrote {args.output}" if args.output else ""
        print(f"{program.name}: {len(program)} instructions, {planes}{wrote}")
    return 0


def cmd_disasm(args: argparse.Namespace) -> int:
    """``ais5000 disasm``: print assembly text for an object file or a source.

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
        For a bad file or parameter.

    Examples
    --------
    >>> import os, tempfile
    >>> from host.cli import main
    >>> p = os.path.join(tempfile.mkdtemp(), "h.asm")
    >>> _ = open(p, "w").write("halt\\n")
    >>> main(["disasm", p])  # doctest: +ELLIPSIS
    ; disassembly of h.asm (1 instructions) by asm.disassemble
            halt ...
    0
    """
    import asm

    params = parse_params(args.param)
    program = load_program(args.file, params, include_path(args))
    text = asm.disassemble(program)
    if args.json:
        print(json.dumps({"program": program.name, "instructions": len(program),
                          "source": text}, indent=2))
    else:
        sys.stdout.write(text)
    return 0


def register(subparsers: Any) -> None:
    """Add ``asm`` and ``disasm`` to the ``ais5000`` command line.

    Parameters
    ----------
    subparsers : argparse subparsers action
        From ``parser.add_subparsers()``.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="ais5000")
    >>> register(parser.add_subparsers())
    >>> parser.parse_args(["asm", "a.asm", "-I", "lib"]).include_dir
    ['lib']
    """
    p = subparsers.add_parser(
        "asm", help="assemble a source file (object file, listing)",
        description="Assemble an AIS-5000 assembly source. Exit 2 with file:line:column on "
                    "an error.")
    p.add_argument("file", metavar="FILE", help="assembly source (.asm)")
    p.add_argument("-o", "--output", metavar="OUT.aso", default=None,
                   help="write the object file (JSON of the program; .aso or .json; "
                        "default: none written)")
    p.add_argument("--listing", action="store_true",
                   help="print address, encoding, cycles, file:line and source per instruction "
                        "(default: not printed)")
    p.add_argument("--param", action="append", metavar="K=V",
                   help="value for a .param of the program (repeatable; default: none)")
    p.add_argument("--json", action="store_true",
                   help="print a JSON summary (default: text)")
    add_include_dir(p)
    p.set_defaults(func=cmd_asm)

    d = subparsers.add_parser(
        "disasm", help="disassemble an object file or a source",
        description="Print assembly text that assembles back to the same words.")
    d.add_argument("file", metavar="FILE", help="object file (from asm -o) or .asm source")
    d.add_argument("--param", action="append", metavar="K=V",
                   help="value for a .param when FILE is a source (repeatable; default: none)")
    d.add_argument("--json", action="store_true",
                   help="print the text inside a JSON object (default: the text alone)")
    add_include_dir(d)
    d.set_defaults(func=cmd_disasm)
