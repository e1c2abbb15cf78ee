"""Subcommand ``match``: minimum representation matching of a model to a scene."""

from __future__ import annotations

import json
import math
from pathlib import Path

from host.errors import UserError
from host.plots import match_picture as plot_match


def register(sub) -> None:
    p = sub.add_parser(
        "match", help="find a model in a scene by minimum representation size",
        description="Match MODEL to SCENE (each a feature JSON file written by host.mrm, or "
                    "an image whose features are extracted) by the minimum representation "
                    "size criterion; print the transform (scene -> model frame), the "
                    "correspondences and the representation size.")
    p.add_argument("model", metavar="MODEL", help="feature JSON file or image")
    p.add_argument("scene", metavar="SCENE", help="feature JSON file or image")
    p.add_argument("--features", choices=("skeleton", "edges"), default="skeleton",
                   help="how to extract features from images (default skeleton)")
    p.add_argument("--bright", action="store_true",
                   help="skeleton features: objects are brighter than the background")
    p.add_argument("--s-a", type=float, default=5.5, metavar="BITS",
                   help="size of an unmodelled feature, S_a (default 5.5)")
    p.add_argument("--method", choices=("exact", "naive", "approximate"), default="exact")
    p.add_argument("--prescreen", type=int, default=200,
                   help="approximate: candidates to evaluate (default 200)")
    p.add_argument("--scale", type=float, nargs=2, metavar=("LOW", "HIGH"),
                   help="bounds on the scale s")
    p.add_argument("--positions-only", action="store_true", help="ignore the attributes")
    p.add_argument("--refine", action="store_true",
                   help="refine the transform by local minimisation")
    p.add_argument("--instances", type=int, default=1, metavar="K",
                   help="find up to K successive instances (default 1)")
    p.add_argument("--plot", metavar="OUT.png", help="draw the model over the scene")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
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
    opts = {}
    if p.suffix.lower() != ".json" and args.features == "skeleton":
        opts["dark"] = not args.bright
    fs = load_features(p, method=args.features, **opts)
    if len(fs) < 2:
        raise UserError(f"{what} {path}: only {len(fs)} feature(s) found; matching needs at "
                        "least two")
    return fs, image


def cmd_match(args) -> int:
    from host.matching.mrm import match, match_all

    model, model_img = _load(args.model, args, "MODEL")
    scene, scene_img = _load(args.scene, args, "SCENE")
    if args.positions_only:
        model, scene = model.without_attributes(), scene.without_attributes()
    if args.instances < 1:
        raise UserError("--instances must be >= 1")
    opts = dict(s_a=args.s_a, method=args.method, refine=args.refine,
                scale=tuple(args.scale) if args.scale else None)
    if args.method == "approximate":
        opts["prescreen"] = args.prescreen
    if args.instances == 1:
        found = [match(model, scene, **opts)]
    else:
        found = match_all(model, scene, args.instances, **opts)
    if args.plot:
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
              + (f", may be up to {m.gap_bits:.2f} bits above the optimum" if m.gap_bits
                 else ""))
        print(f"  transform scene -> model: tu={T.tu:.3f} tv={T.tv:.3f} "
              f"theta={math.degrees(T.theta):.3f} deg s={T.s:.5f}")
        print("  pairs (model, scene, bits): " + ", ".join(
            f"({a}, {b}, {c:.2f})" for (a, b), c in zip(m.pairs, m.pair_bits)))
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


