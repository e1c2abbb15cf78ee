"""
Detect library objects in a generated scene
===========================================

A small generated aerial scene (scene 13: 256 x 256 pixels, three objects of the default
library, two clutter items, difficulty ``easy``; small so that the script runs in well
under a minute here) and what ``host.photointerp.detect`` finds in it with the default
library: threshold and skeleton on the emulated array, skeleton-graph features per region,
minimum representation matching of every model. Each detection's model outline is drawn
at its found pose and labelled; scored against the scene's ground truth, right detections
are solid, false alarms dashed (labelled ``model?``), and the missed objects' true
outlines dotted; the thin white outlines are the truth. A detection of the right model
whose outline is more than 3 pixels (mean) from the truth counts as a false alarm and its
object as missed.

Run: ``python docs/examples/plot_detect_scene.py OUTDIR``
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from host.photointerp import detect, score
from host.plots import pyplot, save_figure
from host.scenes import fill_polygons, generate, load_library

SEED = 13
SIZE = (256, 256)
OBJECTS = 3
CLUTTER = 2
DIFFICULTY = "easy"
#: Okabe-Ito colours (colour-blind safe): right, false alarm, missed
COLOURS = {"right": "#0072B2", "false alarm": "#D55E00", "missed": "#E69F00"}
STYLES = {"right": "-", "false alarm": "--", "missed": ":"}


def scene():
    """The scene and its ground truth (the inputs the gallery test reuses)."""
    return generate(SEED, size=SIZE, objects=OBJECTS, clutter=CLUTTER, difficulty=DIFFICULTY)


def outline(model, pose, shape) -> list[np.ndarray]:
    """The (x, y) boundaries of ``model`` placed at ``pose`` in an image of ``shape``.

    The union of the parts, each filled on its own (filling them in one call would leave
    their overlaps out).
    """
    from skimage.measure import find_contours

    cover = np.max([fill_polygons(shape, [pose.apply(p)]) for p in model.parts.values()],
                   axis=0)
    return [c[:, ::-1] - 1 for c in find_contours(np.pad(cover, 1), 0.5)]


def _outline(ax, lines, kind: str, text: str, seen: set) -> None:
    """One labelled outline; the label sits above its top (below its bottom if missed)."""
    for c in lines:
        ax.plot(*c.T, ls=STYLES[kind], c=COLOURS[kind], lw=2,
                label=None if kind in seen else kind)
        seen.add(kind)
    pts = np.vstack(lines)
    below = kind == "missed"
    ax.annotate(text, (pts[:, 0].mean(), pts[:, 1].max() if below else pts[:, 1].min()),
                xytext=(0, -4 if below else 4), textcoords="offset points", ha="center",
                va="top" if below else "bottom", fontsize=8,
                color="white" if kind != "missed" else "black",
                bbox=dict(facecolor=COLOURS[kind], alpha=0.85, lw=0, pad=1.5))


def main(out: Path) -> dict:
    """Generate, detect, score, draw, print and return the key numbers."""
    lib = load_library()
    image, truth = scene()
    found = detect(image, lib)
    sc = score(found, truth, lib)
    numbers = {"truth_objects": len(truth.objects), "detections": len(found),
               "right": sc["tp"], "false_alarms": sc["fp"], "missed": sc["fn"],
               "cycles": found.stats["cycles"], "regions": found.stats["regions"],
               "features": found.stats["features"]}
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 8.6))
    ax.imshow(image, cmap="gray", vmin=0, vmax=255)
    seen: set = set()
    for o in truth.objects:
        for c in outline(lib[o.model], o.pose, image.shape):
            ax.plot(*c.T, c="white", lw=0.8, label=None if "truth" in seen else "truth")
            seen.add("truth")
    false = set(sc["false"])
    for j, d in enumerate(found):
        kind = "false alarm" if j in false else "right"
        _outline(ax, outline(lib[d.model], d.pose, image.shape), kind,
                 d.model if kind == "right" else f"{d.model}?", seen)
    for k in sc["missed"]:
        o = truth.objects[k]
        _outline(ax, outline(lib[o.model], o.pose, image.shape), "missed",
                 f"missed {o.model}", seen)
    ax.set_xlabel("column (pixels)")
    ax.set_ylabel("row (pixels)")
    ax.set_title(f"scene {SEED} ({DIFFICULTY}, {SIZE[0]} x {SIZE[1]}): {sc['tp']} right, "
                 f"{sc['fp']} false alarm(s), {sc['fn']} missed")
    ax.legend(loc="lower right", fontsize=8, framealpha=0.85)
    fig.text(0.5, 0.015, "Outlines at the found poses; right: within 3 px (mean) of the "
             f"truth. {found.stats['cycles']} array cycles.", ha="center", fontsize=9)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    save_figure(fig, out / "detect_scene.png")
    for name, value in numbers.items():
        print(f"{name} = {value}")
    return numbers


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
