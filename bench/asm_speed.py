"""Assembler speed: a 2000-line program (unrolled 3x3 erosion rows), assembled, listed and
disassembled, best of a few runs, with the share of the time lark's parser takes.

    python bench/asm_speed.py [--lines 2000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # this checkout's asm

import asm
from asm.assembler import source_lines
from asm.parser import parse_lines

ROW = """\
row{k}: ld   a, [SRC - 1 + r1]
        and  a, a, [SRC + r1]
        and  a, a, [SRC + 1 + r1]
        ld   b, a
        and  b, b, left            ; with the neighbours
        and  a, b, right
        st   [DST + r1], a
        addi r1, r1, 1
        blt  r1, ROWS, row{k}
"""


def program_text(lines: int) -> str:
    head = [".param ROWS", ".plane SRC, ROWS", ".plane DST, ROWS", ".input SRC", ".output DST",
            "        li   r1, 0"]
    body: list[str] = []
    k = 0
    while len(head) + len(body) < lines - 1:
        body += ROW.format(k=k).splitlines()
        k += 1
    return "\n".join(head + body + ["        halt"]) + "\n"


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=2000,
                    help="source lines of the program (default 2000)")
    ap.add_argument("--repeat", type=int, default=5,
                    help="runs of each step; the best is reported (default 5)")
    args = ap.parse_args()
    text = program_text(args.lines)
    n_lines = text.count("\n")
    program = asm.assemble(text, params={"ROWS": 64})  # warm-up: builds the LALR tables
    t_asm = best(lambda: asm.assemble(text, params={"ROWS": 64}), args.repeat)
    t_parse = best(lambda: parse_lines(source_lines(text, "<bench>")), args.repeat)
    t_list = best(lambda: asm.listing(program), args.repeat)
    t_dis = best(lambda: asm.disassemble(program), args.repeat)
    print(f"source lines            {n_lines}")
    print(f"instructions            {len(program)}")
    print(f"assemble                {t_asm * 1e3:8.1f} ms  ({n_lines / t_asm:,.0f} lines/s)")
    print(f"  of which lark parse   {t_parse * 1e3:8.1f} ms  ({t_parse / t_asm:.0%})")
    print(f"listing                 {t_list * 1e3:8.1f} ms")
    print(f"disassemble (+ verify)  {t_dis * 1e3:8.1f} ms")


if __name__ == "__main__":
    main()
