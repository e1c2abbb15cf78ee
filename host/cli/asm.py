"""Subcommands ``ais5000 asm`` (assemble, object file, listing) and ``ais5000 disasm``."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import asm
from ais5000.program import Program
from host.errors import UserError
from host.files import atomic_write_json

_PARAM = re.compile(r"([A-Za-z_.][A-Za-z0-9_.]*)=(.*)\Z")


def parse_params(items: list[str] | None) -> dict[str, int]:
    """``["ROWS=64", "K=0x10"]`` -> ``{"ROWS": 64, "K": 16}``; UserError naming a bad one."""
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


def _read_object(path: Path, text: str) -> Program:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: not an ais5000 object file (invalid JSON: {exc.msg} at "
                        f"line {exc.lineno})") from None
    try:
        return Program.from_dict(data)
    except ValueError as exc:
        raise UserError(f"{path}: {exc}") from None


def load_program(path: str, params: dict[str, int] | None = None) -> Program:
    """An object file (JSON from ``asm -o``) or an assembly source, by content."""
    p = Path(path)
    if not p.exists():
        raise UserError(f"{path}: no such file")
    if p.is_dir():
        raise UserError(f"{path}: is a folder, not a program")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise UserError(f"{path}: not UTF-8 text (neither a source nor an object file)") from None
    except OSError as exc:
        raise UserError(f"{path}: cannot read it ({exc.strerror or exc})") from None
    if text.lstrip().startswith("{"):
        if params:
            raise UserError(f"{path}: --param applies to sources; an object file is "
                            "already assembled")
        return _read_object(p, text)
    return asm.assemble(text, params=params, path=str(path))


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


def cmd_asm(args) -> int:
    params = parse_params(args.param)
    path = Path(args.file)
    if not path.exists():
        raise UserError(f"{args.file}: no such file")
    program = asm.assemble_file(args.file, params=params)
    if args.output:
        atomic_write_json(args.output, program.to_dict())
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


def cmd_disasm(args) -> int:
    params = parse_params(args.param)
    program = load_program(args.file, params)
    text = asm.disassemble(program)
    if args.json:
        print(json.dumps({"program": program.name, "instructions": len(program),
                          "source": text}, indent=2))
    else:
        sys.stdout.write(text)
    return 0


def register(subparsers) -> None:
    """Add ``asm`` and ``disasm`` to the ``ais5000`` command line."""
    p = subparsers.add_parser(
        "asm", help="assemble a source file (object file, listing)",
        description="Assemble an AIS-5000 assembly source. Exit 2 with file:line:column on "
                    "an error.")
    p.add_argument("file", metavar="FILE", help="assembly source (.asm)")
    p.add_argument("-o", "--output", metavar="OUT.aso",
                   help="write the object file (JSON of the program)")
    p.add_argument("--listing", action="store_true",
                   help="print address, encoding, cycles, file:line and source per instruction")
    p.add_argument("--param", action="append", metavar="K=V",
                   help="value for a .param of the program (repeatable)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=cmd_asm)

    d = subparsers.add_parser(
        "disasm", help="disassemble an object file or a source",
        description="Print assembly text that assembles back to the same words.")
    d.add_argument("file", metavar="FILE", help="object file (from asm -o) or .asm source")
    d.add_argument("--param", action="append", metavar="K=V",
                   help="value for a .param when FILE is a source (repeatable)")
    d.add_argument("--json", action="store_true", help="print the text inside a JSON object")
    d.set_defaults(func=cmd_disasm)
