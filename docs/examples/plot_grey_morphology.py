"""
Grey-level morphology
=====================

scikit-image's camera at 128 x 128, eroded and dilated by a flat disk of radius 2 on the
emulated array (bit-serial compare-and-select passes over the 8 bit planes), and the
morphological gradient (dilation minus erosion) that outlines the edges. Both results
are checked against ``scipy.ndimage.grey_erosion`` and ``grey_dilation``.

Run: ``python docs/examples/plot_grey_morphology.py OUTDIR``
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import scipy.ndimage as ndi
from skimage import data, transform

from host import morphology
from host.morphology import footprints
from host.plots import pyplot, save_figure

FOOTPRINT = "disk:2"


def camera() -> np.ndarray:
    """The camera image at 128 x 128, uint8."""
    img = transform.resize(data.camera(), (128, 128), anti_aliasing=True, preserve_range=True)
    return np.clip(img, 0, 255).astype(np.uint8)


def main(out: Path) -> dict:
    """Erode and dilate on the array, draw, print and return the key numbers."""
    img = camera()
    fp = footprints.named(FOOTPRINT).array
    eroded, e_stats = morphology.grey_erode(img, FOOTPRINT, return_stats=True)
    dilated, d_stats = morphology.grey_dilate(img, FOOTPRINT, return_stats=True)
    gradient = dilated.astype(int) - eroded.astype(int)
    numbers = {"grey_erode_cycles": e_stats["cycles"], "grey_dilate_cycles": d_stats["cycles"],
               "erode_equals_scipy": bool((eroded == ndi.grey_erosion(img, footprint=fp)).all()),
               "dilate_equals_scipy":
                   bool((dilated == ndi.grey_dilation(img, footprint=fp)).all()),
               "mean_gradient": round(float(gradient.mean()), 3)}
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.6))
    panels = [(img, "input (128 x 128, 8 bits)", "grey level"),
              (eroded, f"grey_erode {FOOTPRINT}: {e_stats['cycles']} cycles", "grey level"),
              (dilated, f"grey_dilate {FOOTPRINT}: {d_stats['cycles']} cycles", "grey level"),
              (gradient, "gradient = dilation - erosion", "grey levels of contrast")]
    for ax, (image, title, label) in zip(axes, panels):
        im = ax.imshow(image, cmap="gray" if label == "grey level" else "cividis",
                       vmin=0, vmax=255 if label == "grey level" else None)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("column (PE)")
        ax.set_ylabel("row")
        fig.colorbar(im, ax=ax, label=label, shrink=0.8)
    fig.suptitle(f"Grey-level morphology on the emulated AIS-5000 "
                 f"({e_stats['hw_s'] * 1e3:.2f} ms per operation at 10 MHz; equal to SciPy)")
    fig.tight_layout()
    save_figure(fig, out / "grey_morphology.png")
    for name, value in numbers.items():
        print(f"{name} = {value}")
    return numbers


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
