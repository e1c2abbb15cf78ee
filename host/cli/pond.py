"""Subcommand ``pond``: Pebble_Pond messages of a point set, computed on the array."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from host.cli._help import POND_LIMITS, POND_METRICS, POND_PRODUCTS
from host.errors import UserError

if TYPE_CHECKING:  # at run time through __getattr__, so the parser stays light
    from host.pebble_pond.inputs import load_points, parse_shape

# the old import path of these helpers
__all__ = ["cmd_pond", "load_points", "parse_shape", "register"]


def __getattr__(name: str) -> Any:
    """``load_points`` and ``parse_shape`` from :mod:`host.pebble_pond.inputs`, on first use."""
    if name in ("load_points", "parse_shape"):
        from host.pebble_pond import inputs

        return getattr(inputs, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def register(sub) -> None:
    """Add the ``pond`` subcommand (Pebble_Pond messages of a point set) to the command line.

    Parameters
    ----------
    sub : argparse subparsers action
        From ``parser.add_subparsers()``.
    """
    LIMITS, METRICS, PRODUCTS = POND_LIMITS, POND_METRICS, POND_PRODUCTS
    p = sub.add_parser(
        "pond", help="Pebble_Pond wavefront messages of a point set (on the array)",
        description="Spread a wave from every source point on the emulated AIS-5000 and "
                    "print one message per meeting pair, in order of arrival, as the 1989 "
                    "report's tables do: t i j x y #-wave theta.  Point ids are renumbered "
                    "in line-scan order (sorted by row y, then column x), whatever the "
                    "input's order; --json lists the points by id.  Limits: "
                    f"{LIMITS['points']} points ({LIMITS['pair_points']} when every pair's "
                    f"message is asked for, i.e. without --max-order), images up to "
                    f"{LIMITS['rows']}x{LIMITS['cols']} and no wider than --pes, "
                    f"{LIMITS['frame_bytes'] >> 20} MiB of wave frames.")
    p.add_argument("input", metavar="INPUT",
                   help="a binary image (.npy or PNG; nonzero pixels are sources), or points: "
                        "a JSON list of [x, y] integers (or {\"points\": [...], \"shape\": "
                        "[rows, cols] or \"ROWSxCOLS\"}), a CSV of x,y lines (',', ';', tab "
                        "or spaces), an (n, 2) .npy array")
    p.add_argument("--shape", metavar="HxW", default=None,
                   help="image shape for a point list (default: the file's \"shape\", else "
                        "the points' bounding box from (0, 0))")
    p.add_argument("--metric", default="octagonal", choices=list(METRICS),
                   help="wave schedule (default: octagonal, square first)")
    p.add_argument("--horizon", type=int, default=None, metavar="N",
                   help="last step to run, 1..rows+cols (default: until every pair has met)")
    p.add_argument("--k", type=int, default=0, metavar="K",
                   help="order of the Gabriel graph to report and draw (default: 0)")
    p.add_argument("--pes", type=int, default=1024,
                   help="number of PEs, at least the image width (default: 1024)")
    p.add_argument("--max-order", type=int, default=None, metavar="K",
                   help="keep only the messages of pairs of order <= K (GG(K) edges; default: "
                        "every pair)")
    p.add_argument("--algorithm", default="auto", choices=("auto", "planes", "labels"),
                   help="array algorithm: planes (one wave plane per source, every pair) or "
                        "labels (the first max-order + 3 waves of every pixel in one pass: "
                        "pairs of order <= --max-order, default 2, and vtK for K <= "
                        "max-order + 3; chessboard and city-block only); auto takes labels "
                        "with --max-order where they run and fit in --mem-bits, else planes "
                        "(default: auto)")
    p.add_argument("--mem-bits", type=int, default=32768, metavar="N",
                   help="bits of memory per PE, 1..8388608 (default: 32768)")
    p.add_argument("--multipass", action="store_true",
                   help="when the sources' wave planes do not fit in PE memory at once, run "
                        "several passes over groups of sources (default: refuse)")
    p.add_argument("--products", metavar="LIST", default=None,
                   help="comma-separated products to compute and print (and draw with "
                        "--png; default: only the messages and GG(k)): "
                        + "; ".join(f"{k}: {v}" for k, v in PRODUCTS.items()))
    p.add_argument("--class-bit", type=int, choices=(0, 1), default=None,
                   help="also print each message encoded, with this class bit "
                        "(default: not encoded)")
    p.add_argument("--format", default="report", metavar="FMT",
                   help="field widths of the encoded messages: 'report' (the 1989 report's "
                        "42 bits: t7,i4,j4,x7,y7,waves4,theta8 + class), 'auto' (wide "
                        "enough for these points, image and horizon) or a list like "
                        "t9,i10,j10 (default: report)")
    p.add_argument("--saturate", action="store_true",
                   help="with --class-bit: clamp fields that overflow instead of failing "
                        "(default: fail)")
    p.add_argument("--json", action="store_true",
                   help="print everything as one JSON document (default: tables)")
    p.add_argument("--png", metavar="OUT.png", default=None,
                   help="draw the points, the GG(k) edges and their midpoints; each product "
                        "of --products goes to OUT-<product>.png (default: no picture)")
    p.add_argument("--frames", metavar="OUT", default=None,
                   help="the waves spreading, read from the array after every step: an "
                        "animated GIF (OUT.gif) or a grid of labelled steps (OUT.png) "
                        "(default: none)")
    p.set_defaults(func=cmd_pond)


def _message_format(text: str, n: int, shape, horizon, metric: str | None = None):
    from host.pebble_pond.formats import REPORT_FORMAT, MessageFormat

    if text == "report":
        return REPORT_FORMAT
    if text == "auto":
        return MessageFormat.fit(n, shape, horizon=horizon, metric=metric)
    return MessageFormat.parse(text)


def _resolve_shape(args, points, shape):
    import numpy as np

    from host.pebble_pond.inputs import parse_shape

    if isinstance(points, np.ndarray) and points.dtype == bool:
        return points.shape
    if shape is None:
        if len(points) == 0:
            raise UserError(f"{args.input}: no points and no --shape")
        if points.min() < 0:
            k = int(np.argmin(points.min(axis=1)))
            raise UserError(f"{args.input}: point {k} ({points[k, 0]}, {points[k, 1]}) has a "
                            f"negative coordinate")
        shape = parse_shape(f"{int(points[:, 1].max()) + 1}x{int(points[:, 0].max()) + 1}",
                            f"{args.input}: the points' bounding box")
    return shape


def _check(args, n: int, shape, products) -> None:
    from host.pebble_pond.catalogue import needs_waves
    from host.pebble_pond.inputs import LIMITS

    rows, cols = shape
    if args.k < 0:
        raise UserError(f"--k must be 0 or more, not {args.k}")
    if not 1 <= args.pes <= LIMITS["cols"]:
        raise UserError(f"--pes must be 1..{LIMITS['cols']}, not {args.pes}")
    from host.pebble_pond.reference import cover_step, last_meeting_step

    cover = max(rows + cols, cover_step(shape, args.metric))
    if args.horizon is not None and not 1 <= args.horizon <= cover:
        raise UserError(f"--horizon must be 1..{cover} on a {rows}x{cols} image (by "
                        f"then every {args.metric} wave covers it), not {args.horizon}")
    if not 1 <= args.mem_bits <= 1 << 23:
        raise UserError(f"--mem-bits must be 1..{1 << 23}, not {args.mem_bits}")
    from host.cli import check_machine_size

    check_machine_size(args.pes, args.mem_bits)
    if args.max_order is None and n > LIMITS["pair_points"]:
        raise UserError(f"{args.input}: {n} points; every pair's message is asked for, so at "
                        f"most {LIMITS['pair_points']} are accepted")
    for out in (args.png, args.frames):
        if out is not None and not Path(out).parent.resolve().is_dir():
            raise UserError(f"{out}: the folder {Path(out).parent} does not exist")
    if args.frames is not None and Path(args.frames).suffix.lower() not in (".gif", ".png"):
        raise UserError(f"--frames {args.frames}: the name must end in .gif or .png")
    steps = args.horizon or max((rows + cols) // 2, last_meeting_step(shape, args.metric)) + 2
    if args.frames is not None:
        need = steps * n * rows * cols
        if need > LIMITS["frame_bytes"]:
            raise UserError(f"--frames: {n} wave planes of {rows}x{cols} over up to {steps} "
                            f"steps need {need / 2**30:.1f} GiB; the limit is "
                            f"{LIMITS['frame_bytes'] / 2**30:.1f} GiB (use fewer points, a "
                            f"smaller image or a --horizon)")
    if needs_waves(products, labels=_uses_labels(args, n, shape, products)):
        need = 4 * n * rows * cols
        if need > LIMITS["frame_bytes"]:
            raise UserError(f"--products {','.join(products)}: the arrival array of {n} "
                            f"waves on {rows}x{cols} needs {need / 2**30:.1f} GiB; the limit "
                            f"is {LIMITS['frame_bytes'] / 2**30:.1f} GiB")


def _uses_labels(args, n: int, shape, products) -> bool:
    """Whether the run takes the label algorithm: asked for, or with ``auto`` where
    ``run`` would take it (``--max-order``, chessboard or city-block, the lists fit in
    ``--mem-bits``) and no product or picture needs the wave planes."""
    from host.pebble_pond import labels
    from host.pebble_pond.catalogue import needs_waves

    if args.algorithm != "auto":
        return args.algorithm == "labels"
    if args.max_order is None or args.metric not in labels.NEIGHBOURS or args.multipass or \
            args.frames is not None or needs_waves(products, labels=True):
        return False
    return labels.memory_needed(n, shape, max_order=args.max_order, horizon=args.horizon,
                                metric=args.metric) <= args.mem_bits


def cmd_pond(args) -> int:
    """``ais5000 pond``: spread the waves on the array, print the messages, write products.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status (0).
    """
    from host.pebble_pond import run
    from host.pebble_pond.catalogue import compute, needs_waves, parse_products
    from host.pebble_pond.inputs import load_points, parse_shape
    from host.pebble_pond.products import meeting_histogram, nearest_neighbours

    shape = parse_shape(args.shape) if args.shape else None
    points, shape = load_points(args.input, shape)
    shape = _resolve_shape(args, points, shape)
    n = int(points.sum()) if points.dtype == bool else len(points)
    products = parse_products(args.products) if args.products else []
    _check(args, n, shape, products)
    fmt = _message_format(args.format, n, shape, args.horizon, args.metric)
    algorithm = "labels" if _uses_labels(args, n, shape, products) else args.algorithm
    waves = needs_waves(products, labels=algorithm == "labels")
    progress = _Progress()
    from host.pebble_pond.reference import cover_step

    result = run(points, shape, metric=args.metric, pes=args.pes, mem_bits=args.mem_bits,
                 horizon=args.horizon if args.horizon or not waves else
                 max(sum(shape), cover_step(shape, args.metric)),
                 frames=args.frames is not None and not waves, arrival=waves,
                 multipass=args.multipass, max_order=args.max_order,
                 algorithm=algorithm, progress=progress)
    progress.done()
    if waves and args.frames is not None:
        frames_result = run(points, shape, metric=args.metric, pes=args.pes,
                            horizon=args.horizon, frames=True)
    else:
        frames_result = result
    msgs = result.messages
    bits = _encoded(args, msgs, fmt) if args.class_bit is not None else None
    values = {name: compute(name, result, k=args.k) for name in ["gabriel", *products]}
    _pictures(args, result, frames_result, values, products)
    stats = dict(result.stats)
    if args.json:
        doc = {"shape": list(result.shape), "metric": args.metric, "horizon": args.horizon,
               "ids": "line-scan order: sorted by y, then x; points[k] is source k",
               "points": result.points.tolist(),
               "messages": [m.as_dict() for m in msgs],
               "gabriel_graph": values["gabriel"][0],
               "nearest_neighbours": nearest_neighbours(msgs, n).tolist(),
               "meeting_histogram": meeting_histogram(msgs, args.horizon).tolist(),
               "products": {name: values[name][0] for name in products},
               "stats": stats}
        if bits is not None:
            doc["format"] = {"spec": fmt.spec(), "width": fmt.width,
                             "slices": {k: [s.start, s.stop] for k, s in fmt.slices().items()}}
            doc["bits"] = bits
        json.dump(doc, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    rows, cols = result.shape
    print(f"# {n} sources on {rows}x{cols}, {args.metric}; ids in line-scan order (by y, "
          f"then x); messages in order of arrival")
    if bits is not None:
        print(f"# encoding: {fmt.spec()} + class, {fmt.width} bits")
    print(f"{'t':>4} {'i':>4} {'j':>4} {'x':>4} {'y':>4} {'#-wave':>6} {'theta':>5}"
          + ("  bits" if bits else ""))
    for k, m in enumerate(msgs):
        print(f"{m.t:>4} {m.i:>4} {m.j:>4} {m.x:>4} {m.y:>4} {m.waves:>6} {m.theta:>5}"
              + (f"  {bits[k]}" if bits else ""))
    for name in ["gabriel", *[p for p in products if p != "gabriel"]]:
        print(values[name][1])
    print(f"# {stats['cycles']} cycles ({stats['hw_s'] * 1e3:.3f} ms at 10 MHz), "
          f"{stats['io_cycles']} I/O cycles, {stats['steps']} steps, "
          f"emulated in {stats['wall_s']:.3f} s")
    return 0


def _encoded(args, msgs: list, fmt) -> list:
    """The messages encoded with ``--class-bit`` in ``fmt``; UserError if a field overflows."""
    from host.pebble_pond import encode

    try:
        return [encode(m, args.class_bit, saturate=args.saturate, fmt=fmt) for m in msgs]
    except UserError as exc:
        head = str(exc).split(";")[0]
        raise UserError(f"{head} of --format {args.format}; use --format auto for wider "
                        f"fields, or --saturate to clamp") from None


class _Progress:
    """One updated line of progress on a terminal's stderr (nothing when stderr is not a
    terminal, so that logs and pipes stay clean); ``done`` ends the line."""

    def __init__(self) -> None:
        self.on = sys.stderr.isatty()
        self.used = False

    def __call__(self, line: str) -> None:
        if self.on:
            sys.stderr.write(f"\r{line[:120]:<120}")
            sys.stderr.flush()
            self.used = True

    def done(self) -> None:
        if self.used:
            sys.stderr.write("\n")


def _pictures(args, result, frames_result, values: dict, products: list) -> None:
    """Write ``--png`` (the Gabriel graph, then one file per product) and ``--frames``."""
    from host.pebble_pond.catalogue import picture

    if args.png:
        picture("gabriel", result, values["gabriel"][0], args.png)
        stem = Path(args.png)
        for name in products:
            if name != "gabriel":
                picture(name, result, values[name][0],
                        stem.with_name(f"{stem.stem}-{name}{stem.suffix}"))
    if args.frames:
        from host.plots import wave_frames_picture

        wave_frames_picture(args.frames, frames_result)
