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
