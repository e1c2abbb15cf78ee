"""
Erode and skeletonize on the array
==================================

scikit-image's horse silhouette, at half size, eroded by a disk of radius 3 and
skeletonized on the emulated AIS-5000. Each result is checked against SciPy and
scikit-image, and the exact cycle counts are printed and put in the titles.

Run: ``python docs/examples/plot_erode_skeletonize.py OUTDIR``
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import scipy.ndimage as ndi
from skimage import data, morphology, transform

from host import morphology as array_morphology
from host.morphology import footprints
from host.plots import pyplot, save_figure

FOOTPRINT = "disk:3"


def horse() -> np.ndarray:
    """The horse silhouette (True inside) at half size, 164 x 200."""
    img = ~data.horse()
    return transform.rescale(img.astype(float), 0.5, order=0, anti_aliasing=False) > 0.5


def main(out: Path) -> dict:
    """Run both operations, draw the picture, print and return the key numbers."""
    img = horse()
    eroded, erode_stats = array_morphology.erode(img, FOOTPRINT, return_stats=True)
    skeleton, skel_stats = array_morphology.skeletonize(img, return_stats=True)
    fp = footprints.named(FOOTPRINT).array
    numbers = {
        "image_shape": f"{img.shape[0]}x{img.shape[1]}",
        "erode_cycles": erode_stats["cycles"],
        "erode_equals_scipy": bool((eroded == ndi.binary_erosion(img, fp)).all()),
        "skeletonize_cycles": skel_stats["cycles"],
        "skeletonize_equals_skimage": bool((skeleton == morphology.skeletonize(img)).all()),
        "skeleton_pixels": int(skeleton.sum()),
    }
    plt = pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    # Okabe-Ito colours: background white, kept pixels blue, removed orange, skeleton black
    cmap = ListedColormap(["#ffffff", "#0072b2", "#e69f00", "#000000"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    layers = [img.astype(int) * 2 - eroded.astype(int), img.astype(int) + 2 * skeleton]
    titles = [f"erode by {FOOTPRINT}: {erode_stats['cycles']} cycles "
              f"({erode_stats['hw_s'] * 1e3:.2f} ms at 10 MHz)",
              f"skeletonize: {skel_stats['cycles']} cycles "
              f"({skel_stats['hw_s'] * 1e3:.2f} ms at 10 MHz)"]
    legends = [[Patch(color="#0072b2", label="kept by the erosion"),
                Patch(color="#e69f00", label="removed by the erosion")],
               [Patch(color="#0072b2", label="silhouette"),
                Patch(color="#000000", label="skeleton")]]
    for ax, layer, title, legend in zip(axes, layers, titles, legends):
        ax.imshow(layer, cmap=cmap, vmin=0, vmax=3, interpolation="nearest")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("column (PE)")
        ax.set_ylabel("row (memory address)")
        ax.legend(handles=legend, loc="upper left", fontsize=8)
    fig.suptitle("The horse on the emulated AIS-5000 (results equal SciPy / scikit-image)")
    fig.tight_layout()
    save_figure(fig, out / "erode_skeletonize.png")
    for name, value in numbers.items():
        print(f"{name} = {value}")
    return numbers


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
