"""Hostile files at the command line: outputs onto special files, links, bad folders and
names; inputs that are not what they claim.  Every refusal is one ``ais5000: error:``
line, exit 2, and no file appears or changes."""

from __future__ import annotations

import builtins
import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import asm
from host import images as hio
from host.cli import main

IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0

TWO_OUTPUTS = """\
.param ROWS
.plane SRC, ROWS
.plane OA, ROWS
.plane OB, ROWS
.input SRC
.output OA
.output OB
        li   r1, 0
row:    ld   a, [SRC + r1]
        st   [OA + r1], a
        not  a, a
        st   [OB + r1], a
        addi r1, r1, 1
        blt  r1, ROWS, row
        halt
"""


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    np.save(tmp_path / "in.npy", np.eye(8, dtype=bool))
    (tmp_path / "two.asm").write_text(TWO_OUTPUTS)
    (tmp_path / "spin.asm").write_text("spin: b spin\n")
    return tmp_path


def cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, err, *fragments):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ais5000: error: ")
    assert "Traceback" not in err
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    return lines[0]


def snapshot(folder: Path) -> dict[str, tuple]:
    """Name -> (kind, size, mode, inode, content) of everything in ``folder``."""
    out = {}
    for p in folder.iterdir():
        st = os.lstat(p)
        content = p.read_bytes() if stat.S_ISREG(st.st_mode) else None
        out[p.name] = (stat.S_IFMT(st.st_mode), st.st_size, stat.S_IMODE(st.st_mode),
                       st.st_ino, content, os.readlink(p) if p.is_symlink() else None)
    return out


def run_invert(capsys, out_path):
    return cli(capsys, "run", "invert", "-i", "SRC=in.npy", "-o", f"DST={out_path}")


# --- outputs onto things that are not regular files ----------------------------------------

def test_an_output_onto_a_fifo_is_refused_and_the_fifo_stays(work, capsys):
    os.mkfifo(work / "pipe.png")
    before = snapshot(work)
    one_line_error(*run_invert(capsys, "pipe.png")[::2], "not a regular file", "a FIFO")
    assert snapshot(work) == before
    assert stat.S_ISFIFO(os.lstat(work / "pipe.png").st_mode)


@pytest.mark.skipif(not IS_ROOT, reason="creating a character device needs root (mknod)")
def test_an_output_onto_a_character_device_is_refused_and_the_device_stays(work, capsys):
    os.mknod(work / "null.png", 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # a /dev/null twin
    before = snapshot(work)
    one_line_error(*run_invert(capsys, "null.png")[::2], "not a regular file",
                   "a character device")
    assert snapshot(work) == before
    assert stat.S_ISCHR(os.lstat(work / "null.png").st_mode)


def test_an_output_through_a_symlink_to_dev_null_is_refused(work, capsys):
    os.symlink(os.devnull, work / "null.png")
    before = snapshot(work)
    one_line_error(*run_invert(capsys, "null.png")[::2], "not a regular file",
                   "character device")
    assert snapshot(work) == before
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


def test_a_symlink_is_followed_the_target_is_replaced_and_the_link_stays(work, capsys):
    (work / "real").mkdir()
    target = work / "real" / "out.npy"
    target.write_bytes(b"old")
    os.chmod(target, 0o600)
    os.symlink(target, work / "link.npy")
    code, _out, err = run_invert(capsys, "link.npy")
    assert code == 0, err
    assert (work / "link.npy").is_symlink() and os.readlink(work / "link.npy") == str(target)
    assert (np.load(target) == ~np.eye(8, dtype=bool)).all()
    assert stat.S_IMODE(target.stat().st_mode) == 0o600
    assert sorted(p.name for p in (work / "real").iterdir()) == ["out.npy"]


def test_a_dangling_symlink_into_a_missing_folder_is_refused(work, capsys):
    os.symlink(work / "gone" / "x.npy", work / "link.npy")
    before = snapshot(work)
    one_line_error(*run_invert(capsys, "link.npy")[::2], "does not exist")
    assert snapshot(work) == before


def test_a_symlink_loop_is_one_line(work, capsys):
    os.symlink("b.npy", work / "a.npy")
    os.symlink("a.npy", work / "b.npy")
    before = snapshot(work)
    one_line_error(*run_invert(capsys, "a.npy")[::2], "symbolic links")
    assert snapshot(work) == before


def test_a_hard_linked_output_is_refused_and_both_names_keep_their_content(work, capsys):
    (work / "a.png").write_bytes(b"shared")
    os.link(work / "a.png", work / "b.png")
    before = snapshot(work)
    one_line_error(*run_invert(capsys, "a.png")[::2], "2 hard links")
    assert snapshot(work) == before
    assert os.stat(work / "a.png").st_ino == os.stat(work / "b.png").st_ino


def test_a_replaced_output_keeps_its_mode(work, capsys):
    (work / "out.png").write_bytes(b"old")
    os.chmod(work / "out.png", 0o600)
    code, _, err = run_invert(capsys, "out.png")
    assert code == 0, err
    assert stat.S_IMODE((work / "out.png").stat().st_mode) == 0o600
    assert hio.load_array(work / "out.png").shape == (8, 8)


@pytest.mark.skipif(not IS_ROOT, reason="giving a file to another owner needs root (chown)")
def test_as_root_a_replaced_output_keeps_its_owner(work, capsys):
    (work / "out.npy").write_bytes(b"old")
    os.chown(work / "out.npy", 4321, 4322)
    code, _, err = run_invert(capsys, "out.npy")
    assert code == 0, err
    st = (work / "out.npy").stat()
    assert (st.st_uid, st.st_gid) == (4321, 4322)


# --- outputs in bad places or with bad names ----------------------------------------------

@pytest.mark.parametrize("path, fragment", [
    (".", "is a folder"),
    ("sub/", "is a folder"),
    ("x.txt", "unknown output suffix '.txt' (write .png or .npy)"),
    ("x.npz", "unknown output suffix '.npz'"),
    ("noext", "no suffix"),
    ("out.jpg", "JPEG is lossy"),
    ("out.JPEG", "JPEG is lossy"),
    ("nodir/out.png", "the folder nodir does not exist"),
    ("in.npy/out.png", "not a directory"),
    ("", "malformed"),
    ("a" * 260 + ".png", "file name too long"),
])
def test_a_bad_output_path_is_one_line_and_writes_nothing(work, capsys, path, fragment):
    (work / "sub").mkdir()
    before = snapshot(work)
    one_line_error(*run_invert(capsys, path)[::2], fragment)
    assert snapshot(work) == before


def test_a_250_character_output_name_is_written_the_temporary_name_stays_short(work, capsys):
    name = "a" * 246 + ".png"
    code, _, err = run_invert(capsys, name)
    assert code == 0, err
    assert sorted(p.name for p in work.iterdir()) == sorted([name, "in.npy", "two.asm",
                                                             "spin.asm"])


def test_a_read_only_folder_is_refused_before_running(work, capsys, monkeypatch):
    (work / "ro").mkdir()
    real_access = os.access

    def access(path, mode, **kw):  # what a non-root user sees in a read-only folder
        if Path(path).resolve() == (work / "ro").resolve() and mode & os.W_OK:
            return False
        return real_access(path, mode, **kw)

    monkeypatch.setattr(os, "access", access)
    one_line_error(*run_invert(capsys, "ro/out.png")[::2], "ro is not writable",
                   "permission denied")
    assert list((work / "ro").iterdir()) == []


@pytest.mark.skipif(IS_ROOT, reason="root writes into read-only folders; run as a normal user")
def test_a_really_read_only_folder_is_refused(work, capsys):
    (work / "ro").mkdir()
    os.chmod(work / "ro", 0o555)
    try:
        one_line_error(*run_invert(capsys, "ro/out.png")[::2], "not writable")
    finally:
        os.chmod(work / "ro", 0o755)


def test_every_output_is_checked_before_the_run_so_the_first_is_not_written(work, capsys):
    before = snapshot(work)
    code, _out, err = cli(capsys, "run", "two.asm", "-i", "SRC=in.npy", "-o", "OA=first.png",
                         "-o", "OB=x.txt")
    one_line_error(code, err, "--output OB x.txt", "unknown output suffix")
    assert snapshot(work) == before


def test_two_outputs_to_one_file_are_refused(work, capsys):
    before = snapshot(work)
    code, _out, err = cli(capsys, "run", "two.asm", "-i", "SRC=in.npy", "-o", "OA=same.png",
                         "-o", "OB=same.png")
    one_line_error(code, err, "the same file as --output OA")
    assert snapshot(work) == before


def test_morph_refuses_jpeg_naming_png_and_npy(work, capsys):
    before = snapshot(work)
    code, _out, err = cli(capsys, "morph", "erode", "in.npy", "out.jpg")
    one_line_error(code, err, "JPEG is lossy", ".png or .npy")
    assert snapshot(work) == before


def test_asm_refuses_to_write_its_object_over_the_source(work, capsys):
    (work / "h.asm").write_text("halt\n")
    os.symlink("h.asm", work / "h.aso")
    before = snapshot(work)
    one_line_error(*cli(capsys, "asm", "h.asm", "-o", "h.aso")[::2], "the same file as the source")
    assert snapshot(work) == before


# --- traces --------------------------------------------------------------------------------

def test_a_trace_into_a_missing_folder_is_refused(work, capsys):
    before = snapshot(work)
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=in.npy", "--trace",
                        "nodir/t.txt")[::2], "--trace nodir/t.txt", "does not exist")
    assert snapshot(work) == before


def test_a_faulting_traced_run_leaves_no_trace_and_no_temporary(work, capsys):
    before = snapshot(work)
    one_line_error(*cli(capsys, "run", "spin.asm", "--max-cycles", "500", "--trace",
                        "t.txt")[::2], "cycle budget of 500 cycles exceeded", "--max-cycles")
    assert snapshot(work) == before


def test_a_trace_past_its_byte_limit_leaves_nothing(work, capsys):
    before = snapshot(work)
    one_line_error(*cli(capsys, "run", "spin.asm", "--max-cycles", "100000", "--trace",
                        "t.txt", "--max-trace-bytes", "1000")[::2],
                   "would exceed 1000 bytes", "--max-trace-bytes", "nothing was written")
    assert snapshot(work) == before


def test_a_trace_that_completes_is_there_with_one_line_per_instruction(work, capsys):
    code, out, err = cli(capsys, "run", "invert", "-i", "SRC=in.npy", "--trace", "t.txt",
                         "--json")
    assert code == 0, err
    report = json.loads(out)
    lines = (work / "t.txt").read_text().splitlines()
    assert len(lines) == report["stats"]["instructions"]
    assert not [p for p in work.iterdir() if p.name.endswith(".tmp")]


# --- inputs --------------------------------------------------------------------------------

def _bad_npy(work: Path) -> dict[str, tuple[str, str]]:
    np.savez(work / "z.npz", a=np.eye(3))
    (work / "zip.npy").write_bytes((work / "z.npz").read_bytes())
    np.save(work / "struct.npy", np.zeros((2, 2), dtype=[("a", "i4"), ("b", "f4")]))
    np.save(work / "complex.npy", np.zeros((2, 2), complex))
    np.save(work / "scalar.npy", np.array(5))
    np.save(work / "cube.npy", np.zeros((2, 3, 4), bool))
    np.save(work / "nan.npy", np.full((2, 2), np.nan))
    np.save(work / "text.npy", np.array([["a", "b"]]))
    (work / "trunc.npy").write_bytes((work / "in.npy").read_bytes()[:-10])
    (work / "empty.npy").write_bytes(b"")
    obj = np.empty((2, 2), object)
    np.save(work / "object.npy", obj, allow_pickle=True)
    return {
        "zip.npy": ("zip archive", "not a .npy array"),
        "struct.npy": ("structured array", "dtype"),
        "complex.npy": ("complex array", "complex128"),
        "scalar.npy": ("2-D", "shape ()"),
        "cube.npy": ("2-D", "shape (2, 3, 4)"),
        "nan.npy": ("NaN", ""),
        "text.npy": ("string array", ""),
        "trunc.npy": ("truncated or corrupt", ""),
        "empty.npy": ("the file is empty", ""),
        "object.npy": ("object array", ""),
    }


def test_bad_npy_inputs_are_one_line_each(work, capsys):
    cases = _bad_npy(work)
    for name, fragments in cases.items():
        before = snapshot(work)
        code, _out, err = cli(capsys, "run", "invert", "-i", f"SRC={name}", "-o", "DST=o.png")
        one_line_error(code, err, name, *[f for f in fragments if f])
        assert snapshot(work) == before


def test_a_folder_as_input_image_program_or_mask_is_one_line(work, capsys):
    (work / "d").mkdir()
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=d")[::2], "d: is a folder")
    one_line_error(*cli(capsys, "run", "d")[::2], "d: is a folder, not a program")
    one_line_error(*cli(capsys, "asm", "d")[::2], "d: is a folder, not a program")
    one_line_error(*cli(capsys, "disasm", "d")[::2], "d: is a folder, not a program")
    one_line_error(*cli(capsys, "morph", "erode", "d", "o.png")[::2], "d: is a folder")


def test_a_fifo_as_input_is_refused_without_blocking(work, capsys):
    os.mkfifo(work / "pipe.npy")
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=pipe.npy")[::2],
                   "not a regular file")
    one_line_error(*cli(capsys, "asm", "pipe.npy")[::2], "not a regular file")


@pytest.fixture
def unreadable(monkeypatch):
    """Make ``open`` refuse the named files as a non-root user's kernel would."""
    names: set[str] = set()
    real_open = builtins.open

    def fake_open(file, *a, **kw):
        if isinstance(file, (str, os.PathLike)) and Path(file).name in names:
            raise PermissionError(13, "Permission denied", str(file))
        return real_open(file, *a, **kw)

    monkeypatch.setattr(builtins, "open", fake_open)
    return names


def test_unreadable_files_say_permission_denied(work, capsys, unreadable):
    hio.save_array(work / "img.png", np.eye(8, dtype=bool))
    (work / "p.asm").write_text("halt\n")
    assert main(["asm", "p.asm", "-o", "p.aso"]) == 0
    (work / "p.json").write_text((work / "p.aso").read_text())
    capsys.readouterr()
    unreadable.update({"img.png", "in.npy", "p.asm", "p.aso", "p.json"})
    for argv in (["run", "invert", "-i", "SRC=img.png"], ["run", "invert", "-i", "SRC=in.npy"],
                 ["run", "p.asm"], ["asm", "p.asm"], ["disasm", "p.aso"], ["run", "p.json"],
                 ["morph", "erode", "img.png", "o.png"]):
        line = one_line_error(*cli(capsys, *argv)[::2], "permission denied")
        assert "cannot read it as an image" not in line


@pytest.mark.skipif(IS_ROOT, reason="root reads files whatever their mode; run as a normal user")
def test_really_unreadable_files_say_permission_denied(work, capsys):
    hio.save_array(work / "img.png", np.eye(8, dtype=bool))
    os.chmod(work / "img.png", 0)
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=img.png")[::2], "permission denied")


def test_a_16_bit_mask_of_0_and_1_gives_the_same_result_as_8_bits(work, capsys):
    mask = np.zeros((8, 8), np.uint16)
    mask[2:5, 1:7] = 1
    Image.fromarray(mask).save(work / "m16.png")
    assert hio.load_array(work / "m16.png").tolist() == mask.astype(np.uint8).tolist()
    code, _, err = cli(capsys, "run", "invert", "-i", "SRC=m16.png", "-o", "DST=o.npy")
    assert code == 0, err
    assert (np.load(work / "o.npy") == (mask == 0)).all()


def test_a_16_bit_image_with_values_past_255_is_refused_saying_why(work, capsys):
    Image.fromarray(np.arange(64, dtype=np.uint16).reshape(8, 8) * 1000).save(work / "b16.png")
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=b16.png")[::2],
                   "16-bit image with values 0..63000", "does not fit 8 bits without loss")


def test_a_16_bit_colour_image_is_refused(work):
    import zlib

    def chunk(kind, data):
        return (len(data).to_bytes(4, "big") + kind + data
                + zlib.crc32(kind + data).to_bytes(4, "big"))
    ihdr = (4).to_bytes(4, "big") * 2 + bytes([16, 2, 0, 0, 0])  # 4x4, 16-bit RGB
    raw = b"".join(b"\0" + bytes(4 * 6) for _ in range(4))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) \
        + chunk(b"IEND", b"")
    (work / "rgb16.png").write_bytes(png)
    with pytest.raises(hio.UserError, match="16-bit colour image"):
        hio.load_array(work / "rgb16.png")


@pytest.mark.parametrize("values", [(0, 1), (0, 255)])
def test_binary_planes_come_from_0_1_and_0_255_images(work, capsys, values):
    img = np.where(np.eye(8, dtype=bool), values[1], values[0]).astype(np.uint8)
    Image.fromarray(img).save(work / "b.png")
    code, _, err = cli(capsys, "run", "invert", "-i", "SRC=b.png", "-o", "DST=o.npy")
    assert code == 0, err
    assert (np.load(work / "o.npy") == ~np.eye(8, dtype=bool)).all()


def test_a_decompression_bomb_is_an_error_not_a_warning(work, capsys):
    side = 9000  # 81 M pixels of one bit: a few kilobytes of PNG
    Image.new("1", (side, side)).save(work / "bomb.png")
    assert (work / "bomb.png").stat().st_size < 100_000
    line = one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=bomb.png")[::2],
                          "more than the limit of", str(hio.MAX_PIXELS))
    assert "Warning" not in line


def test_input_bytes_and_pixels_are_bounded_before_decoding(work, capsys, monkeypatch):
    monkeypatch.setattr(hio, "MAX_INPUT_BYTES", 100)
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=in.npy")[::2],
                   "more than the limit of 100 bytes")
    monkeypatch.setattr(hio, "MAX_INPUT_BYTES", 1 << 30)
    monkeypatch.setattr(hio, "MAX_PIXELS", 63)
    one_line_error(*cli(capsys, "run", "invert", "-i", "SRC=in.npy")[::2],
                   "8x8 = 64 pixels, more than the limit of 63")


def test_images_are_read_without_opencv_messages(work, capfd):
    (work / "junk.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"garbage" * 10)
    code = main(["run", "invert", "-i", "SRC=junk.png"])
    _out, err = capfd.readouterr()
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("ais5000: error: junk.png")
    assert "[ERROR" not in err and "WARN" not in err


def test_run_and_disasm_sniff_the_content_not_the_suffix(work, capsys):
    (work / "src.aso").write_text(".param ROWS\n.plane SRC, ROWS\n.plane DST, ROWS\n"
                                  ".input SRC\n.output DST\nhalt\n")
    assert main(["asm", "src.aso", "--param", "ROWS=8", "-o", "obj.json"]) == 0
    (work / "obj.asm").write_text((work / "obj.json").read_text())
    capsys.readouterr()
    for program in ("src.aso", "obj.asm", "obj.json"):
        code, out, err = cli(capsys, "run", program, "-i", "SRC=in.npy", "--json")
        assert code == 0, (program, err)
        code, out, err = cli(capsys, "disasm", program, *(["--param", "ROWS=8"]
                                                            if program == "src.aso" else []))
        assert code == 0 and "halt" in out, (program, err)
    one_line_error(*cli(capsys, "asm", "obj.asm")[::2], "an object file, not an assembly source")


def test_a_binary_file_as_a_program_is_one_line(work, capsys):
    (work / "blob.asm").write_bytes(bytes(range(256)))
    one_line_error(*cli(capsys, "run", "blob.asm")[::2], "not UTF-8 text")
    one_line_error(*cli(capsys, "disasm", "blob.asm")[::2], "not UTF-8 text")


def test_the_assembler_still_reads_what_the_runner_reads(work):
    # the object file written by asm loads back through the runner's sniffing reader
    program = asm.assemble(TWO_OUTPUTS, params={"ROWS": 8})
    (work / "two.aso").write_text(json.dumps(program.to_dict()))
    from host.runner import load_program
    assert (load_program(work / "two.aso").words == program.words).all()
