"""Scaling on Dask: 1 against 2 workers in one run, cost against mosaic size and item count,
and what a cluster would do for a mosaic far larger than this machine can hold.

    python bench/scaling.py                 # the default sizes (a few minutes here)
    python bench/scaling.py --quick         # smaller, for a check

Prints, side by side in one run: per-block cost (emulated array), wall time of a mosaic on
1 and 2 workers with the speed-up, wall time of a batch of Pebble_Pond items on 1 and 2
workers, and a simulated cluster estimate from the measured per-block cost.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from host import distributed as D


def _mosaic(side: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).random((side, side)) < 0.6


def time_mosaic(img: np.ndarray, workers: int, *, footprint: str, block: int, pes: int) -> float:
    """Wall seconds for erosion of ``img`` on a fresh LocalCluster of ``workers``."""
    with D.Session(workers=workers, quiet=True) as s:
        s.warm_up()
        t0 = time.perf_counter()
        D.compute(D.morphology("erode", img, footprint=footprint, pes=pes, block=block),
                  s.client, progress=False)
        return time.perf_counter() - t0


def _pond_item(points: list) -> int:
    from host import pebble_pond

    return pebble_pond.run(points, (64, 64), pes=64).stats["cycles"]


def time_items(n: int, workers: int, seed: int) -> float:
    """Wall seconds for ``n`` Pebble_Pond point sets of 12 points on 64x64."""
    rng = np.random.default_rng(seed)
    items = [rng.choice(64 * 64, 12, replace=False) for _ in range(n)]
    items = [[[int(c % 64), int(c // 64)] for c in cells] for cells in items]
    with D.Session(workers=workers, quiet=True) as s:
        s.warm_up()
        D.map_items(_pond_item, items[:workers], dask_client=s.client, progress=False)
        t0 = time.perf_counter()
        D.map_items(_pond_item, items, dask_client=s.client, progress=False)
        return time.perf_counter() - t0


def per_block_seconds(block: int, footprint: str, pes: int, seed: int, repeat: int = 3) -> float:
    """Best-of-``repeat`` seconds for one block (with its halo) on one emulated array."""
    from host import morphology

    ry, rx = D.reach("erode", footprint)
    img = _mosaic(block + 2 * max(ry, rx), seed)
    morphology.erode(img, footprint, pes=pes)
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        morphology.erode(img, footprint, pes=pes)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="smaller sizes (default: the full "
                   "sizes)")
    p.add_argument("--footprint", default="disk:5", help="default %(default)s")
    p.add_argument("--block", type=int, default=1024, help="block side (default %(default)s)")
    p.add_argument("--seed", type=int, default=None, help="default: random, printed")
    p.add_argument("--nodes", type=int, default=16, help="simulated cluster size (default 16)")
    p.add_argument("--cores-per-node", type=int, default=2, help="default %(default)s")
    p.add_argument("--side", type=int, default=100_000,
                   help="simulated mosaic side (default %(default)s)")
    args = p.parse_args(argv)
    seed = args.seed if args.seed is not None else int(np.random.SeedSequence().entropy % 2**31)
    print(f"seed {seed}")
    block = 256 if args.quick else args.block
    pes = min(1024, block + 64)
    sides = [512, 1024] if args.quick else [1024, 2048, 3072]
    print(f"\n## Mosaic erosion, footprint {args.footprint}, blocks of {block}, {pes} PEs")
    print("| side | blocks | 1 worker (s) | 2 workers (s) | speed-up |")
    print("|---|---|---|---|---|")
    per_task = []
    for side in sides:
        img = _mosaic(side, seed)
        t1 = time_mosaic(img, 1, footprint=args.footprint, block=block, pes=pes)
        t2 = time_mosaic(img, 2, footprint=args.footprint, block=block, pes=pes)
        blocks = math.ceil(side / block) ** 2
        per_task.append(t1 / blocks)
        print(f"| {side} | {blocks} | {t1:.2f} | {t2:.2f} | {t1 / t2:.2f} |", flush=True)
    print("\n## Pebble_Pond batch, 12 points on 64x64 each")
    print("| items | 1 worker (s) | 2 workers (s) | speed-up |")
    print("|---|---|---|---|")
    for n in ([8, 16] if args.quick else [16, 64]):
        t1, t2 = time_items(n, 1, seed), time_items(n, 2, seed)
        print(f"| {n} | {t1:.2f} | {t2:.2f} | {t1 / t2:.2f} |", flush=True)
    b = per_block_seconds(block, args.footprint, pes, seed)
    task = max(per_task[-1], b)  # a block as a task: emulation plus Dask's own cost
    ry, _ = D.reach("erode", args.footprint)
    blocks = math.ceil(args.side / block) ** 2
    cores = args.nodes * args.cores_per_node
    waves = math.ceil(blocks / cores)
    # reading and writing a block: bool in, bool out, at an assumed 200 MB/s per core
    io = 2 * (block + 2 * ry) ** 2 / 200e6
    print(f"\n## Simulated: {args.side}x{args.side} on {args.nodes} nodes x "
          f"{args.cores_per_node} cores")
    print(f"measured: {b * 1e3:.1f} ms a block on one emulated array ({block}x{block} + halo "
          f"{ry}), {task * 1e3:.1f} ms a block as a Dask task on one worker")
    print(f"{blocks} blocks in {waves} waves of {cores} cores, {io * 1e3:.1f} ms of I/O a "
          f"block assumed: about {waves * (task + io) / 60:.1f} min, against "
          f"{blocks * (task + io) / 3600:.1f} h on one core; the scheduler hands out about "
          f"{blocks / max(waves * (task + io), 1e-9):.0f} tasks/s, within what one Dask "
          f"scheduler sustains (a few thousand a second)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
