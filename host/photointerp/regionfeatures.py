"""Attributed features per region (skeleton graphs, edges) and of the library's models."""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from host.errors import UserError
from host.matching.features import ATTRIBUTES, edge_features, graph_features, skeleton_graph
from host.matching.mrm import FeatureSet
from host.photointerp.popeye import edge_plane, popeye_features
from host.photointerp.segment import Segmentation
from host.scenes.models import Model

FEATURE_KINDS = ("skeleton", "edges", "both")
#: The edge features' extractors: ``popeye`` (the default: the report's Popeye steps, the
#: filter and the thinning on the array: :mod:`host.photointerp.popeye`) and ``hough``
#: (Canny edges and probabilistic Hough segments, on the host).
EDGE_METHODS = ("popeye", "hough")
DEFAULT_EDGES = "popeye"
#: Edge extraction settings (the objects are small: short segments, small gaps).
EDGE_OPTIONS: dict = dict(sigma=1.2, line_length=7, line_gap=2, hough_threshold=6, join=3.0)
MIN_BRANCH = 4.0
MARGIN = 4


def _one_of(value: str, allowed: tuple, name: str) -> str:
    if value not in allowed:
        raise UserError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
    return value


def check_kind(features: str) -> str:
    """``features`` if it is one of :data:`FEATURE_KINDS` (else a UserError).

    Examples
    --------
    >>> check_kind("edges")
    'edges'
    """
    return _one_of(features, FEATURE_KINDS, "features")


def check_edges(edges: str) -> str:
    """``edges`` if it is one of :data:`EDGE_METHODS` (else a UserError).

    >>> check_edges("popeye")
    'popeye'
    """
    return _one_of(edges, EDGE_METHODS, "edges")


def empty_features() -> FeatureSet:
    """A feature set with no features and the standard attribute columns.

    Returns
    -------
    FeatureSet

    Examples
    --------
    >>> len(empty_features())
    0
    """
    return FeatureSet(np.zeros((0, 2)), attributes=np.zeros((0, len(ATTRIBUTES))), kinds=[],
                      attribute_info=ATTRIBUTES, _check_columns=False)


def concat(sets, offsets=None) -> FeatureSet:
    """Features of several sets in one (shifted by ``offsets``), coincident ones dropped.

    Parameters
    ----------
    sets : sequence of FeatureSet
        With the standard attribute columns.
    offsets : sequence of (dx, dy), optional

    Returns
    -------
    FeatureSet

    Examples
    --------
    >>> a = FeatureSet([[0, 0], [1, 0]], attributes=np.full((2, len(ATTRIBUTES)), 1.0),
    ...                attribute_info=ATTRIBUTES)
    >>> len(concat([a, a], [(0, 0), (5, 0)]))
    4
    """
    sets = [s for s in sets]
    if offsets is None:
        offsets = [(0.0, 0.0)] * len(sets)
    xy = [s.xy + np.asarray(o, float) for s, o in zip(sets, offsets) if len(s)]
    if not xy:
        return empty_features()
    xy_all = np.vstack(xy)
    att = np.vstack([s.attributes for s in sets if len(s)])
    kinds = [k for s in sets for k in s.kinds]
    _, first = np.unique(np.round(xy_all, 3), axis=0, return_index=True)
    keep = np.sort(first)
    return FeatureSet(xy_all[keep], attributes=att[keep], kinds=[kinds[k] for k in keep],
                      attribute_info=ATTRIBUTES, _check_columns=False)


def _graph_fs(skel: np.ndarray, offset) -> FeatureSet:
    g = skeleton_graph(skel, min_branch=MIN_BRANCH)
    if len(g.nodes) == 0:
        return empty_features()
    off = np.asarray(offset, float)
    branches = [(a, b, np.asarray(p, float) + off) for a, b, p in g.branches]
    return graph_features(g.nodes + off, branches)


def _box(sl, shape, margin=MARGIN):
    y0, y1 = max(0, sl[0].start - margin), min(shape[0], sl[0].stop + margin)
    x0, x1 = max(0, sl[1].start - margin), min(shape[1], sl[1].stop + margin)
    return slice(y0, y1), slice(x0, x1)


def region_features(seg: Segmentation, k: int, features: str, *, seed: int = 0,
                    edges: str = DEFAULT_EDGES) -> FeatureSet:
    """The features of region ``k`` (1-based label) in image coordinates.

    ``skeleton``: the graph of the region's skeleton (computed on the array); ``edges``:
    segments and their vertices in the region grown by three pixels, with ``edges="popeye"``
    by the Popeye steps from the scene's edge plane (computed on the array once per
    segmentation: :func:`scene_edges`), with ``edges="hough"`` from Canny edges and Hough
    segments of the grey image masked to it; ``both``: the union.

    Parameters
    ----------
    seg : Segmentation
    k : int
    features : {"skeleton", "edges", "both"}
    seed : int
        Seed of the probabilistic Hough transform.
    edges : {"popeye", "hough"}

    Returns
    -------
    FeatureSet

    Examples
    --------
    >>> from host.photointerp.segment import segment
    >>> img = np.full((48, 64), 90, np.uint8); img[10:22, 10:34] = 220
    >>> len(region_features(segment(img), 1, "skeleton")) > 2
    True
    """
    sl = _box(seg.regions[k - 1], seg.labels.shape)
    own = seg.labels[sl] == k
    out = []
    if features in ("skeleton", "both"):
        out.append(_graph_fs(seg.skeleton[sl] & own, (sl[1].start, sl[0].start)))
    if features in ("edges", "both"):
        grown = ndimage.binary_dilation(own, iterations=3)
        if edges == "popeye":
            plane = scene_edges(seg)[sl] & grown
            out.append(concat([popeye_features(plane)], [(sl[1].start, sl[0].start)]))
            return concat(out)
        crop = seg.enhanced[sl]
        outside = float(np.median(crop[~grown])) if (~grown).any() else seg.level - 40
        masked = np.where(grown, crop, outside)
        out.append(_edges_fs(masked, (sl[1].start, sl[0].start), seed))
    return concat(out)


def scene_edges(seg: Segmentation) -> np.ndarray:
    """The Popeye edge plane of a segmentation's enhanced image, computed on the array the
    first time (its cycles added to ``seg.stats``: ``edge_cycles`` and ``cycles``).

    The gradient threshold is a fraction of the contrast between the ground (the median
    grey level) and the segmentation's object level (:func:`edge_plane`).

    Parameters
    ----------
    seg : Segmentation

    Returns
    -------
    (H, W) bool array

    Examples
    --------
    >>> from host.photointerp.segment import segment
    >>> img = np.full((48, 64), 90, np.uint8); img[10:22, 10:34] = 220
    >>> seg = segment(img); plane = scene_edges(seg)
    >>> bool(plane[10:22, 10:34].any()), seg.stats["edge_cycles"] > 0
    (True, True)
    """
    if seg.edges is None:
        plane, st = edge_plane(seg.enhanced, ground=float(np.median(seg.enhanced)),
                               level=seg.level, pes=seg.stats.get("pes"))
        seg.edges = plane
        seg.stats["edge_cycles"] = st["cycles"]
        seg.stats["cycles"] = seg.stats.get("cycles", 0) + st["cycles"]
    return seg.edges


#: The grey levels of a model's rendering (ground, object): the edge threshold of a
#: rendering sits at the middle.
RENDER_GREYS = (90.0, 220.0)
#: A rendering's edge plane is computed on a grid of whole blocks of this many pixels.
RENDER_BLOCK = 32


def _edges_fs(img: np.ndarray, offset, seed: int) -> FeatureSet:
    if min(img.shape) < 8 or np.ptp(img) == 0:
        return empty_features()
    fs = edge_features(img, seed=seed, **EDGE_OPTIONS)
    return concat([fs], [offset])


_MODEL_CACHE: dict = {}


def model_features(model: Model, features: str, *, scale: float = 1.0,
                   pes: int | None = None, edges: str = DEFAULT_EDGES
                   ) -> tuple[FeatureSet, np.ndarray]:
    """A model's features, extracted the same way as a scene's, and its pixel offset.

    The model is rendered at ``scale`` (pixels per model unit), opened and skeletonised on
    the emulated array like a scene region (``skeleton``), and its grey rendering gives the
    edge features (``edges``, by the ``edges`` method).  Cached per model, kind, method and
    scale.

    Parameters
    ----------
    model : Model
    features : {"skeleton", "edges", "both"}
    scale : float
    pes : int, optional
    edges : {"popeye", "hough"}

    Returns
    -------
    fs : FeatureSet
        In the rendering's pixel frame.
    offset : (2,) array
        ``pixel = scale * model_xy + offset``.

    Examples
    --------
    >>> from host.scenes import load_library
    >>> fs, off = model_features(load_library()["airliner"], "skeleton")
    >>> len(fs) > 8
    True
    """
    import json

    from host import morphology

    key = (json.dumps(model.to_json(), sort_keys=True), features, scale, edges)
    if key in _MODEL_CACHE:
        return _MODEL_CACHE[key]
    mask, off = model.mask(scale=scale, margin=8)
    npes = pes or max(8, math.ceil(mask.shape[1] / 8) * 8)
    out = []
    if features in ("skeleton", "both"):
        plane = np.asarray(morphology.opening(mask, "square:3", pes=npes), bool)
        skel = np.asarray(morphology.skeletonize(plane, pes=npes), bool)
        out.append(_graph_fs(skel, (0.0, 0.0)))
    if features in ("edges", "both"):
        ground, obj = RENDER_GREYS
        img = ndimage.gaussian_filter(np.where(mask, obj, ground), 1.0)
        if edges == "popeye":
            # padded with ground to whole blocks of rows and PEs: a few array programs
            # serve every rendering (a program is assembled for its number of rows)
            rows, cols = (-(-n // RENDER_BLOCK) * RENDER_BLOCK for n in img.shape)
            padded = np.pad(img, ((0, rows - img.shape[0]), (0, cols - img.shape[1])),
                            constant_values=ground)
            plane, _ = edge_plane(padded, ground=ground, level=(ground + obj) / 2,
                                  pes=pes or cols)
            out.append(popeye_features(plane[:img.shape[0], :img.shape[1]]))
        else:
            out.append(_edges_fs(img, (0.0, 0.0), 0))
    fs = concat(out)
    if len(fs) < 2:
        raise UserError(f"model {model.name!r}: only {len(fs)} {features} feature(s) at "
                        f"scale {scale}; matching needs at least two")
    _MODEL_CACHE[key] = (fs, off)
    return fs, off
