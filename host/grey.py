"""Grey-level (8-bit) operations in the byte-parallel mode of model v2, on the emulator.

Each function lays its image out in the *slice layout* (docs/machine.md): every group of 8
PEs is one byte processor holding one image column, PE 8g+j holding bit j of group g's
byte; an image wider than the ``pes // 8`` groups is cut into slices of columns, slice s in
bit plane s of the program's plane (so the runner's ordinary bit-plane I/O moves the bytes,
one row address per I/O cycle, as the byte-wide host port does).  Neighbourhood operations
give every slice a halo column at each end (``erode3`` and ``dilate3`` use by default the
*blocked layout* of :mod:`host.grey_blocked`, which needs none).  The programs are in
``programs/`` (``lut8``, ``histogram8``, ``threshold8``, ``byte_add``, ``byte_min``,
``byte_max``, ``grey_erode3_byte``, ``grey_dilate3_byte``) and run through
:func:`host.runner.run_program`.

Every function takes ``pes`` (the machine's PE count) and ``return_stats``: with it, the
result comes with the run's statistics (``stats["cycles"]`` the exact compute cycles), as
the functions of :mod:`host.morphology` do.

>>> import numpy as np
>>> from host import grey
>>> img = np.arange(48, dtype=np.uint8).reshape(4, 12)
>>> bool((grey.lut(img, 255 - np.arange(256), pes=16) == 255 - img).all())
True
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import UserError

__all__ = ["add", "dilate3", "erode3", "histogram", "image_from_slices", "lut", "maximum",
           "minimum", "planes_from_slices", "reference", "slice_layout", "slices_from_planes",
           "threshold"]

#: Most slices a grey image may take (the runner reads up to 16 bit planes as uint16).
MAX_SLICES = 16
#: Most pixels one group may count in :func:`histogram` (its counters are 16 bits).
MAX_GROUP_PIXELS = 65535


def _image(image: Any, name: str = "image") -> np.ndarray:
    arr = np.asarray(image)
    if arr.ndim != 2 or arr.size == 0:
        raise UserError(f"host.grey: {name} must be a non-empty 2-D array, not shape "
                        f"{arr.shape}")
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        raise UserError(f"host.grey: {name} must be an 8-bit integer image, not {arr.dtype}")
    if arr.min() < 0 or arr.max() > 255:
        raise UserError(f"host.grey: {name} has values {arr.min()}..{arr.max()}; 8-bit "
                        "pixels are 0..255")
    return arr.astype(np.uint8)


def _groups(pes: int, halo: int) -> int:
    if isinstance(pes, bool) or not isinstance(pes, (int, np.integer)) or pes % 8 \
            or not 8 * (1 + 2 * halo) <= pes <= 8192:
        raise UserError(f"host.grey: pes must be a multiple of 8 from {8 * (1 + 2 * halo)} "
                        f"to 8192, not {pes!r}")
    return int(pes) // 8


def slice_layout(image: np.ndarray, groups: int, halo: int = 0, fill: int = 0) -> np.ndarray:
    """The slices of an image: (slices, rows, groups) uint8, group g of slice s holding
    column ``s * (groups - 2 * halo) - halo + g`` (``fill`` outside the image).

    Parameters
    ----------
    image : np.ndarray
        (rows, cols) uint8.
    groups : int
        Groups of the machine (``pes // 8``).
    halo : int
        Columns each slice shares with each neighbour slice (1 for a 3x3 neighbourhood).
    fill : int
        The byte of columns outside the image.

    Returns
    -------
    np.ndarray

    Raises
    ------
    UserError
        If the image needs more than :data:`MAX_SLICES` slices.

    Examples
    --------
    >>> slice_layout(np.array([[1, 2, 3]], np.uint8), 2).tolist()
    [[[1, 2]], [[3, 0]]]
    >>> slice_layout(np.array([[1, 2, 3]], np.uint8), 3, halo=1, fill=9).tolist()
    [[[9, 1, 2]], [[1, 2, 3]], [[2, 3, 9]]]
    """
    rows, cols = image.shape
    step = groups - 2 * halo
    slices = -(-cols // step)
    if slices > MAX_SLICES:
        raise UserError(f"host.grey: an image {cols} columns wide takes {slices} slices of "
                        f"{step} columns; at most {MAX_SLICES} (use more PEs)")
    padded = np.full((rows, slices * step + 2 * halo), fill, dtype=np.uint8)
    padded[:, halo:halo + cols] = image
    out = np.empty((slices, rows, groups), dtype=np.uint8)
    for s in range(slices):
        out[s] = padded[:, s * step: s * step + groups]
    return out


def image_from_slices(slices: np.ndarray, cols: int, halo: int = 0) -> np.ndarray:
    """The image :func:`slice_layout` laid out: (rows, cols) uint8.

    Parameters
    ----------
    slices : np.ndarray
        (slices, rows, groups) uint8.
    cols : int
        Columns of the image.
    halo : int
        As given to :func:`slice_layout`.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> img = np.arange(10, dtype=np.uint8).reshape(1, 10)
    >>> bool((image_from_slices(slice_layout(img, 4, halo=1), 10, halo=1) == img).all())
    True
    """
    inner = slices[:, :, halo: slices.shape[2] - halo]
    return np.concatenate(list(inner), axis=1)[:, :cols].copy()


def planes_from_slices(slices: np.ndarray) -> np.ndarray:
    """The (rows, pes) integer array whose bit plane s is slice s in byte layout (PE 8g+j
    holding bit j of group g's byte): what the runner writes as a ``SLICES``-bit plane.

    Parameters
    ----------
    slices : np.ndarray
        (slices, rows, groups) uint8.

    Returns
    -------
    np.ndarray
        uint8 for up to 8 slices, else uint16.

    Examples
    --------
    >>> planes_from_slices(np.array([[[3]], [[1]]], np.uint8)).tolist()
    [[3, 1, 0, 0, 0, 0, 0, 0]]
    """
    count, rows, groups = slices.shape
    bits = np.unpackbits(slices[..., None], axis=-1, bitorder="little")
    bits = bits.reshape(count, rows, groups * 8)
    dtype = np.uint8 if count <= 8 else np.uint16
    out = np.zeros((rows, groups * 8), dtype=dtype)
    for s in range(count):
        out |= bits[s].astype(dtype) << dtype(s)
    return out


def slices_from_planes(planes: np.ndarray, count: int) -> np.ndarray:
    """The inverse of :func:`planes_from_slices`: (count, rows, groups) uint8.

    Parameters
    ----------
    planes : np.ndarray
        (rows, pes) unsigned integers.
    count : int
        Slices.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> s = np.array([[[3, 250]], [[1, 7]]], np.uint8)
    >>> bool((slices_from_planes(planes_from_slices(s), 2) == s).all())
    True
    """
    rows, pes = planes.shape
    out = np.empty((count, rows, pes // 8), dtype=np.uint8)
    for s in range(count):
        bits = ((planes >> s) & 1).astype(np.uint8).reshape(rows, pes // 8, 8)
        out[s] = np.packbits(bits, axis=-1, bitorder="little")[..., 0]
    return out


def _run(program: str, inputs: dict, params: dict, pes: int) -> Any:
    from .runner import run_program

    return run_program(program, inputs, params=params, pes=pes)


def _pointwise(program: str, images: dict[str, np.ndarray], pes: int, extra: dict | None = None,
               fill: int = 0) -> tuple[np.ndarray, dict]:
    groups = _groups(pes, 0)
    shapes = {a.shape for a in images.values()}
    if len(shapes) != 1:
        raise UserError(f"host.grey: the images differ in shape: {sorted(shapes)}")
    rows, cols = shapes.pop()
    inputs = {}
    count = 0
    for name, arr in images.items():
        sl = slice_layout(arr, groups, 0, fill)
        count = sl.shape[0]
        inputs[name] = planes_from_slices(sl)
    inputs.update(extra or {})
    r = _run(program, inputs, {"ROWS": rows, "SLICES": count}, pes)
    out = r.outputs["DST"]
    return image_from_slices(slices_from_planes(out, count), cols), r.stats


def _finish(value: Any, stats: dict, return_stats: bool) -> Any:
    return (value, stats) if return_stats else value


def lut(image: Any, table: Any, *, pes: int = 1024, return_stats: bool = False) -> Any:
    """``table[image]``: an 8-bit lookup table applied on the array (``programs/lut8.asm``).

    Parameters
    ----------
    image : array_like
        (rows, cols) 8-bit image.
    table : array_like
        256 values 0..255.
    pes : int
        PEs of the machine.
    return_stats : bool
        Also return the run's statistics.

    Returns
    -------
    np.ndarray or (np.ndarray, dict)
        uint8, the image's shape.

    Raises
    ------
    UserError
        For an image or a table that is not 8-bit, or a table without 256 entries.

    Examples
    --------
    >>> img = np.array([[0, 1, 254, 255]], np.uint8)
    >>> lut(img, np.arange(256)[::-1], pes=8).tolist()
    [[255, 254, 1, 0]]
    """
    img = _image(image)
    tab = np.asarray(table)
    if tab.shape != (256,):
        raise UserError(f"host.grey.lut: the table needs 256 entries, not shape {tab.shape}")
    tab = _image(tab.reshape(1, 256), "the table")[0]
    groups = _groups(pes, 0)
    bits = np.unpackbits(tab[:, None], axis=1, bitorder="little").astype(bool)
    out, stats = _pointwise("lut8", {"SRC": img}, pes, {"TABLE": np.tile(bits, (1, groups))})
    return _finish(out, stats, return_stats)


def threshold(image: Any, t: int, *, pes: int = 1024, return_stats: bool = False) -> Any:
    """``image >= t`` on the array (``programs/threshold8.asm``).

    Parameters
    ----------
    image : array_like
        8-bit image.
    t : int
        0..255.
    pes : int
    return_stats : bool

    Returns
    -------
    np.ndarray or (np.ndarray, dict)
        bool, the image's shape.

    Raises
    ------
    UserError
        For a threshold outside 0..255 or an image that is not 8-bit.

    Examples
    --------
    >>> threshold(np.array([[3, 200]], np.uint8), 100, pes=8).tolist()
    [[False, True]]
    """
    img = _image(image)
    if isinstance(t, bool) or not isinstance(t, (int, np.integer)) or not 0 <= t <= 255:
        raise UserError(f"host.grey.threshold: t must be an int 0..255, not {t!r}")
    groups = _groups(pes, 0)
    sl = slice_layout(img, groups)
    r = _run("threshold8", {"SRC": planes_from_slices(sl)},
             {"ROWS": img.shape[0], "SLICES": sl.shape[0], "T": int(t)}, pes)
    out = image_from_slices(slices_from_planes(r.outputs["DST"], sl.shape[0]), img.shape[1])
    return _finish(out == 255, r.stats, return_stats)


def _binary(program: str, x: Any, y: Any, pes: int, return_stats: bool) -> Any:
    out, stats = _pointwise(program, {"X": _image(x, "x"), "Y": _image(y, "y")}, pes)
    return _finish(out, stats, return_stats)


def add(x: Any, y: Any, *, pes: int = 1024, return_stats: bool = False) -> Any:
    """``min(x + y, 255)`` per pixel on the array (``programs/byte_add.asm``).

    Parameters
    ----------
    x, y : array_like
        8-bit images of one shape.
    pes : int
    return_stats : bool

    Returns
    -------
    np.ndarray or (np.ndarray, dict)

    Raises
    ------
    UserError
        For images that are not 8-bit or differ in shape.

    Examples
    --------
    >>> add(np.array([[200, 1]], np.uint8), np.array([[100, 2]], np.uint8), pes=8).tolist()
    [[255, 3]]
    """
    return _binary("byte_add", x, y, pes, return_stats)


def minimum(x: Any, y: Any, *, pes: int = 1024, return_stats: bool = False) -> Any:
    """``min(x, y)`` per pixel on the array (``programs/byte_min.asm``).

    Parameters
    ----------
    x, y : array_like
    pes : int
    return_stats : bool

    Returns
    -------
    np.ndarray or (np.ndarray, dict)

    Raises
    ------
    UserError

    Examples
    --------
    >>> minimum(np.array([[9, 1]], np.uint8), np.array([[3, 2]], np.uint8), pes=8).tolist()
    [[3, 1]]
    """
    return _binary("byte_min", x, y, pes, return_stats)


def maximum(x: Any, y: Any, *, pes: int = 1024, return_stats: bool = False) -> Any:
    """``max(x, y)`` per pixel on the array (``programs/byte_max.asm``).

    Parameters
    ----------
    x, y : array_like
    pes : int
    return_stats : bool

    Returns
    -------
    np.ndarray or (np.ndarray, dict)

    Raises
    ------
    UserError

    Examples
    --------
    >>> maximum(np.array([[9, 1]], np.uint8), np.array([[3, 2]], np.uint8), pes=8).tolist()
    [[9, 2]]
    """
    return _binary("byte_max", x, y, pes, return_stats)


def histogram(image: Any, *, pes: int = 1024, return_stats: bool = False) -> Any:
    """The 256-bin grey-level histogram, counted on the array (``programs/histogram8.asm``):
    every group counts its pixels, the host adds the groups' counters.

    Parameters
    ----------
    image : array_like
        8-bit image.
    pes : int
    return_stats : bool

    Returns
    -------
    np.ndarray or (np.ndarray, dict)
        int64, 256 counts.

    Raises
    ------
    UserError
        For an image that is not 8-bit, or one so tall that a group would count more than
        :data:`MAX_GROUP_PIXELS` pixels.

    Examples
    --------
    >>> histogram(np.array([[0, 5, 5, 255]], np.uint8), pes=8)[[0, 5, 255]].tolist()
    [1, 2, 1]
    """
    img = _image(image)
    groups = _groups(pes, 0)
    sl = slice_layout(img, groups)
    if img.shape[0] * sl.shape[0] > MAX_GROUP_PIXELS:
        raise UserError(f"host.grey.histogram: {img.shape[0]} rows in {sl.shape[0]} slices "
                        f"is more than the {MAX_GROUP_PIXELS} pixels a group can count")
    r = _run("histogram8", {"SRC": planes_from_slices(sl)},
             {"ROWS": img.shape[0], "SLICES": sl.shape[0]}, pes)
    counters = slices_from_planes(r.outputs["HIST"].astype(np.uint8), 1)[0].astype(np.int64)
    counts = (counters[:256] + 256 * counters[256:]).sum(axis=1)
    counts[0] -= sl.size - img.size     # the fill columns past the image are zeros
    return _finish(counts, r.stats, return_stats)


def _grey3(program: str, image: Any, fill: int, pes: int, return_stats: bool) -> Any:
    img = _image(image)
    groups = _groups(pes, 1)
    padded = np.pad(img, 1, mode="symmetric")        # scipy.ndimage's mode "reflect"
    sl = _halo_slices(padded, groups, fill)
    r = _run(program, {"SRC": planes_from_slices(sl)},
             {"ROWS": padded.shape[0], "SLICES": sl.shape[0]}, pes)
    out = slices_from_planes(r.outputs["DST"], sl.shape[0])
    full = image_from_slices(out, img.shape[1], halo=1)   # padded columns 1..cols
    return _finish(full[1:-1], r.stats, return_stats)


def _halo_slices(padded: np.ndarray, groups: int, fill: int) -> np.ndarray:
    """Slices of the padded image, group g of slice s holding padded column
    ``s * (groups - 2) + g``."""
    rows, cols = padded.shape
    step = groups - 2
    count = -(-(cols - 2) // step)
    if count > MAX_SLICES:
        raise UserError(f"host.grey: an image {cols - 2} columns wide takes {count} slices "
                        f"of {step} columns; at most {MAX_SLICES} (use more PEs)")
    wide = np.full((rows, count * step + 2), fill, dtype=np.uint8)
    wide[:, :cols] = padded
    return np.stack([wide[:, s * step: s * step + groups] for s in range(count)])


def _layout(layout: str) -> str:
    if layout not in ("blocked", "slices"):
        raise UserError(f"host.grey: layout must be 'blocked' or 'slices', not {layout!r}")
    return layout


def erode3(image: Any, *, pes: int = 1024, return_stats: bool = False,
           layout: str = "blocked") -> Any:
    """Grey erosion by the 3x3 square in byte mode; borders as
    ``scipy.ndimage.grey_erosion(image, size=3, mode="reflect")``.

    Parameters
    ----------
    image : array_like
        8-bit image.
    pes : int
        PEs of the machine (with ``layout="slices"`` at least 24: a slice needs a halo
        group at each end).
    return_stats : bool
    layout : str
        "blocked" (the default, fewer cycles for every image: ``host.grey_blocked``,
        ``programs/grey_erode3_blocked.asm``) or "slices" (the slice layout with halo
        columns, ``programs/grey_erode3_byte.asm``).

    Returns
    -------
    np.ndarray or (np.ndarray, dict)

    Raises
    ------
    UserError

    Examples
    --------
    >>> erode3(np.array([[5, 1, 7, 7]], np.uint8), pes=24, layout="slices").tolist()
    [[1, 1, 1, 7]]
    """
    if _layout(layout) == "blocked":
        from .grey_blocked import erode3_blocked

        return erode3_blocked(image, pes=pes, return_stats=return_stats)
    return _grey3("grey_erode3_byte", image, 255, pes, return_stats)


def dilate3(image: Any, *, pes: int = 1024, return_stats: bool = False,
            layout: str = "blocked") -> Any:
    """Grey dilation by the 3x3 square in byte mode; borders as
    ``scipy.ndimage.grey_dilation(image, size=3, mode="reflect")``.

    Parameters
    ----------
    image : array_like
    pes : int
    return_stats : bool
    layout : str
        "blocked" (default, ``programs/grey_dilate3_blocked.asm``) or "slices"
        (``programs/grey_dilate3_byte.asm``), as in :func:`erode3`.

    Returns
    -------
    np.ndarray or (np.ndarray, dict)

    Raises
    ------
    UserError

    Examples
    --------
    >>> dilate3(np.array([[5, 1, 7, 0]], np.uint8), pes=24).tolist()
    [[5, 7, 7, 7]]
    """
    if _layout(layout) == "blocked":
        from .grey_blocked import dilate3_blocked

        return dilate3_blocked(image, pes=pes, return_stats=return_stats)
    return _grey3("grey_dilate3_byte", image, 0, pes, return_stats)


def reference(name: str, *args: Any) -> Any:
    """The NumPy / SciPy reference of the function ``name`` of this module.

    Parameters
    ----------
    name : str
        "lut", "threshold", "add", "minimum", "maximum", "histogram", "erode3", "dilate3".
    *args
        Its arguments (without ``pes``).

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> reference("add", np.array([[250]], np.uint8), np.array([[9]], np.uint8)).tolist()
    [[255]]
    """
    from scipy import ndimage

    a = [np.asarray(x) for x in args]
    if name == "lut":
        return a[1].astype(np.uint8)[a[0]]
    if name == "threshold":
        return a[0] >= int(a[1])
    if name == "add":
        return np.minimum(a[0].astype(int) + a[1], 255).astype(np.uint8)
    if name == "minimum":
        return np.minimum(a[0], a[1])
    if name == "maximum":
        return np.maximum(a[0], a[1])
    if name == "histogram":
        return np.bincount(a[0].ravel(), minlength=256)
    if name == "erode3":
        return ndimage.grey_erosion(a[0], size=(3, 3), mode="reflect")
    if name == "dilate3":
        return ndimage.grey_dilation(a[0], size=(3, 3), mode="reflect")
    raise ValueError(f"no reference for {name!r}")
