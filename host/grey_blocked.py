"""Grey 3x3 erosion and dilation in byte mode (model v2) in the *blocked layout*.

The slice layout of :mod:`host.grey` gives every slice a halo column at each end, so a
512-wide image on 64 groups takes 9 slices of 62 columns.  The blocked layout has no halo:
column x of the image is in group ``x // S``, slice ``x % S``, with ``S = ceil(width /
groups)`` slices (512 columns on 64 groups: exactly 8).  A slice's horizontal neighbours are
the slices beside it in the same group, except at the ends of a group: the left neighbour
of slice 0 is slice S-1 of group g-1, which the program reads through ``bleft`` after
loading that slice into A, and the right neighbour of slice S-1 is slice 0 of group g+1
(``bright``).  With SciPy's default mode "reflect" a 3x3 window only ever repeats a pixel it
already holds, so the outside of the image can be the neutral value (255 for erosion, 0 for
dilation): the end groups read it as the edge value, the host writes it into the columns
past the image, and the programs take the first and last rows' results from two rows.

The programs are ``programs/grey_erode3_blocked.asm`` and ``grey_dilate3_blocked.asm``
(shared body ``programs/grey3x3_blocked.inc``); their exact cycles are
:func:`blocked_cycles`.  :func:`host.grey.erode3` and :func:`host.grey.dilate3` use them by
default (``layout="blocked"``).

>>> import numpy as np
>>> from scipy import ndimage
>>> img = np.random.default_rng(1).integers(0, 256, (5, 30), dtype=np.uint8)
>>> bool((erode3_blocked(img, pes=16) == ndimage.grey_erosion(img, size=3)).all())
True
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import UserError
from .grey import MAX_SLICES, _finish, _groups, _image, planes_from_slices, slices_from_planes

__all__ = ["DEFAULT_UNROLL", "blocked_cycles", "blocked_layout", "blocked_slices",
           "dilate3_blocked", "erode3_blocked", "image_from_blocked"]

#: Triples of rows the programs' block loop does a pass (their ``UNROLL``; at most 18 fit
#: the assembler's token limit).
DEFAULT_UNROLL = 16


def blocked_slices(cols: int, groups: int) -> int:
    """The slices of the blocked layout: ``ceil(cols / groups)``.

    Parameters
    ----------
    cols : int
        Columns of the image (at least 1).
    groups : int
        Groups of 8 PEs of the machine (``pes // 8``).

    Returns
    -------
    int

    Raises
    ------
    UserError
        If the image needs more than :data:`host.grey.MAX_SLICES` slices.

    Examples
    --------
    >>> blocked_slices(512, 64), blocked_slices(513, 64), blocked_slices(1, 64)
    (8, 9, 1)
    """
    slices = -(-int(cols) // int(groups))
    if slices > MAX_SLICES:
        raise UserError(f"host.grey: an image {cols} columns wide takes {slices} slices of "
                        f"{groups} groups; at most {MAX_SLICES} (use more PEs)")
    return slices


def blocked_layout(image: np.ndarray, groups: int, fill: int = 0) -> np.ndarray:
    """The blocked layout of an image: (slices, rows, groups) uint8, group g of slice s
    holding column ``g * slices + s`` (``fill`` past the image).

    Parameters
    ----------
    image : np.ndarray
        (rows, cols) uint8.
    groups : int
        Groups of the machine (``pes // 8``).
    fill : int
        The byte of the columns past the image (the neutral value of the operation).

    Returns
    -------
    np.ndarray

    Raises
    ------
    UserError
        If the image needs more than :data:`host.grey.MAX_SLICES` slices.

    Examples
    --------
    >>> blocked_layout(np.array([[1, 2, 3, 4, 5]], np.uint8), 3, fill=9).tolist()
    [[[1, 3, 5]], [[2, 4, 9]]]
    """
    rows, cols = image.shape
    slices = blocked_slices(cols, groups)
    wide = np.full((rows, groups * slices), fill, dtype=np.uint8)
    wide[:, :cols] = image
    return np.ascontiguousarray(wide.reshape(rows, groups, slices).transpose(2, 0, 1))


def image_from_blocked(slices: np.ndarray, cols: int) -> np.ndarray:
    """The image :func:`blocked_layout` laid out: (rows, cols) uint8.

    Parameters
    ----------
    slices : np.ndarray
        (slices, rows, groups) uint8.
    cols : int
        Columns of the image.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> img = np.arange(20, dtype=np.uint8).reshape(2, 10)
    >>> bool((image_from_blocked(blocked_layout(img, 4), 10) == img).all())
    True
    """
    count, rows, groups = slices.shape
    return slices.transpose(1, 2, 0).reshape(rows, groups * count)[:, :cols].copy()


def blocked_cycles(rows: int, slices: int, unroll: int = DEFAULT_UNROLL) -> int:
    """The exact compute cycles of ``grey_erode3_blocked`` / ``grey_dilate3_blocked``.

    With R = rows, S = slices, Q = (R - 2) // 3 triples of inner rows (0 if R = 1), P =
    ceil(Q / unroll) passes of the block loop, and a slice's body
    ``body(h) = (h + 2) * R - [R = 1] + [P >= 1] * (1 + 2 * P + [Q mod unroll != 0])``
    (h = 3 cycles for a row's horizontal three, 2 with a single slice):
    ``3 + body(2)`` for S = 1, ``4 + S * body(3) + [S >= 3] * 2 * (S - 1)`` for S >= 2.

    Parameters
    ----------
    rows : int
        Rows of the image (at least 1).
    slices : int
        Slices of the blocked layout (at least 1).
    unroll : int
        The programs' ``UNROLL``.

    Returns
    -------
    int

    Examples
    --------
    >>> blocked_cycles(512, 8)
    20690
    >>> blocked_cycles(1, 1), blocked_cycles(2, 1)
    (6, 11)
    """
    q = max(rows - 2, 0) // 3
    passes = -(-q // unroll)
    h = 2 if slices == 1 else 3
    body = (h + 2) * rows - (rows == 1)
    if passes:
        body += 1 + 2 * passes + (q % unroll != 0)
    if slices == 1:
        return 3 + body
    return 4 + slices * body + (2 * (slices - 1) if slices >= 3 else 0)


def _grey3_blocked(program: str, image: Any, fill: int, pes: int, return_stats: bool,
                   unroll: int) -> Any:
    from .runner import run_program

    img = _image(image)
    groups = _groups(pes, 0)
    if isinstance(unroll, bool) or not isinstance(unroll, (int, np.integer)) \
            or not 1 <= unroll <= 18:
        raise UserError(f"host.grey: unroll must be an int from 1 to 18, not {unroll!r}")
    sl = blocked_layout(img, groups, fill)
    r = run_program(program, {"SRC": planes_from_slices(sl)}, pes=pes,
                    params={"ROWS": img.shape[0], "SLICES": sl.shape[0], "UNROLL": int(unroll)})
    out = image_from_blocked(slices_from_planes(r.outputs["DST"], sl.shape[0]), img.shape[1])
    return _finish(out, r.stats, return_stats)


def erode3_blocked(image: Any, *, pes: int = 1024, return_stats: bool = False,
                   unroll: int = DEFAULT_UNROLL) -> Any:
    """Grey erosion by the 3x3 square in byte mode, blocked layout
    (``programs/grey_erode3_blocked.asm``); equal to
    ``scipy.ndimage.grey_erosion(image, size=3)`` (mode "reflect").

    Parameters
    ----------
    image : array_like
        (rows, cols) 8-bit image.
    pes : int
        PEs of the machine, a multiple of 8 from 8 to 8192.
    return_stats : bool
        Also return the run's statistics (``stats["cycles"]`` is :func:`blocked_cycles`).
    unroll : int
        Triples of rows a pass of the programs' block loop, 1..18.

    Returns
    -------
    np.ndarray or (np.ndarray, dict)
        uint8, the image's shape.

    Raises
    ------
    UserError
        For an image that is not 8-bit, a bad ``pes`` or ``unroll``, or an image wider than
        16 slices.

    Examples
    --------
    >>> erode3_blocked(np.array([[5, 1, 7, 7, 9]], np.uint8), pes=8).tolist()
    [[1, 1, 1, 7, 7]]
    """
    return _grey3_blocked("grey_erode3_blocked", image, 255, pes, return_stats, unroll)


def dilate3_blocked(image: Any, *, pes: int = 1024, return_stats: bool = False,
                    unroll: int = DEFAULT_UNROLL) -> Any:
    """Grey dilation by the 3x3 square in byte mode, blocked layout
    (``programs/grey_dilate3_blocked.asm``); equal to
    ``scipy.ndimage.grey_dilation(image, size=3)`` (mode "reflect").

    Parameters
    ----------
    image : array_like
        (rows, cols) 8-bit image.
    pes : int
        PEs of the machine, a multiple of 8 from 8 to 8192.
    return_stats : bool
        Also return the run's statistics.
    unroll : int
        Triples of rows a pass of the programs' block loop, 1..18.

    Returns
    -------
    np.ndarray or (np.ndarray, dict)
        uint8, the image's shape.

    Raises
    ------
    UserError
        As :func:`erode3_blocked`.

    Examples
    --------
    >>> dilate3_blocked(np.array([[5, 1, 7, 0, 0]], np.uint8), pes=8).tolist()
    [[5, 7, 7, 7, 0]]
    """
    return _grey3_blocked("grey_dilate3_blocked", image, 0, pes, return_stats, unroll)
