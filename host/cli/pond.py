"""Subcommand ``pond``: Pebble_Pond messages of a point set, computed on the array."""

from __future__ import annotations

import csv
import io
import json
import sys
from pathlib import Path

import numpy as np

from host import images
from host.errors import UserError
from host.plots import gabriel_picture, wave_frames_picture


def parse_shape(text: str) -> tuple[int, int]:
    """``"HxW"`` -> (H, W)."""
    rows, sep, cols = text.lower().partition("x")
    try:
        shape = (int(rows), int(cols))
    except ValueError:
        raise UserError(f"--shape {text!r} is malformed: write ROWSxCOLS, e.g. 128x128") from None
    if not sep or shape[0] < 1 or shape[1] < 1:
        raise UserError(f"--shape {text!r} is malformed: write ROWSxCOLS, e.g. 128x128")
    return shape


def _points_from_rows(rows, where: str) -> np.ndarray:
    pts = []
    for k, row in enumerate(rows):
        if len(row) != 2:
            raise UserError(f"{where}: entry {k} is {row!r}, not a pair x, y")
        try:
            x, y = (int(str(v).strip()) for v in row)
        except ValueError:
            raise UserError(f"{where}: entry {k} ({row!r}) is not two integers") from None
        pts.append((x, y))
    return np.array(pts, dtype=np.int64).reshape(-1, 2)


def load_points(path: str, shape: tuple[int, int] | None):
    """Read INPUT: a binary image (.npy or PNG: nonzero pixels are sources), an (n, 2) .npy
    array of (x, y), a JSON list of [x, y] (or {"points": [...], "shape": [H, W]}) or a CSV
    of x,y lines.  Returns (points or image, shape or None)."""
    p = Path(path)
    if not p.exists():
        raise UserError(f"{p}: no such file")
    suffix = p.suffix.lower()
    if suffix == ".json":
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
        except (ValueError, UnicodeDecodeError) as exc:
            raise UserError(f"{p}: not valid JSON ({exc})") from None
        if isinstance(data, dict):
            if shape is None and "shape" in data:
                try:
                    shape = (int(data["shape"][0]), int(data["shape"][1]))
                except (TypeError, ValueError, IndexError, KeyError):
                    raise UserError(f"{p}: \"shape\" must be [rows, cols]") from None
            data = data.get("points")
        if not isinstance(data, list):
            raise UserError(f"{p}: expected a list of [x, y] points or "
                            "{\"points\": [...], \"shape\": [rows, cols]}")
        return _points_from_rows(data, str(p)), shape
    if suffix in (".csv", ".txt"):
        text = p.read_text(encoding="utf-8", errors="replace")
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
        if rows and not rows[0][0].strip().lstrip("-").isdigit():
            rows = rows[1:]  # a header line
        return _points_from_rows(rows, str(p)), shape
    arr = images.load_array(p)
    if arr.ndim == 2 and arr.shape[1] == 2 and suffix == ".npy" and arr.dtype != bool \
            and np.issubdtype(arr.dtype, np.integer) and arr.size and arr.max() > 1:
        return arr.astype(np.int64), shape  # (n, 2) points, not a 2-column 0/1 image
    if arr.ndim != 2:
        raise UserError(f"{p}: expected a 2-D image or an (n, 2) array of points, got "
                        f"shape {arr.shape}")
    img = arr != 0
    if shape is not None and tuple(shape) != img.shape:
        raise UserError(f"{p}: the image is {img.shape[0]}x{img.shape[1]} but --shape is "
                        f"{shape[0]}x{shape[1]}")
    return img, None


def register(sub) -> None:
    p = sub.add_parser(
        "pond", help="Pebble_Pond wavefront messages of a point set (on the array)",
        description="Spread a wave from every source point on the emulated AIS-5000 and "
                    "print one message per meeting pair, in order of arrival, as the seed "
                    "paper's tables do: t i j x y #-wave theta.")
    p.add_argument("input", metavar="INPUT",
                   help="a binary image (.npy or PNG; nonzero pixels are sources), or points: "
                        "a JSON list of [x, y], a CSV of x,y lines, an (n, 2) .npy array")
    p.add_argument("--shape", metavar="HxW", default=None,
                   help="image shape for a point list (default: the points' bounding box)")
    from host.pebble_pond import METRICS

    p.add_argument("--metric", default="octagonal", choices=list(METRICS),
                   help="wave schedule (default octagonal, square first)")
    p.add_argument("--horizon", type=int, default=None, metavar="N",
                   help="last step to run (default: until every pair has met)")
    p.add_argument("--k", type=int, default=0, metavar="K",
                   help="order of the Gabriel graph to report and draw (default 0)")
    p.add_argument("--pes", type=int, default=1024, help="number of PEs (default 1024)")
    p.add_argument("--multipass", action="store_true",
                   help="when the sources' wave planes do not fit in PE memory at once, run "
                        "several passes over groups of sources")
    p.add_argument("--class-bit", type=int, choices=(0, 1), default=None,
                   help="also print each message as the seed's 42-bit string with this class")
    p.add_argument("--saturate", action="store_true",
                   help="with --class-bit: clamp fields that overflow instead of failing")
    p.add_argument("--json", action="store_true", help="print everything as JSON")
    p.add_argument("--png", metavar="OUT.png", default=None,
                   help="draw the points, the GG(k) edges and their midpoints")
    p.add_argument("--frames", metavar="OUT", default=None,
                   help="the waves spreading, read from the array after every step: an "
                        "animated GIF (OUT.gif) or a strip of frames (OUT.png)")
    p.set_defaults(func=cmd_pond)


def cmd_pond(args) -> int:
    from host.pebble_pond import encode, run
    from host.pebble_pond.products import gabriel_graph, meeting_histogram, nearest_neighbours

    shape = parse_shape(args.shape) if args.shape else None
    points, shape = load_points(args.input, shape)
    if not isinstance(points, np.ndarray) or points.dtype != bool:
        if shape is None:
            if len(points) == 0:
                raise UserError(f"{args.input}: no points and no --shape")
            if points.min() < 0:
                raise UserError(f"{args.input}: a point has a negative coordinate")
            shape = (int(points[:, 1].max()) + 1, int(points[:, 0].max()) + 1)
    if args.k < 0:
        raise UserError(f"--k must be 0 or more, not {args.k}")
    for out in (args.png, args.frames):
        if out is not None and not Path(out).parent.resolve().is_dir():
            raise UserError(f"{out}: the folder {Path(out).parent} does not exist")
    if args.frames is not None and Path(args.frames).suffix.lower() not in (".gif", ".png"):
        raise UserError(f"--frames {args.frames}: the name must end in .gif or .png")
    result = run(points, shape, metric=args.metric, horizon=args.horizon, pes=args.pes,
                 frames=args.frames is not None, multipass=args.multipass)
    msgs = result.messages
    bits = None
    if args.class_bit is not None:
        bits = [encode(m, args.class_bit, saturate=args.saturate) for m in msgs]
    n = len(result.points)
    gg = sorted(gabriel_graph(msgs, args.k))
    if args.png:
        gabriel_picture(args.png, result, gg, args.k)
    if args.frames:
        wave_frames_picture(args.frames, result)
    stats = dict(result.stats)
    if args.json:
        doc = {"shape": list(result.shape), "metric": args.metric, "horizon": args.horizon,
               "points": result.points.tolist(),
               "messages": [m.as_dict() for m in msgs],
               "gabriel_graph": {"k": args.k, "edges": [list(e) for e in gg]},
               "nearest_neighbours": nearest_neighbours(msgs, n).tolist(),
               "meeting_histogram": meeting_histogram(msgs, args.horizon).tolist(),
               "stats": stats}
        if bits is not None:
            doc["bits"] = bits
        json.dump(doc, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    rows, cols = result.shape
    print(f"# {n} sources on {rows}x{cols}, {args.metric}; messages in order of arrival")
    print(f"{'t':>4} {'i':>4} {'j':>4} {'x':>4} {'y':>4} {'#-wave':>6} {'theta':>5}"
          + ("  bits" if bits else ""))
    for k, m in enumerate(msgs):
        print(f"{m.t:>4} {m.i:>4} {m.j:>4} {m.x:>4} {m.y:>4} {m.waves:>6} {m.theta:>5}"
              + (f"  {bits[k]}" if bits else ""))
    print(f"# GG({args.k}): {len(gg)} edges: " + " ".join(f"{i}-{j}" for i, j in gg))
    print(f"# {stats['cycles']} cycles ({stats['hw_s'] * 1e3:.3f} ms at 10 MHz), "
          f"{stats['io_cycles']} I/O cycles, {stats['steps']} steps, "
          f"emulated in {stats['wall_s']:.3f} s")
    return 0


