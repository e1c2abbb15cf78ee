"""Synthetic matching trials after the Fig. 7 protocol of the 1989 report.

A trial: a random polygon model (vertices: position, number of segments, entering angles;
segments: midpoint, length, slope); a scene made by a random similarity (any rotation,
scale in [0.5, 2], any translation) of a noisy copy of the polygon (noise on the vertices,
so that the attributes carry the same noise), a random subset of the model's features kept,
an overlapping second polygon and random synthetic features with plausible attributes added
until the wanted fraction of the scene's features are real.  Everything is drawn from one
seed per trial.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from host.matching.mrm import Attribute, FeatureSet, Transform

#: The attribute columns of every feature set here (vertices use the first four, segments
#: the last two; the rest is NaN).
ATTRIBUTES = (
    Attribute("segments", "plain", 4.0),
    Attribute("enter0", "angle", 10.0, "entering"),
    Attribute("enter1", "angle", 10.0, "entering"),
    Attribute("enter2", "angle", 10.0, "entering"),
    Attribute("length", "length", 0.5),
    Attribute("slope", "slope", 10.0),
)
VERTEX_ATTRIBUTES = ("segments", "enter0", "enter1", "enter2")
SEGMENT_ATTRIBUTES = ("length", "slope")

#: The four strategies of the paper's Fig. 7: (use segments?, vertex attributes?,
#: segment attributes?) and the paper's percentage correct.
STRATEGIES = {
    1: dict(segments=False, vertex_attributes=False, segment_attributes=False, paper=90.5),
    2: dict(segments=False, vertex_attributes=True, segment_attributes=False, paper=99.5),
    3: dict(segments=True, vertex_attributes=False, segment_attributes=False, paper=96.0),
    4: dict(segments=True, vertex_attributes=True, segment_attributes=True, paper=100.0),
}


def random_polygon(rng, n_vertices: int, radius: float = 100.0) -> np.ndarray:
    """A star-shaped simple polygon: sorted angles with a minimum gap, radii in [0.45, 1],
    every edge longer than 0.15 radius; past 20,000 draws (many vertices: the condition
    cannot hold beyond about 40) the least edge asked for shrinks to 1.5 radius / n."""
    for attempt in range(10**9):
        gaps = rng.uniform(0.5, 1.5, n_vertices)
        angles = np.cumsum(gaps) / gaps.sum() * 2 * np.pi + rng.uniform(0, 2 * np.pi)
        r = radius * rng.uniform(0.45, 1.0, n_vertices)
        pts = np.column_stack([r * np.cos(angles), r * np.sin(angles)])
        edges = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)
        least = 0.15 if attempt < 20_000 else min(0.15, 1.5 / n_vertices)
        if edges.min() > least * radius:
            return pts
    raise AssertionError("unreachable")


def polygon_features(pts: np.ndarray):
    """(xy, attributes, kinds) of a closed polygon's vertices and segments."""
    n = len(pts)
    rows, xy, kinds = [], [], []
    nxt, prv = np.roll(pts, -1, axis=0), np.roll(pts, 1, axis=0)
    for k in range(n):
        a_out = math.atan2(*(nxt[k] - pts[k])[::-1]) % (2 * np.pi)
        a_in = math.atan2(*(prv[k] - pts[k])[::-1]) % (2 * np.pi)
        xy.append(pts[k])
        kinds.append("vertex")
        rows.append([2, a_out, a_in, np.nan, np.nan, np.nan])
    for k in range(n):
        d = nxt[k] - pts[k]
        xy.append((pts[k] + nxt[k]) / 2)
        kinds.append("segment")
        rows.append([np.nan] * 4 + [float(np.hypot(*d)), math.atan2(d[1], d[0]) % np.pi])
    return np.array(xy), np.array(rows, dtype=float), kinds


@dataclass
class Trial:
    """One trial: the model, the scene, the true transform (scene -> model frame), which
    scene feature is the true instance of which model feature, and the noise level."""

    seed: int
    model: FeatureSet
    scene: FeatureSet
    truth: Transform
    true_pairs: dict            # model index -> scene index, for the kept features
    sigma_model: float          # position noise in model units
    model_vertices: np.ndarray  # noise-free polygon vertices (model frame)

    def for_strategy(self, number: int) -> tuple[FeatureSet, FeatureSet, dict]:
        """(model, scene, true pairs) restricted to the strategy's features and attributes."""
        st = STRATEGIES[number]
        kinds = ("vertex", "segment") if st["segments"] else ("vertex",)
        cols = []
        if st["vertex_attributes"]:
            cols += VERTEX_ATTRIBUTES
        if st["segments"] and st["segment_attributes"]:
            cols += SEGMENT_ATTRIBUTES
        mi = [i for i, k in enumerate(self.model.kinds) if k in kinds]
        di = [i for i, k in enumerate(self.scene.kinds) if k in kinds]
        model = self.model.subset(mi).select_attributes(cols)
        scene = self.scene.subset(di).select_attributes(cols)
        mpos = {v: q for q, v in enumerate(mi)}
        dpos = {v: q for q, v in enumerate(di)}
        pairs = {mpos[m]: dpos[d] for m, d in self.true_pairs.items() if m in mpos}
        return model, scene, pairs


def make_trial(seed: int, *, real_fraction: float = 0.42, missing: tuple = (0.1, 0.35),
               sigma: float = 1.0, n_vertices: tuple = (6, 10), overlap: bool = True) -> Trial:
    """Draw one trial from ``seed``.

    Parameters
    ----------
    real_fraction : float
        Clutter is added until at most this fraction of the scene's features are real.
    missing : (low, high)
        The fraction of model features left out of the scene is drawn from this range.
    sigma : float
        Standard deviation of the position noise on the scene's polygon vertices (scene
        units).
    """
    rng = np.random.default_rng(seed)
    nv = int(rng.integers(n_vertices[0], n_vertices[1] + 1))
    poly = random_polygon(rng, nv)
    mxy, mattr, mkinds = polygon_features(poly)
    model = FeatureSet(mxy, attributes=mattr, kinds=mkinds, attribute_info=ATTRIBUTES)
    # the scene similarity (model -> scene); truth maps scene -> model
    s = float(np.exp(rng.uniform(math.log(0.5), math.log(2.0))))
    sim = Transform(rng.uniform(-200, 200), rng.uniform(-200, 200),
                    rng.uniform(-math.pi, math.pi), s)
    noisy = sim.apply(poly) + rng.normal(0, sigma, poly.shape)
    sxy, sattr, skinds = polygon_features(noisy)
    m_total = len(mxy)
    miss = rng.uniform(*missing)
    keep = np.sort(rng.permutation(m_total)[:max(2, round(m_total * (1 - miss)))])
    real_xy, real_attr = sxy[keep], sattr[keep]
    real_kinds = [skinds[k] for k in keep]
    n_real = len(keep)
    n_total = math.ceil(n_real / real_fraction)
    while n_real / n_total > real_fraction + 1e-12:
        n_total += 1
    n_clutter = n_total - n_real
    lo, hi = noisy.min(axis=0), noisy.max(axis=0)
    pad = 0.2 * (hi - lo)
    lo, hi = lo - pad, hi + pad
    c_xy, c_attr, c_kinds = [], [], []
    if overlap and n_clutter >= 4:
        # an overlapping polygon: structured clutter, as in the paper's Fig. 6
        other = random_polygon(rng, int(rng.integers(4, 7)), radius=100 * s * 0.8)
        other = other + rng.uniform(lo + pad, hi - pad)
        oxy, oattr, okinds = polygon_features(other)
        take = rng.permutation(len(oxy))[:min(len(oxy), n_clutter // 2)]
        c_xy += list(oxy[take])
        c_attr += list(oattr[take])
        c_kinds += [okinds[t] for t in take]
    seg_lengths = sattr[[k for k in range(len(skinds)) if skinds[k] == "segment"], 4]
    while len(c_xy) < n_clutter:
        p = rng.uniform(lo, hi)
        if rng.random() < 0.5:
            deg = 2 if rng.random() < 0.7 else 3
            ang = list(rng.uniform(0, 2 * np.pi, deg)) + [np.nan] * (3 - deg)
            c_attr.append([deg, *ang, np.nan, np.nan])
            c_kinds.append("vertex")
        else:
            length = float(rng.choice(seg_lengths) * rng.uniform(0.7, 1.3))
            c_attr.append([np.nan] * 4 + [length, rng.uniform(0, np.pi)])
            c_kinds.append("segment")
        c_xy.append(p)
    xy = np.vstack([real_xy, np.array(c_xy).reshape(-1, 2)])
    attr = np.vstack([real_attr, np.array(c_attr, dtype=float).reshape(-1, 6)])
    kinds = real_kinds + c_kinds
    order = rng.permutation(len(xy))
    inv = np.argsort(order)
    xy, attr, kinds = xy[order], attr[order], [kinds[o] for o in order]
    # coincident features are rejected by host.mrm: nudge the (measure-zero) collisions
    while len(np.unique(xy, axis=0)) < len(xy):
        xy = xy + rng.normal(0, 1e-6, xy.shape)
    scene = FeatureSet(xy, attributes=attr, kinds=kinds, attribute_info=ATTRIBUTES)
    true_pairs = {int(m): int(inv[q]) for q, m in enumerate(keep)}
    return Trial(seed, model, scene, sim.inverse(), true_pairs, sigma / s, poly)


def transform_error(trial: Trial, T: Transform) -> float:
    """Mean distance (model units) between the model's polygon vertices and their true
    instances mapped back by T."""
    scene_pts = trial.truth.inverse().apply(trial.model_vertices)
    return float(np.linalg.norm(T.apply(scene_pts) - trial.model_vertices, axis=1).mean())


def is_correct(trial: Trial, T: Transform, pairs, true_pairs: dict,
               tolerance_sigmas: float = 3.0) -> bool:
    """The protocol's test, fixed before any run: mean model-point error under
    ``tolerance_sigmas`` noise sigmas (model units), and more than half of the true
    correspondences among ``pairs``."""
    if T is None or not all(math.isfinite(v) for v in (T.tu, T.tv, T.theta, T.s)):
        return False
    if transform_error(trial, T) >= tolerance_sigmas * trial.sigma_model:
        return False
    found = sum(1 for m, d in pairs if true_pairs.get(m) == d)
    return found > 0.5 * len(true_pairs)
