"""Every ``ais5000`` command that README.md and docs/*.md show runs as written.

The rule (docs/index.md, "Writing commands in the docs", says the same for writers):

- Commands live in fenced code blocks (```` ``` ````).  Blocks tagged with a language
  other than ``console``, ``sh``, ``shell`` or ``bash`` (```` ```text ````,
  ```` ```python ````, ...) are never run: mark synopses and sample output ```` ```text ````.
- In a block, a line starting with ``$ `` is a command; the lines after it, up to the next
  ``$ `` line or the end of the block, are the output it shows.
- In a block without ``$ `` lines, every line starting with ``ais5000 `` is a command
  (and no output is shown).
- Only ``ais5000`` commands run (as ``python -m host.cli``, with ``PYTHONPATH`` at the
  checkout, without a shell); other ``$ `` lines (``$ python ...``) are left alone.  A
  command may end in ``| ...`` (what follows the pipe is not run) or ``> FILE`` (the
  output is written to FILE).
- A trailing comment starting ``# exits N`` says the command must exit with status N; by
  default it must exit 0.  Other trailing comments are ignored.
- Each document runs in its own empty temporary folder, after ``ais5000 examples .``
  (unless its first command is an ``ais5000 examples`` command), its commands in document
  order, so a command may use an earlier one's output.

Checked for every command: its exit status; that the files it names after ``-o``,
``--out``, ``--png``, ``--plot``, ``--frames``, ``--truth`` (also as ``-o NAME=FILE``) and
the file names among its positional arguments that were not there before, are written and
not empty (and that a failing command leaves no new file behind); and, for ``$ ``
commands, that every output line the docs show appears in what the command prints
(stdout or stderr; trailing spaces ignored, ``...`` matches anything).
"""

from __future__ import annotations

import itertools
import os
import re
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUN_TAGS = {"", "console", "sh", "shell", "bash"}
OUTPUT_OPTIONS = {"-o", "--out", "--png", "--plot", "--frames", "--truth"}
#: Extensions that make a positional argument a file name.
FILE_SUFFIXES = {".png", ".npy", ".json", ".gif", ".aso", ".asm", ".txt", ".csv", ".npz",
                 ".jpg", ".tif", ".tiff", ".pgm", ".pbm"}
#: Seconds one command may take before the test gives up on it (the docs' commands are
#: chosen to take well under 20 s; this only stops a hung command).
TIMEOUT_S = 300
EXITS = re.compile(r"#\s*exits\s+(\d+)\b")


@dataclass
class Command:
    """One command of a document: where it is, its text, and the output the docs show."""

    doc: str
    line: int
    text: str
    expected_status: int = 0
    shown: list[str] = field(default_factory=list)

    def where(self) -> str:
        return f"{self.doc}:{self.line}: {self.text}"


def _blocks(text: str) -> list[tuple[str, int, list[str]]]:
    """The fenced blocks of a markdown text: (tag, line of the first body line, lines)."""
    blocks = []
    tag, start, body = None, 0, []
    for k, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if tag is None:
            if stripped.startswith("```"):
                tag, start, body = stripped[3:].strip().lower(), k + 1, []
        elif stripped.startswith("```"):
            blocks.append((tag, start, body))
            tag = None
        else:
            body.append(line)
    return blocks


def _command(doc: str, line: int, text: str) -> Command:
    status = EXITS.search(text)
    return Command(doc, line, text.strip(), int(status.group(1)) if status else 0)


def extract(text: str, doc: str = "<doc>") -> list[Command]:
    """The ``ais5000`` commands of a markdown text, by the rule above."""
    found: list[Command] = []
    for tag, start, body in _blocks(text):
        if tag not in RUN_TAGS:
            continue
        dollar = any(line.startswith("$ ") for line in body)
        current: Command | None = None
        for k, line in enumerate(body):
            if dollar and line.startswith("$ "):
                current = None
                cmd = line[2:].strip()
                if cmd.startswith("ais5000 ") or cmd == "ais5000":
                    current = _command(doc, start + k, cmd)
                    found.append(current)
            elif dollar:
                if current is not None:
                    current.shown.append(line.rstrip())
            elif line.startswith("ais5000 "):
                found.append(_command(doc, start + k, line))
    return found


def _documents() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


#: Documents whose commands need files the document itself defines (``File `name`:``
#: blocks, one of them a one-line change to another), run instead by a test of their own
#: that writes those files and checks every printed line exactly.
OWN_TESTS = {"docs/debugging.md": "tests/test_debugger.py::"
                                  "test_the_chapter_runs_and_prints_what_it_shows"}


def _with_commands() -> list[str]:
    return [str(p.relative_to(ROOT)) for p in _documents()
            if extract(p.read_text(encoding="utf-8"), p.name)
            and str(p.relative_to(ROOT)) not in OWN_TESTS]


@pytest.mark.parametrize("doc", sorted(OWN_TESTS))
def test_documents_left_to_their_own_test_are_run_there(doc):
    path, _, name = OWN_TESTS[doc].partition("::")
    text = (ROOT / path).read_text(encoding="utf-8")
    assert f"def {name}(" in text and doc.split("/")[-1] in text


def _split(cmd: Command) -> tuple[list[str], str | None]:
    """Arguments after ``ais5000`` and the file stdout goes to (``> FILE``), if any."""
    words = shlex.split(cmd.text, comments=True)
    if "|" in words:
        words = words[: words.index("|")]
    redirect = None
    if ">" in words:
        k = words.index(">")
        redirect, words = words[k + 1], words[:k]
    return words[1:], redirect


def _named_outputs(args: list[str]) -> list[str]:
    names = []
    for option, value in itertools.pairwise(args):
        if option in OUTPUT_OPTIONS and not value.startswith("-"):
            names.append(value.split("=", 1)[1] if "=" in value else value)
    return names


def _positional_files(args: list[str]) -> list[str]:
    """Words that look like file names (an option's value included: an input that exists
    is left alone, and a missing input makes the command fail anyway)."""
    return [word for word in args if not word.startswith("-") and "=" not in word
            and Path(word).suffix.lower() in FILE_SUFFIXES]


def _shown_line_found(shown: str, actual: list[str]) -> bool:
    pattern = re.compile(".*".join(re.escape(part) for part in shown.split("...")) + r"\s*")
    return any(pattern.fullmatch(line.rstrip()) for line in actual)


def _env() -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg", COLUMNS="100")


def run_command(cmd: Command, folder: Path) -> tuple[list[str], float]:
    """Run one command in ``folder``; return what is wrong with it (empty when nothing)
    and the seconds it took."""
    args, redirect = _split(cmd)
    named = _named_outputs(args)
    candidates = set(named) | set(_positional_files(args)) | ({redirect} if redirect else set())
    before = {name: (folder / name).stat().st_mtime_ns
              for name in candidates if (folder / name).exists()}
    t0 = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, "-m", "host.cli", *args], cwd=folder,
                              env=_env(), capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return [f"{cmd.where()}\n    did not finish in {TIMEOUT_S} s"], time.perf_counter() - t0
    seconds = time.perf_counter() - t0
    if redirect:
        (folder / redirect).write_text(proc.stdout, encoding="utf-8")
    problems = []
    if proc.returncode != cmd.expected_status:
        tail = (proc.stderr.strip().splitlines() or [""])[-1]
        problems.append(f"exit status {proc.returncode}, expected {cmd.expected_status}: "
                        f"{tail}")
    for name in sorted(candidates - {redirect}):
        path = folder / name
        written = (path.exists() and path.stat().st_size > 0
                   and path.stat().st_mtime_ns != before.get(name))
        must_write = name in named or name not in before
        if cmd.expected_status != 0:
            if name not in before and path.exists():
                problems.append(f"failed but left {name} behind")
        elif must_write and not written:
            problems.append(f"did not write {name}")
    if "|" not in shlex.split(cmd.text, comments=True):
        actual = (proc.stdout + "\n" + proc.stderr).splitlines()
        problems += [f"printed no line like: {line.strip()}" for line in cmd.shown
                     if line.strip() and not _shown_line_found(line, actual)]
    return [f"{cmd.where()}\n    " + "\n    ".join(problems)] if problems else [], seconds


def test_the_rule_on_a_sample():
    sample = "\n".join([
        "```", "ais5000 examples .", "ais5000 asm bad.asm   # exits 2: a caret", "python x.py",
        "```",
        "```text", "ais5000 asm FILE [-o OUT]", "```",
        "```console", "$ ais5000 run a.asm --stats", "cycles 3 ...", "$ ls", "a.asm", "```",
        "```python", "ais5000 = 1", "```",
    ])
    cmds = extract(sample, "sample.md")
    assert [c.text for c in cmds] == ["ais5000 examples .",
                                      "ais5000 asm bad.asm   # exits 2: a caret",
                                      "ais5000 run a.asm --stats"]
    assert [c.expected_status for c in cmds] == [0, 2, 0]
    assert [c.line for c in cmds] == [2, 3, 10]
    assert cmds[2].shown == ["cycles 3 ..."]
    assert _shown_line_found("cycles 3 ...", ["cycles 3  emulator 1.2 ms"])
    assert not _shown_line_found("cycles 3 ...", ["cycles 4  emulator 1.2 ms"])


def test_outputs_are_found_among_the_arguments():
    args = shlex.split("run p.asm -i SRC=in.png -o DST=out.png --plot f.png --k 1 x.png")
    assert _named_outputs(args) == ["out.png", "f.png"]
    assert _positional_files(args) == ["p.asm", "f.png", "x.png"]
    assert _split(Command("d", 1, "ais5000 run p.asm | grep x # note"))[0] == ["run", "p.asm"]
    assert _split(Command("d", 1, "ais5000 asm p.asm > l.txt")) == (["asm", "p.asm"], "l.txt")


@pytest.mark.parametrize("doc", ["README.md", "docs/tutorial.md"])
def test_the_first_pages_show_commands(doc):
    assert len(extract((ROOT / doc).read_text(encoding="utf-8"), doc)) >= 5


@pytest.mark.slow
@pytest.mark.parametrize("doc", _with_commands())
def test_every_command_of_the_document_runs_as_written(doc, tmp_path):
    folder = tmp_path / "work"
    folder.mkdir()
    commands = extract((ROOT / doc).read_text(encoding="utf-8"), doc)
    if _split(commands[0])[0][:1] != ["examples"]:
        setup = subprocess.run([sys.executable, "-m", "host.cli", "examples", "."],
                               cwd=folder, env=_env(), capture_output=True, text=True,
                               timeout=TIMEOUT_S)
        assert setup.returncode == 0, setup.stderr
    failures: list[str] = []
    for cmd in commands:
        problems, seconds = run_command(cmd, folder)
        print(f"{seconds:6.1f} s  {cmd.where()}")
        failures += problems
    assert not failures, f"{len(failures)} command(s) of {doc} fail:\n" + "\n".join(failures)


@pytest.mark.parametrize("script", ["emulator.py", "instructions.py", "asm_speed.py"])
def test_a_benchmark_answers_help_without_running(script):
    # docs/benchmarks.md names these scripts; --help must print usage and return at once
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / script), "--help"],
                          cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage:")
    assert "ns a cycle" not in proc.stdout and "cycles/s" not in proc.stdout
