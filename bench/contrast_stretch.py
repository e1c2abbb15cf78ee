"""The contrast stretch: ``host.matching.features.enhance_contrast`` against
``skimage.exposure.rescale_intensity``, side by side.

The project's stretch maps the ``low``..``high`` percentiles linearly onto 0..255, rounds
half up and clips, to uint8.  Two scikit-image spellings of it, with the same
percentiles as ``in_range``: (a) ``out_range="uint8"`` (the obvious call) and (b)
``out_range=(0, 255)`` then ``+ 0.5`` and a cast (rounding half up, as the project does).
For each image: pixels that differ and the largest difference, for the matching's
percentiles (2, 98) and the detector's (0.5, 99.9), and the time ratio skimage / ours
(best of ``--repeat``).  Images: the example images (``model.png``, ``scene.png`` of
``ais5000 examples``, scikit-image's camera), generated aerial scenes and random float
images (seeds drawn at run time and printed), and a constant image.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

PERCENTILES = ((2.0, 98.0), (0.5, 99.9))


def _images(seed: int, n_random: int):
    from skimage import data

    from host.matching.demo import build
    from host.scenes import generate

    model, scene, _, _ = build(seed=0)
    yield "example model.png", model
    yield "example scene.png", scene
    yield "camera", data.camera()
    rng = np.random.default_rng(seed)
    for _ in range(n_random):
        s = int(rng.integers(1 << 31))
        yield f"scene {s}", generate(s, size=(256, 256))[0]
    for _ in range(n_random):
        s = int(rng.integers(1 << 31))
        yield f"float {s}", np.random.default_rng(s).normal(100.0, 30.0, (256, 256))
    yield "constant", np.full((64, 64), 7.0)


def _skimage_a(img, low, high):
    """``rescale_intensity(..., out_range="uint8")``."""
    from skimage.exposure import rescale_intensity

    lo, hi = np.percentile(img, [low, high])
    return rescale_intensity(img.astype(float), in_range=(lo, hi), out_range="uint8")


def _skimage_b(img, low, high):
    """``rescale_intensity(..., out_range=(0, 255))``, rounded half up, to uint8."""
    from skimage.exposure import rescale_intensity

    lo, hi = np.percentile(img, [low, high])
    out = rescale_intensity(img.astype(float), in_range=(lo, hi), out_range=(0, 255))
    return (out + 0.5).astype(np.uint8)


def _diff(a, b) -> str:
    d = np.abs(a.astype(int) - b.astype(int))
    return f"{int((d > 0).sum())} / {int(d.max())}"


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main(argv=None) -> None:
    from host.matching.features import enhance_contrast

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=5,
                    help="random images of each kind, scenes and float noise (default "
                         "%(default)s)")
    ap.add_argument("--repeat", type=int, default=5,
                    help="timed runs per image, best taken (default %(default)s)")
    ap.add_argument("--seed", type=int, default=None,
                    help="seed of the random images' seeds (default: drawn, printed)")
    args = ap.parse_args(argv)
    seed = args.seed if args.seed is not None else int(np.random.SeedSequence().entropy
                                                       % 2**31)
    print(f"seed {seed}")
    print("| image | pixels | percentiles | (a) differing / max | (b) differing / max | "
          "ours ms | (b) ms | (b) / ours |")
    print("|---|---|---|---|---|---|---|---|")
    exact_b, rows, ratios = 0, 0, []
    for name, img in _images(seed, args.random):
        for low, high in PERCENTILES:
            ours = enhance_contrast(img, low, high)
            a, b = _skimage_a(img, low, high), _skimage_b(img, low, high)
            t_o = _best(lambda i=img, p=(low, high): enhance_contrast(i, *p), args.repeat)
            t_b = _best(lambda i=img, p=(low, high): _skimage_b(i, *p), args.repeat)
            rows += 1
            exact_b += bool((ours == b).all())
            ratios.append(t_b / t_o)
            print(f"| {name} | {img.size} | {low:g}-{high:g} | {_diff(ours, a)} | "
                  f"{_diff(ours, b)} | {1e3 * t_o:.2f} | {1e3 * t_b:.2f} | "
                  f"{t_b / t_o:.2f} |", flush=True)
    print(f"\n(b) equals ours on {exact_b} of {rows}; time ratio (b) / ours: median "
          f"{np.median(ratios):.2f} (range {min(ratios):.2f}-{max(ratios):.2f})")


if __name__ == "__main__":
    main()
