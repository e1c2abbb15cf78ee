"""Subcommand ``morph``: run a morphology operation on an image file.

``ais5000 morph OP INPUT OUTPUT [--footprint SPEC] [--pes N] [--stats] [--json]``
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING, Any

from host.cli import check_outputs, pes_count
from host.errors import UserError

if TYPE_CHECKING:
    import numpy as np

BINARY_OPS = ("erode", "dilate", "opening", "closing", "hit_or_miss", "thin", "skeletonize",
              "reconstruct", "distance")
GREY_OPS = ("grey_erode", "grey_dilate")
OPS = BINARY_OPS + GREY_OPS
WITH_FOOTPRINT = ("erode", "dilate", "opening", "closing", "hit_or_miss", "reconstruct",
                  "grey_erode", "grey_dilate")


def register(sub: Any) -> None:
    """Add ``morph`` to the ``ais5000`` command line.

    Parameters
    ----------
    sub : argparse subparsers action
        From ``parser.add_subparsers()``.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="ais5000")
    >>> register(parser.add_subparsers())
    >>> parser.parse_args(["morph", "erode", "a.png", "b.png"]).footprint
    'square:3'
    """
    p = sub.add_parser(
        "morph", help="run a morphology operation on the emulated machine",
        description="Run a morphology operation on the emulated AIS-5000 and write the "
                    "result. Binary operations take images holding only 0/1 or 0/255 (or "
                    "use --threshold); grey operations take 8-bit images. Results equal "
                    "scipy.ndimage / skimage.morphology (see docs/programs.md).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="footprints: square:K rectangle:H,W diamond:R cross:K octagon:A,B disk:R "
               "line:L,ANGLE, or a .npy / text file of 0/1 rows (odd sides, at most 15x15)")
    p.add_argument("op", metavar="OP", help="one of: " + ", ".join(OPS))
    p.add_argument("input", metavar="INPUT", help="input image (PNG or .npy); the marker for "
                                                  "reconstruct")
    p.add_argument("output", metavar="OUTPUT", help="output image (PNG or .npy; distance "
                                                    "values above 255 need .npy)")
    p.add_argument("--footprint", "-f", default="square:3", metavar="SPEC",
                   help="footprint (default %(default)s)")
    p.add_argument("--miss", default=None, metavar="SPEC",
                   help="hit_or_miss: the footprint that must be clear (default: the "
                        "complement of --footprint)")
    p.add_argument("--mask", default=None, metavar="PATH",
                   help="reconstruct: the mask image (required for reconstruct; no default)")
    p.add_argument("--metric", default="chessboard",
                   choices=("chessboard", "taxicab", "octagonal"),
                   help="distance metric (default %(default)s)")
    p.add_argument("--threshold", type=int, default=None, metavar="T",
                   help="binary operations: take pixel > T as foreground (default: "
                        "no threshold, images must be 0/1 or 0/255)")
    p.add_argument("--pes", type=pes_count, default=1024, metavar="N",
                   help="number of PEs, a multiple of 8 from 8 to 8192; wider images run "
                        "in strips (default %(default)s)")
    p.add_argument("--stats", action="store_true",
                   help="print cycles and hardware time (default: not printed)")
    p.add_argument("--json", action="store_true",
                   help="print the statistics as JSON (default: text)")
    p.set_defaults(func=handler)


def _binary(arr: np.ndarray, threshold: int | None, what: str) -> np.ndarray:
    from host import images as hio

    return hio.to_plane(arr, threshold, what)


def _apply(op: str, image: np.ndarray, args: argparse.Namespace) -> tuple[np.ndarray, dict]:
    """Run operation ``op`` on the loaded INPUT with the command line's options."""
    import numpy as np

    from host import images as hio
    from host import morphology

    kw = dict(pes=args.pes, return_stats=True)
    if op in GREY_OPS:
        if image.dtype != np.uint8:
            raise UserError(f"{args.input}: grey operations take 8-bit images, not "
                            f"{image.dtype}")
        return getattr(morphology, op)(image, args.footprint, **kw)
    image = _binary(image, args.threshold, args.input)
    if op == "reconstruct":
        if args.mask is None:
            raise UserError("morph reconstruct: give the mask with --mask PATH (INPUT is "
                            "the marker)")
        mask = _binary(hio.load_array(args.mask), args.threshold, args.mask)
        return morphology.reconstruct(image, mask, args.footprint, **kw)
    if op == "distance":
        return morphology.distance(image, args.metric, **kw)
    if op in ("thin", "skeletonize"):
        return getattr(morphology, op)(image, **kw)
    if op == "hit_or_miss":
        return morphology.hit_or_miss(image, args.footprint, args.miss, **kw)
    return getattr(morphology, op)(image, args.footprint, **kw)


def handler(args: argparse.Namespace) -> int:
    """``ais5000 morph OP INPUT OUTPUT``: check the output, run the operation, write it.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0.

    Raises
    ------
    host.errors.UserError
        For an unknown operation, a bad image or footprint, or an output path refused
        (checked before running: PNG or .npy only, never a lossy format).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from host.cli import main
    >>> folder = tempfile.mkdtemp()
    >>> np.save(os.path.join(folder, "a.npy"), np.ones((3, 3), bool))
    >>> main(["morph", "erode", f"{folder}/a.npy", f"{folder}/b.npy"])
    0
    >>> np.load(f"{folder}/b.npy").astype(int).tolist()
    [[0, 0, 0], [0, 1, 0], [0, 0, 0]]
    """
    import numpy as np

    from host import images as hio

    op = args.op
    if op not in OPS:
        raise UserError(f"morph: unknown operation {op!r} (choose from {', '.join(OPS)})")
    if args.footprint != "square:3" and op not in WITH_FOOTPRINT:
        raise UserError(f"morph {op}: takes no --footprint")
    check_outputs({"OUTPUT": args.output})
    out, stats = _apply(op, hio.load_array(args.input), args)
    if op == "distance" and out.max() > 255 and not args.output.lower().endswith(".npy"):
        raise UserError(f"{args.output}: distances reach {out.max()}, more than 8 bits; "
                        "write a .npy file")
    if op == "distance" and not args.output.lower().endswith(".npy"):
        out = np.where(out < 0, 0, out).astype(np.uint8)
    hio.save_array(args.output, out, what="OUTPUT")
    record = {"op": op, "input": args.input, "output": args.output,
              "footprint": args.footprint if op in WITH_FOOTPRINT else None,
              "shape": list(out.shape), "pes": args.pes,
              "cycles": int(stats.get("cycles", 0)), "io_cycles": int(stats.get("io_cycles", 0)),
              "hw_s": float(stats.get("hw_s", 0.0)), "wall_s": float(stats.get("wall_s", 0.0)),
              "strips": int(stats.get("strips", 0))}
    if args.json:
        print(json.dumps(record, indent=2))
    elif args.stats:
        print(f"{op}: {record['cycles']} cycles ({record['hw_s'] * 1e3:.3f} ms at 10 MHz), "
              f"{record['io_cycles']} I/O cycles, {record['strips']} strip(s), "
              f"emulator {record['wall_s']:.3f} s", file=sys.stderr)
    return 0
