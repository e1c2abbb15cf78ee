"""
Pebble_Pond waves and GG(k)
===========================

Twelve points on a 16 x 24 image (the ``points.json`` of ``ais5000 examples``) send a
digital wave each, computed on the emulated array; where two waves first meet, a message
reports the number of other waves already there. The top row shows how many waves cover
each pixel at three steps; the bottom row the k-th order Gabriel graphs GG(0), GG(1) and
GG(2) read off the messages (an edge joins i and j when at most k other waves were there).

Run: ``python docs/examples/plot_pebble_pond.py OUTDIR``
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from host import pebble_pond
from host.examples import points_json
from host.plots import pyplot, save_figure

SHAPE = (16, 24)
ORDERS = (0, 1, 2)


def main(out: Path) -> dict:
    """Run the waves on the array, draw, print and return the key numbers."""
    points = points_json()
    r = pebble_pond.run(points, SHAPE, frames=True)
    graphs = {k: sorted(pebble_pond.gabriel_graph(r.messages, k)) for k in ORDERS}
    numbers = {"sources": len(r.points), "messages": len(r.messages),
               "cycles": r.stats["cycles"], "steps": r.stats["steps"],
               "equals_reference": r.messages == pebble_pond.reference_messages(points, SHAPE)}
    numbers.update({f"gg{k}_edges": len(graphs[k]) for k in ORDERS})
    plt = pyplot()
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    steps = np.unique(np.linspace(1, len(r.frames) - 1, 3).round().astype(int))
    for ax, t in zip(axes[0], steps):
        im = ax.imshow(r.frames[t].sum(axis=0), cmap="cividis", vmin=0, vmax=len(r.points))
        ax.plot(r.points[:, 0], r.points[:, 1], "o", color="#d55e00", ms=5, label="sources")
        ax.set_title(f"waves after step {t}")
        ax.legend(loc="lower left", fontsize=7, framealpha=0.7)
        fig.colorbar(im, ax=ax, label="waves covering the pixel", shrink=0.8)
    for ax, k in zip(axes[1], ORDERS):
        for n, (i, j) in enumerate(graphs[k]):
            xs, ys = r.points[[i, j], 0], r.points[[i, j], 1]
            ax.plot(xs, ys, color="#0072b2", lw=1.2, label="edge" if n == 0 else None)
        ax.plot(r.points[:, 0], r.points[:, 1], "o", color="#d55e00", ms=5, label="sources")
        ax.set_xlim(-0.5, SHAPE[1] - 0.5)
        ax.set_ylim(SHAPE[0] - 0.5, -0.5)
        ax.set_aspect("equal")
        ax.set_title(f"GG({k}): {len(graphs[k])} edges")
        ax.legend(loc="lower left", fontsize=7, framealpha=0.7)
    for ax in axes.flat:
        ax.set_xlabel("x (column, PE)")
        ax.set_ylabel("y (row)")
    fig.suptitle(f"Pebble_Pond on the emulated AIS-5000: {len(r.messages)} messages, "
                 f"{r.stats['cycles']} cycles ({r.stats['hw_s'] * 1e3:.2f} ms at 10 MHz)")
    fig.tight_layout()
    save_figure(fig, out / "pebble_pond.png")
    for name, value in numbers.items():
        print(f"{name} = {value}")
    return numbers


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
