"""Attributed feature sets from grey-level images, for minimum representation matching.

Two extractors, as in the 1989 report's section 5:

* :func:`skeleton_features` (the paper's preferred method for the aerial images): contrast
  enhancement, a threshold, a skeleton computed on the emulated array (by default
  ``host.morphology.skeletonize``), then a graph of junctions and end points (nodes:
  position, degree, entering angles) and branches (edges: midpoint, length, slope).
* :func:`edge_features`: Canny edges, straight segments by the probabilistic Hough
  transform, and the vertices where segments meet or end, with the same attributes.

Both return a :class:`host.mrm.FeatureSet` whose kinds are ``"node"``/``"branch"`` or
``"vertex"``/``"segment"`` and whose attribute columns are :data:`ATTRIBUTES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from host.errors import UserError
from host.matching.mrm import Attribute, FeatureSet

MAX_DEGREE = 4
#: Attribute columns: nodes/vertices use degree and entering angles (a set), branches/
#: segments length and slope.
ATTRIBUTES = (
    Attribute("degree", "plain", 4.0),
    *(Attribute(f"enter{k}", "angle", 6.0, "entering") for k in range(MAX_DEGREE)),
    Attribute("length", "length", 0.3),
    Attribute("slope", "slope", 6.0),
)
_NCOL = len(ATTRIBUTES)
_EIGHT = np.ones((3, 3), dtype=bool)


# ----------------------------------------------------------------------------------------
# Grey-level preprocessing
# ----------------------------------------------------------------------------------------
def _grey(image) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2)
    if img.ndim != 2 or img.size == 0:
        raise UserError(f"feature extraction needs a 2-D grey image, got shape {img.shape}")
    if img.dtype == bool:
        img = img.astype(np.uint8) * 255
    img = img.astype(float)
    if not np.isfinite(img).all():
        raise UserError("the image has NaN or infinite pixels")
    return img


def enhance_contrast(image, low: float = 2.0, high: float = 98.0) -> np.ndarray:
    """Linear contrast stretch between two percentiles, to uint8.

    Examples
    --------
    >>> enhance_contrast(np.array([[10, 20], [30, 40]]), 0, 100).tolist()
    [[0, 85], [170, 255]]
    """
    img = _grey(image)
    lo, hi = np.percentile(img, [low, high])
    if hi <= lo:
        return np.zeros(img.shape, dtype=np.uint8)
    return np.clip((img - lo) / (hi - lo) * 255.0 + 0.5, 0, 255).astype(np.uint8)


def threshold(image, *, dark: bool = True, level: float | None = None) -> np.ndarray:
    """Objects as a binary plane: pixels darker (``dark``) or brighter than Otsu's level."""
    from skimage.filters import threshold_otsu

    img = _grey(image)
    if level is None:
        level = threshold_otsu(img) if np.ptp(img) > 0 else img.flat[0]
    return img < level if dark else img > level


#: The largest array (PEs) the emulator runs; wider images run in column strips.
MAX_PES = 8192


def default_pes(width: int) -> int:
    """The PE count used for an image ``width`` pixels wide: the width rounded up to a
    multiple of 8, at most :data:`MAX_PES` (a wider image runs in column strips).

    Parameters
    ----------
    width : int

    Returns
    -------
    int

    Examples
    --------
    >>> default_pes(300), default_pes(9000)
    (304, 8192)
    """
    return int(min(MAX_PES, max(8, math.ceil(width / 8) * 8)))


def _default_skeletonize(pes: int | None = None):
    from host import morphology

    def on_the_array(plane):
        fn = getattr(morphology, "skeletonize", None) or morphology.thin
        n = default_pes(plane.shape[1]) if pes is None else pes
        return np.asarray(fn(plane, pes=n), dtype=bool)

    return on_the_array


# ----------------------------------------------------------------------------------------
# Skeleton graphs
# ----------------------------------------------------------------------------------------
@dataclass
class SkeletonGraph:
    """Nodes (junctions and end points) and branches of a skeleton.

    ``nodes`` is (K, 2) in (x, y) image coordinates; ``branches`` a list of
    (node a, node b, pixel path as an (L, 2) array of (x, y) from a to b).
    """

    nodes: np.ndarray
    branches: list


def _neighbours(skel: np.ndarray) -> np.ndarray:
    return ndimage.convolve(skel.astype(np.int32), _EIGHT.astype(np.int32),
                            mode="constant") - skel


def skeleton_graph(skeleton, *, min_branch: float = 4.0) -> SkeletonGraph:
    """The graph of a one-pixel-wide skeleton plane.

    Junction pixels (three or more 8-neighbours) are grouped into one node each (at their
    centroid); end pixels (one neighbour) are nodes; every connected run of other pixels is
    a branch joining the nodes it touches.  Spurs (branches to an end point shorter than
    ``min_branch`` pixels) are removed once and the graph rebuilt.  Closed loops without a
    node get one node at their first pixel.
    """
    skel = np.asarray(skeleton, dtype=bool).copy()
    if skel.ndim != 2:
        raise UserError(f"a skeleton must be a 2-D plane, got shape {skel.shape}")
    graph = _graph_once(skel)
    if min_branch > 0:
        degree = np.zeros(len(graph.nodes), dtype=int)
        for a, b, _ in graph.branches:
            degree[a] += 1
            degree[b] += 1
        removed = False
        for a, b, path in graph.branches:
            length = _path_length(path)
            if length < min_branch and (degree[a] == 1) != (degree[b] == 1):
                end = a if degree[a] == 1 else b
                # delete the spur's pixels and its end pixel, not the junction it hangs from
                ex, ey = graph.nodes[end]
                for x, y in [*list(path[1:-1]), (ex, ey)]:
                    skel[round(y), round(x)] = False
                removed = True
        if removed:
            from skimage.morphology import thin

            graph = _graph_once(thin(skel))
    return graph


def _path_length(path) -> float:
    if len(path) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def _graph_once(skel: np.ndarray) -> SkeletonGraph:
    nb = _neighbours(skel)
    junction = skel & (nb >= 3)
    end = skel & (nb <= 1)
    jlab, nj = ndimage.label(junction, structure=_EIGHT)
    nodes = []
    node_of = -np.ones(skel.shape, dtype=np.int64)
    if nj:
        cents = ndimage.center_of_mass(junction, jlab, range(1, nj + 1))
        for cy, cx in cents:
            nodes.append((cx, cy))
        node_of[junction] = jlab[junction] - 1
    for y, x in zip(*np.nonzero(end)):
        node_of[y, x] = len(nodes)
        nodes.append((float(x), float(y)))
    body = skel & ~junction
    blab, _ = ndimage.label(body, structure=_EIGHT)
    branches = []
    h, w = skel.shape
    objects = ndimage.find_objects(blab)
    for lab, sl in enumerate(objects, start=1):
        if sl is None:
            continue
        ys, xs = np.nonzero(blab[sl] == lab)
        ys, xs = ys + sl[0].start, xs + sl[1].start
        pix = set(zip(xs.tolist(), ys.tolist()))
        # the branch's own ends: pixels with at most one neighbour inside the branch
        def inside_neighbours(p, pix=pix):
            x, y = p
            return [(x + dx, y + dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
                    if (dx or dy) and (x + dx, y + dy) in pix]

        ends = [p for p in pix if len(inside_neighbours(p)) <= 1]
        loop = None
        if not ends:                                  # a closed loop: cut it at one pixel
            start = min(pix)
            loop = len(nodes)
            node_of[start[1], start[0]] = loop
            nodes.append((float(start[0]), float(start[1])))
            ends = [start]
        path = _walk(ends[0], pix, inside_neighbours)
        # the nodes at either end: an end pixel itself, or an adjacent junction cluster
        def node_at(p, other=None):
            x, y = p
            if node_of[y, x] >= 0 and (other is None or node_of[y, x] != other):
                return int(node_of[y, x])
            best = None
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    xx, yy = x + dx, y + dy
                    if 0 <= xx < w and 0 <= yy < h and junction[yy, xx]:
                        k = int(node_of[yy, xx])
                        if k != other:
                            best = k
            return best

        a = node_at(path[0])
        # a loop's walk ends beside its start: the branch returns to the loop's node
        b = loop if loop is not None else node_at(path[-1], other=a if len(path) == 1
                                                  else None)
        if a is None or b is None or (a == b and len(path) < 3):
            continue
        pts = np.array(path, dtype=float)
        pts = np.vstack([nodes[a], pts, nodes[b]])
        branches.append((a, b, pts))
    # junction clusters touching each other directly (no body pixels between)
    if nj > 1:
        touching = set()
        dil = ndimage.grey_dilation(jlab, footprint=_EIGHT)
        for y, x in zip(*np.nonzero(junction)):
            k, o = jlab[y, x], dil[y, x]
            if o and o != k:
                touching.add((min(k, o) - 1, max(k, o) - 1))
        for a, b in sorted(touching):
            branches.append((a, b, np.array([nodes[a], nodes[b]], dtype=float)))
    return SkeletonGraph(np.array(nodes, dtype=float).reshape(-1, 2), branches)


def _walk(start, pix, inside_neighbours):
    path, seen = [start], {start}
    cur = start
    while True:
        nxt = [p for p in inside_neighbours(cur) if p not in seen]
        if not nxt:
            return path
        # prefer 4-neighbours so that diagonal shortcuts do not skip pixels
        nxt.sort(key=lambda p: abs(p[0] - cur[0]) + abs(p[1] - cur[1]))
        cur = nxt[0]
        seen.add(cur)
        path.append(cur)


def graph_features(nodes, branches, *, node_kind: str = "node",
                   branch_kind: str = "branch", reach: float = 6.0) -> FeatureSet:
    """A :class:`FeatureSet` of a graph: nodes (position, degree, entering angles, the
    direction ``reach`` pixels along each branch) and branches (midpoint along the path,
    path length, slope of the chord)."""
    nodes = np.asarray(nodes, dtype=float).reshape(-1, 2)
    xy, rows, kinds = [], [], []
    enter: list[list[float]] = [[] for _ in range(len(nodes))]
    for a, b, path in branches:
        path = np.asarray(path, dtype=float)
        for node, p in ((a, path), (b, path[::-1])):
            d = np.linalg.norm(p - p[0], axis=1)
            far = np.flatnonzero(d >= reach)
            q = p[far[0]] if len(far) else p[-1]
            v = q - p[0]
            if np.hypot(*v) > 0:
                enter[node].append(math.atan2(v[1], v[0]) % (2 * np.pi))
    for k, (x, y) in enumerate(nodes):
        ang = sorted(enter[k])[:MAX_DEGREE]
        row = [float(len(enter[k]))] + ang + [np.nan] * (MAX_DEGREE - len(ang)) + [np.nan] * 2
        if not ang:
            row[0] = 0.0
        xy.append((x, y))
        rows.append(row)
        kinds.append(node_kind)
    links = []
    for a, b, path in branches:
        path = np.asarray(path, dtype=float)
        seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
        total = float(seg.sum())
        if total <= 0:
            continue
        cum = np.concatenate([[0], np.cumsum(seg)])
        k = int(np.searchsorted(cum, total / 2))
        k = min(max(k, 1), len(path) - 1)
        f = (total / 2 - cum[k - 1]) / max(seg[k - 1], 1e-12)
        mid = path[k - 1] + f * (path[k] - path[k - 1])
        chord = path[-1] - path[0]
        slope = math.atan2(chord[1], chord[0]) % np.pi if np.hypot(*chord) > 0 else np.nan
        links += [(int(a), len(xy)), (int(b), len(xy))]
        xy.append(tuple(mid))
        rows.append([np.nan] * (1 + MAX_DEGREE) + [total, slope])
        kinds.append(branch_kind)
    return _feature_set(xy, rows, kinds, links)


def _feature_set(xy, rows, kinds, links=()) -> FeatureSet:
    """The feature set, coincident features dropped; ``links`` (index pairs into xy, the
    graph's node-branch incidences) are kept where both ends survive."""
    xy = np.array(xy, dtype=float).reshape(-1, 2)
    rows = np.array(rows, dtype=float).reshape(-1, _NCOL)
    # coincident features are ambiguous for matching: keep the first of each position
    _, first = np.unique(np.round(xy, 6), axis=0, return_index=True)
    keep = np.sort(first)
    new = np.full(len(xy), -1, dtype=np.int64)
    new[keep] = np.arange(len(keep))
    xy, rows = xy[keep], rows[keep]
    kinds = [kinds[k] for k in keep]
    if len(xy) == 0:
        return FeatureSet(np.zeros((0, 2)), attributes=np.zeros((0, _NCOL)), kinds=[],
                          attribute_info=ATTRIBUTES, _check_columns=False)
    fs = FeatureSet(xy, attributes=rows, kinds=kinds, attribute_info=ATTRIBUTES,
                    _check_columns=False)
    kept = new[np.asarray(links, dtype=np.int64).reshape(-1, 2)]
    return fs.with_links(kept[(kept >= 0).all(axis=1)])


def skeleton_features(image, *, skeletonize=None, dark: bool = True,
                      level: float | None = None, min_area: int = 20,
                      min_branch: float = 4.0, smooth: float = 1.0,
                      return_graph: bool = False, pes: int | None = None):
    """Skeleton-based attributed graph features of a grey-level image.

    Parameters
    ----------
    image : array_like
        Grey-level (or binary) image.
    skeletonize : callable(bool plane) -> bool plane, optional
        The skeletoniser; default ``host.morphology.skeletonize`` on the emulated array
        (``host.morphology.thin`` while that is not available).
    dark : bool
        Objects are darker than the background (the aircraft of the paper's aerial images).
    level : float, optional
        Threshold (after contrast enhancement); default Otsu's.
    min_area : int
        Object components smaller than this (pixels) are dropped before skeletonising.
    min_branch : float
        Spurs shorter than this (pixels) are pruned.
    smooth : float
        Gaussian sigma before the threshold (0: none).
    return_graph : bool
        Also return the :class:`SkeletonGraph`.
    pes : int, optional
        PEs of the emulated array for the default skeletoniser (default
        :func:`default_pes` of the width; an image wider than the array runs in strips).

    Returns
    -------
    FeatureSet (and SkeletonGraph)
        Kinds ``node`` (junctions and end points) and ``branch``.
    """
    from skimage.morphology import remove_small_holes, remove_small_objects

    img = enhance_contrast(image).astype(float)
    if smooth > 0:
        img = ndimage.gaussian_filter(img, smooth)
    plane = threshold(img, dark=dark, level=level)
    plane = remove_small_objects(plane, max_size=min_area) if _has_max_size() else \
        remove_small_objects(plane, min_size=min_area)
    plane = remove_small_holes(plane, max_size=min_area) if _has_max_size() else \
        remove_small_holes(plane, area_threshold=min_area)
    skel_fn = skeletonize or _default_skeletonize(pes)
    skel = np.asarray(skel_fn(plane), dtype=bool)
    if skel.shape != plane.shape:
        raise UserError(f"the skeletoniser returned shape {skel.shape} for a "
                        f"{plane.shape} plane")
    graph = skeleton_graph(skel, min_branch=min_branch)
    fs = graph_features(graph.nodes, graph.branches)
    return (fs, graph) if return_graph else fs


def _has_max_size() -> bool:
    import inspect

    from skimage.morphology import remove_small_objects

    return "max_size" in inspect.signature(remove_small_objects).parameters


# ----------------------------------------------------------------------------------------
# Edge-based features
# ----------------------------------------------------------------------------------------
def edge_features(image, *, sigma: float = 2.0, line_length: int = 15, line_gap: int = 3,
                  hough_threshold: int = 10, join: float = 4.0, seed: int = 0,
                  return_segments: bool = False):
    """Edge-based features: straight segments and the vertices where they meet.

    Canny edges (:func:`skimage.feature.canny`) of the contrast-enhanced image, straight
    segments by :func:`skimage.transform.probabilistic_hough_line` (seeded), then segment
    ends within ``join`` pixels of each other (or of another segment's line, where the
    two cross) merged into vertices.  Vertices carry their degree and the directions of the
    segments leaving them; segments their midpoint, length and slope.
    """
    from skimage.feature import canny
    from skimage.transform import probabilistic_hough_line

    img = enhance_contrast(image).astype(float) / 255.0
    edges = canny(img, sigma=sigma)
    lines = probabilistic_hough_line(edges, threshold=hough_threshold,
                                     line_length=line_length, line_gap=line_gap,
                                     rng=seed)
    segs = np.array([[p0[0], p0[1], p1[0], p1[1]] for p0, p1 in lines],
                    dtype=float).reshape(-1, 4)
    segs = _merge_collinear(segs, join)
    ends = segs.reshape(-1, 2)                  # end 2k, 2k+1 belong to segment k
    # vertices: clusters of segment ends within `join` pixels
    from scipy.cluster.hierarchy import fcluster, linkage

    if len(ends) >= 2:
        cl = fcluster(linkage(ends, "single"), join, criterion="distance") - 1
    else:
        cl = np.zeros(len(ends), dtype=int)
    ncl = int(cl.max()) + 1 if len(cl) else 0
    nodes = np.array([ends[cl == k].mean(axis=0) for k in range(ncl)]).reshape(-1, 2)
    branches = []
    for k, _s in enumerate(segs):
        a, b = int(cl[2 * k]), int(cl[2 * k + 1])
        if a == b:
            continue
        branches.append((a, b, np.array([nodes[a], nodes[b]])))
    fs = graph_features(nodes, branches, node_kind="vertex", branch_kind="segment",
                        reach=1e9)
    return (fs, segs) if return_segments else fs


def _merge_collinear(segs: np.ndarray, tol: float) -> np.ndarray:
    """Drop segments that lie within ``tol`` of a longer one (Hough returns duplicates)."""
    if len(segs) == 0:
        return segs
    length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
    order = np.argsort(-length)
    kept: list[int] = []
    for k in order:
        p0, p1 = segs[k, :2], segs[k, 2:]
        dup = False
        for q in kept:
            a, b = segs[q, :2], segs[q, 2:]
            if _point_seg(p0, a, b) < tol and _point_seg(p1, a, b) < tol:
                dup = True
                break
        if not dup:
            kept.append(k)
    return segs[np.sort(kept)]


def _point_seg(p, a, b) -> float:
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0, 1)
    return float(np.hypot(*(a + t * ab - p)))


def load_features(path, *, method: str = "skeleton", **options) -> FeatureSet:
    """A feature set from a feature JSON file, or extracted from an image file."""
    from pathlib import Path

    from host.images import load_array

    path = Path(path)
    if path.suffix.lower() == ".json":
        return FeatureSet.load(path)
    img = load_array(path)
    if method == "skeleton":
        return skeleton_features(img, **options)
    if method == "edges":
        return edge_features(img, **options)
    raise UserError(f"feature method must be 'skeleton' or 'edges', got {method!r}")
