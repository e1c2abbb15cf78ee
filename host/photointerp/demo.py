"""``ais5000 demo detect``: a generated scene and what the pipeline finds in it."""

from __future__ import annotations

import json
from pathlib import Path

from host.errors import UserError

SEED = 1004


def run(args) -> int:
    """Generate scene ``SEED``, detect, score against the truth, draw it.

    Parameters
    ----------
    args : argparse.Namespace
        ``out`` (folder for the PNG) and ``json``.

    Returns
    -------
    int
        0.
    """
    from host.photointerp import detect, score
    from host.photointerp.plot import detection_picture
    from host.scenes import generate, load_library

    out = Path(getattr(args, "out", ".") or ".")
    if not out.is_dir():
        raise UserError(f"--out {out}: no such folder")
    lib = load_library()
    image, truth = generate(SEED)
    found = detect(image, lib)
    sc = score(found, truth, lib)
    png = out / "ais5000-demo-detect.png"
    detection_picture(png, image, found, lib, truth=truth,
                      title=f"scene {SEED} ({truth.difficulty}): {sc['tp']} right, "
                            f"{sc['fp']} false alarms, {sc['fn']} missed")
    result = {"demo": "detect", "seed": SEED, "difficulty": truth.difficulty,
              "truth": [o.model for o in truth.objects],
              "detections": [d.as_dict() for d in found], "tp": sc["tp"], "fp": sc["fp"],
              "fn": sc["fn"], "cycles": found.stats["cycles"],
              "seconds": found.stats["total_s"], "png": str(png)}
    if getattr(args, "json", False):
        print(json.dumps(result, indent=2))
    else:
        print(f"scene {SEED} ({truth.difficulty}): truth "
              f"{', '.join(result['truth']) or 'empty'}")
        print(f"found {', '.join(d.model for d in found) or 'nothing'}: {sc['tp']} right, "
              f"{sc['fp']} false alarm(s), {sc['fn']} missed; {found.stats['cycles']} array "
              f"cycles, {found.stats['total_s']:.1f} s")
        print(f"wrote {png}")
    return 0
