"""Reading point sets for ``ais5000 pond``, strictly: every refusal is one UserError naming
the file and what is wrong, and nothing is guessed (no truncation, no silent zero points).

Limits (:data:`LIMITS`) bound what is read before anything big is allocated.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from host.errors import UserError

#: The bounds of an input: points, image rows and columns, file size, and the memory
#: the host may allocate for wave frames or arrival arrays.
LIMITS = {
    "points": 20000,          # sources in one image
    "pair_points": 3000,      # sources when every pair's message is asked for
    "rows": 8192,
    "cols": 8192,
    "file_bytes": 64 << 20,
    "frame_bytes": 1 << 30,   # frames / arrival arrays held by the host
}

_INT = re.compile(r"[+-]?\d+")


def parse_shape(text, where: str = "--shape") -> tuple[int, int]:
    """``"HxW"`` or a [rows, cols] pair -> (rows, cols), both 1..the limits.

    >>> parse_shape("16x16"), parse_shape([4, 8])
    ((16, 16), (4, 8))
    """
    if isinstance(text, str):
        m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
        if not m:
            raise UserError(f"{where} {text!r} is malformed: write ROWSxCOLS, e.g. 128x128")
        shape = (int(m.group(1)), int(m.group(2)))
    elif isinstance(text, list) and len(text) == 2 and all(_is_int(v) for v in text):
        shape = (int(text[0]), int(text[1]))
    else:
        raise UserError(f"{where} must be [rows, cols] (two integers) or \"ROWSxCOLS\", "
                        f"not {_show(text)}")
    if not (1 <= shape[0] <= LIMITS["rows"] and 1 <= shape[1] <= LIMITS["cols"]):
        raise UserError(f"{where} {shape[0]}x{shape[1]}: rows must be 1..{LIMITS['rows']} "
                        f"and columns 1..{LIMITS['cols']}")
    return shape


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _show(v) -> str:
    s = json.dumps(v) if isinstance(v, (int, float, str, list, dict, bool)) or v is None \
        else type(v).__name__
    return s if len(s) <= 40 else s[:37] + "..."


def _check_count(n: int, where: str) -> None:
    if n > LIMITS["points"]:
        raise UserError(f"{where}: {n} points; at most {LIMITS['points']} are accepted")


def points_from_json(data, where: str) -> tuple[np.ndarray, tuple[int, int] | None]:
    """A decoded JSON document -> ((n, 2) int64 points, shape or None).

    >>> points_from_json({"points": [[1, 2]], "shape": "16x16"}, "f.json")[1]
    (16, 16)
    """
    shape = None
    if isinstance(data, dict):
        unknown = set(data) - {"points", "shape"}
        if unknown:
            raise UserError(f"{where}: unknown key {sorted(unknown)[0]!r} (expected "
                            f"\"points\" and optionally \"shape\")")
        if "shape" in data:
            shape = parse_shape(data["shape"], f"{where}: \"shape\"")
        if "points" not in data:
            raise UserError(f"{where}: expected a list of [x, y] points or "
                            "{\"points\": [...], \"shape\": [rows, cols]}")
        data = data["points"]
    if not isinstance(data, list):
        raise UserError(f"{where}: expected a list of [x, y] points or "
                        "{\"points\": [...], \"shape\": [rows, cols]}, not " + _show(data))
    _check_count(len(data), where)
    pts = np.zeros((len(data), 2), dtype=np.int64)
    for k, row in enumerate(data):
        if not isinstance(row, list) or len(row) != 2:
            raise UserError(f"{where}: entry {k} is {_show(row)}, not a pair [x, y]")
        for c, v in enumerate(row):
            if not _is_int(v):
                raise UserError(f"{where}: entry {k} ({_show(row)}): {'xy'[c]} is {_show(v)}, "
                                f"not an integer (pixel coordinates are whole numbers)")
            if abs(v) > 1 << 31:
                raise UserError(f"{where}: entry {k} ({_show(row)}): {'xy'[c]} is out of range")
        pts[k] = row
    return pts, shape


def points_from_text(text: str, where: str) -> np.ndarray:
    """CSV or whitespace text -> (n, 2) points: one ``x,y`` (or ``x;y``, ``x y``, tab)
    per line, ``#`` comments and one optional header line (``x,y``) allowed.

    >>> points_from_text("x;y\\n1;2\\n3;4\\n", "p.csv").tolist()
    [[1, 2], [3, 4]]
    """
    pts: list[tuple[int, int]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        fields = [f for f in re.split(r"\s*[,;\t ]\s*", body) if f != ""]
        if not pts and lineno == _first_line(text) and not any(_INT.fullmatch(f) for f in fields):
            continue  # a header
        if len(fields) != 2 or not all(_INT.fullmatch(f) for f in fields):
            raise UserError(f"{where}:{lineno}: {body[:40]!r} is not two integers x, y "
                            f"(separated by ',', ';', a tab or spaces)")
        pts.append((int(fields[0]), int(fields[1])))
        _check_count(len(pts), where)
    return np.array(pts, dtype=np.int64).reshape(-1, 2)


def _first_line(text: str) -> int:
    for lineno, line in enumerate(text.splitlines(), start=1):
        if line.split("#", 1)[0].strip():
            return lineno
    return 0


def _check_array_size(p: Path, suffix: str) -> None:
    """Refuse an array or image larger than the limits before decoding it."""
    if suffix == ".npy":
        try:
            shape = np.load(p, mmap_mode="r", allow_pickle=False).shape
        except Exception as exc:  # any failure to read is the file's
            raise UserError(f"{p}: cannot read it as a .npy array ({exc})") from None
        if len(shape) == 2 and shape[1] == 2:
            _check_count(shape[0], str(p))
            return
    else:
        try:
            from PIL import Image

            with Image.open(p) as im:
                shape = (im.size[1], im.size[0])
        except Exception as exc:  # any failure to read is the file's
            raise UserError(f"{p}: cannot read it as an image (PNG, PGM, ... or .npy): "
                            f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                            ) from None
    if len(shape) == 2:
        parse_shape(f"{shape[0]}x{shape[1]}", f"{p}: the image")


def load_points(path: str, shape: tuple[int, int] | None):
    """Read INPUT: a binary image (.npy or PNG: nonzero pixels are sources), an (n, 2)
    .npy array of (x, y), a JSON list of [x, y] (or {"points": [...], "shape": [H, W]}) or
    a CSV of x,y lines.  Returns (points or bool image, shape or None).

    Raises
    ------
    UserError
        For a missing file, a folder, a file over the size limit, and every malformed
        document, with the file's name and the place.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "p.csv")
    >>> _ = open(path, "w").write("x;y\\n1;2\\n")
    >>> pts, shape = load_points(path, (4, 4)); pts.tolist(), shape
    ([[1, 2]], (4, 4))
    """
    from host import images

    p = Path(path)
    if not p.exists():
        raise UserError(f"{p}: no such file")
    if not p.is_file():
        raise UserError(f"{p}: is a folder (or not a regular file), not a point file")
    size = p.stat().st_size
    if size > LIMITS["file_bytes"]:
        raise UserError(f"{p}: {size} bytes; at most {LIMITS['file_bytes']} are read")
    suffix = p.suffix.lower()
    if suffix == ".json":
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except RecursionError:
            raise UserError(f"{p}: the JSON is nested too deeply") from None
        except (ValueError, UnicodeDecodeError) as exc:
            raise UserError(f"{p}: not valid JSON ({str(exc).splitlines()[0]})") from None
        pts, file_shape = points_from_json(data, str(p))
        if shape is not None and file_shape is not None and shape != file_shape:
            raise UserError(f"{p}: \"shape\" is {file_shape[0]}x{file_shape[1]} but --shape "
                            f"is {shape[0]}x{shape[1]}")
        return pts, shape or file_shape
    if suffix in (".csv", ".txt"):
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise UserError(f"{p}: not UTF-8 text") from None
        return points_from_text(text, str(p)), shape
    _check_array_size(p, suffix)
    arr = images.load_array(p)
    if arr.ndim == 2 and arr.shape[1] == 2 and suffix == ".npy" and arr.dtype != bool \
            and np.issubdtype(arr.dtype, np.integer) and arr.size and arr.max() > 1:
        _check_count(len(arr), str(p))
        return arr.astype(np.int64), shape  # (n, 2) points, not a 2-column 0/1 image
    if arr.ndim != 2:
        raise UserError(f"{p}: expected a 2-D image or an (n, 2) array of points, got "
                        f"shape {arr.shape}")
    parse_shape(f"{arr.shape[0]}x{arr.shape[1]}", f"{p}: the image")
    img = arr != 0
    _check_count(int(img.sum()), str(p))
    if shape is not None and tuple(shape) != img.shape:
        raise UserError(f"{p}: the image is {img.shape[0]}x{img.shape[1]} but --shape is "
                        f"{shape[0]}x{shape[1]}")
    return img, None
