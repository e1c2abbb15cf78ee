"""Skeleton graphs: the project's branch walking against skan, side by side.

For each skeleton, ``host.matching.features.skeleton_graph(skel, min_branch=0)`` (no spur
pruning: the raw graph) and ``skan.Skeleton(skel)`` are compared on node count, branch
count and branch lengths, and timed (best of ``--repeat``, ratio skan / ours).  skan keeps
every junction pixel as its own node, joined by 1-pixel branches; the project merges each
cluster of touching junction pixels into one node at its centroid.  The ``skan+merge``
columns apply that merge to skan's graph (union of junction-to-junction paths of two
pixels), which is what the matching would need on top of skan.

Skeletons: the example images (``model.png`` and ``scene.png`` of ``ais5000 examples``,
scikit-image's horse), random binary blobs and generated aerial scenes (seeds drawn at run
time and printed), each thresholded as ``skeleton_features`` does and skeletonized with
``skimage.morphology.skeletonize`` (equal to the array's skeleton, see ``ais5000 verify``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _skeletons(seed: int, n_random: int):
    """(name, skeleton plane) for the example images and the random ones."""
    from skimage import data
    from skimage.morphology import skeletonize

    from host.matching.demo import build
    from host.matching.features import enhance_contrast, threshold
    from host.scenes import generate

    model, scene, _, _ = build(seed=0)
    yield "example model.png", skeletonize(threshold(enhance_contrast(model)))
    yield "example scene.png", skeletonize(threshold(enhance_contrast(scene)))
    yield "horse", skeletonize(~data.horse())
    rng = np.random.default_rng(seed)
    for _ in range(n_random):
        s = int(rng.integers(1 << 31))
        blobs = data.binary_blobs(256, blob_size_fraction=0.08, volume_fraction=0.35, rng=s)
        yield f"blobs {s}", skeletonize(blobs)
    for _ in range(n_random):
        s = int(rng.integers(1 << 31))
        img, _ = generate(s, size=(256, 256))
        yield f"scene {s}", skeletonize(threshold(enhance_contrast(img), dark=False))


def _ours(skel):
    """(nodes, branch lengths) of the project's raw graph."""
    from host.matching.features import _path_length, skeleton_graph

    g = skeleton_graph(skel, min_branch=0)
    return len(g.nodes), sorted(_path_length(p) for *_, p in g.branches)


def _skan_graph(skel, merge: bool):
    """(nodes, branch lengths) of skan's graph, junction clusters merged or not."""
    from skan import Skeleton

    s = Skeleton(skel)
    lengths = s.path_lengths()
    ends = [(int(s.paths[k].indices[0]), int(s.paths[k].indices[-1]))
            for k in range(s.n_paths)]
    parent = {v: v for e in ends for v in e}

    def root(v):
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    inner = set()
    if merge:
        degree = np.diff(s.graph.indptr)
        for k, (a, b) in enumerate(ends):
            if s.paths[k].indices.size == 2 and degree[a] >= 3 and degree[b] >= 3:
                parent[root(a)] = root(b)
                inner.add(k)
    nodes = {root(v) for v in parent}
    return len(nodes), sorted(float(x) for k, x in enumerate(lengths) if k not in inner)


def _single(skel) -> int:
    """Skeleton pixels without a neighbour (a node of ours, not of skan's)."""
    from scipy import ndimage

    nb = ndimage.convolve(skel.astype(np.int32), np.ones((3, 3), np.int32), mode="constant")
    return int((skel & (nb == 1)).sum())


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def _compare(a, b) -> str:
    """Node/branch agreement and, when the branch counts agree, the largest length gap."""
    (na, la), (nb, lb) = a, b
    gap = f"{max(abs(x - y) for x, y in zip(la, lb)):.2f}" if len(la) == len(lb) and la else "-"
    return f"{nb - na:+d} / {len(lb) - len(la):+d} / {gap}"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=5,
                    help="random skeletons of each kind, blobs and scenes (default "
                         "%(default)s)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="timed runs per graph, best taken (default %(default)s)")
    ap.add_argument("--seed", type=int, default=None,
                    help="seed of the random skeletons' seeds (default: drawn, printed)")
    args = ap.parse_args(argv)
    try:
        import skan
    except ImportError:
        raise SystemExit("skeleton_graph.py: needs skan (pip install skan)") from None

    seed = args.seed if args.seed is not None else int(np.random.SeedSequence().entropy
                                                       % 2**31)
    print(f"seed {seed}; skan {skan.__version__}")
    _skan_graph(np.eye(8, dtype=bool), True)             # numba compilation, not timed
    print("| skeleton | pixels | single pixels | ours: nodes / branches | skan: Δnodes / "
          "Δbranches / max Δlength | skan+merge: same | ours ms | skan ms | skan / ours |")
    print("|---|---|---|---|---|---|---|---|---|")
    same = 0
    total = 0
    ratios = []
    for name, skel in _skeletons(seed, args.random):
        o, raw, merged = _ours(skel), _skan_graph(skel, False), _skan_graph(skel, True)
        t_o = _best(lambda s=skel: _ours(s), args.repeat)
        t_s = _best(lambda s=skel: _skan_graph(s, False), args.repeat)
        ratios.append(t_s / t_o)
        total += 1
        same += (o[0], len(o[1])) == (merged[0], len(merged[1]))
        print(f"| {name} | {int(skel.sum())} | {_single(skel)} | {o[0]} / {len(o[1])} | "
              f"{_compare(o, raw)} | {_compare(o, merged)} | {1e3 * t_o:.1f} | {1e3 * t_s:.1f} | "
              f"{t_s / t_o:.2f} |", flush=True)
    print(f"\nskan+merge has the same node and branch counts on {same} of {total}; "
          f"time ratio skan / ours: median {np.median(ratios):.2f} "
          f"(range {min(ratios):.2f}-{max(ratios):.2f})")


if __name__ == "__main__":
    main()
