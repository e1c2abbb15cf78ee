"""Pebble_Pond on many small images: packed side by side (run_many) against one run each.

Usage: ``python bench/pond_packing.py [--images 15,63] [--points 8] [--size 64] [--pes 1024]
[--metric octagonal] [--per-class 30] [--seed S]``

Prints markdown tables (for docs/benchmarks_pond.md):
1. k images of SIZE x SIZE with N random points each on PES PEs: ``run_many`` (packed) and
   one ``run`` per image: packs, compute cycles, modelled hardware seconds (10 MHz), I/O
   cycles, emulator wall seconds, the ratios side by side, and whether every image's
   messages agree (and equal the brute-force reference);
2. ``messages_for_images`` on ``host.point_classes.triangles(PER_CLASS, seed=...)``: the
   array path (one ``run_many`` call) against one ``image_messages`` array run per image.
The seed is drawn at run time unless given, and printed.  The numba executor is compiled by
a small run first; wall times are printed "cold" (the first call: the programs of the packs,
or of the single runs, assembled inside the timing) and "warm" (the same call again, the
programs cached).  Cycles do not vary.  Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from tqdm import tqdm

sys.path.insert(0, __file__.rsplit("/bench/", 1)[0])

from ais5000 import CLOCK_HZ
from host.classifiers.point_classes import image_messages, messages_for_images, triangles
from host.pebble_pond import reference_messages, run, run_many
from host.pebble_pond.array import METRIC_CODES
from host.pebble_pond.packing import stats_total


def random_sets(k: int, n: int, size: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(k):
        flat = rng.choice(size * size, size=n, replace=False)
        out.append(np.stack([flat % size, flat // size], axis=1))
    return out


def compare(k: int, n: int, size: int, pes: int, metric: str, seed: int) -> dict:
    shape = (size, size)
    sets = random_sets(k, n, size, seed)
    run_many(random_sets(2, n, size, seed - 1), shape, metric=metric, pes=pes)  # numba
    walls = {}
    for key in ("cold", "warm"):     # cold: the pack's program assembled in the timing
        t0 = time.perf_counter()
        packed = run_many(sets, shape, metric=metric, pes=pes)
        walls["p_" + key] = time.perf_counter() - t0
        t0 = time.perf_counter()
        alone = [run(s, shape, metric=metric, pes=pes)
                 for s in tqdm(sets, desc=f"{k} images one by one ({key})", file=sys.stderr,
                               leave=False)]
        walls["a_" + key] = time.perf_counter() - t0
    tot = stats_total(packed)
    seen = {r.stats["pack"]: r.stats for r in packed}
    equal = all(p.messages == a.messages for p, a in zip(packed, alone))
    ref = all(p.messages == reference_messages(s, shape, metric=metric)
              for p, s in zip(packed, sets))
    return {"k": k, "n": n, "packs": tot["packs"],
            "per_pack": "/".join(str(s["images_in_pack"]) for s in seen.values()),
            "idle": "/".join(f"{s['pes_idle'] / pes:.0%}" for s in seen.values()),
            "cyc_p": tot["cycles"], "cyc_a": sum(a.stats["cycles"] for a in alone),
            "io_p": tot["io_cycles"], "io_a": sum(a.stats["io_cycles"] for a in alone),
            **walls, "equal": equal and ref}


def classes_compare(per_class: int, metric: str, seed: int) -> dict:
    classes = triangles(per_class, seed=seed)
    walls = {}
    for key in ("cold", "warm"):
        t0 = time.perf_counter()
        packed = messages_for_images(classes, source="array", metric=metric)
        walls["p_" + key] = time.perf_counter() - t0
        t0 = time.perf_counter()
        alone = [image_messages(p, classes.shape, int(c), source="array", metric=metric,
                                horizon=classes.horizon)
                 for p, c in tqdm(list(zip(classes.points, classes.labels)), file=sys.stderr,
                                  desc=f"image_messages one by one ({key})", leave=False)]
        walls["a_" + key] = time.perf_counter() - t0
    ref = messages_for_images(classes, source="reference", metric=metric)
    return {"images": len(classes), **walls, "equal": packed == alone == ref}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--images", default="15,63",
                    help="comma-separated numbers of images (default: 15,63)")
    ap.add_argument("--points", type=int, default=8,
                    help="random points per image (default: 8)")
    ap.add_argument("--size", type=int, default=64,
                    help="image side in pixels, square images (default: 64)")
    ap.add_argument("--pes", type=int, default=1024, help="PEs of the machine (default: 1024)")
    ap.add_argument("--metric", default="octagonal", choices=list(METRIC_CODES),
                    help="wave schedule (default: octagonal)")
    ap.add_argument("--per-class", type=int, default=30,
                    help="triangles per class for messages_for_images (default: 30; 0 skips "
                         "that table)")
    ap.add_argument("--seed", type=int, default=None,
                    help="evaluation seed (default: drawn at random at run time, printed)")
    args = ap.parse_args(argv)
    seed = int(np.random.SeedSequence().entropy % 2**32) if args.seed is None else args.seed
    print(f"# seed {seed}; {args.size}x{args.size} images, {args.points} points each, "
          f"{args.pes} PEs, {args.metric}; hardware seconds at {CLOCK_HZ / 1e6:g} MHz\n")
    print("| images | packs (images each) | idle PEs | cycles packed | cycles one by one "
          "| cycle ratio | hw s packed | hw s one by one | I/O cycles packed / one by one "
          "| wall s packed cold / warm | wall s one by one cold / warm | wall ratio warm "
          "| messages equal |")
    print("|" + "---|" * 13)
    for k in (int(v) for v in args.images.split(",")):
        r = compare(k, args.points, args.size, args.pes, args.metric, seed + k)
        print(f"| {k} | {r['packs']} ({r['per_pack']}) | {r['idle']} | {r['cyc_p']} "
              f"| {r['cyc_a']} | {r['cyc_a'] / r['cyc_p']:.2f} | {r['cyc_p'] / CLOCK_HZ:.4f} "
              f"| {r['cyc_a'] / CLOCK_HZ:.4f} | {r['io_p']} / {r['io_a']} "
              f"| {r['p_cold']:.3f} / {r['p_warm']:.3f} | {r['a_cold']:.3f} / {r['a_warm']:.3f} "
              f"| {r['a_warm'] / r['p_warm']:.2f} "
              f"| {'yes' if r['equal'] else 'NO'} |", flush=True)
    if args.per_class > 0:
        c = classes_compare(args.per_class, args.metric, seed)
        print(f"\nmessages_for_images(triangles({args.per_class}, seed={seed}), "
              f"source='array'): {c['images']} images\n")
        print("| wall s packed (run_many) cold / warm | wall s one run per image cold / warm "
              "| wall ratio warm | equal (packed, one by one, reference) |")
        print("|---|---|---|---|")
        print(f"| {c['p_cold']:.3f} / {c['p_warm']:.3f} | {c['a_cold']:.3f} / "
              f"{c['a_warm']:.3f} | {c['a_warm'] / c['p_warm']:.2f} "
              f"| {'yes' if c['equal'] else 'NO'} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
