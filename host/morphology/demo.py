"""``ais5000 demo erode``: scikit-image's horse silhouette eroded on the emulated array."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from host.errors import UserError
from host.plots import erosion_picture
from host.runner import format_stats, run_program


def run(args) -> int:
    """Erode scikit-image's horse silhouette with a 3x3 square on the emulated array."""
    from scipy import ndimage
    from skimage import data

    horse = ~data.horse()  # the silhouette is False in skimage's image
    result = run_program("erode3_square", {"SRC": horse}, pes=args.pes)
    eroded = result.outputs["DST"]
    reference = ndimage.binary_erosion(horse, np.ones((3, 3), bool), border_value=0)
    equal = bool((eroded == reference).all())
    out = Path(args.out)
    if not out.is_dir():
        raise UserError(f"--out {out}: no such folder")
    png = out / "ais5000-demo-erode.png"
    erosion_picture(png, horse, eroded, result.stats)
    st = result.stats
    if args.json:
        print(json.dumps({"demo": "erode", "image": list(horse.shape), "equal_to_scipy": equal,
                          "png": str(png), "stats": st}, indent=2))
    else:
        print(f"horse silhouette {horse.shape[0]}x{horse.shape[1]}, 3x3 square erosion on "
              f"{args.pes} PEs")
        print(format_stats(st))
        print(f"cycles per row {st['cycles'] / horse.shape[0]:.2f}; equal to "
              f"scipy.ndimage.binary_erosion: {'yes' if equal else 'NO'}")
        print(f"wrote {png}")
    return 0 if equal else 1
