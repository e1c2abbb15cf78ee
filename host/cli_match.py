"""Subcommand ``match``: minimum representation matching of a model to a scene."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .errors import UserError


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
    from .features import load_features

    p = Path(path)
    if not p.exists():
        raise UserError(f"{what} {path}: no such file")
    image = None
    if p.suffix.lower() != ".json":
        from .io import load_array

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
    from .mrm import match, match_all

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


def plot_match(path, model, scene, matches, *, scene_image=None, title=None) -> None:
    """Draw the scene's features (and image) with the model mapped onto it, as in the
    paper's Fig. 16 and 19: model features placed by the inverse of each match's transform,
    matched pairs joined."""
    import io as _io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .io import atomic_write_bytes

    fig, ax = plt.subplots(figsize=(7, 7))
    if scene_image is not None:
        ax.imshow(scene_image, cmap="gray", alpha=0.6)
    kinds = sorted(set(scene.kinds))
    markers = ["o", "s", "^", "D"]
    for k, kind in enumerate(kinds):
        sel = np.array([x == kind for x in scene.kinds])
        ax.scatter(scene.xy[sel, 0], scene.xy[sel, 1], s=14, c="tab:blue",
                   marker=markers[k % 4], label=f"scene {kind}", alpha=0.7)
    colours = ["tab:red", "tab:orange", "tab:green", "tab:purple"]
    for n, m in enumerate(matches):
        placed = m.transform.inverse().apply(model.xy)
        c = colours[n % len(colours)]
        ax.scatter(placed[:, 0], placed[:, 1], s=40, facecolors="none", edgecolors=c,
                   label=f"model, instance {n + 1} ({m.bits:.1f} bits)")
        for a, b in m.pairs:
            ax.plot([placed[a, 0], scene.xy[b, 0]], [placed[a, 1], scene.xy[b, 1]], c=c,
                    lw=1)
    if scene_image is None:
        ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title(title or "minimum representation match")
    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
