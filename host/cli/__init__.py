"""The ``ais5000`` command line.

Each area keeps its subcommands in a module ``host.cli.<area>`` with a function
``register(subparsers)`` that adds them (each sets ``func=handler`` where
``handler(args) -> int``).  Bad input raises :class:`host.errors.UserError` (or
``asm.AsmError`` / ``ais5000.MachineFault``); ``main`` prints it as one line and exits 2.
Ctrl-C prints ``ais5000: interrupted`` and exits 130; outputs are written atomically, so
neither leaves a partial file.

This module also holds the option types and checks the subcommands share
(:func:`count_type`, :func:`pes_count`, :func:`add_include_dir`, :func:`check_outputs`,
:func:`check_machine_size`).
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import importlib
import os
import sys
from collections.abc import Callable, Iterator, Mapping
from typing import Any, NoReturn

from host.errors import UserError

#: The modules that add subcommands, in the order they appear in ``--help``.
SUBCOMMAND_MODULES = [
    "host.cli.run",
    "host.cli.asm",
    "host.cli.morph",
    "host.cli.pond",
    "host.cli.classify",
    "host.cli.match",
    "host.cli.scene",
    "host.cli.detect",
    "host.cli.batch",
    "host.cli.examples",
    "host.cli.verify",
    "host.cli.debug",
]

#: Largest emulated PE memory a command builds, in bytes of host memory (2 GiB).
MAX_MACHINE_BYTES = 2 << 30


def version() -> str:
    """The installed version of the ``ais5000`` package ("0+unknown" if not installed).

    Returns
    -------
    str
        E.g. ``"0.1.0"``.

    Examples
    --------
    >>> isinstance(version(), str)
    True
    """
    try:
        from importlib.metadata import PackageNotFoundError
        from importlib.metadata import version as _version

        return _version("ais5000")
    except (ImportError, PackageNotFoundError):
        return "0+unknown"


def count_type(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse type: an integer in ``lo..hi``, written ``1000``, ``0x10`` or ``1e7``.

    Parameters
    ----------
    lo, hi : int
        The allowed range (inclusive).

    Returns
    -------
    callable
        ``str -> int``, raising :class:`argparse.ArgumentTypeError` with the range.

    Examples
    --------
    >>> count_type(1, 100)("1e2")
    100
    >>> count_type(1, 100)("-5")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: -5 is outside the allowed range 1..100
    """
    def parse(text: str) -> int:
        value: int | None
        try:
            value = int(text, 0)
        except ValueError:
            try:
                f = float(text)
                value = int(f) if f.is_integer() else None
            except (ValueError, OverflowError):
                value = None
        if value is None:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer (allowed range "
                                             f"{lo}..{hi})")
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{text} is outside the allowed range {lo}..{hi}")
        return value

    parse.__name__ = "integer"
    return parse


def pes_count(text: str) -> int:
    """An argparse type for ``--pes``: a multiple of 8 from 8 to 8192.

    Parameters
    ----------
    text : str
        The value as given.

    Returns
    -------
    int
        The number of PEs.

    Raises
    ------
    argparse.ArgumentTypeError
        For anything else.

    Examples
    --------
    >>> pes_count("64")
    64
    """
    value = count_type(8, 8192)(text)
    if value % 8:
        raise argparse.ArgumentTypeError(f"{text} is not a multiple of 8 (allowed: 8, 16, ..., "
                                         "8192)")
    return value


def add_include_dir(p: argparse.ArgumentParser) -> None:
    """Add ``-I DIR`` / ``--include-dir DIR`` (repeatable) to a subcommand.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.

    Examples
    --------
    >>> p = argparse.ArgumentParser()
    >>> add_include_dir(p)
    >>> p.parse_args(["-I", "a", "--include-dir", "b"]).include_dir
    ['a', 'b']
    """
    p.add_argument("-I", "--include-dir", action="append", metavar="DIR", default=None,
                   help="a folder searched for .include files (repeatable; default: "
                        "only the including file's folder)")


def include_path(args: argparse.Namespace) -> list[str] | None:
    """The ``-I`` folders (each checked to be a folder), or None when none was given.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of a subcommand with :func:`add_include_dir`.

    Returns
    -------
    list of str or None
        The folders.

    Raises
    ------
    host.errors.UserError
        If one is not a folder.

    Examples
    --------
    >>> include_path(argparse.Namespace(include_dir=None)) is None
    True
    """
    dirs = getattr(args, "include_dir", None)
    if not dirs:
        return None
    for d in dirs:
        if not os.path.isdir(d):
            raise UserError(f"--include-dir {d}: no such folder")
    return list(dirs)


def check_outputs(images: Mapping[str, str], others: Mapping[str, str] | None = None) -> None:
    """Check every output path before a command runs (see :mod:`host.files`).

    Parameters
    ----------
    images : mapping
        Flag (e.g. ``"--output DST"``) -> path of an image or array output (.png/.npy).
    others : mapping, optional
        Flag -> path of another output (a trace, a JSON file).

    Raises
    ------
    host.errors.UserError
        For the first path refused, or two outputs that are the same file.

    Examples
    --------
    >>> check_outputs({"--output A": "a.png", "--output B": "a.png"})
    Traceback (most recent call last):
    ...
    host.errors.UserError: --output B a.png: the same file as --output A
    """
    from host.files import check_output_path
    from host.images import check_output_image

    seen: dict[str, str] = {}
    for what, path in {**images, **(others or {})}.items():
        if what in images:
            target = check_output_image(path, what)
        else:
            target = check_output_path(path, what=what)
        key = os.path.normcase(str(target))
        if key in seen:
            raise UserError(f"{what} {path}: the same file as {seen[key]}")
        seen[key] = what


def check_machine_size(pes: int, mem_bits: int | None) -> None:
    """Refuse a machine whose PE memory would take more than :data:`MAX_MACHINE_BYTES`.

    Parameters
    ----------
    pes : int
        Number of PEs.
    mem_bits : int or None
        Bits per PE (None: the default).

    Raises
    ------
    host.errors.UserError
        If ``--mem-bits`` is not positive or the memory is too large.

    Examples
    --------
    >>> check_machine_size(8192, 1 << 23)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    host.errors.UserError: --mem-bits 8388608: 8192 PEs x 8388608 bits take 8589934592 ...
    """
    if mem_bits is None:
        return
    if mem_bits < 1:
        raise UserError(f"--mem-bits {mem_bits}: must be at least 1")
    need = mem_bits * (-(-pes // 64)) * 8
    if need > MAX_MACHINE_BYTES:
        raise UserError(f"--mem-bits {mem_bits}: {pes} PEs x {mem_bits} bits take {need} bytes "
                        f"of host memory, more than the limit of {MAX_MACHINE_BYTES}")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, exit 2, without usage spam
        command = self.prog.removeprefix("ais5000").strip()
        raise UserError(f"{command}: {message}" if command else message)


class _VersionAction(argparse._VersionAction):
    """``--version``: print ``ais5000 X.Y.Z`` and exit; looks the version up only then
    (importlib.metadata takes longer to load than the whole parser)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        self.version = f"ais5000 {version()}"
        super().__call__(parser, namespace, values, option_string)


def build_parser() -> argparse.ArgumentParser:
    """The ``ais5000`` argument parser with every subcommand.

    Returns
    -------
    argparse.ArgumentParser
        The parser.

    Examples
    --------
    >>> build_parser().prog
    'ais5000'
    """
    parser = _Parser(prog="ais5000",
                     description="AIS-5000 linear-array emulator, assembler and "
                                 "photointerpretation methods")
    parser.add_argument("--version", action=_VersionAction,
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    with _remembered_translations():
        for name in SUBCOMMAND_MODULES:
            importlib.import_module(name).register(sub)
    return parser


@contextlib.contextmanager
def _remembered_translations() -> Iterator[None]:
    """While the parser is built, argparse's gettext lookups remember their answers.

    argparse passes every message through :func:`gettext.gettext`, which searches the disk
    for message catalogues on each call: a third of the time to build the parser.  The
    answers cannot change while it is built, so each is looked up once.
    """
    saved = getattr(argparse, "_", None)
    if saved is None:  # an argparse without it: nothing to speed up
        yield
        return
    argparse._ = functools.lru_cache(maxsize=None)(saved)  # type: ignore[attr-defined]
    try:
        yield
    finally:
        argparse._ = saved  # type: ignore[attr-defined]


def _user_error_types() -> tuple[type[BaseException], ...]:
    """UserError, and AsmError / MachineFault once their packages are loaded.

    Neither can be raised before its package is imported, so looking them up only then
    keeps ``ais5000 --help`` from loading the assembler and the emulator.
    """
    types: list[type[BaseException]] = [UserError]
    if "asm" in sys.modules:
        from asm import AsmError

        types.append(AsmError)
    if "ais5000" in sys.modules:
        from ais5000 import MachineFault

        types.append(MachineFault)
    return tuple(types)


def _print_error(exc: BaseException) -> None:
    if isinstance(exc, UserError):  # one line, whatever a path in it holds
        msg = [str(exc).strip().replace("\r", "\\r").replace("\n", "\\n")]
    else:
        msg = str(exc).strip().splitlines()
    text = msg[0] if msg and msg[0] else type(exc).__name__
    print(f"ais5000: error: {text}", file=sys.stderr)
    # AsmError messages carry the source line and a caret on the lines after the first
    for extra in msg[1:]:
        print(f"  {extra}", file=sys.stderr)


def _os_error_text(exc: OSError) -> str:
    reason = "permission denied" if isinstance(exc, PermissionError) else \
        (exc.strerror or str(exc)).lower()
    return f"{exc.filename}: {reason}" if exc.filename else reason


def _quiet_stdout() -> None:
    """After a broken pipe, point stdout at /dev/null so the exit flush stays silent."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


def _exit_now(code: int) -> None:
    """Flush and leave at once (after Ctrl-C, interpreter shutdown takes ~0.6 s with numba).

    Nothing is left to clean up: outputs are written atomically and their temporary files
    were removed while the interrupt unwound.
    """
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def _handle_error(exc: Exception) -> int:
    """The exit status of a failed command, after its one-line message; re-raise a bug."""
    if isinstance(exc, _user_error_types()):
        _print_error(exc)
        return 2
    if isinstance(exc, BrokenPipeError):
        _quiet_stdout()
        return 0
    if isinstance(exc, OSError):
        print(f"ais5000: error: {_os_error_text(exc)}", file=sys.stderr)
        return 2
    if isinstance(exc, MemoryError):
        print("ais5000: error: out of memory (the input or the machine is too large)",
              file=sys.stderr)
        return 2
    raise exc


def _catch_ctrl_c() -> None:
    """On the real command line, a Ctrl-C also sets :data:`host.errors.interrupt_requested`
    (checked before every slice of a run), so that it stops the run even when a library
    swallowed the KeyboardInterrupt while the command was starting; a SIGINT the parent
    ignores stays ignored."""
    import signal
    import threading

    from host.errors import interrupt_requested

    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        return

    def on_sigint(signum, frame):
        interrupt_requested.set()
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, on_sigint)


def main(argv: list[str] | None = None) -> int:
    """Run the ``ais5000`` command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 2 on bad input (one ``ais5000: error: ...`` line on stderr), 130
        when interrupted (``ais5000: interrupted``).

    Raises
    ------
    SystemExit
        With status 0 after ``--help`` or ``--version`` (argparse's behaviour).

    Examples
    --------
    >>> main(["run", "--max-cycles", "-5", "invert"])
    2
    """
    if argv is None:
        _catch_ctrl_c()
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        code = args.func(args)
        return int(code or 0)
    except Exception as exc:
        return _handle_error(exc)
    except KeyboardInterrupt:
        print("ais5000: interrupted", file=sys.stderr)
        if argv is None:  # the real command line: leave now, not after a slow shutdown
            _exit_now(130)
        return 130
    # --help and --version leave through argparse's SystemExit(0), as callers expect
