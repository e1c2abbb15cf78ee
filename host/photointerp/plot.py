"""The detection picture: outlines at their poses, labelled; misses and false alarms."""

from __future__ import annotations

import os

import numpy as np


def detection_picture(path: str | os.PathLike, image, detections, library: dict, *,
                      truth=None, title: str | None = None) -> None:
    """Draw the scene with each detection's model outline at its pose, labelled.

    With ``truth``, right detections are drawn solid, false alarms dashed, and missed
    objects' outlines dotted, each with a legend entry.

    Parameters
    ----------
    path : str or os.PathLike
        The PNG to write (atomically).
    image : (H, W) array
    detections : sequence of Detection
    library : dict of str -> Model
    truth : host.scenes.Truth, optional
    title : str, optional

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from host.scenes import load_library
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "d.png"
    >>> detection_picture(f, np.zeros((32, 32), np.uint8), [], load_library())
    >>> f.stat().st_size > 0
    True
    """
    from host.photointerp.evaluate import score
    from host.plots import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 8))
    ax.imshow(np.asarray(image), cmap="gray", vmin=0, vmax=255)
    sc = score(detections, truth, library) if truth is not None else None
    false = set(sc["false"]) if sc else set()
    # Okabe-Ito colours (colour-blind safe)
    right_c, false_c, miss_c = "#0072B2", "#D55E00", "#F0E442"
    seen = set()
    for j, d in enumerate(detections):
        bad = j in false
        pts = d.pose.apply(library[d.model].outline(step=2.0))
        lab = ("false alarm" if bad else "detection") if sc else "detection"
        ax.plot(*np.vstack([pts, pts[:1]]).T, ls="--" if bad else "-",
                c=false_c if bad else right_c, lw=1.5,
                label=None if lab in seen else lab)
        seen.add(lab)
        ax.text(d.pose.x, d.pose.y, d.model, color="white", fontsize=7, ha="center",
                bbox=dict(facecolor=false_c if bad else right_c, alpha=0.7, lw=0, pad=1))
    if sc:
        for k in sc["missed"]:
            o = truth.objects[k]
            pts = o.pose.apply(library[o.model].outline(step=2.0))
            ax.plot(*np.vstack([pts, pts[:1]]).T, ls=":", c=miss_c, lw=2,
                    label=None if "missed" in seen else "missed")
            seen.add("missed")
            ax.text(o.pose.x, o.pose.y + 10, f"missed {o.model}", color="black", fontsize=7,
                    ha="center", bbox=dict(facecolor=miss_c, alpha=0.7, lw=0, pad=1))
    ax.set_xlabel("column (pixels)")
    ax.set_ylabel("row (pixels)")
    if sc:
        head = f"{sc['tp']} right, {sc['fp']} false alarms, {sc['fn']} missed"
    else:
        head = f"{len(detections)} detections"
    ax.set_title(title or f"photointerpretation: {head}")
    if seen:
        ax.legend(loc="upper right", fontsize=8)
    save_figure(fig, path, dpi=100, tight=True)
