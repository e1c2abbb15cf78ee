"""Pictures of the Pebble_Pond products (titles, legends, labelled axes, colour-blind-safe
colours: the Okabe-Ito palette and the cividis colormap)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from host.plots import pyplot, save_figure

#: Okabe-Ito colours (colour-blind safe).
PALETTE = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442",
           "#000000")


def _axes(result: Any, title: str) -> tuple[Any, Any]:
    plt = pyplot()
    rows, cols = result.shape
    fig, ax = plt.subplots(figsize=(6.4, 6 * rows / max(cols, 1) + 0.9))
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (column = PE)")
    ax.set_ylabel("y (row)")
    ax.set_title(title, fontsize=10)
    return fig, ax


def _sources(ax: Any, xy: np.ndarray) -> None:
    ax.plot(xy[:, 0], xy[:, 1], "o", color="black", ms=4, label="source")
    if len(xy) <= 40:
        for k, (x, y) in enumerate(xy):
            ax.annotate(str(k), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=7)


def _finish(fig: Any, ax: Any, path: str | os.PathLike) -> None:
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    fig.tight_layout()
    save_figure(fig, path)


def voronoi_picture(path: str | os.PathLike, result: Any, sets: np.ndarray) -> None:
    """VT(k): each region (one set of k first waves) in its own shade, region boundaries
    in black, the sources on top.

    Parameters
    ----------
    path : str or os.PathLike
    result : PondResult
    sets : (rows, cols, k) array from :func:`host.pebble_pond.higher_order_voronoi`

    Examples
    --------
    >>> import os, tempfile
    >>> from host.pebble_pond import run
    >>> r = run([(1, 1), (5, 2), (3, 6), (6, 6)], (8, 8), pes=8, arrival=True, horizon=16)
    >>> out = os.path.join(tempfile.mkdtemp(), "p.png")
    >>> from host.pebble_pond import higher_order_voronoi
    >>> voronoi_picture(out, r, higher_order_voronoi(r.arrival, 2)); os.path.getsize(out) > 0
    True
    """
    from host.pebble_pond.structures import voronoi_regions

    idx, names = voronoi_regions(sets)
    k = sets.shape[2]
    fig, ax = _axes(result, f"VT({k}) from the wave planes ({result.metric}): "
                            f"{len(names)} regions")
    perm = np.random.default_rng(0).permutation(max(len(names), 1))  # neighbours differ
    im = ax.imshow(perm[idx], cmap="cividis", interpolation="nearest")
    edge = np.zeros(idx.shape, bool)
    edge[:, 1:] |= idx[:, 1:] != idx[:, :-1]
    edge[1:, :] |= idx[1:, :] != idx[:-1, :]
    ys, xs = np.nonzero(edge)
    ax.plot(xs, ys, ",", color="black", label="region boundary")
    _sources(ax, result.points)
    fig.colorbar(im, ax=ax, fraction=0.046, label="region (shuffled index)")
    _finish(fig, ax, path)


def covariance_picture(path: str | os.PathLike, h2: np.ndarray, h1: np.ndarray,
                       metric: str) -> None:
    """The co-variance histogram: pairs per (meeting step r, direction theta), and the
    1-D histogram in r beside it.

    Parameters
    ----------
    path : str or os.PathLike
    h2, h1 : arrays from :func:`host.pebble_pond.covariance_histogram`
    metric : str

    Examples
    --------
    >>> import os, tempfile
    >>> from host.pebble_pond import run
    >>> r = run([(1, 1), (5, 2), (3, 6), (6, 6)], (8, 8), pes=8, arrival=True, horizon=16)
    >>> out = os.path.join(tempfile.mkdtemp(), "p.png")
    >>> from host.pebble_pond import covariance_histogram
    >>> covariance_picture(out, *covariance_histogram(r.messages), r.metric)
    >>> os.path.getsize(out) > 0
    True
    """
    plt = pyplot()
    fig, (a2, a1) = plt.subplots(1, 2, figsize=(11, 4.2),
                                 gridspec_kw={"width_ratios": [3, 2]})
    bins = h2.shape[1]
    im = a2.imshow(h2.T, aspect="auto", origin="lower", cmap="cividis",
                   extent=(-0.5, len(h2) - 0.5, 0, 180), interpolation="nearest")
    fig.colorbar(im, ax=a2, label="pairs")
    a2.set_xlabel("meeting step t (half the distance, r)")
    a2.set_ylabel(f"theta (degrees from vertical, {180 // bins}-degree bins)")
    a2.set_title(f"co-variance in (r, theta), {metric}", fontsize=10)
    a1.bar(np.arange(len(h1)), h1, color=PALETTE[0], label="pairs meeting at step t")
    a1.set_xlabel("meeting step t")
    a1.set_ylabel("pairs")
    a1.set_title("co-variance in r (the meeting histogram)", fontsize=10)
    a1.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def sets_picture(path: str | os.PathLike, result: Any, sets: Sequence[Sequence[int]],
                 what: str, *, ordered: bool = True) -> None:
    """Source sets (collinear or co-convex) drawn as polylines through their members.

    Parameters
    ----------
    path : str or os.PathLike
    result : PondResult
    sets : sequence of source-id sequences
    what : str
        ``"collinear"`` or ``"co-convex"`` (title and legend).
    ordered : bool
        Collinear sets are joined along their principal direction; co-convex ones as a
        closed ring around their centroid.

    Examples
    --------
    >>> import os, tempfile
    >>> from host.pebble_pond import run
    >>> r = run([(1, 1), (5, 2), (3, 6), (6, 6)], (8, 8), pes=8, arrival=True, horizon=16)
    >>> out = os.path.join(tempfile.mkdtemp(), "p.png")
    >>> sets_picture(out, r, [(0, 1, 3)], "collinear"); os.path.getsize(out) > 0
    True
    """
    xy = result.points
    fig, ax = _axes(result, f"{what} sets from Pebble_Pond ({result.metric}): {len(sets)}")
    for n_, s in enumerate(sets[:len(PALETTE) * 4]):
        p = xy[list(s)].astype(float)
        c = p.mean(axis=0)
        if ordered:
            d = np.linalg.svd(p - c)[2][0] if len(p) > 1 else np.array([1.0, 0.0])
            p = p[np.argsort((p - c) @ d)]
        else:
            p = p[np.argsort(np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0]))]
            p = np.vstack([p, p[:1]])
        ax.plot(p[:, 0], p[:, 1], "-", lw=2, color=PALETTE[n_ % len(PALETTE)],
                label=f"set {n_}: {len(s)} sources" if n_ < 10 else None)
    _sources(ax, xy)
    _finish(fig, ax, path)


def events_picture(path: str | os.PathLike, result: Any, events: Sequence[Any],
                   what: str) -> None:
    """Crossing clusters or enclosures: a circle of radius t around each event's centre
    (its sources lie near it), coloured by step.

    Parameters
    ----------
    path : str or os.PathLike
    result : PondResult
    events : CrossingCluster or Enclosure objects (fields t, x, y, sources)
    what : str
        The title's name for them.

    Examples
    --------
    >>> import os, tempfile
    >>> from host.pebble_pond import run
    >>> r = run([(1, 1), (5, 2), (3, 6), (6, 6)], (8, 8), pes=8, arrival=True, horizon=16)
    >>> out = os.path.join(tempfile.mkdtemp(), "p.png")
    >>> from host.pebble_pond import crossing_clusters
    >>> events_picture(out, r, crossing_clusters(r.arrival, min_sources=2), "crossings")
    >>> os.path.getsize(out) > 0
    True
    """
    plt = pyplot()
    fig, ax = _axes(result, f"{what} ({result.metric}): {len(events)}")
    top = max((e.t for e in events), default=1)
    cmap = plt.get_cmap("cividis")
    for n_, e in enumerate(events):
        ax.add_patch(plt.Circle((e.x, e.y), e.t, fill=False, lw=0.8,
                                color=cmap(e.t / max(top, 1)),
                                label="circle of radius t (steps)" if n_ == 0 else None))
    if events:
        sc = ax.scatter([e.x for e in events], [e.y for e in events],
                        c=[e.t for e in events], cmap="cividis", marker="x", s=30,
                        vmin=0, vmax=top, label="event centre")
        fig.colorbar(sc, ax=ax, fraction=0.046, label="step t")
    _sources(ax, result.points)
    _finish(fig, ax, path)


def triggers_picture(path: str | os.PathLike, h1: np.ndarray, trig: Sequence[Any],
                     metric: str) -> None:
    """The meeting histogram with its threshold, its spikes and the lattice period.

    Parameters
    ----------
    path : str or os.PathLike
    h1 : the meeting histogram
    trig : Trigger objects from :func:`host.pebble_pond.triggers`
    metric : str

    Examples
    --------
    >>> import os, tempfile
    >>> from host.pebble_pond import run
    >>> r = run([(1, 1), (5, 2), (3, 6), (6, 6)], (8, 8), pes=8, arrival=True, horizon=16)
    >>> out = os.path.join(tempfile.mkdtemp(), "p.png")
    >>> from host.pebble_pond import meeting_histogram, triggers
    >>> triggers_picture(out, meeting_histogram(r.messages), triggers(r.messages), r.metric)
    >>> os.path.getsize(out) > 0
    True
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.bar(np.arange(len(h1)), h1, color=PALETTE[4], label="pairs meeting at step t")
    spikes = [g for g in trig if g.kind == "meetings"]
    if spikes:
        ax.axhline(spikes[0].threshold, color=PALETTE[5], ls="--",
                   label=f"threshold {spikes[0].threshold}")
        ax.plot([g.t for g in spikes], [g.count for g in spikes], "v", color=PALETTE[5],
                label="meetings trigger (spike)")
    for g in trig:
        if g.kind == "lattice":
            for m, s in enumerate(g.steps):
                ax.axvline(s, color=PALETTE[2], lw=1.5,
                           label=f"lattice trigger, period {g.period}" if m == 0 else None)
    ax.set_xlabel("meeting step t")
    ax.set_ylabel("pairs")
    ax.set_title(f"Pebble_Pond triggers ({metric}): {len(trig)}", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
