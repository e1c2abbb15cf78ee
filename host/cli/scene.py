"""Subcommand ``scene``: generate a synthetic aerial scene and its ground truth."""

from __future__ import annotations

from host.errors import UserError


def register(sub) -> None:
    """Add the ``scene`` subcommand to ``sub``."""
    p = sub.add_parser(
        "scene", help="generate a synthetic aerial scene with ground truth",
        description="Generate a grey-level aerial scene (ground texture, runway and taxiway, "
                    "shadows, occlusion, look-alikes, clutter, noise) with objects from a "
                    "model library; write the image and the truth (models and poses).")
    p.add_argument("--seed", type=int, required=True, help="random seed (the scene is a "
                   "function of it)")
    p.add_argument("-o", "--output", required=True, metavar="SCENE.png", help="image to write")
    p.add_argument("--truth", metavar="TRUTH.json", help="ground truth to write "
                   "(default: not written)")
    p.add_argument("--size", type=int, nargs=2, default=(512, 512), metavar=("ROWS", "COLS"),
                   help="scene size (default 512 512)")
    p.add_argument("--objects", type=int, default=None, help="library objects (default 1-4)")
    p.add_argument("--clutter", type=int, default=None, help="clutter items (default 0-3, "
                   "10-18 in clutter scenes)")
    p.add_argument("--difficulty", default=None,
                   help="easy, occlusion, look-alikes, clutter, noise or empty (default: "
                        "drawn from the seed)")
    p.add_argument("--library", default="default", help="library name or folder (default "
                   "%(default)s)")
    p.add_argument("--json", action="store_true", help="print the ground truth as "
                   "JSON (default: a one-line summary)")
    p.set_defaults(func=cmd_scene)


def cmd_scene(args) -> int:
    """Run ``ais5000 scene``."""
    from host.images import save_array
    from host.scenes import generate

    if not args.output.lower().endswith((".png", ".pgm", ".npy")):
        raise UserError(f"-o {args.output}: write a .png, .pgm or .npy image")
    image, truth = generate(args.seed, size=tuple(args.size), objects=args.objects,
                            clutter=args.clutter, difficulty=args.difficulty,
                            library=args.library)
    save_array(args.output, image)
    if args.truth:
        truth.save(args.truth)
    if args.json:
        import json

        print(json.dumps({"seed": args.seed, "output": args.output, "truth": args.truth,
                          "scene": truth.to_json()}, indent=2))
        return 0
    names = ", ".join(o.model for o in truth.objects) or "no objects"
    print(f"scene seed {args.seed} ({truth.difficulty}): {names}; "
          f"{len(truth.distractors)} distractor(s); wrote {args.output}"
          + (f" and {args.truth}" if args.truth else ""))
    return 0
