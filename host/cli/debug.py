"""Subcommand ``debug``: the debugger of :mod:`host.debugger` at a prompt or from a script.

``ais5000 debug prog.asm -i SRC=in.png`` loads the program and its inputs as ``ais5000 run``
does and gives a prompt with readline history and completion (Python's :mod:`cmd`);
``--commands FILE`` runs the commands of FILE instead, echoing each after ``(ais5000)``,
and exits.  A bad command prints one line and the session goes on.
"""

from __future__ import annotations

import cmd
import sys
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from host.errors import UserError

if TYPE_CHECKING:
    from host.debugger import Debugger

PROMPT = "(ais5000) "

HELP = """commands:
  step [n]            run n instructions (default 1)      (s)
  next                step, running a call through to its return  (n)
  continue            run to a breakpoint, watchpoint, halt, sync or fault  (c)
  break LABEL | FILE:LINE | @CYCLE                         (b)
  watch rN | a..e | [ADDR] | PLANE[+ROW]   stop when it changes
  delete N, info      remove / list breakpoints and watchpoints
  print rN | a..e | pc | flag | cycles | [ADDR] | PLANE[+ROW]   (/b: bytes per group)  (p)
  show PLANE [--png FILE]   a plane as text, or as a PNG
  save FILE, diff FILE      save the state / compare with a saved state
  list                the listing around pc, with cycles  (l)
  reverse-step [n]    go back n instructions (rs)
  where, help, quit"""


class Shell(cmd.Cmd):
    """The interactive prompt: every line goes to :meth:`Debugger.command`."""

    prompt = PROMPT

    def __init__(self, debugger: Debugger, stdin: IO[str] | None = None,
                 stdout: IO[str] | None = None):
        super().__init__(stdin=stdin, stdout=stdout)
        self.debugger = debugger

    def _say(self, text: str) -> None:
        if text:
            self.stdout.write(text + "\n")

    def default(self, line: str) -> bool:  # type: ignore[override]
        # cmd.Cmd.onecmd returns what default returns; True ends cmdloop
        if line.strip() in ("quit", "q", "EOF", "exit"):
            return True
        self._say(self.debugger.command(line))
        return False

    def emptyline(self) -> bool:
        return False

    def do_help(self, arg: str) -> bool | None:
        self._say(HELP)
        return None

    def completenames(self, text: str, *ignored: Any) -> list[str]:
        from host.debugger import COMMANDS

        return [c for c in (*COMMANDS, "help", "quit") if c.startswith(text)]

    def completedefault(self, text: str, line: str, begidx: int, endidx: int) -> list[str]:
        p = self.debugger.program
        names = [*p.labels, *p.planes, "a", "b", "c", "d", "e", "pc", "flag", "cycles",
                 *(f"r{k}" for k in range(16))]
        return sorted({n for n in names if n.startswith(text)})


def _subsections(args) -> int:
    """``--subsections`` as a number: ``auto`` counts the inputs' columns."""
    import math

    from host.cli.run import _subsections_flag

    value = _subsections_flag(args.subsections)
    if value != "auto":
        return int(value)
    from host.images import load_array

    widths = [load_array(path).shape[1] for path in
              (a.split("=", 1)[1] for a in (args.input or []) if "=" in a)]
    pes = args.pes or 1024
    return max(1, math.ceil(max(widths, default=pes) / pes))


def register(sub) -> None:
    """Add the ``debug`` subcommand (step through a program on the traced executor).

    Parameters
    ----------
    sub : argparse subparsers action
        From ``parser.add_subparsers()``.
    """
    from host.cli.run import _add_program_args

    p = sub.add_parser("debug", help="step through a program: breakpoints, watchpoints, "
                                     "planes, stepping back",
                       description="Debug a program on the emulated machine (traced "
                                   "executor). Inputs load as for 'ais5000 run'.")
    _add_program_args(p, traced=True)
    p.add_argument("--commands", metavar="FILE", default=None,
                   help="run the commands in FILE (one a line) instead of a prompt "
                        "(default: the prompt)")
    p.set_defaults(func=cmd_debug)


def run_script(debugger: Debugger, lines: list[str], out: IO[str]) -> None:
    """Run command lines as the prompt would, echoing each after the prompt.

    Parameters
    ----------
    debugger : Debugger
    lines : list of str
        Blank lines and lines starting with ``#`` are skipped; ``quit`` ends the script.
    out : text file

    Examples
    --------
    >>> import io
    >>> from host.debugger import Debugger
    >>> buf = io.StringIO()
    >>> run_script(Debugger("li r2, 5\\nhalt", pes=8), ["step", "print r2", "quit"], buf)
    >>> print(buf.getvalue(), end="")
    (ais5000) step
    cycle=1 pc=1 <source>:2  halt
    (ais5000) print r2
    r2 = 5
    (ais5000) quit
    """
    shell = Shell(debugger, stdout=out)
    for line in lines:
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        out.write(PROMPT + text + "\n")
        if text in ("help", "?"):
            shell.do_help("")
            continue
        if shell.default(text):
            break


def cmd_debug(args) -> int:
    """``ais5000 debug``: load the program and inputs, then run the prompt or ``--commands``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status (0).
    """
    from host.cli.run import _prepare_inputs
    from host.debugger import Debugger

    arrays, program = _prepare_inputs(args)
    debugger = Debugger(program, arrays, pes=args.pes, mem_bits=args.mem_bits,
                        subsections=_subsections(args))
    if args.commands is not None:
        path = Path(args.commands)
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise UserError(f"--commands {path}: cannot read it ({exc})") from None
        run_script(debugger, lines, sys.stdout)
        return 0
    shell = Shell(debugger)
    shell.intro = (f"debugging {debugger.program.name}: {len(debugger.program)} instructions, "
                   f"{debugger.machine.pes} PEs; help lists the commands\n{debugger.where()}")
    try:
        shell.cmdloop()
    except KeyboardInterrupt:
        sys.stdout.write("\n")
    return 0
