"""The ``ais5000`` command line.

Each area keeps its subcommands in a module ``host.cli.<area>`` with a function
``register(subparsers)`` that adds them (each sets ``func=handler`` where
``handler(args) -> int``).  Bad input raises :class:`host.errors.UserError` (or
``asm.AsmError`` / ``ais5000.MachineFault``); ``main`` prints it as one line and exits 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from host.errors import UserError

#: The modules that add subcommands, in the order they appear in ``--help``.
SUBCOMMAND_MODULES = [
    "host.cli.run",
    "host.cli.asm",
    "host.cli.morph",
    "host.cli.pond",
    "host.cli.classify",
    "host.cli.match",
    "host.cli.examples",
    "host.cli.batch",
    "host.cli.debug",
]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as argparse does, without usage spam
        raise UserError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="ais5000",
                     description="AIS-5000 linear-array emulator, assembler and "
                                 "photointerpretation methods")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def _user_error_types() -> tuple[type[BaseException], ...]:
    types: list[type[BaseException]] = [UserError]
    try:
        from asm import AsmError

        types.append(AsmError)
    except ImportError:  # pragma: no cover - asm is part of the package
        pass
    from ais5000 import MachineFault

    types.append(MachineFault)
    return tuple(types)


def main(argv: list[str] | None = None) -> int:
    errors = _user_error_types()
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        code = args.func(args)
        return int(code or 0)
    except errors as exc:
        msg = str(exc).strip().splitlines()
        text = msg[0] if msg else type(exc).__name__
        # AsmError messages carry the source line and a caret on the lines after the first
        print(f"ais5000: error: {text}", file=sys.stderr)
        for extra in msg[1:]:
            print(f"  {extra}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ais5000: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


