"""NumPy / SciPy / scikit-image references for every morphology program and operation.

Each array program in ``programs/`` and each operation of :mod:`host.morphology` has a
reference here that the property tests compare against, pixel for pixel. The references
call SciPy or scikit-image wherever one of them defines the operation; the few the
libraries lack (the octagonal distance, the first programs' shifts) are written out here
from their definitions.

Border conventions follow ``scipy.ndimage``'s defaults: binary operations use
``border_value=0``; grey erosion and dilation use ``mode="reflect"``.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

from host.morphology.footprints import Footprint, as_footprint

SQUARE3 = np.ones((3, 3), bool)
CROSS3 = ndi.generate_binary_structure(2, 1)


# --- first programs ------------------------------------------------------------------------
def copy(src: np.ndarray) -> np.ndarray:
    """programs/copy.asm: the plane itself."""
    return np.asarray(src, bool).copy()


def invert(src: np.ndarray) -> np.ndarray:
    """programs/invert.asm: every pixel flipped."""
    return ~np.asarray(src, bool)


def shift_left(src: np.ndarray) -> np.ndarray:
    """out[y, x] = src[y, x + 1]; the last column becomes 0."""
    out = np.zeros_like(src, bool)
    out[:, :-1] = src[:, 1:]
    return out


def shift_right(src: np.ndarray) -> np.ndarray:
    """out[y, x] = src[y, x - 1]; column 0 becomes 0."""
    out = np.zeros_like(src, bool)
    out[:, 1:] = src[:, :-1]
    return out


def shift_up(src: np.ndarray) -> np.ndarray:
    """out[y] = src[y + 1]; the last row becomes 0."""
    out = np.zeros_like(src, bool)
    out[:-1] = src[1:]
    return out


def shift_down(src: np.ndarray) -> np.ndarray:
    """out[y] = src[y - 1]; row 0 becomes 0."""
    out = np.zeros_like(src, bool)
    out[1:] = src[:-1]
    return out


def erode3_square(src):
    """programs/erode3_square.asm: binary erosion by the 3x3 square, border 0."""
    return ndi.binary_erosion(src, SQUARE3, border_value=0)


def dilate3_square(src):
    """programs/dilate3_square.asm: binary dilation by the 3x3 square, border 0."""
    return ndi.binary_dilation(src, SQUARE3, border_value=0)


def erode3_cross(src):
    """programs/erode3_cross.asm: binary erosion by the 3x3 cross, border 0."""
    return ndi.binary_erosion(src, CROSS3, border_value=0)


def dilate3_cross(src):
    """programs/dilate3_cross.asm: binary dilation by the 3x3 cross, border 0."""
    return ndi.binary_dilation(src, CROSS3, border_value=0)


def add8_wrap(x, y):
    """programs/add8_wrap.asm: 8-bit sum modulo 256."""
    return (x.astype(np.uint16) + y).astype(np.uint8)


def add8_sat(x, y):
    """programs/add8_sat.asm: 8-bit sum saturated at 255."""
    return np.minimum(x.astype(np.uint16) + y, 255).astype(np.uint8)


def min8(x, y):
    """programs/min8.asm: the smaller of two 8-bit images, pixel by pixel."""
    return np.minimum(x, y)


def max8(x, y):
    """programs/max8.asm: the larger of two 8-bit images, pixel by pixel."""
    return np.maximum(x, y)


#: program name -> (reference function, its input plane names, its output plane name)
PROGRAMS = {
    "copy": (copy, ("SRC",), "DST"),
    "invert": (invert, ("SRC",), "DST"),
    "shift_left": (shift_left, ("SRC",), "DST"),
    "shift_right": (shift_right, ("SRC",), "DST"),
    "shift_up": (shift_up, ("SRC",), "DST"),
    "shift_down": (shift_down, ("SRC",), "DST"),
    "erode3_square": (erode3_square, ("SRC",), "DST"),
    "dilate3_square": (dilate3_square, ("SRC",), "DST"),
    "erode3_square_unrolled": (erode3_square, ("SRC",), "DST"),
    "dilate3_square_unrolled": (dilate3_square, ("SRC",), "DST"),
    "erode3_cross": (erode3_cross, ("SRC",), "DST"),
    "dilate3_cross": (dilate3_cross, ("SRC",), "DST"),
    "add8_wrap": (add8_wrap, ("X", "Y"), "DST"),
    "add8_sat": (add8_sat, ("X", "Y"), "DST"),
    "min8": (min8, ("X", "Y"), "DST"),
    "max8": (max8, ("X", "Y"), "DST"),
}


# --- morphology operations ------------------------------------------------------------------
def _fp(footprint) -> np.ndarray:
    fp = footprint if isinstance(footprint, Footprint) else as_footprint(footprint)
    return fp.array


def erode(image, footprint="square:3"):
    """``scipy.ndimage.binary_erosion(image, fp, border_value=0)``."""
    return ndi.binary_erosion(image, _fp(footprint), border_value=0)


def dilate(image, footprint="square:3"):
    """``scipy.ndimage.binary_dilation(image, fp, border_value=0)``."""
    return ndi.binary_dilation(image, _fp(footprint), border_value=0)


def opening(image, footprint="square:3"):
    """``scipy.ndimage.binary_opening``: dilation of the erosion, border_value 0."""
    return ndi.binary_opening(image, _fp(footprint), border_value=0)


def closing(image, footprint="square:3"):
    """``scipy.ndimage.binary_closing``: erosion of the dilation, border_value 0 (so not
    extensive next to the image border, unlike skimage's ``mode='ignore'``)."""
    return ndi.binary_closing(image, _fp(footprint), border_value=0)


def hit_or_miss(image, hit="cross:3", miss=None):
    """``scipy.ndimage.binary_hit_or_miss(image, hit, miss)``; miss defaults to not hit."""
    s1 = _fp(hit)
    s2 = ~s1 if miss is None else _fp(miss)
    return ndi.binary_hit_or_miss(image, s1, s2)


def thin(image):
    """``skimage.morphology.thin`` (Guo and Hall's two sub-iterations)."""
    from skimage.morphology import thin as sk_thin

    return sk_thin(np.asarray(image, bool))


def skeletonize(image):
    """``skimage.morphology.skeletonize`` (2-D: Zhang and Suen's method)."""
    from skimage.morphology import skeletonize as sk_skel

    return sk_skel(np.asarray(image, bool))


def reconstruct(marker, mask, footprint="square:3"):
    """``skimage.morphology.reconstruction(marker, mask, method='dilation')`` as bool."""
    from skimage.morphology import reconstruction

    fp = _fp(footprint)
    out = reconstruction(np.asarray(marker, np.uint8), np.asarray(mask, np.uint8),
                         method="dilation", footprint=fp)
    return out.astype(bool)


def _iterated_distance(image, steps):
    """Count how many successive erosions (border value 1) keep each pixel."""
    image = np.asarray(image, bool)
    if image.size and image.all():
        return np.full(image.shape, -1, np.int32)
    out = np.zeros(image.shape, np.int32)
    cur = image.copy()
    k = 0
    while cur.any():
        out += cur
        cur = ndi.binary_erosion(cur, steps[k % len(steps)], border_value=1)
        k += 1
    return out


def distance(image, metric="chessboard"):
    """The distance of every pixel to the nearest 0 pixel (0 on the background).

    ``chessboard`` and ``taxicab`` are ``scipy.ndimage.distance_transform_cdt``; the image
    border is not background, and an image without any 0 pixel gives -1 everywhere, as in
    SciPy. ``octagonal`` alternates a 3x3 square and a 3x3 cross, square first (the
    Pebble_Pond convention), with the same border rule.
    """
    if metric in ("chessboard", "taxicab"):
        return ndi.distance_transform_cdt(np.asarray(image, bool), metric=metric).astype(np.int32)
    if metric == "octagonal":
        return _iterated_distance(image, [SQUARE3, CROSS3])
    raise ValueError(f"unknown metric {metric!r}")


def grey_erode(image, footprint="square:3"):
    """``scipy.ndimage.grey_erosion(image, footprint=fp)`` (mode 'reflect')."""
    return ndi.grey_erosion(np.asarray(image, np.uint8), footprint=_fp(footprint))


def grey_dilate(image, footprint="square:3"):
    """``scipy.ndimage.grey_dilation(image, footprint=fp)`` (mode 'reflect')."""
    return ndi.grey_dilation(np.asarray(image, np.uint8), footprint=_fp(footprint))


#: morphology operation name -> reference
OPERATIONS = {
    "erode": erode, "dilate": dilate, "opening": opening, "closing": closing,
    "hit_or_miss": hit_or_miss, "thin": thin, "skeletonize": skeletonize,
    "reconstruct": reconstruct, "distance": distance, "grey_erode": grey_erode,
    "grey_dilate": grey_dilate,
}
