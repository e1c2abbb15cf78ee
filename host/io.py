"""Reading and writing images and arrays for the command line, safely.

Outputs are written to a temporary file in the destination folder and renamed into place,
so a failed run never leaves a partial or corrupted output file.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import UserError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise UserError(f"{path}: the folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike, obj) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2) + "\n")


def load_array(path: str | os.PathLike) -> np.ndarray:
    """Load a ``.npy`` file or an image (PNG, ...) as a NumPy array.

    PNG images come back as uint8 (grey; colour images are converted to grey) or bool
    when they hold only 0 and 255 / 0 and 1 and the caller asks for a plane.
    """
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: no such file")
    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            return np.load(path, allow_pickle=False)
        import cv2

        img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    except UserError:
        raise
    except Exception as exc:  # noqa: BLE001 - any decoder failure is bad input
        raise UserError(f"{path}: cannot read it as an array or image ({exc})") from None
    if img is None:
        raise UserError(f"{path}: cannot read it as an image (PNG, PGM, ... or .npy)")
    if img.ndim == 3:
        import cv2

        code = cv2.COLOR_BGRA2GRAY if img.shape[2] == 4 else cv2.COLOR_BGR2GRAY
        img = cv2.cvtColor(img, code)
    if img.dtype != np.uint8:
        if img.dtype == np.uint16:
            img = (img >> 8).astype(np.uint8)
        else:
            raise UserError(f"{path}: unsupported image type {img.dtype}")
    return img


def save_array(path: str | os.PathLike, array: np.ndarray) -> None:
    """Save ``.npy`` or an image (bool planes as 0/255 PNG), atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    arr = np.asarray(array)
    if suffix == ".npy":
        import io

        buf = io.BytesIO()
        np.save(buf, arr, allow_pickle=False)
        atomic_write_bytes(path, buf.getvalue())
        return
    import cv2

    if arr.dtype == bool:
        arr = arr.astype(np.uint8) * 255
    elif arr.dtype != np.uint8:
        if arr.min() < 0 or arr.max() > 255:
            raise UserError(f"{path}: values {arr.min()}..{arr.max()} do not fit an 8-bit image; "
                            "use a .npy output")
        arr = arr.astype(np.uint8)
    ext = suffix if suffix else ".png"
    ok, enc = cv2.imencode(ext, arr)
    if not ok:
        raise UserError(f"{path}: cannot encode an image with suffix {suffix!r}")
    atomic_write_bytes(path, enc.tobytes())
