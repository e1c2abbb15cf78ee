"""A fuzz of the command line: random subcommands with random flags, values and paths drawn
from a hostile vocabulary (tests/strategies_hostile.py), run in a fresh folder each time.

Whatever the arguments: the exit status is 0 or 2 (never 130, never a crash; ``--help`` and
``--version`` exit 0 through argparse's ``SystemExit``); an exit 2
prints exactly one ``ais5000: error:`` line (an assembler error may add its source line and
caret, indented); there is no traceback; and no file appears or changes except the declared
outputs of a successful run.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import re
import stat
import tempfile
from pathlib import Path

from hypothesis import event, given

from host.cli import main
from tests.strategies_hostile import argv, declared_outputs, make_playground

_ASM_PLACE = re.compile(r"^ais5000: error: \S+:\d+:\d+: ")


def _tree(root: Path) -> dict[str, tuple]:
    """Relative path -> (kind, mode, inode, content digest) of everything under ``root``."""
    out = {}
    for folder, dirs, files in os.walk(root):
        for name in dirs + files:
            p = Path(folder, name)
            st = os.lstat(p)
            digest = None
            if stat.S_ISREG(st.st_mode):
                digest = hashlib.sha256(p.read_bytes()).hexdigest()
            elif stat.S_ISLNK(st.st_mode):
                digest = os.readlink(p)
            out[str(p.relative_to(root))] = (stat.S_IFMT(st.st_mode), stat.S_IMODE(st.st_mode),
                                             st.st_ino, digest)
    return out


def _allowed(root: Path, args: list[str]) -> set[str]:
    allowed = set()
    for path in declared_outputs(args):
        if not path or "\x00" in path:
            continue
        real = Path(os.path.realpath(root / path))
        with contextlib.suppress(ValueError):
            allowed.add(str(real.relative_to(root.resolve())))
    return allowed


def _check_stderr(code: int, err: str) -> None:
    assert "Traceback" not in err, err
    if code != 2:
        return
    lines = err.rstrip("\n").split("\n")
    assert lines[0].startswith("ais5000: error: "), err
    if len(lines) > 1:  # only an assembler error shows its source line and a caret
        assert _ASM_PLACE.match(lines[0]) and len(lines) <= 3, err
        assert all(line.startswith("  ") for line in lines[1:]), err


@given(args=argv())
def test_any_command_line_exits_0_or_2_with_one_line_and_no_stray_file(args):
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as d:
        root = Path(d)
        make_playground(root)
        before = _tree(root)
        out, err = io.StringIO(), io.StringIO()
        os.chdir(root)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                try:
                    code = main(list(args))
                except SystemExit as exc:  # --help and --version, as argparse does
                    code = exc.code
        finally:
            os.chdir(cwd)
        after = _tree(root)
        allowed = _allowed(root, list(args))
    event(f"{args[0] if args else '(none)'} exit {code}")
    assert code in (0, 2), (args, code, err.getvalue())
    _check_stderr(code, err.getvalue())
    changed = {k for k in before.keys() | after.keys() if before.get(k) != after.get(k)}
    assert not [k for k in changed if k.endswith(".tmp")], changed
    if code == 2:
        assert not changed, (args, changed, err.getvalue())
    else:
        assert changed <= allowed, (args, changed)
