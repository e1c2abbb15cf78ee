"""Subcommand ``detect``: find library objects in an aerial image."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from host.errors import UserError


def register(sub) -> None:
    """Add the ``detect`` subcommand to ``sub``."""
    p = sub.add_parser(
        "detect", help="find library objects in an aerial image",
        description="Segment the image, compute skeleton graphs (on the emulated array) "
                    "and/or edge features per region, and match every library model by "
                    "minimum representation size; print the detections.")
    p.add_argument("image", metavar="IMAGE", help="grey-level image (objects bright)")
    p.add_argument("--library", default="default", help="library name or folder of models "
                   "(default %(default)s)")
    p.add_argument("--features", choices=("skeleton", "edges", "both"), default="skeleton",
                   help="features per region (default %(default)s)")
    p.add_argument("--edges", choices=("popeye", "hough"), default="popeye",
                   help="edge features (with --features edges or both): the report's "
                   "Popeye steps, the filter and the thinning on the array, or Canny and "
                   "Hough segments (default %(default)s)")
    p.add_argument("--truth", metavar="TRUTH.json", help="ground truth: score the "
                   "detections (default: no score)")
    p.add_argument("--plot", metavar="OUT.png", help="draw the detections (default: no "
                   "picture)")
    p.add_argument("-o", "--output", metavar="DETECTIONS.json", help="write the detections "
                   "(default: not written)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (default: "
                   "text)")
    p.add_argument("--method", choices=("exact", "approximate", "global"),
                   default="approximate", help="MRM search; global is the report's search "
                   "over every similarity, tens of seconds a scene (default %(default)s)")
    p.add_argument("--min-fit", type=_fit, default=0.7, metavar="IOU|none",
                   help="least IoU of a detection's silhouette with its region; none: the "
                   "representation size alone (default %(default)s)")
    p.add_argument("--max-misfit", type=_misfit, default=0.18, metavar="FRACTION|none",
                   help="most of a detection's outline that may lie off its region's edge; "
                   "none: no outline check (default %(default)s)")
    p.add_argument("--no-refine", action="store_true",
                   help="keep the pose of the matched features, not fitted to the region's "
                   "edge (default: fitted where the fit is better)")
    p.set_defaults(func=cmd_detect)


def _unit(text: str, what: str) -> float | None:
    """A number in 0..1, or ``none``."""
    if text.lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number or 'none': {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"{what} is 0..1, not {text}")
    return value


def _fit(text: str) -> float | None:
    """``--min-fit``: an IoU in 0..1, or ``none``."""
    return _unit(text, "an IoU")


def _misfit(text: str) -> float | None:
    """``--max-misfit``: a fraction in 0..1, or ``none``."""
    return _unit(text, "a fraction of the outline")


def cmd_detect(args) -> int:
    """Run ``ais5000 detect``."""
    from host.files import atomic_write_json
    from host.images import load_array
    from host.photointerp import detect, score
    from host.photointerp.plot import detection_picture
    from host.scenes import load_library, load_truth

    if not Path(args.image).is_file():
        raise UserError(f"IMAGE {args.image}: no such file")
    image = load_array(args.image)
    if image.ndim != 2:
        raise UserError(f"IMAGE {args.image}: expected a grey image, got shape {image.shape}")
    truth = load_truth(args.truth) if args.truth else None
    models = load_library(args.library)
    found = detect(image, models, features=args.features, method=args.method,
                   min_fit=args.min_fit, refine=not args.no_refine,
                   max_misfit=args.max_misfit, edges=args.edges)
    sc = score(found, truth, models) if truth is not None else None
    result = {"image": args.image, "features": args.features, "edges": args.edges,
              "detections": [d.as_dict() for d in found],
              "stats": {k: v for k, v in found.stats.items()},
              "score": ({k: sc[k] for k in ("tp", "fn", "fp", "ignored", "errors")}
                        if sc else None)}
    if args.output:
        atomic_write_json(args.output, result)
    if args.plot:
        detection_picture(args.plot, image, found, models, truth=truth)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    st = found.stats
    print(f"{args.image}: {st['regions']} regions, {st['features']} {args.features} features, "
          f"{st['cycles']} array cycles, {st['total_s']:.2f} s")
    for d in found:
        print(f"  {d.model}: x={d.pose.x:.1f} y={d.pose.y:.1f} "
              f"theta={math.degrees(d.pose.theta):.1f} deg scale={d.pose.scale:.3f}, "
              f"{d.bits:.1f} bits (no model {d.no_model_bits:.1f}), {len(d.pairs)} pairs"
              + ("" if math.isnan(d.fit) else f", silhouette IoU {d.fit:.2f}"))
    if sc:
        print(f"against the truth: {sc['tp']} right, {sc['fp']} false alarm(s), "
              f"{sc['fn']} missed")
    for f in (args.output, args.plot):
        if f:
            print(f"wrote {f}")
    return 0
