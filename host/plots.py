"""Pictures: every PNG and GIF the command line and the demos write, in one place.

Each ``*_picture`` function draws one kind of result and writes it atomically (a failed
run never leaves a partial file).  matplotlib is imported only when a picture is drawn,
with the non-interactive Agg backend.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from host.files import atomic_write_bytes, check_output_path


def pyplot() -> Any:
    """``matplotlib.pyplot`` with the non-interactive Agg backend selected.

    Returns
    -------
    module
        ``matplotlib.pyplot``.

    Examples
    --------
    >>> pyplot().get_backend().lower()
    'agg'
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | os.PathLike, *, dpi: int = 100, tight: bool = False) -> None:
    """Write ``fig`` as a PNG to ``path`` atomically and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or os.PathLike
        Where to write it.
    dpi : int
        Resolution.
    tight : bool
        Crop to the drawn area (``bbox_inches="tight"``).

    Raises
    ------
    host.errors.UserError
        If the path is refused (see :func:`host.files.check_output_path`: a folder, a
        special file, a missing folder ...); it is checked before drawing.

    Examples
    --------
    >>> import os, tempfile
    >>> plt = pyplot()
    >>> fig, ax = plt.subplots()
    >>> _ = ax.plot([0, 1], [0, 1], label="y = x")
    >>> p = os.path.join(tempfile.mkdtemp(), "line.png")
    >>> save_figure(fig, p)
    >>> open(p, "rb").read(4)
    b'\\x89PNG'
    """
    try:
        check_output_path(path, suffixes=(".png",), what="picture")
    except BaseException:
        pyplot().close(fig)
        raise
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi, **({"bbox_inches": "tight"} if tight else {}))
    finally:
        pyplot().close(fig)
    atomic_write_bytes(path, buf.getvalue())


def erosion_picture(path: str | os.PathLike, before: np.ndarray, after: np.ndarray,
                    stats: dict) -> None:
    """Input, eroded image and removed pixels side by side, the cycles in the title."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    axes[0].imshow(before, cmap="gray")
    axes[0].set_title("input")
    axes[1].imshow(after, cmap="gray")
    axes[1].set_title(f"eroded: {stats['cycles']} cycles, {stats['hw_s'] * 1e3:.2f} ms at 10 MHz")
    axes[2].imshow(before & ~after, cmap="magma")
    axes[2].set_title("removed pixels")
    for ax in axes:
        ax.set_axis_off()
    fig.tight_layout()
    save_figure(fig, path, dpi=80)


def gabriel_picture(path: str | os.PathLike, result: Any, edges: Sequence[tuple[int, int]],
                    k: int) -> None:
    """The GG(k) edges of a Pebble_Pond result, with the meeting points of each edge.

    Parameters
    ----------
    path : str or os.PathLike
        The PNG to write.
    result : PondResult
        ``host.pebble_pond.run``'s result (its points, shape, metric and messages).
    edges : sequence of (i, j)
        The GG(k) edges.
    k : int
        The order (for the title).
    """
    plt = pyplot()
    rows, cols = result.shape
    xy = result.points
    by_pair = {(m.i, m.j): m for m in result.messages}
    fig, ax = plt.subplots(figsize=(6, 6 * rows / max(cols, 1) + 0.8))
    for n_, (i, j) in enumerate(edges):
        ax.plot([xy[i, 0], xy[j, 0]], [xy[i, 1], xy[j, 1]], "-", color="#0072B2", lw=1,
                label=f"GG({k}) edge" if n_ == 0 else None)
    mids = [by_pair[e] for e in edges if e in by_pair]
    if mids:
        ax.plot([m.x for m in mids], [m.y for m in mids], "s", color="#E69F00", ms=3,
                label="edge midpoint (x, y of the message)")
    ax.plot(xy[:, 0], xy[:, 1], "o", color="black", ms=4, label="source (id in line-scan order)")
    for k_, (x, y) in enumerate(xy):
        if len(xy) <= 40:
            ax.annotate(str(k_), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7)
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (column = PE)")
    ax.set_ylabel("y (row)")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    ax.set_title(f"GG({k}) from Pebble_Pond messages ({result.metric}): {len(edges)} edges")
    fig.tight_layout()
    save_figure(fig, path)


def wave_frame_images(result: Any) -> list[np.ndarray]:
    """RGB frames of a Pebble_Pond run, each labelled with its step in its top-left corner:
    grey = how many waves cover a pixel (darker = more), red = sources.

    Parameters
    ----------
    result : PondResult
        A result of ``run(..., frames=True)``.

    Returns
    -------
    list of (H, W, 3) uint8 arrays, frame t showing the waves of step t.
    """
    from PIL import Image, ImageDraw

    out = []
    n = max(len(result.points), 1)
    for t, waves in enumerate(result.frames):
        count = waves.sum(axis=0).astype(float) / n
        grey = (255 * (1 - 0.85 * count)).astype(np.uint8)
        rgb = np.stack([grey, grey, grey], axis=-1)
        if len(result.points):
            rgb[result.points[:, 1], result.points[:, 0]] = (213, 94, 0)
        scale = max(1, 256 // max(result.shape))
        big = np.kron(rgb, np.ones((scale, scale, 1), dtype=np.uint8))
        pad = np.full((12, big.shape[1], 3), 255, dtype=np.uint8)
        im = Image.fromarray(np.concatenate([pad, big], axis=0))
        ImageDraw.Draw(im).text((2, 0), f"t = {t}", fill=(0, 0, 0))
        out.append(np.asarray(im))
    return out


def wave_frames_picture(path: str | os.PathLike, result: Any) -> None:
    """The waves of a Pebble_Pond run: an animated GIF (``.gif``, every step, each frame
    labelled) or a PNG grid of every step (at most 24; beyond that 24 evenly spaced steps,
    each labelled, and the title says which).

    Parameters
    ----------
    path : str or os.PathLike
        ``.gif`` or ``.png``.
    result : PondResult
        A result of ``run(..., frames=True)``.
    """
    images = wave_frame_images(result)
    if Path(path).suffix.lower() == ".gif":
        from PIL import Image

        buf = io.BytesIO()
        pil = [Image.fromarray(im) for im in images]
        pil[0].save(buf, format="GIF", save_all=True, append_images=pil[1:], duration=120,
                    loop=0)
        atomic_write_bytes(path, buf.getvalue())
        return
    plt = pyplot()
    pick = np.unique(np.linspace(0, len(images) - 1, min(len(images), 24)).round().astype(int))
    ncol = min(len(pick), 8)
    nrow = -(-len(pick) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.2 * ncol, 2.5 * nrow + 0.6), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, k in zip(axes.ravel(), pick):
        ax.imshow(images[k][12:], interpolation="nearest")
        ax.set_title(f"t = {k}", fontsize=9)
    every = len(pick) == len(images)
    fig.suptitle(f"Pebble_Pond waves read from the array ({result.metric}): "
                 + ("every step" if every else f"{len(pick)} of {len(images)} steps, as labelled")
                 + "; grey = waves covering a pixel, orange = sources", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def fitness_picture(run: Any, path: str | os.PathLike) -> None:
    """Best and mean fitness per order, and each species' best fitness and size."""
    plt = pyplot()
    names = sorted({k for e in run.orders for k in e.history.species if k != "other"})
    colour = {name: f"C{k}" for k, name in enumerate(names)}
    colour["other"] = "lightgrey"
    n = len(run.orders)
    fig, axes = plt.subplots(2, n, figsize=(5 * n, 6.5), squeeze=False, sharex="col")
    for k, evo in enumerate(run.orders):
        h = evo.history
        ax, ax2 = axes[0, k], axes[1, k]
        ax.plot(h.generation, h.best, color="black", label="best")
        ax.plot(h.generation, h.mean, color="grey", ls="--", label="mean")
        for name, best in h.species_best.items():
            if name != "other":
                ax.plot(h.generation, best, color=colour[name], label=f"best of species {name}")
        ax.set_title(f"order {k + 1}")
        ax.set_ylabel("fitness")
        ax.legend(fontsize=7)
        if h.species:
            for name, counts in h.species.items():
                ax2.plot(h.generation, counts, color=colour[name], label=name)
            ax2.set_ylabel("members")
            ax2.legend(fontsize=7)
        else:
            ax2.plot(h.generation, h.distinct, color="black", label="distinct classifiers")
            ax2.set_ylabel("distinct classifiers")
        ax2.set_xlabel("generation")
    fig.tight_layout()
    save_figure(fig, path, dpi=90)


#: Colour-blind-safe colours (Okabe and Ito) for the instances of a match picture.
MATCH_COLOURS = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")


def _model_outline(model: Any) -> list[tuple[int, int]]:
    """Index pairs to draw the model by: its recorded graph links, else its convex hull."""
    links = getattr(model, "links", None)
    if links is not None and len(links):
        return [(int(a), int(b)) for a, b in links]
    if len(model.xy) < 3:
        return [(0, 1)] if len(model.xy) == 2 else []
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(model.xy).vertices
    except QhullError:                      # collinear: one segment end to end
        order = np.lexsort((model.xy[:, 1], model.xy[:, 0]))
        return [(int(order[0]), int(order[-1]))]
    return [(int(hull[k]), int(hull[(k + 1) % len(hull)])) for k in range(len(hull))]


def match_picture(path: str | os.PathLike, model: Any, scene: Any, matches: Sequence[Any], *,
                  scene_image: np.ndarray | None = None, title: str | None = None) -> None:
    """The scene's features (and image) with the model placed on it by each match.

    Model features are placed by the inverse of each match's transform and drawn along
    the model's graph links (``model.links``, e.g. a skeleton graph's node-branch
    incidences) or, without links, its convex hull; each matched pair is joined by a
    thick line, as in the 1989 report's figures of matches.  The title gives each
    instance's size in bits and transform.

    Parameters
    ----------
    path : str or os.PathLike
        The PNG to write (atomically).
    model, scene : host.matching.mrm.FeatureSet
    matches : sequence of host.matching.mrm.Match
    scene_image : numpy.ndarray, optional
        Drawn under the features (grey).
    title : str, optional
        Replaces the first title line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from host.matching.mrm import FeatureSet, match
    >>> fs = FeatureSet([[0, 0], [10, 0], [10, 5], [0, 5]])
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "m.png"
    >>> match_picture(out, fs, fs, [match(fs, fs)]); out.read_bytes()[:4]
    b'\x89PNG'
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    if scene_image is not None:
        ax.imshow(scene_image, cmap="gray", alpha=0.5)
    markers = ["o", "s", "^", "D"]
    for k, kind in enumerate(sorted(set(scene.kinds))):
        sel = np.array([x == kind for x in scene.kinds])
        ax.scatter(scene.xy[sel, 0], scene.xy[sel, 1], s=16, c="#333333",
                   marker=markers[k % 4], label=f"scene {kind}", alpha=0.8, zorder=3)
    outline = _model_outline(model)
    lines = []
    for n, m in enumerate(matches):
        c = MATCH_COLOURS[n % len(MATCH_COLOURS)]
        placed = m.transform.inverse().apply(model.xy)
        for q, (a, b) in enumerate(outline):
            ax.plot(placed[[a, b], 0], placed[[a, b], 1], "-", c=c, lw=1.5, alpha=0.9,
                    zorder=2, label=f"model outline, instance {n + 1}" if q == 0 else None)
        ax.scatter(placed[:, 0], placed[:, 1], s=46, facecolors="none", edgecolors=c,
                   linewidths=1.5, zorder=4, label=f"model features, instance {n + 1}")
        for q, (a, b) in enumerate(m.pairs):
            ax.plot([placed[a, 0], scene.xy[b, 0]], [placed[a, 1], scene.xy[b, 1]], "-",
                    c="#F0E442", lw=3.5, solid_capstyle="round", zorder=5,
                    path_effects=_outlined(), label="matched pair" if n == q == 0 else None)
        T = m.transform
        lines.append(f"instance {n + 1}: {m.bits:.1f} bits, {m.n_matched} pairs; T: s={T.s:.3f} "
                     f"theta={np.degrees(T.theta):.1f} deg t=({T.tu:.1f}, {T.tv:.1f})"
                     + ("" if getattr(m, "complete", True) else " (time limit: best so far)"))
    if scene_image is None:
        ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_xlabel("x (scene pixels)")
    ax.set_ylabel("y (scene pixels)")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    ax.set_title("\n".join([title or "minimum representation match", *lines]), fontsize=9)
    save_figure(fig, path, dpi=110, tight=True)


def _outlined() -> list:
    """A thin dark outline around a line, so that it stands out on any background."""
    from matplotlib import patheffects

    return [patheffects.Stroke(linewidth=5.5, foreground="#000000"), patheffects.Normal()]
