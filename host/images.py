"""Images and arrays in and out: reading, writing and thresholding in one place.

Every command and function that turns a file into a plane or an 8-bit image goes through
here, so that a threshold means the same everywhere: a pixel is set when its value is
greater than the threshold (``image > T``), as with
``image > skimage.filters.threshold_otsu(image)``.

Files are read by content, not by suffix: a ``.npy`` array starts with ``\\x93NUMPY``,
anything else is decoded with Pillow.  Sizes are bounded before decoding
(:data:`MAX_INPUT_BYTES`, :data:`MAX_PIXELS`).  Images that are not 8-bit are converted
only when that is lossless (every value an integer in 0..255); otherwise they are refused.
Outputs are PNG or ``.npy`` only: both are lossless, so a written result is exact.
"""

from __future__ import annotations

import io
import os
import stat
import warnings
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from host.errors import UserError
from host.files import atomic_write_bytes, check_output_path

#: Largest input file read, in bytes (1 GiB).
MAX_INPUT_BYTES = 1 << 30
#: Largest input image or array, in pixels (8192 x 8192, the widest machine squared).
MAX_PIXELS = 8192 * 8192
#: Suffixes an image or array output may have (both lossless).
OUTPUT_SUFFIXES = (".png", ".npy")
#: Lossy formats refused as outputs, with their suffixes.
LOSSY_SUFFIXES = {".jpg": "JPEG", ".jpeg": "JPEG", ".jpe": "JPEG", ".jfif": "JPEG",
                  ".webp": "WebP"}
#: Image formats Pillow may decode as inputs.
INPUT_FORMATS = ("PNG", "PPM", "BMP", "TIFF", "GIF", "JPEG", "WEBP")

_NPY_MAGIC = b"\x93NUMPY"
_ZIP_MAGIC = b"PK\x03\x04"
_GREY_MODES = ("1", "L", "P", "PA", "LA", "RGB", "RGBA", "RGBX", "CMYK", "YCbCr", "LAB",
               "HSV")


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


def _stat_input(text: str) -> os.stat_result:
    if not text:
        raise UserError("input: the path is empty")
    if "\x00" in text:
        raise UserError(f"{text!r}: the path contains a NUL character")
    try:
        st = os.stat(text)
    except FileNotFoundError:
        raise UserError(f"{text}: no such file") from None
    except PermissionError:
        raise UserError(f"{text}: permission denied") from None
    except OSError as exc:
        raise UserError(f"{text}: cannot read it ({(exc.strerror or str(exc)).lower()})") from None
    if stat.S_ISDIR(st.st_mode):
        raise UserError(f"{text}: is a folder, not an image or array file")
    if not stat.S_ISREG(st.st_mode):
        raise UserError(f"{text}: not a regular file (inputs are read from regular files)")
    if st.st_size > MAX_INPUT_BYTES:
        raise UserError(f"{text}: the file is {st.st_size} bytes, more than the limit of "
                        f"{MAX_INPUT_BYTES} bytes")
    if st.st_size == 0:
        raise UserError(f"{text}: the file is empty")
    return st


def _check_shape(text: str, shape: tuple[int, ...]) -> None:
    if len(shape) != 2:
        raise UserError(f"{text}: expected a 2-D array (rows, columns), got shape {shape}")
    pixels = int(np.prod(shape, dtype=np.int64))
    if pixels > MAX_PIXELS:
        raise UserError(f"{text}: {shape[0]}x{shape[1]} = {pixels} pixels, more than the "
                        f"limit of {MAX_PIXELS}")


def _read_npy(f: BinaryIO, text: str) -> np.ndarray:
    fmt = np.lib.format
    try:
        version = fmt.read_magic(f)
        if version == (1, 0):
            shape, _, dtype = fmt.read_array_header_1_0(f)
        else:
            shape, _, dtype = fmt.read_array_header_2_0(f)
    except (ValueError, OSError, EOFError, SyntaxError) as exc:
        raise UserError(f"{text}: not a valid .npy file ({exc})") from None
    if dtype.names is not None or dtype.subdtype is not None:
        raise UserError(f"{text}: a structured array (dtype {dtype}) is not an image; "
                        "save a plain 2-D bool, integer or float array")
    if dtype.kind not in "biuf":
        kinds = {"O": "an object", "c": "a complex", "U": "a string", "S": "a bytes",
                 "V": "a raw", "M": "a datetime", "m": "a timedelta"}
        raise UserError(f"{text}: {kinds.get(dtype.kind, 'an unsupported')} array (dtype "
                        f"{dtype}) is not an image; save a bool, integer or float array")
    _check_shape(text, tuple(shape))
    f.seek(0)
    try:
        arr = np.load(f, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise UserError(f"{text}: a truncated or corrupt .npy file ({exc})") from None
    if arr.dtype.kind == "f" and arr.size and not np.isfinite(arr).all():
        raise UserError(f"{text}: the array holds NaN or infinite values")
    return arr


def _lossless_uint8(arr: np.ndarray, text: str, kind: str) -> np.ndarray:
    if arr.size == 0:
        return arr.astype(np.uint8)
    lo, hi = arr.min(), arr.max()
    integral = np.issubdtype(arr.dtype, np.integer) or bool(np.all(np.floor(arr) == arr))
    if lo < 0 or hi > 255 or not integral:
        raise UserError(f"{text}: a {kind} image with values {lo}..{hi} does not fit 8 bits "
                        "without loss; convert it to 8 bits yourself or give a .npy array")
    return arr.astype(np.uint8)


def _sixteen_bit_tiles(img: Any) -> bool:
    """Whether the file stores 16 bits a sample (Pillow would reduce colour ones to 8)."""
    rawmodes = [t[3] if len(t) > 3 else "" for t in getattr(img, "tile", None) or []]
    return any(";16" in str(r) for r in rawmodes)


def _image_array(img: Any, text: str, sixteen: bool) -> np.ndarray:
    mode = img.mode
    if mode == "L":
        return np.asarray(img, dtype=np.uint8)
    if mode in _GREY_MODES:
        if sixteen:
            raise UserError(f"{text}: a 16-bit colour image is not supported; convert it to "
                            "an 8-bit grey image")
        return np.asarray(img.convert("L"), dtype=np.uint8)
    if mode.startswith("I") or mode == "F":
        kind = "16-bit" if mode.startswith("I;16") else "32-bit integer" if mode == "I" \
            else "floating-point"
        return _lossless_uint8(np.asarray(img), text, kind)
    raise UserError(f"{text}: unsupported image mode {mode!r}; give an 8-bit grey image")


def _read_image(f: BinaryIO, text: str) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    Image.MAX_IMAGE_PIXELS = MAX_PIXELS
    with warnings.catch_warnings():
        warnings.simplefilter("error", Image.DecompressionBombWarning)
        try:
            img = Image.open(f, formats=INPUT_FORMATS)
        except UnidentifiedImageError:
            raise UserError(f"{text}: cannot read it as an image (PNG, PGM, ... or .npy)") \
                from None
        except (Image.DecompressionBombError, Image.DecompressionBombWarning):
            raise UserError(f"{text}: the image has more than the limit of {MAX_PIXELS} "
                            "pixels") from None
        except (OSError, ValueError, SyntaxError) as exc:
            raise UserError(f"{text}: a corrupt image ({exc})") from None
        width, height = img.size
        _check_shape(text, (height, width))
        frames = int(getattr(img, "n_frames", 1))
        if frames > 1:
            raise UserError(f"{text}: the image has {frames} frames; give a single image")
        sixteen = _sixteen_bit_tiles(img)
        try:
            img.load()
            return _image_array(img, text, sixteen)
        except UserError:
            raise
        except (Image.DecompressionBombError, Image.DecompressionBombWarning):
            raise UserError(f"{text}: the image has more than the limit of {MAX_PIXELS} "
                            "pixels") from None
        except (OSError, ValueError, SyntaxError, EOFError) as exc:
            raise UserError(f"{text}: a truncated or corrupt image ({exc})") from None


def load_array(path: str | os.PathLike) -> np.ndarray:
    """Load a ``.npy`` array or an image (PNG, PGM, ...) as a 2-D NumPy array.

    The content decides, not the suffix.  Images come back as uint8 grey (colour images
    are converted to grey; 16-bit and other images only when every value fits 0..255);
    ``.npy`` files come back as saved (bool, integer or float, 2-D).

    Parameters
    ----------
    path : str or os.PathLike
        A regular file of at most :data:`MAX_INPUT_BYTES` bytes and :data:`MAX_PIXELS`
        pixels.

    Returns
    -------
    numpy.ndarray
        A 2-D array.

    Raises
    ------
    host.errors.UserError
        If the file is missing, unreadable ("permission denied"), a folder or a special
        file, too large, not an image or ``.npy`` array, a zip archive, corrupt, not 2-D,
        of an unsupported dtype, or not convertible to 8 bits without loss.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "a.npy")
    >>> np.save(p, np.eye(2, dtype=bool))
    >>> load_array(p).tolist()
    [[True, False], [False, True]]
    >>> load_array(os.path.dirname(p))
    Traceback (most recent call last):
    ...
    host.errors.UserError: ...: is a folder, not an image or array file
    """
    text = os.fspath(path)
    _stat_input(text)
    try:
        f = open(text, "rb")  # noqa: SIM115 - closed below
    except PermissionError:
        raise UserError(f"{text}: permission denied") from None
    except OSError as exc:
        raise UserError(f"{text}: cannot read it ({(exc.strerror or str(exc)).lower()})") from None
    with f:
        head = f.read(8)
        f.seek(0)
        if head.startswith(_NPY_MAGIC):
            return _read_npy(f, text)
        if head.startswith(_ZIP_MAGIC):
            raise UserError(f"{text}: a zip archive (an .npz?), not a .npy array or an image; "
                            "save one array with numpy.save")
        return _read_image(f, text)


def check_output_image(path: str | os.PathLike, what: str = "output") -> Path:
    """Check an image/array output path before running: lossless suffix, writable place.

    Parameters
    ----------
    path : str or os.PathLike
        The output path; its suffix must be one of :data:`OUTPUT_SUFFIXES`.
    what : str
        What the path is (e.g. ``--output DST``), for the messages.

    Returns
    -------
    pathlib.Path
        The file that will be replaced (symbolic links resolved).

    Raises
    ------
    host.errors.UserError
        For a lossy format (JPEG), an unknown suffix, or anything
        :func:`host.files.check_output_path` refuses.

    Examples
    --------
    >>> check_output_image("result.jpg")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    host.errors.UserError: output result.jpg: JPEG is lossy and would change the result; ...
    """
    suffix = Path(os.fspath(path)).suffix.lower()
    if suffix in LOSSY_SUFFIXES:
        raise UserError(f"{what} {os.fspath(path)}: {LOSSY_SUFFIXES[suffix]} is lossy and "
                        "would change the result; write .png or .npy")
    return check_output_path(path, suffixes=OUTPUT_SUFFIXES, what=what)


def _png_bytes(arr: np.ndarray, text: str) -> bytes:
    from PIL import Image

    if arr.ndim != 2:
        raise UserError(f"{text}: a PNG holds a 2-D grey image, not shape {arr.shape}; "
                        "write a .npy file")
    if arr.dtype == bool:
        arr = arr.astype(np.uint8) * 255
    elif arr.dtype != np.uint8:
        if arr.dtype.kind not in "iuf":
            raise UserError(f"{text}: cannot write a {arr.dtype} array as PNG; write .npy")
        if arr.size and (arr.min() < 0 or arr.max() > 255
                         or not np.all(np.floor(arr) == arr)):
            raise UserError(f"{text}: values {arr.min()}..{arr.max()} do not fit an 8-bit "
                            "image; use a .npy output")
        arr = arr.astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(arr)).save(buf, format="PNG")
    return buf.getvalue()


def save_array(path: str | os.PathLike, array: np.ndarray, *, what: str = "output") -> None:
    """Save a ``.npy`` array or a PNG image (bool planes as 0/255), atomically.

    Parameters
    ----------
    path : str or os.PathLike
        ``*.npy`` or ``*.png`` (see :func:`check_output_image`).
    array : numpy.ndarray
        The data; a PNG takes a 2-D array whose values fit 0..255.
    what : str
        What the path is, for the messages.

    Raises
    ------
    host.errors.UserError
        If the path is refused or the values do not fit the format.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "plane.png")
    >>> save_array(p, np.eye(2, dtype=bool))
    >>> load_array(p).tolist()
    [[255, 0], [0, 255]]
    """
    check_output_image(path, what)
    text = os.fspath(path)
    arr = np.asarray(array)
    if Path(text).suffix.lower() == ".npy":
        if arr.dtype.kind == "O":
            raise UserError(f"{what} {text}: cannot save an object array")
        buf = io.BytesIO()
        np.save(buf, arr, allow_pickle=False)
        atomic_write_bytes(path, buf.getvalue(), what=what)
        return
    atomic_write_bytes(path, _png_bytes(arr, f"{what} {text}"), what=what)
