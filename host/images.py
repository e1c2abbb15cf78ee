"""Images and arrays in and out: reading, writing and thresholding in one place.

Every command and function that turns a file into a plane or an 8-bit image goes through
here, so that a threshold means the same everywhere: a pixel is set when its value is
greater than the threshold (``image > T``), as with ``image > skimage.filters.threshold_otsu(image)``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from host.errors import UserError
from host.files import atomic_write_bytes


def to_plane(array: np.ndarray, threshold: float | None = None, what: str = "image") -> np.ndarray:
    """A binary plane from ``array``: ``array > threshold``, or the array itself if binary.

    Parameters
    ----------
    array : numpy.ndarray
        A bool array, a 0/1 or 0/255 integer array, or any grey image when ``threshold``
        is given.
    threshold : float, optional
        Pixels greater than this become 1.
    what : str
        What the array is, for the error message.

    Returns
    -------
    numpy.ndarray
        A bool array of the same shape.

    Raises
    ------
    host.errors.UserError
        If the array is not binary and no threshold is given.

    Examples
    --------
    >>> to_plane(np.array([[0, 255]], np.uint8)).tolist()
    [[False, True]]
    >>> to_plane(np.array([[10, 200]], np.uint8), threshold=127).tolist()
    [[False, True]]
    """
    arr = np.asarray(array)
    if threshold is not None:
        return arr > threshold
    if arr.dtype == bool:
        return arr
    values = np.unique(arr)
    if np.issubdtype(arr.dtype, np.integer) and set(values.tolist()) <= {0, 1}:
        return arr.astype(bool)
    if np.issubdtype(arr.dtype, np.integer) and set(values.tolist()) <= {0, 255}:
        return arr == 255
    lo, hi = (arr.min(), arr.max()) if arr.size else (0, 0)
    raise UserError(f"{what}: not a binary image (values {lo}..{hi}); "
                    "threshold it first, e.g. --threshold 127 (pixels > 127 become 1)")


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
    except Exception as exc:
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
