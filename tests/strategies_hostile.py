"""Hypothesis strategies for hostile command lines: a vocabulary of good and bad paths,
names and values, and whole ``ais5000`` argument lists built from it.

:func:`make_playground` fills a folder with the files the vocabulary names.
"""

from __future__ import annotations

import itertools
import json
import os
import stat
from pathlib import Path

import numpy as np
from hypothesis import strategies as st
from PIL import Image

IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0

SOURCE = """\
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, 0
row:    ld   a, [SRC + r1]
        not  a, a
        st   [DST + r1], a
        addi r1, r1, 1
        blt  r1, ROWS, row
        halt
"""

#: Files that exist in the playground, as inputs or programs.
INPUTS = ["in.npy", "in.png", "grey.png", "m16.png", "big16.png", "zip.npy", "struct.npy",
          "cube.npy", "cplx.npy", "empty.npy", "dir", "dir/", "missing.png", "fifo.png",
          "hl.png", "link.png", "p.asm", "obj.aso", "nan.npy"]
#: Programs: good, bad, and things that are not programs.
PROGRAMS = ["p.asm", "obj.aso", "src.aso", "bad.asm", "blob.asm", "bad.aso", "invert",
            "erode3_square", "nope", "dir", "missing.asm", "fifo.png", "in.npy", "obj.asm"]
#: Output paths: good, refused, and hostile.
OUTPUTS = ["out.png", "out.npy", "dir/out.png", "x.txt", "x.npz", "out.jpg", "noext", "dir",
           "dir/", ".", "nodir/out.png", "fifo.png", "hl.png", "link.png", "in.npy/o.png",
           "a" * 250 + ".png", "a" * 300 + ".png", "", "bad\x00.png", "new.aso", "t.txt",
           "p.asm", "dangling.png"] + (["dev.png", "devlink.png"] if IS_ROOT else [])
NAMES = ["SRC", "DST", "X", "", "SRC=in.npy"]
INTS = ["0", "1", "8", "12", "64", "-5", "1e3", "1e20", "2**63", "0x10", "x", "1.5", ""]


def make_playground(folder: Path) -> None:
    """Create the files :data:`INPUTS`, :data:`PROGRAMS` and :data:`OUTPUTS` name."""
    import asm

    np.save(folder / "in.npy", np.eye(8, dtype=bool))
    Image.fromarray((np.eye(8) * 255).astype(np.uint8)).save(folder / "in.png")
    Image.fromarray((np.arange(64) * 4).astype(np.uint8).reshape(8, 8)).save(folder / "grey.png")
    Image.fromarray(np.eye(8, dtype=np.uint16)).save(folder / "m16.png")
    Image.fromarray(np.eye(8, dtype=np.uint16) * 999).save(folder / "big16.png")
    np.savez(folder / "z.npz", a=np.eye(2))
    os.replace(folder / "z.npz", folder / "zip.npy")
    np.save(folder / "struct.npy", np.zeros((2, 2), dtype=[("a", "i4")]))
    np.save(folder / "cube.npy", np.zeros((2, 2, 2), bool))
    np.save(folder / "cplx.npy", np.zeros((8, 8), complex))
    np.save(folder / "nan.npy", np.full((8, 8), np.nan))
    (folder / "empty.npy").write_bytes(b"")
    (folder / "dir").mkdir()
    os.mkfifo(folder / "fifo.png")
    (folder / "hl.png").write_bytes(b"linked")
    os.link(folder / "hl.png", folder / "hl2.png")
    os.symlink("in.png", folder / "link.png")
    os.symlink("gone/x.png", folder / "dangling.png")
    if IS_ROOT:
        os.mknod(folder / "dev.png", 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        os.symlink("dev.png", folder / "devlink.png")
    (folder / "p.asm").write_text(SOURCE)
    (folder / "src.aso").write_text(SOURCE)
    obj = json.dumps(asm.assemble(SOURCE, params={"ROWS": 8}).to_dict())
    (folder / "obj.aso").write_text(obj)
    (folder / "obj.asm").write_text(obj)
    (folder / "bad.asm").write_text("halt\n  frob a, b\n")
    (folder / "blob.asm").write_bytes(bytes(range(256)))
    (folder / "bad.aso").write_text("{nope")
    (folder / "t.txt").write_text("an old trace\n")
    os.chmod(folder / "t.txt", 0o600)


def _assign(names: list[str], values: list[str]) -> st.SearchStrategy[str]:
    return st.builds(lambda n, v: f"{n}={v}", st.sampled_from(names), st.sampled_from(values))


def _flag(flag: str, values: st.SearchStrategy[str]) -> st.SearchStrategy[list[str]]:
    return st.builds(lambda v: [flag, v], values)


def _switch(flag: str) -> st.SearchStrategy[list[str]]:
    return st.just([flag])


def _flags(options: list[st.SearchStrategy[list[str]]]) -> st.SearchStrategy[list[str]]:
    return st.lists(st.one_of(options), max_size=6).map(lambda xs: [t for x in xs for t in x])


_INT = st.sampled_from(INTS)
_PARAMS = st.one_of(_assign(["ROWS", "COLS", "K", ""], INTS), st.sampled_from(["ROWS", "=5"]))
_COMMON = [
    _flag("-i", _assign(NAMES, INPUTS)), _flag("--param", _PARAMS),
    _flag("--pes", st.sampled_from(["8", "16", "12", "0", "9000", "1e3", "x"])),
    _flag("--mem-bits", st.sampled_from(["1", "64", "100000", "-1", "x"])),
    _flag("--max-cycles", _INT), _flag("--threshold", _INT),
    _flag("-I", st.sampled_from(["dir", "nodir", "in.npy"])),
]


def run_argv() -> st.SearchStrategy[list[str]]:
    """``ais5000 run`` / ``trace`` argument lists."""
    run_flags = _flags([
        *_COMMON, _flag("-o", _assign(NAMES, OUTPUTS)),
        _flag("--trace", st.sampled_from(OUTPUTS)), _flag("--max-trace-bytes", _INT),
        _switch("--profile"), _switch("--stats"), _switch("--json")])
    trace_flags = _flags([*_COMMON, _flag("--limit", _INT), _switch("--json")])
    return st.one_of(
        st.builds(lambda p, f: ["run", p, *f], st.sampled_from(PROGRAMS), run_flags),
        st.builds(lambda p, f: ["trace", p, *f], st.sampled_from(PROGRAMS), trace_flags))


def asm_argv() -> st.SearchStrategy[list[str]]:
    """``ais5000 asm`` / ``disasm`` argument lists."""
    flags = _flags([_flag("-o", st.sampled_from(OUTPUTS)), _switch("--listing"),
                    _switch("--json"), _flag("--param", _PARAMS),
                    _flag("-I", st.sampled_from(["dir", "nodir"]))])
    return st.builds(lambda c, p, f: [c, p, *f], st.sampled_from(["asm", "disasm"]),
                     st.sampled_from(PROGRAMS), flags)


def morph_argv() -> st.SearchStrategy[list[str]]:
    """``ais5000 morph`` argument lists."""
    ops = st.sampled_from(["erode", "dilate", "opening", "thin", "distance", "grey_erode",
                           "reconstruct", "frob"])
    flags = _flags([_flag("--footprint", st.sampled_from(["square:3", "disk:1", "cross:3",
                                                          "square:99", "x", "dir"])),
                    _flag("--mask", st.sampled_from(INPUTS)), _flag("--threshold", _INT),
                    _flag("--pes", st.sampled_from(["8", "16", "12"])), _switch("--json"),
                    _switch("--stats")])
    return st.builds(lambda o, i, out, f: ["morph", o, i, out, *f], ops,
                     st.sampled_from(INPUTS), st.sampled_from(OUTPUTS), flags)


def good_argv() -> st.SearchStrategy[list[str]]:
    """Mostly valid commands with a hostile output or budget, so that runs succeed often."""
    outs = st.sampled_from(OUTPUTS)
    run_flags = _flags([_flag("-o", st.builds("DST={}".format, outs)), _flag("--trace", outs),
                        _switch("--json"), _switch("--stats"), _switch("--profile"),
                        _flag("--max-cycles", st.sampled_from(["100", "100000", "1e6"]))])
    good_input = st.sampled_from(["SRC=in.npy", "SRC=in.png", "SRC=m16.png"])
    run = st.builds(lambda c, p, i, f: [c, p, "-i", i, *f], st.sampled_from(["run", "trace"]),
                    st.sampled_from(["p.asm", "obj.aso", "src.aso", "invert"]), good_input,
                    run_flags)
    asm_ = st.builds(lambda o, f: ["asm", "p.asm", "--param", "ROWS=8", *o, *f],
                     st.one_of(st.just([]), outs.map(lambda x: ["-o", x])),
                     _flags([_switch("--json"), _switch("--listing")]))
    morph = st.builds(lambda o, i, out, f: ["morph", o, i, out, *f],
                      st.sampled_from(["erode", "dilate", "thin", "distance"]),
                      st.sampled_from(["in.npy", "in.png"]), outs,
                      _flags([_switch("--json"), _switch("--stats")]))
    return st.one_of(run, asm_, morph)


def top_argv() -> st.SearchStrategy[list[str]]:
    """Top-level oddities: no command, ``--version``, unknown commands, stray flags."""
    return st.sampled_from([[], ["--version"], ["frob"], ["--frob"], ["run"], ["morph"],
                            ["asm", "--listing"], ["--help"], ["run", "--help"]])


def argv() -> st.SearchStrategy[list[str]]:
    """Any hostile ``ais5000`` argument list (``demo`` is left out: it takes seconds)."""
    return st.one_of(good_argv(), run_argv(), asm_argv(), morph_argv(), top_argv())


def declared_outputs(args: list[str]) -> list[str]:
    """The paths a successful run of ``args`` may write."""
    out: list[str] = []
    if args[:1] == ["morph"] and len(args) >= 4:
        out.append(args[3])
    for flag, value in itertools.pairwise(args):
        if flag == "-o" or flag == "--trace":
            out.append(value.partition("=")[2] if args[0] == "run" and flag == "-o" else value)
    return out
