"""Subcommand ``verify``: differential check of host.morphology against SciPy / scikit-image.

``ais5000 verify [--cases N] [--seed S] [--ops OP ...] [--pes P] [--json]``
``ais5000 verify --upstream [--pes P] [--json]``
"""

from __future__ import annotations

import argparse
import json
import sys

from host.cli._help import VERIFY_DEFAULT_PES, VERIFY_OPS


def register(sub) -> None:
    """Add the ``verify`` subcommand."""
    p = sub.add_parser(
        "verify", help="check every morphology operation against SciPy / scikit-image",
        description="Run N random cases of every host.morphology operation on the emulated "
                    "machine and compare with SciPy / scikit-image; print a table and, for "
                    "each mismatch, a minimised reproducer as runnable Python.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", type=int, default=300, help="cases per operation (default 300)")
    p.add_argument("--seed", type=int, default=None, help="NumPy seed (default: random, "
                                                          "printed)")
    p.add_argument("--ops", nargs="+", default=None, metavar="OP",
                   help="operations (default all: " + ", ".join(VERIFY_OPS) + ")")
    p.add_argument("--pes", type=int, default=VERIFY_DEFAULT_PES,
                   help=f"PEs of the machine (default {VERIFY_DEFAULT_PES})")
    p.add_argument("--batch", type=int, default=None,
                   help="cases per group: one footprint and set of keywords, run as one "
                        "stack packed across the PEs (default: cases / 50, from 16 to "
                        "2048)")
    p.add_argument("--json", action="store_true", help="print the report as JSON (default: "
                   "a table)")
    p.add_argument("--upstream", action="store_true",
                   help="run SciPy's own scipy/ndimage/tests/test_morphology.py with every "
                        "2-D call the project can express also run on the array, and "
                        "compare (routed, equal, different, refused, not 2-D; default: the "
                        "differential check instead)")
    p.add_argument("--executors", action="store_true",
                   help="only the fast and the traced executor on random programs, the same "
                        "as --ops executors (default: every operation, the executors too)")
    p.add_argument("--jobs", type=int, default=1,
                   help="worker processes running operations side by side; each operation "
                        "draws its own cases, so the counts do not depend on it (default 1)")
    p.set_defaults(func=handler)


def handler(args) -> int:
    """``ais5000 verify``: the differential check, its table and its reproducers."""
    from host import verify as hv
    from host.errors import UserError

    if args.executors:
        if args.ops not in (None, [hv.EXECUTORS]):
            raise UserError("verify: --executors and --ops name different operations; "
                            "give one of them")
        args.ops = [hv.EXECUTORS]
    if args.upstream:
        from host.morphology import upstream

        up = upstream.run_upstream(pes=args.pes, quiet=True)
        if args.json:
            json.dump(up, sys.stdout, indent=1)
            print()
        else:
            print(upstream.summary(up))
            for r in up["reproducers"]:
                print("\n# mismatch:\n" + r)
        return 1 if up["different"] else 0
    seed = hv.draw_seed() if args.seed is None else args.seed
    if not args.json:
        print(f"verify: seed {seed}", file=sys.stderr, flush=True)
    report = hv.verify(cases=args.cases, seed=seed, ops=args.ops, pes=args.pes,
                       progress=not args.json, batch=args.batch, jobs=args.jobs)
    if args.json:
        json.dump(report, sys.stdout, indent=1)
        print()
    else:
        print(hv.table(report))
        for r in report["reproducers"]:
            print("\n# mismatch:\n" + r)
    return 1 if any(r["mismatches"] for r in report["rows"]) else 0
