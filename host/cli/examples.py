"""``ais5000 examples DIR``: write the example inputs the README and tutorial use."""

from __future__ import annotations

import argparse
import json

from host.cli._help import EXAMPLES_DESCRIPTION


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``examples`` subcommand."""
    p = sub.add_parser(
        "examples", help="write the example inputs the README and the tutorial use",
        description="Write example inputs (images from scikit-image's bundled data, "
                    "programs, points, a model and a scene) into DIR. Files already there "
                    "are kept unless --force.\n\n" + EXAMPLES_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folder", metavar="DIR", help="an existing folder, e.g. .")
    p.add_argument("--force", action="store_true",
                   help="replace example files already in DIR (default: keep them)")
    p.add_argument("--json", action="store_true", help="print the files written as "
                   "JSON (default: one line each)")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    """Write the files and say which."""
    from host import examples

    written = examples.write_examples(args.folder, force=args.force)
    if args.json:
        print(json.dumps({"written": [str(p) for p in written]}))
    else:
        for path in written:
            print(f"wrote {path}")
        kept = len(examples.names()) - len(written)
        if kept:
            print(f"kept {kept} example file(s) already in {args.folder} (--force replaces)")
    return 0
