"""``ais5000 demo match``: learn a model from one image, find it in a cluttered scene.

The model is the skeleton graph of scikit-image's horse silhouette (half size).  The scene
is built from real bundled images: the horse rotated, scaled, shifted and partly occluded,
pasted with the dark coins of ``skimage.data.coins`` as clutter onto a light background.
Features of both come from the skeleton computed on the emulated array; the match is the
minimum representation match (exact two-on-two search), and the transform error is reported
against the known truth.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from host.errors import UserError

TRUTH: dict = dict(scale=0.8, rotation_deg=35.0, translation=(150.0, 20.0))


def build(seed: int = 0):
    """(model image, scene image, the true model -> scene similarity, occluder box)."""
    from skimage import data, transform
    from skimage.measure import label, regionprops

    horse = transform.rescale(data.horse().astype(float), 0.5, anti_aliasing=True)
    model_img = (horse * 255).astype(np.uint8)                 # dark horse on white
    tf = transform.SimilarityTransform(scale=TRUTH["scale"],
                                       rotation=math.radians(TRUTH["rotation_deg"]),
                                       translation=TRUTH["translation"])
    shape = (300, 360)
    placed = transform.warp(horse, tf.inverse, output_shape=shape, cval=1.0)
    scene = np.ones(shape)
    scene = np.minimum(scene, placed)
    # partial occlusion: a light box over part of the horse's body
    ys, xs = np.nonzero(placed < 0.5)
    cy, cx = int(np.percentile(ys, 70)), int(np.percentile(xs, 35))
    box = (cy - 12, cy + 12, cx - 14, cx + 14)
    scene[box[0]:box[1], box[2]:box[3]] = 1.0
    # clutter: dark coins cut from skimage.data.coins, placed away from the horse
    coins = transform.rescale(data.coins().astype(float) / 255, 0.45, anti_aliasing=True)
    lab = label(coins > 0.45)
    rng = np.random.default_rng(seed)
    horse_mask = transform.warp(horse < 0.5, tf.inverse, output_shape=shape, order=0) > 0
    props = [r for r in regionprops(lab) if r.area > 60]
    rng.shuffle(props)
    n = 0
    for r in props:
        patch = r.image
        h, w = patch.shape
        for _ in range(40):
            y, x = rng.integers(0, shape[0] - h), rng.integers(0, shape[1] - w)
            if not horse_mask[max(0, y - 6):y + h + 6, max(0, x - 6):x + w + 6].any():
                region = scene[y:y + h, x:x + w]
                region[patch] = np.minimum(region[patch], 0.15)
                horse_mask[y:y + h, x:x + w] |= patch     # do not stack coins
                n += 1
                break
        if n >= 8:
            break
    scene_img = (np.clip(scene, 0, 1) * 255).astype(np.uint8)
    return model_img, scene_img, tf, box


def run(args) -> int:
    """``ais5000 demo match``: find the horse in the built scene and report the error."""
    from skimage import transform as sktf

    from host.matching.features import skeleton_features
    from host.matching.mrm import Transform, match
    from host.plots import match_picture as plot_match

    t0 = time.perf_counter()
    model_img, scene_img, tf, _box = build()
    model = skeleton_features(model_img)
    scene = skeleton_features(scene_img)
    t_features = time.perf_counter() - t0
    m = match(model, scene, refine=True)
    # truth: scene -> model is the inverse of the model -> scene similarity
    inv = np.linalg.inv(tf.params)
    truth = Transform(float(inv[0, 2]), float(inv[1, 2]), math.atan2(inv[1, 0], inv[0, 0]),
                      float(math.hypot(inv[0, 0], inv[1, 0])))
    nodes = model.xy
    on_scene = sktf.matrix_transform(nodes, tf.params)
    err = np.linalg.norm(m.transform.apply(on_scene) - nodes, axis=1)
    rot_err = math.degrees(math.remainder(m.transform.theta - truth.theta, 2 * math.pi))
    scale_err = 100 * (m.transform.s / truth.s - 1)
    ok = bool(err.mean() < 3.0 and abs(rot_err) < 3 and abs(scale_err) < 3)
    png = None
    out = getattr(args, "out", None)
    if out:
        folder = Path(out)
        if not folder.is_dir():
            raise UserError(f"--out {folder}: no such folder")
        png = folder / "ais5000-demo-match.png"
        plot_match(png, model, scene, [m], scene_image=scene_img,
                   title=f"horse model in a cluttered scene: {m.bits:.1f} bits, "
                         f"{m.n_matched} pairs")
    result = {
        "demo": "match", "model_features": len(model), "scene_features": len(scene),
        "truth": truth.as_dict(), "found": m.transform.as_dict(), "bits": m.bits,
        "no_match_bits": m.no_match_bits, "pairs": m.n_matched,
        "mean_node_error_px": float(err.mean()), "rotation_error_deg": rot_err,
        "scale_error_percent": scale_err, "match_s": m.wall_s,
        "features_s": t_features, "correct": ok, "png": str(png) if png else None,
    }
    if getattr(args, "json", False):
        print(json.dumps(result, indent=2))
    else:
        print(f"model: horse skeleton graph, {len(model)} features; scene: rotated "
              f"{TRUTH['rotation_deg']} deg, scaled {TRUTH['scale']}, occluded, 8 coins of "
              f"clutter, {len(scene)} features (extraction {t_features:.1f} s on the array)")
        print(f"match: {m.bits:.1f} bits (all unmodelled {m.no_match_bits:.1f}), "
              f"{m.n_matched} pairs, {m.wall_s:.2f} s")
        print(f"transform error: mean node {err.mean():.2f} px, rotation {rot_err:+.2f} deg, "
              f"scale {scale_err:+.2f} %  -> {'correct' if ok else 'WRONG'}")
        if png:
            print(f"wrote {png}")
    return 0 if ok else 1
