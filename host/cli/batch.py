"""``ais5000 batch``: mosaics and batches on Dask (the optional ``[distributed]`` extra).

``ais5000 batch morph erode mosaic.zarr out.zarr --footprint disk:5 --workers 2`` runs a
morphology operation over a mosaic block by block; ``ais5000 batch pond a.json b.json
--shape 64x64 --out messages.json`` runs Pebble_Pond on many point sets, one task each.
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path
from typing import Any

from host.errors import UserError


def _cluster_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of a local cluster (default: one per core)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="connect to a running Dask scheduler instead (tcp://host:8786; "
                        "default: start a local cluster)")
    p.add_argument("--pes", type=int, default=1024, help="PEs of each emulated array "
                   "(default %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no dashboard link, no progress bar "
                   "(default: print both)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (default: "
                   "text)")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``batch`` subcommand and its ``morph`` and ``pond`` forms."""
    p = sub.add_parser("batch", help="mosaics and batches on a Dask cluster",
                       description="Run morphology over a mosaic block by block, or "
                                   "Pebble_Pond over many point sets, on a Dask cluster "
                                   "(a local one by default). Needs the [distributed] "
                                   "extra.")
    forms = p.add_subparsers(dest="form", metavar="FORM", required=True)
    m = forms.add_parser("morph", help="a morphology operation over a mosaic",
                         description="Read a mosaic (.zarr folder, .npy, .tif or .png), run "
                                     "the operation block by block with halos sized from "
                                     "the footprint, write a .zarr folder (or .npy).")
    m.add_argument("op", help="erode, dilate, opening, closing, grey_erode or grey_dilate")
    m.add_argument("input", metavar="IN", help="the mosaic: a .zarr folder, .npy, .tif or .png")
    m.add_argument("output", metavar="OUT", help="where to write the result (the same kinds)")
    m.add_argument("--footprint", default="square:3",
                   help="footprint spec, file or array (default %(default)s)")
    m.add_argument("--block", type=int, default=1024,
                   help="block side for inputs without chunks (default %(default)s)")
    m.add_argument("--force", action="store_true", help="replace OUT if it exists "
                   "(default: refuse)")
    _cluster_args(m)
    m.set_defaults(func=_morph)
    q = forms.add_parser("pond", help="Pebble_Pond on many point sets, one task each",
                         description="Run Pebble_Pond on each JSON point file "
                                     "([[x, y], ...]) and write all messages as JSON.")
    q.add_argument("inputs", nargs="+", metavar="POINTS.json", help="point sets, one JSON file "
                   "each (a list of [x, y] integers)")
    q.add_argument("--shape", required=True, metavar="ROWSxCOLS", help="image shape")
    q.add_argument("--out", required=True, metavar="OUT.json", help="the messages of every set")
    _cluster_args(q)
    q.set_defaults(func=_pond)


def _open_mosaic(path: str) -> Any:
    import dask.array as da
    import numpy as np

    p = Path(path)
    if not p.exists():
        raise UserError(f"{path}: no such file or folder")
    suffix = p.suffix.lower()
    if suffix == ".zarr" or p.is_dir():
        try:
            return da.from_zarr(str(p))
        except Exception as exc:  # any reader failure is bad input
            raise UserError(f"{path}: cannot read it as a Zarr array ({exc})") from None
    if suffix == ".npy":
        try:
            arr = np.load(p, mmap_mode="r", allow_pickle=False)
        except Exception as exc:
            raise UserError(f"{path}: cannot read it as a .npy array ({exc})") from None
        return da.from_array(arr, chunks=(1024, 1024))
    if suffix in (".tif", ".tiff"):
        import tifffile

        return da.from_zarr(tifffile.imread(str(p), aszarr=True))
    from host.images import load_array

    return da.from_array(load_array(p), chunks=(1024, 1024))


def _prepare(arr: Any, op: str) -> Any:
    import numpy as np

    if arr.ndim != 2:
        raise UserError(f"the mosaic must be 2-D, not {arr.ndim}-D")
    if op.startswith("grey"):
        if arr.dtype != np.uint8:
            raise UserError(f"{op} needs an 8-bit (uint8) mosaic, not {arr.dtype}")
        return arr
    if arr.dtype == bool:
        return arr
    if arr.dtype == np.uint8:
        return arr > 0
    raise UserError(f"{op} needs a binary mosaic (bool, or uint8 0/nonzero), not {arr.dtype}")


def _check_output(path: str, force: bool) -> Path:
    out = Path(path)
    if out.suffix.lower() not in (".zarr", ".npy"):
        raise UserError(f"{path}: the output must be a .zarr folder or a .npy file")
    if not out.parent.is_dir():
        raise UserError(f"{path}: the folder {out.parent} does not exist")
    if out.exists() and not force:
        raise UserError(f"{path}: exists (use --force to replace it)")
    return out


def _morph(args: argparse.Namespace) -> int:
    from host import distributed as D

    out = _check_output(args.output, args.force)
    mosaic = _prepare(_open_mosaic(args.input), args.op)
    result = D.morphology(args.op, mosaic, footprint=args.footprint, pes=args.pes,
                          block=args.block)
    t0 = time.perf_counter()
    with D.Session(workers=args.workers, scheduler=args.scheduler, quiet=args.quiet) as s:
        _store(D.compute(result, s.client, progress=not args.quiet), out)
    wall = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"op": args.op, "footprint": args.footprint,
                          "shape": list(mosaic.shape), "blocks": result.npartitions,
                          "wall_s": wall, "output": str(out)}))
        return 0
    print(f"{args.op} {args.footprint}: {mosaic.shape[0]}x{mosaic.shape[1]} in "
          f"{result.npartitions} blocks, {wall:.2f} s; wrote {out}")
    return 0


def _store(result: Any, out: Path) -> None:
    """Write a computed result to ``out`` through a temporary name, so no partial output
    is ever left at ``out``."""
    import numpy as np

    tmp = out.with_name(out.name + ".partial" + out.suffix)
    _remove(tmp)
    try:
        if out.suffix.lower() == ".zarr":
            result.to_zarr(str(tmp))
        else:
            np.save(tmp, result.compute(), allow_pickle=False)
        _remove(out)
        tmp.rename(out)
    except BaseException:
        _remove(tmp)
        raise


def _remove(path: Path) -> None:
    if path.is_dir():
        shutil.rmtree(path)
    elif path.exists():
        path.unlink()


def _pond_item(job: tuple[str, list, tuple[int, int], int]) -> dict:
    from host import pebble_pond

    name, points, shape, pes = job
    res = pebble_pond.run(points, shape, pes=pes)
    return {"file": name, "cycles": res.stats["cycles"],
            "messages": [m.as_dict() for m in res.messages]}


def _pond(args: argparse.Namespace) -> int:
    from host import distributed as D
    from host.files import atomic_write_json

    try:
        rows, cols = (int(v) for v in args.shape.lower().split("x"))
    except ValueError:
        raise UserError(f"--shape {args.shape!r}: expected ROWSxCOLS, e.g. 64x64") from None
    jobs = []
    for name in args.inputs:
        try:
            points = json.loads(Path(name).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise UserError(f"{name}: cannot read it as JSON points ({exc})") from None
        jobs.append((name, points, (rows, cols), args.pes))
    with D.Session(workers=args.workers, scheduler=args.scheduler, quiet=args.quiet) as s:
        results = D.map_items(_pond_item, jobs, dask_client=s.client, progress=not args.quiet)
    atomic_write_json(args.out, {"shape": [rows, cols], "results": results})
    if args.json:
        print(json.dumps({"items": len(results), "cycles": [r["cycles"] for r in results],
                          "output": args.out}))
        return 0
    print(f"{len(results)} point sets, {sum(r['cycles'] for r in results)} cycles; "
          f"wrote {args.out}")
    return 0
