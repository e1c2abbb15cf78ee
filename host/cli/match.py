"""Subcommand ``match``: minimum representation matching of a model to a scene."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from host.errors import UserError

#: The command line's default time limit for one search, seconds (the API has none).
DEFAULT_TIMEOUT_S = 60.0


def register(sub) -> None:
    """Add the ``match`` subcommand."""
    p = sub.add_parser(
        "match", help="find a model in a scene by minimum representation size",
        description="Match MODEL to SCENE (each a feature JSON file written by FeatureSet.save, or "
                    "an image whose features are extracted) by the minimum representation "
                    "size criterion; print the transform (scene -> model frame), the "
                    "correspondences and the representation size.")
    p.add_argument("model", metavar="MODEL", help="feature JSON file or image")
    p.add_argument("scene", metavar="SCENE", help="feature JSON file or image")
    p.add_argument("--features", choices=("skeleton", "edges"), default="skeleton",
                   help="how to extract features from images (default skeleton)")
    p.add_argument("--bright", action="store_true",
                   help="skeleton features: objects are brighter than the background "
                        "(default: darker)")
    p.add_argument("--s-a", type=float, default=5.5, metavar="BITS",
                   help="size of an unmodelled feature, S_a (default 5.5)")
    p.add_argument("--method", choices=("exact", "naive", "approximate", "global"),
                   default="exact",
                   help="MRM search (default %(default)s; global: minimise over every "
                        "similarity from the exact result, docs/mrm.md)")
    p.add_argument("--seed", type=int, default=0,
                   help="global: seed of the random adaptive search (default 0)")
    p.add_argument("--prescreen", type=int, default=200,
                   help="approximate: candidates to evaluate (default 200)")
    p.add_argument("--scale", type=float, nargs=2, metavar=("LOW", "HIGH"),
                   help="bounds on the scale s (default: "
                   "unbounded)")
    p.add_argument("--positions-only", action="store_true", help="ignore the attributes "
                   "(default: match them too)")
    p.add_argument("--refine", action="store_true",
                   help="refine the transform by local minimisation "
                        "(default: the search's transform)")
    p.add_argument("--instances", type=int, default=1, metavar="K",
                   help="find up to K successive instances (default 1)")
    p.add_argument("--max-features", type=int, default=None, metavar="N",
                   help="refuse feature sets larger than N (default "
                        "host.matching.mrm.MAX_FEATURES, 2000)")
    p.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT_S, metavar="SECONDS",
                   help="stop the search after SECONDS and report the best match found so "
                        f"far, marked incomplete (default {DEFAULT_TIMEOUT_S:g}; 0: no limit)")
    p.add_argument("--pes", type=int, default=None,
                   help="PEs of the emulated array for skeleton features (default: the image "
                        "width rounded up to a multiple of 8, at most 8192; wider images run "
                        "in column strips)")
    p.add_argument("--plot", metavar="OUT.png", help="draw the model over the scene "
                   "(default: no picture)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (default: "
                   "text)")
    p.set_defaults(func=cmd_match)


def _load(path: str, args, what: str):
    from host.matching.features import load_features

    p = Path(path)
    if not p.exists():
        raise UserError(f"{what} {path}: no such file")
    image = None
    if p.suffix.lower() != ".json":
        from host.images import load_array

        image = load_array(p)
        if image.ndim != 2:
            raise UserError(f"{what} {path}: expected a grey image, got shape {image.shape}")
    opts: dict = {}
    if p.suffix.lower() != ".json" and args.features == "skeleton":
        opts["dark"] = not args.bright
        opts["pes"] = args.pes
    fs = load_features(p, method=args.features, **opts)
    if len(fs) < 2:
        raise UserError(f"{what} {path}: only {len(fs)} feature(s) found; matching needs at "
                        "least two")
    return fs, image


def _check_flags(args) -> None:
    """The flags that need more than argparse's type check."""
    if args.instances < 1:
        raise UserError(f"--instances must be >= 1, not {args.instances}")
    if args.pes is not None and not (8 <= args.pes <= 8192 and args.pes % 8 == 0):
        raise UserError(f"--pes must be a multiple of 8 from 8 to 8192, not {args.pes}")
    if not (math.isfinite(args.timeout) and args.timeout >= 0):
        raise UserError(f"--timeout must be a number of seconds >= 0 (0: no limit), not "
                        f"{args.timeout}")
    if args.max_features is not None and args.max_features < 2:
        raise UserError(f"--max-features must be >= 2, not {args.max_features}")


def cmd_match(args) -> int:
    """``ais5000 match``: find the model in the scene, print the match, draw it."""
    from host.matching.mrm import MAX_FEATURES, GlobalMatch, match, match_all

    _check_flags(args)
    model, _ = _load(args.model, args, "MODEL")
    scene, scene_img = _load(args.scene, args, "SCENE")
    if args.positions_only:
        model, scene = model.without_attributes(), scene.without_attributes()
    opts = dict(s_a=args.s_a, method=args.method, refine=args.refine,
                scale=tuple(args.scale) if args.scale else None,
                max_features=args.max_features or MAX_FEATURES,
                timeout=args.timeout or None)
    if args.method == "approximate":
        opts["prescreen"] = args.prescreen
    if args.method == "global":
        opts["seed"] = args.seed
    if args.instances == 1:
        found = [match(model, scene, **opts)]
    else:
        found = match_all(model, scene, args.instances, **opts)
    if not all(m.complete for m in found):
        print(f"ais5000: warning: the search stopped at the --timeout of {args.timeout:g} s; "
              "the match shown is the best found so far, not necessarily the optimum",
              file=sys.stderr)
    if args.plot:
        from host.plots import match_picture as plot_match

        plot_match(args.plot, model, scene, found, scene_image=scene_img)
    if args.json:
        print(json.dumps({"model": {"path": args.model, "features": len(model)},
                          "scene": {"path": args.scene, "features": len(scene)},
                          "instances": [m.as_dict() for m in found],
                          "plot": args.plot}, indent=2))
        return 0
    print(f"model {args.model}: {len(model)} features; scene {args.scene}: {len(scene)} "
          "features")
    for k, m in enumerate(found, 1):
        T = m.transform
        print(f"instance {k}: {m.bits:.2f} bits (all unmodelled: {m.no_match_bits:.2f}), "
              f"{m.n_matched} pairs, method {m.method}"
              + (", incomplete (time limit)" if not m.complete else
                 f", may be up to {m.gap_bits:.2f} bits above the optimum" if m.gap_bits
                 else ""))
        if isinstance(m, GlobalMatch):             # what the global search did
            print(f"  global search: {m.boxes} boxes, {m.evaluations} evaluations, best "
                  f"two-on-two {m.two_on_two_bits:.2f} bits, "
                  + (f"optimal within {m.tolerance:g} bits" if m.proved else
                     f"lower bound {m.lower_bound_bits:.2f} bits (not proved)"))
        print(f"  transform scene -> model: tu={T.tu:.3f} tv={T.tv:.3f} "
              f"theta={math.degrees(T.theta):.3f} deg s={T.s:.5f}")
        print("  pairs (model, scene, bits): " + ", ".join(
            f"({a}, {b}, {c:.2f})" for (a, b), c in zip(m.pairs, m.pair_bits)))
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


