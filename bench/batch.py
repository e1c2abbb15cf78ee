"""A stack of images packed across the PEs against a loop of single calls, in one run.

For erode, dilate, closing, grey_erode, skeletonize and pebble_pond.run this times a
stack of ``--images`` random images of ``--size`` x ``--size`` (one call, the images side by
side on the machine) and a loop of one call per image, on the same machine (``--pes``),
and prints both wall times (best of ``--repeat`` after a warm-up that assembles the
programs), their ratio, both compute cycle counts, and whether the results are equal.

    PYTHONPATH=. python bench/batch.py [--images 15] [--size 64] [--pes 1024] [--repeat 3]
                                       [--seed S]

The images are drawn from ``--seed`` (default: drawn at random and printed).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from morphology import best_of  # bench/morphology.py: a warm-up, then the best of n


def _cases(images: int, size: int, pes: int, seed: int) -> list[tuple]:
    from host import morphology as hm
    from host import pebble_pond

    rng = np.random.default_rng(seed)
    binary = rng.random((images, size, size)) < 0.6
    grey = rng.integers(0, 256, (images, size, size)).astype(np.uint8)
    pond = np.zeros((images, size, size), bool)
    for k in range(images):
        pond[k, rng.integers(0, size, 6), rng.integers(0, size, 6)] = True

    def morph(fn, stack, *args):
        def one(x):
            out, stats = fn(x, *args, pes=pes, return_stats=True)
            return out, stats["cycles"]

        def loop():
            pairs = [one(a) for a in stack]
            return np.stack([p[0] for p in pairs]), sum(p[1] for p in pairs)
        return (lambda: one(stack)), loop

    def pond_run(x):
        results = pebble_pond.run(x, pes=pes)
        if isinstance(results, list):
            # a packed image's stats are its pack's: count each pack once (its slot 0)
            return [r.messages for r in results], sum(r.stats["cycles"] for r in results
                                                       if r.stats.get("slot", 0) == 0)
        return [results.messages], results.stats["cycles"]

    def pond_loop():
        parts = [pond_run(a) for a in pond]
        return [m for p in parts for m in p[0]], sum(p[1] for p in parts)

    return [("erode square:3", *morph(hm.erode, binary, "square:3")),
            ("dilate square:3", *morph(hm.dilate, binary, "square:3")),
            ("closing square:3", *morph(hm.closing, binary, "square:3")),
            ("grey_erode square:3", *morph(hm.grey_erode, grey, "square:3")),
            ("skeletonize", *morph(hm.skeletonize, binary)),
            ("pebble_pond.run, 6 points", lambda: pond_run(pond), pond_loop)]


def _equal(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return bool((a == np.asarray(b)).all())
    return a == b


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n".join(__doc__.splitlines()[1:]))
    p.add_argument("--images", type=int, default=15, help="images in the stack (default 15)")
    p.add_argument("--size", type=int, default=64, help="image side (default 64)")
    p.add_argument("--pes", type=int, default=1024, help="PEs of the machine (default 1024)")
    p.add_argument("--repeat", type=int, default=3, help="timed runs, best kept (default 3)")
    p.add_argument("--seed", type=int, default=None, help="image seed (default: random)")
    args = p.parse_args(argv)
    seed = int(np.random.SeedSequence().entropy % (2**31)) if args.seed is None else args.seed
    print(f"{args.images} images of {args.size}x{args.size}, {args.pes} PEs, seed {seed}, "
          f"best of {args.repeat}")
    head = (f"{'operation':28s} {'loop ms':>8s} {'stack ms':>8s} {'ratio':>6s} "
            f"{'loop cycles':>12s} {'stack cycles':>12s} {'equal':>5s}")
    print(head)
    for name, stack_fn, loop_fn in _cases(args.images, args.size, args.pes, seed):
        t_loop, (out_loop, cyc_loop) = best_of(loop_fn, args.repeat)
        t_stack, (out_stack, cyc_stack) = best_of(stack_fn, args.repeat)
        print(f"{name:28s} {1e3 * t_loop:8.2f} {1e3 * t_stack:8.2f} {t_loop / t_stack:6.1f} "
              f"{cyc_loop:12d} {cyc_stack:12d} {_equal(out_stack, out_loop)!s:>5s}",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
