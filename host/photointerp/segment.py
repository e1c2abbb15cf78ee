"""Contrast enhancement, grey-level segmentation and the morphology on the emulated array."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from host.errors import UserError


@dataclass
class Segmentation:
    """The bright-object planes of a scene, computed on the emulated array.

    Attributes
    ----------
    enhanced : (H, W) float array
        Contrast-stretched, smoothed image (0..255).
    level : float
        The grey level of the threshold.
    plane : (H, W) bool array
        Thresholded, then opened on the array.
    skeleton : (H, W) bool array
        Skeleton of ``plane``, on the array.
    labels : (H, W) int array
        Regions (8-connected components of ``plane`` of at least ``min_area`` pixels).
    regions : list of tuple(slice, slice)
        Bounding boxes of the regions, label k at index k - 1.
    stats : dict
        ``cycles`` (compute cycles on the array), ``opening_cycles``,
        ``skeleton_cycles``, ``io_cycles``, ``pes``; ``edge_cycles`` once the Popeye
        edge plane is computed.
    edges : (H, W) bool array or None
        The Popeye edge plane (:func:`host.photointerp.regionfeatures.scene_edges`),
        computed when first asked for.
    """

    enhanced: np.ndarray
    level: float
    plane: np.ndarray
    skeleton: np.ndarray
    labels: np.ndarray
    regions: list
    stats: dict = field(default_factory=dict)
    edges: np.ndarray | None = None


def grey(image) -> np.ndarray:
    """A 2-D float image from a grey or colour array.

    Parameters
    ----------
    image : array_like

    Returns
    -------
    (H, W) float array

    Raises
    ------
    UserError
        Not 2-D (or 3-D colour), empty, or with non-finite pixels.

    Examples
    --------
    >>> grey(np.zeros((8, 9, 3), np.uint8)).shape
    (8, 9)
    """
    img = np.asarray(image)
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2)
    if img.ndim != 2 or img.size == 0 or min(img.shape) < 8:
        raise UserError(f"detection needs a 2-D grey image of at least 8x8 pixels, got "
                        f"shape {img.shape}")
    img = img.astype(float)
    if not np.isfinite(img).all():
        raise UserError("the image has NaN or infinite pixels")
    return img


def object_level(enhanced: np.ndarray) -> float:
    """The threshold between the ground and the bright objects.

    The ground is the bulk of an aerial scene and the objects its bright tail: the level
    is the median plus the larger of 5.3 times the ground's spread and 45 % of the way to
    the 99.9th percentile.  The ground's spread is the smaller of the median's distances
    to the two quartiles (5.3 times it is 2.8 times the distance to the 90th percentile
    on a Gaussian ground): bright objects over a quarter of the image pull the upper
    quartile up to their grey, dark runways over a quarter pull the lower one down, and
    the smaller distance keeps the level between the ground and the objects unless both
    happen at once.

    Parameters
    ----------
    enhanced : (H, W) float array

    Returns
    -------
    float

    Examples
    --------
    >>> img = np.full((40, 40), 100.0); img[10:13, 10:20] = 220
    >>> 100 < object_level(img) < 220
    True
    >>> img[:18] = 220                 # 45 % of the image is one object
    >>> 100 < object_level(img) < 220
    True
    >>> img[32:] = 20                  # and a fifth is a dark runway
    >>> 100 < object_level(img) < 220
    True
    """
    p25, p50, p75, p999 = np.percentile(enhanced, [25, 50, 75, 99.9])
    spread = min(p75 - p50, p50 - p25)
    return float(p50 + max(5.3 * spread, 0.45 * (p999 - p50), 4.0))


def segment(image, *, level: float | None = None, smooth: float = 1.0,
            min_area: int = 40, opening: str | None = "square:3",
            pes: int | None = None) -> Segmentation:
    """Segment a scene into bright-object regions and skeletonise them on the array.

    Contrast stretch (0.5-99.9 %), Gaussian smoothing, a threshold (:func:`object_level`),
    then on the emulated array an opening (removes runway markings and noise thinner
    than the footprint) and the skeleton (``host.morphology.skeletonize``).

    Parameters
    ----------
    image : (H, W) array_like
    level : float, optional
        Threshold on the enhanced image; default :func:`object_level`.
    smooth : float
        Gaussian sigma before the threshold.
    min_area : int
        Regions smaller than this (pixels) are dropped.
    opening : str or None
        Footprint of the opening (``None``: none).
    pes : int, optional
        PEs of the emulated array (default: the image width rounded up to 8).

    Returns
    -------
    Segmentation

    Examples
    --------
    A bright block on a tenth of a flat image (the threshold sits between the ground and
    its bright tail, so the block must be a small part of the scene):

    >>> img = np.full((48, 64), 90, np.uint8); img[10:22, 10:34] = 220
    >>> seg = segment(img)
    >>> len(seg.regions), seg.stats["cycles"] > 0
    (1, True)
    """
    from host import morphology
    from host.matching.features import enhance_contrast

    img = grey(image)
    enh = enhance_contrast(img, 0.5, 99.9).astype(float)
    if smooth > 0:
        enh = ndimage.gaussian_filter(enh, smooth)
    lev = object_level(enh) if level is None else float(level)
    plane = enh > lev
    npes = pes or max(8, math.ceil(img.shape[1] / 8) * 8)
    stats = {"cycles": 0, "io_cycles": 0, "opening_cycles": 0, "skeleton_cycles": 0,
             "pes": npes}
    if opening:
        plane, st = morphology.opening(plane, opening, pes=npes, return_stats=True)
        plane = np.asarray(plane, bool)
        stats["opening_cycles"] = int(st["cycles"])
        stats["io_cycles"] += int(st.get("io_cycles", 0))
    lab, n = ndimage.label(plane, structure=np.ones((3, 3), bool))
    if n:
        areas = ndimage.sum_labels(np.ones_like(lab), lab, np.arange(1, n + 1))
        keep = np.concatenate([[False], areas >= min_area])
        plane = keep[lab]
        lab, n = ndimage.label(plane, structure=np.ones((3, 3), bool))
    skel, st = morphology.skeletonize(plane, pes=npes, return_stats=True)
    stats["skeleton_cycles"] = int(st["cycles"])
    stats["io_cycles"] += int(st.get("io_cycles", 0))
    stats["cycles"] = stats["opening_cycles"] + stats["skeleton_cycles"]
    regions = list(ndimage.find_objects(lab)) if n else []
    return Segmentation(enh, lev, plane, np.asarray(skel, bool), lab, regions, stats)
