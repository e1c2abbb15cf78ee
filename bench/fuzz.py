"""Mutation fuzz of the assembler: every source must assemble or raise AsmError, fast.

Mutates the bundled programs (programs/*.asm) and small generated sources (byte flips,
token deletions and duplications, hostile directives: nested .rept, huge literals,
includes of absolute, ``..`` and device paths, doubling macros) and feeds them to
``asm.assemble``; every ``--cli-every``-th case also goes through ``python -m host.cli asm
FILE``, whose exit code must be 0 or 2.

    PYTHONPATH=. python bench/fuzz.py [--cases N] [--seed S] [--cli-every K]
"""

from __future__ import annotations

import argparse
import os
import random
import re
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

import asm

ROOT = Path(__file__).resolve().parent.parent
HOSTILE = [
    ".rept 65536\n.rept 65536\n halt\n.endr\n.endr", ".equ Z, " + "9" * 5000,
    '.include "/etc/passwd"', '.include "../../etc/passwd"', '.include "/dev/zero"',
    '.include "/proc/self/environ"', ".equ B, 0x7fffffffffffffff * 3",
    "".join(f".equ A{k + 1}, A{k} * A{k}\n" for k in range(31)).replace("A0 * A0", "3 * 3"),
    ".macro D0 x\n li r1, x\n.endm\n" + "".join(
        f".macro D{k + 1} x\n D{k} (x)+(x)\n.endm\n" for k in range(20)) + " D20 1",
    ".macro R\n R\n.endm\n R", "\x1b[2J\x07", "\0", "\udcff",
    " li r1, " + "(" * 3000 + "1" + ")" * 3000, " li r1, " + "1+" * 40000 + "1",
    ".rept 65536\n halt\n.endr", "\n" * 60000, "x" * 100_000 + ":",
]
GENERATED = [" li r1, {n}", " addi r1, r1, {n}", "l{n}: ld a, [{n} + r1]", ".equ K{n}, {n} * 3",
             " lut a, {n}, a, b, c", ".rept {n}\n halt\n.endr", " b l{n}", ".plane P{n}, {n}",
             ".macro M{n} x\n li r2, x\n.endm\n M{n} {n}", " halt", ".word {n}"]
TOKEN = re.compile(r"\s+|[A-Za-z0-9_.]+|.", re.DOTALL)


def seeds() -> list[tuple[str, str]]:
    """(text, path) of each bundled program."""
    paths = sorted((ROOT / "programs").glob("*.asm"))
    return [(p.read_text(encoding="utf-8"), str(p)) for p in paths]


def generated(rng: random.Random) -> str:
    return "\n".join(rng.choice(GENERATED).format(n=rng.choice([0, 1, 3, 255, 65536, -1, 1 << 40]))
                     for _ in range(rng.randint(1, 12)))


def mutate(rng: random.Random, text: str) -> str:
    for _ in range(rng.randint(1, 4)):
        kind = rng.randrange(5)
        if kind == 0 and text:  # byte flip
            data = bytearray(text.encode("utf-8", "surrogatepass"))
            i = rng.randrange(len(data))
            data[i] ^= 1 << rng.randrange(8)
            text = data.decode("utf-8", "replace")
        elif kind in (1, 2):  # token deletion / duplication
            toks = TOKEN.findall(text)
            if toks:
                i = rng.randrange(len(toks))
                toks[i] = "" if kind == 1 else toks[i] * rng.randint(2, 4)
                text = "".join(toks)
        else:  # a hostile line
            lines = text.split("\n")
            lines.insert(rng.randint(0, len(lines)), rng.choice(HOSTILE))
            text = "\n".join(lines)
    return text


def cli_module() -> list[str] | None:
    for module in ("host.cli",):
        probe = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True,
                               check=False, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)})
        if probe.returncode == 0:
            return [sys.executable, "-m", module]
    print("note: 'python -m host.cli' does not run here (is host moving?); CLI cases skipped")
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=2000, help="number of cases (default 2000)")
    ap.add_argument("--seed", type=int, default=None, help="random seed (default: drawn, printed)")
    ap.add_argument("--cli-every", type=int, default=50, help="run every K-th case via the CLI "
                    "(default %(default)s)")
    args = ap.parse_args(argv)
    seed = args.seed if args.seed is not None else random.SystemRandom().randrange(1 << 32)
    print(f"seed {seed} (rerun with --seed {seed})", flush=True)
    rng = random.Random(seed)
    bases = seeds()
    cli = cli_module() if args.cli_every > 0 else None
    counts = {"assembled": 0, "AsmError": 0, "other": 0}
    others: list[tuple[int, str, str]] = []
    slowest = (0.0, -1, "")
    exits: dict[int, int] = {}
    bad_exits: list[tuple[int, int, str]] = []
    work = Path(tempfile.mkdtemp(prefix="asmfuzz-"))
    start = time.perf_counter()
    for case in range(args.cases):
        if rng.random() < 0.7:
            text, path = rng.choice(bases)
        else:
            text, path = generated(rng), None
        source = mutate(rng, text)
        t0 = time.perf_counter()
        try:
            asm.assemble(source, path=path)
            counts["assembled"] += 1
        except asm.AsmError:
            counts["AsmError"] += 1
        except Exception:
            counts["other"] += 1
            if len(others) < 5:
                others.append((case, source, traceback.format_exc(limit=3)))
        took = time.perf_counter() - t0
        if took > slowest[0]:
            slowest = (took, case, source)
        if cli is not None and case % args.cli_every == 0:
            f = work / f"case{case}.asm"
            f.write_text(source, encoding="utf-8", errors="surrogateescape")
            r = subprocess.run([*cli, "asm", str(f)], capture_output=True, check=False, cwd=ROOT,
                               env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=60)
            exits[r.returncode] = exits.get(r.returncode, 0) + 1
            if r.returncode not in (0, 2):
                bad_exits.append((case, r.returncode, r.stderr.decode(errors="replace")[-500:]))
        if (case + 1) % 1000 == 0:
            print(f"{case + 1} cases, {time.perf_counter() - start:.0f} s: {counts}", flush=True)
    print(f"cases {args.cases}: assembled {counts['assembled']}, AsmError {counts['AsmError']}, "
          f"other exceptions {counts['other']}")
    print(f"slowest case {slowest[1]}: {slowest[0]:.3f} s (limit 2 s)")
    if cli is not None:
        print("CLI exit codes: " + ", ".join(f"{k}: {v}" for k, v in sorted(exits.items())))
    for case, source, tb in others:
        repro = work / f"other{case}.asm"
        repro.write_text(source, encoding="utf-8", errors="surrogateescape")
        print(f"--- case {case} raised (reproducer {repro}):\n{tb}")
    for case, code, err in bad_exits[:5]:
        print(f"--- case {case}: CLI exit {code}:\n{err}")
    ok = counts["other"] == 0 and slowest[0] < 2.0 and not bad_exits
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
