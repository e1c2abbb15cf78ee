"""
Find the horse (minimum representation matching)
================================================

The horse at half size is the model; the scene holds it rotated by 35 degrees, scaled by
0.8, partly covered by a box and among eight coins (the ``model.png`` and ``scene.png`` of
``ais5000 examples``). Features are the nodes of each image's skeleton graph, computed on
the emulated array; minimum representation matching picks the similarity transform and
the correspondences that describe the scene in the fewest bits. The model's features are
drawn where the found transform puts them in the scene.

Run: ``python docs/examples/plot_find_the_horse.py OUTDIR``
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from host.matching.demo import build
from host.matching.features import skeleton_features
from host.matching.mrm import match
from host.plots import pyplot, save_figure


def main(out: Path) -> dict:
    """Extract features, match, draw, print and return the key numbers."""
    model_img, scene_img, truth, _ = build(seed=0)
    model = skeleton_features(model_img)
    scene = skeleton_features(scene_img)
    m = match(model, scene)
    placed = m.transform.inverse().apply(model.xy)  # model frame -> scene
    on_scene = truth(np.asarray(model.xy, float))   # where the model's features really are
    error = float(np.linalg.norm(placed - on_scene, axis=1).mean())
    numbers = {"model_features": len(model), "scene_features": len(scene),
               "bits": round(m.bits, 2), "no_match_bits": round(m.no_match_bits, 2),
               "pairs": m.n_matched, "rotation_deg": round(math.degrees(m.transform.theta), 2),
               "scale": round(m.transform.s, 4), "mean_error_px": round(error, 2)}
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), gridspec_kw={"width_ratios": [1, 1.8]})
    axes[0].imshow(model_img, cmap="gray")
    axes[0].plot(model.xy[:, 0], model.xy[:, 1], "o", color="#0072b2", ms=4,
                 label=f"model features ({len(model)})")
    axes[0].set_title("model: skeleton-graph nodes")
    axes[1].imshow(scene_img, cmap="gray")
    axes[1].plot(scene.xy[:, 0], scene.xy[:, 1], "s", color="#e69f00", ms=4,
                 label=f"scene features ({len(scene)})")
    for n, (i, j) in enumerate(m.pairs):
        axes[1].plot([placed[i, 0], scene.xy[j, 0]], [placed[i, 1], scene.xy[j, 1]],
                     color="#009e73", lw=1.5, label="matched pair" if n == 0 else None)
    axes[1].plot(placed[:, 0], placed[:, 1], "o", color="#0072b2", ms=4,
                 label="model features, transformed")
    axes[1].set_title(f"found: {m.bits:.1f} bits (all unmodelled {m.no_match_bits:.1f}), "
                      f"{m.n_matched} pairs, mean error {error:.1f} px", fontsize=10)
    for ax in axes:
        ax.set_xlabel("x (pixels)")
        ax.set_ylabel("y (pixels)")
        ax.legend(loc="lower left", fontsize=8, framealpha=0.8)
    fig.suptitle("Minimum representation matching: the horse in a rotated, cluttered scene")
    fig.tight_layout()
    save_figure(fig, out / "find_the_horse.png")
    for name, value in numbers.items():
        print(f"{name} = {value}")
    return numbers


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
