"""Hypothesis strategies for minimum representation matching beyond tests/strategies.py."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st


@st.composite
def polygon_instances(draw, max_model: int = 8, max_clutter: int = 6,
                      attributes: bool = True):
    """(model, scene): a bench/mrm_trials-style polygon (vertices and segments with their
    attributes) and a noisy similar copy of part of it plus clutter, from a drawn seed."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
    from mrm_trials import make_trial

    seed = draw(st.integers(0, 2**32 - 1))
    nv = draw(st.integers(3, max(3, max_model // 2)))
    real = draw(st.sampled_from([0.4, 0.6, 1.0]))
    trial = make_trial(seed, real_fraction=real, missing=(0.0, 0.4), n_vertices=(nv, nv),
                       overlap=draw(st.booleans()))
    model, scene = trial.model, trial.scene
    if len(scene) > 2 * nv + max_clutter:
        scene = scene.subset(np.arange(2 * nv + max_clutter))
    if not attributes:
        model, scene = model.without_attributes(), scene.without_attributes()
    return model, scene


def _oracle_attributes():
    from host.matching.mrm import Attribute

    return (Attribute("count", "plain", 4.0), Attribute("direction", "angle", 10.0),
            Attribute("slope", "slope", 10.0), Attribute("length", "length", 0.5))


#: Values at the edges of each column's range (angles at 0 and just under the period, a
#: slope at pi, a zero length) and NaN, drawn as often as ordinary values.
_EDGES = {1: [0.0, 2 * np.pi - 1e-12, np.pi, -np.pi], 2: [0.0, np.pi, np.pi - 1e-12],
          3: [0.0, 1e-9], 0: [0.0, 1.0, 3.0]}


def _column_values(draw, rng, n: int, c: int) -> np.ndarray:
    hi = {0: 3.0, 1: 2 * np.pi, 2: np.pi, 3: 40.0}[c]
    vals = rng.uniform(0, hi, n)
    for q in range(n):
        pick = draw(st.integers(0, 3))
        if pick == 1:
            vals[q] = draw(st.sampled_from(_EDGES[c]))
        elif pick == 2:
            vals[q] = np.nan
    if np.isnan(vals).all():
        vals[0] = draw(st.sampled_from(_EDGES[c]))
    if c == 0:
        vals = np.where(np.isnan(vals), vals, np.round(vals))
    return vals


def _layout(draw, rng, n: int, layout: str, base=None) -> np.ndarray:
    if layout == "collinear":
        t = rng.choice(np.arange(-20, 21), n, replace=False).astype(float)
        d = rng.normal(size=2)
        return np.column_stack([t * d[0], t * d[1]]) + rng.uniform(-5, 5, 2)
    if layout == "repeated" and base is not None and n >= 2:
        # the model twice over (similar copies), then random points
        z = complex(*rng.normal(size=2))
        pts = []
        for shift in (0.0, 37.0):
            q = z * (base[:, 0] + 1j * base[:, 1]) + shift + 11j
            pts.extend(zip(q.real, q.imag))
        pts = np.array(pts[:n])
        if len(pts) < n:
            pts = np.vstack([pts, rng.uniform(-30, 30, (n - len(pts), 2))])
        return pts
    return rng.integers(-12, 13, (n, 2)).astype(float)


@st.composite
def oracle_instances(draw, max_model: int = 5, max_data: int = 6):
    """(model, data) for comparing a search with the naive oracle: 2 to ``max_model``
    and 2 to ``max_data`` features laid out at random on a small integer grid (ties),
    on one line, or as the model repeated twice (two instances); optional two kinds;
    attributes of every role (plain, angle, slope, length) with values at the edges of
    their ranges and NaN, or none.  Coincident positions are moved apart."""
    from host.matching.mrm import FeatureSet

    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    M = draw(st.integers(2, max_model))
    N = draw(st.integers(2, max_data))
    layout = draw(st.sampled_from(["grid", "collinear", "repeated"]))
    mxy = _distinct(rng, _layout(draw, rng, M, "collinear" if layout == "collinear"
                                 else "grid"))
    dxy = _distinct(rng, _layout(draw, rng, N, layout, base=mxy))
    kinds = draw(st.booleans())
    mk = [("a", "b")[int(v)] for v in rng.integers(0, 2, M)] if kinds else None
    dk = [("a", "b")[int(v)] for v in rng.integers(0, 2, N)] if kinds else None
    if not draw(st.booleans()):
        return FeatureSet(mxy, kinds=mk), FeatureSet(dxy, kinds=dk)
    info = _oracle_attributes()
    ma = np.column_stack([_column_values(draw, rng, M, c) for c in range(4)])
    da = np.column_stack([_column_values(draw, rng, N, c) for c in range(4)])
    return (FeatureSet(mxy, attributes=ma, kinds=mk, attribute_info=info),
            FeatureSet(dxy, attributes=da, kinds=dk, attribute_info=info))


def _distinct(rng, xy: np.ndarray) -> np.ndarray:
    """``xy`` with repeated positions moved by whole units until all differ."""
    xy = np.array(xy, float)
    while len(np.unique(xy, axis=0)) < len(xy):
        _, first = np.unique(xy, axis=0, return_index=True)
        dup = np.setdiff1d(np.arange(len(xy)), first)
        xy[dup] += rng.integers(-3, 4, (len(dup), 2)) + np.array([0.5, 0.0])
    return xy
