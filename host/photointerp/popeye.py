"""Edge features by the steps of the report's Popeye system: filter, thin, fit local line
segments, reconnect across gaps, simplify the line graph.

The two image operations run on the emulated array: the filter is the morphological
gradient (grey dilation minus grey erosion by a 3 x 3 square, the difference on the host)
thresholded at a fraction of the object contrast, and the thinning is
``host.morphology.thin``.  The rest works on the thinned edge's graph on the host:

1. *fit*: each branch of the edge graph (:func:`host.matching.features.skeleton_graph`)
   is split into straight segments by recursive splitting at the pixel farthest from the
   chord, while that pixel is more than ``tolerance`` pixels off it;
2. *reconnect*: a free end (a vertex of one segment) is joined to another free end at
   most ``gap`` pixels away that lies ahead of it (within 45 degrees of the direction its
   segment leaves it), or, failing that, to the first segment its extension meets within
   ``gap`` pixels (that segment is split there): the breaks a low-contrast stretch of
   edge, noise or a partial occlusion leave;
3. *simplify*: a segment shorter than :data:`MERGE` pixels is contracted to one vertex, a
   vertex joining two segments that turn by less than ``straight`` degrees is removed
   (the two become one), and spurs (a segment to a free end) shorter than
   ``min_segment`` pixels are dropped.

The features are those of :func:`host.matching.features.edge_features`: vertices (degree,
directions of the segments) and segments (midpoint, length, slope), so they mix with the
skeleton's in ``features="both"``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from host.matching.features import graph_features, skeleton_graph
from host.matching.mrm import FeatureSet

#: The Popeye steps' settings: the gradient threshold as a fraction of the contrast
#: between the ground and the object level, the fit's tolerance (px), the largest gap
#: reconnected (px), the turn under which two segments become one (degrees), the shortest
#: spur kept (px).
POPEYE_OPTIONS: dict = dict(fraction=0.5, tolerance=1.5, gap=6.0, straight=20.0,
                            min_segment=3.0)
#: A segment shorter than this (px) is contracted to one vertex.
MERGE = 1.5


def edge_plane(enhanced, *, ground: float, level: float, pes: int | None = None,
               fraction: float = POPEYE_OPTIONS["fraction"]) -> tuple[np.ndarray, dict]:
    """The thinned edge plane of a grey image, on the emulated array.

    Parameters
    ----------
    enhanced : (H, W) array_like
        Grey levels 0..255 (rounded to uint8 for the array).
    ground, level : float
        The ground's grey level and the object level: the gradient threshold is
        ``fraction * (level - ground)`` (at least 4).
    pes : int, optional
        PEs of the emulated array (default: the width rounded up to 8).
    fraction : float

    Returns
    -------
    plane : (H, W) bool array
        One pixel wide edges.
    stats : dict
        ``gradient_cycles``, ``thin_cycles`` and their sum ``cycles``.

    Examples
    --------
    >>> img = np.full((24, 32), 90.0); img[6:18, 8:24] = 220
    >>> plane, st = edge_plane(img, ground=90, level=155)
    >>> bool(plane[6:18, 8:24].any()), bool(plane[:4].any()), st["cycles"] > 0
    (True, False, True)
    """
    from host import morphology

    img = np.clip(np.round(np.asarray(enhanced, float)), 0, 255).astype(np.uint8)
    npes = pes or max(8, math.ceil(img.shape[1] / 8) * 8)
    grad, s1 = morphology.morphological_gradient(img, size=(3, 3), pes=npes,
                                                 return_stats=True)
    strong = grad >= max(fraction * (level - ground), 4.0)
    thin, s2 = morphology.thin(strong, pes=npes, return_stats=True)
    stats = {"gradient_cycles": int(s1["cycles"]), "thin_cycles": int(s2["cycles"])}
    stats["cycles"] = stats["gradient_cycles"] + stats["thin_cycles"]
    return np.asarray(thin, bool), stats


def _split(path: np.ndarray, tol: float) -> list[int]:
    """Indices of the breakpoints of a pixel path (first and last included)."""
    keep = [0, len(path) - 1]
    stack = [(0, len(path) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, b = path[i], path[j]
        ab = b - a
        n = math.hypot(*ab)
        seg = path[i + 1:j]
        if n < 1e-9:
            d = np.hypot(*(seg - a).T)
        else:
            d = np.abs(ab[0] * (seg[:, 1] - a[1]) - ab[1] * (seg[:, 0] - a[0])) / n
        k = int(np.argmax(d))
        if d[k] > tol:
            m = i + 1 + k
            keep.append(m)
            stack += [(i, m), (m, j)]
    return sorted(set(keep))


class _Graph:
    """Vertices (x, y) and straight segments (a, b) between them."""

    def __init__(self) -> None:
        self.xy: list[np.ndarray] = []
        self.segs: set[tuple[int, int]] = set()

    def vertex(self, p) -> int:
        self.xy.append(np.asarray(p, float))
        return len(self.xy) - 1

    def link(self, a: int, b: int) -> None:
        if a != b:
            self.segs.add((min(a, b), max(a, b)))

    def neighbours(self) -> dict[int, list[int]]:
        out: dict[int, list[int]] = {}
        for a, b in self.segs:
            out.setdefault(a, []).append(b)
            out.setdefault(b, []).append(a)
        return out

    def length(self, a: int, b: int) -> float:
        return float(math.hypot(*(self.xy[a] - self.xy[b])))


def fit_segments(plane, *, tolerance: float = POPEYE_OPTIONS["tolerance"]) -> _Graph:
    """The edge graph of a thinned plane with each branch split into straight segments."""
    g = skeleton_graph(plane, min_branch=0)
    graph = _Graph()
    for p in g.nodes:
        graph.vertex(p)
    for a, b, path in g.branches:
        path = np.asarray(path, float)
        if len(path) < 2:
            graph.link(a, b)
            continue
        idx = _split(path, tolerance)
        ids = [a] + [graph.vertex(path[i]) for i in idx[1:-1]] + [b]
        for u, v in itertools.pairwise(ids):
            graph.link(u, v)
    return graph


def reconnect(graph: _Graph, *, gap: float = POPEYE_OPTIONS["gap"]) -> int:
    """Join free ends across gaps of at most ``gap`` pixels (see the module docstring);
    returns the number of joins."""
    nb = graph.neighbours()
    free = [v for v, n in nb.items() if len(n) == 1]
    joined: set[int] = set()
    joins = 0
    cos45 = math.cos(math.pi / 4)
    for e in free:
        if e in joined:
            continue
        d = graph.xy[e] - graph.xy[nb[e][0]]
        n = math.hypot(*d)
        if n < 1e-9:
            continue
        d = d / n
        best, best_dist = None, gap
        for f in free:
            if f == e or f in joined or f == nb[e][0]:
                continue
            v = graph.xy[f] - graph.xy[e]
            dist = math.hypot(*v)
            if 0 < dist <= best_dist and float(v @ d) >= cos45 * dist:
                best, best_dist = f, dist
        if best is not None:
            graph.link(e, best)
            joined |= {e, best}
            joins += 1
            continue
        hit = _ray_hit(graph, e, d, gap, nb[e][0])
        if hit is not None:
            (a, b), q = hit
            graph.segs.discard((a, b))
            v = graph.vertex(q)
            graph.link(a, v)
            graph.link(v, b)
            graph.link(e, v)
            joined.add(e)
            joins += 1
    return joins


def _ray_hit(graph: _Graph, e: int, d: np.ndarray, gap: float, own: int):
    """The nearest segment (not at ``e``) the ray from vertex ``e`` along ``d`` crosses
    within ``gap`` pixels, and the crossing point; or None."""
    p = graph.xy[e]
    best, best_t = None, gap
    for a, b in graph.segs:
        if e in (a, b) or own in (a, b):
            continue
        q0, q1 = graph.xy[a], graph.xy[b]
        s = q1 - q0
        den = d[0] * s[1] - d[1] * s[0]
        if abs(den) < 1e-9:
            continue
        w = q0 - p
        t = (w[0] * s[1] - w[1] * s[0]) / den
        u = (w[0] * d[1] - w[1] * d[0]) / den
        if 0 < t <= best_t and 0.0 <= u <= 1.0:
            best, best_t = (a, b), t
    if best is None:
        return None
    return best, p + best_t * d


def simplify(graph: _Graph, *, straight: float = POPEYE_OPTIONS["straight"],
             min_segment: float = POPEYE_OPTIONS["min_segment"]) -> _Graph:
    """Merge close vertices, remove straight degree-2 vertices and short spurs; returns a
    compact graph (every vertex on a segment)."""
    _merge_close(graph)
    cos_straight = math.cos(math.radians(straight))
    changed = True
    while changed:
        changed = False
        nb = graph.neighbours()
        for v, n in nb.items():
            if len(n) == 1 and graph.length(v, n[0]) < min_segment and \
                    len(nb.get(n[0], ())) >= 3:
                graph.segs.discard((min(v, n[0]), max(v, n[0])))
                changed = True
                break
            if len(n) == 2:
                a, b = n
                u, w = graph.xy[v] - graph.xy[a], graph.xy[b] - graph.xy[v]
                nu, nw = math.hypot(*u), math.hypot(*w)
                if nu < 1e-9 or nw < 1e-9 or float(u @ w) >= cos_straight * nu * nw:
                    if (min(a, b), max(a, b)) in graph.segs:
                        continue
                    graph.segs.discard((min(a, v), max(a, v)))
                    graph.segs.discard((min(v, b), max(v, b)))
                    graph.link(a, b)
                    changed = True
                    break
    used = sorted({v for s in graph.segs for v in s})
    out = _Graph()
    new = {v: out.vertex(graph.xy[v]) for v in used}
    for a, b in graph.segs:
        out.link(new[a], new[b])
    return out


def _merge_close(graph: _Graph) -> None:
    """Vertices within :data:`MERGE` pixels of each other joined by a segment become one
    (at their mean)."""
    while True:
        short = [(a, b) for a, b in graph.segs if graph.length(a, b) < MERGE]
        if not short:
            return
        a, b = short[0]
        graph.xy[a] = (graph.xy[a] + graph.xy[b]) / 2
        segs = set()
        for u, v in graph.segs:
            u, v = (a if u == b else u), (a if v == b else v)
            if u != v:
                segs.add((min(u, v), max(u, v)))
        graph.segs = segs


def popeye_features(plane, *, tolerance: float = POPEYE_OPTIONS["tolerance"],
                    gap: float = POPEYE_OPTIONS["gap"],
                    straight: float = POPEYE_OPTIONS["straight"],
                    min_segment: float = POPEYE_OPTIONS["min_segment"]) -> FeatureSet:
    """Vertex and segment features of a thinned edge plane: fit, reconnect, simplify.

    Parameters
    ----------
    plane : (H, W) bool array
        One pixel wide edges (:func:`edge_plane`).
    tolerance, gap, straight, min_segment : float
        See :data:`POPEYE_OPTIONS`.

    Returns
    -------
    FeatureSet
        Kinds ``vertex`` and ``segment``, in the plane's (x, y) pixel coordinates.

    Examples
    --------
    The outline of a rectangle with a 4-pixel break in one side: the break is reconnected
    and the sides simplified to four segments between four corners.

    >>> p = np.zeros((20, 30), bool); p[3, 3:27] = p[16, 3:27] = True
    >>> p[3:17, 3] = p[3:17, 26] = True; p[16, 12:16] = False
    >>> fs = popeye_features(p)
    >>> sorted(fs.kinds).count("segment"), sorted(fs.kinds).count("vertex")
    (4, 4)
    """
    graph = fit_segments(plane, tolerance=tolerance)
    reconnect(graph, gap=gap)
    graph = simplify(graph, straight=straight, min_segment=min_segment)
    nodes = np.array(graph.xy, float).reshape(-1, 2)
    branches = [(a, b, np.array([nodes[a], nodes[b]])) for a, b in sorted(graph.segs)]
    return graph_features(nodes, branches, node_kind="vertex", branch_kind="segment",
                          reach=1e9)
