"""The photointerpretation pipeline: segment, extract features per region, match the library.

Each region's features are explained, one object at a time, by the library model of least
representation size (the rule of :func:`host.matching.mrm.recognize`: the match's size plus
the bits of a transform and of the model's name); the "no model" hypothesis (every
feature unmodelled, N S_a bits) wins when no model pays for its transform and name, and the
modelled features are removed before the next object in the region is sought.

A silhouette check follows the 1989 report's size rule: of the hypotheses within
:data:`VERIFY_BITS` of the least size, only those whose model silhouette, placed at the
match's pose, covers the region's pixels around it with an IoU of at least ``min_fit``
(:data:`MIN_FIT`) are kept, and the best fitting of them wins; when none fits, the region
holds no further object.  Without it (``min_fit=None``) a wrong model that explains more
of a region's features than the right one (a hangar's rectangle has 5 to 7 skeleton
features, an aircraft 13) wins and is a false alarm.

A model whose rendering at a region's scale has too few skeleton features for the MRM to
pay for a transform (:data:`FEW_FEATURES`: a small vehicle's bare axis) is sought by its
silhouette alone in a region the MRM explains by nothing, under stricter checks.  The same
checks keep a hypothesis that matches features but does not pay (:data:`WEAK_TRIES`: a
hangar seen along the image axes, an object merged with another) when its silhouette at
the pose of its pairs fits, and try every model's silhouette in a region where nothing
is kept.  A hypothesis's pose may not leave its rendering's scale, nor lie on an object
already found in its region (:data:`MAX_OVERLAP`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from host.errors import UserError
from host.matching.mrm import FeatureSet, Match, match
from host.photointerp.detection import Detection, Detections
from host.photointerp.fit import moment_poses, outline_misfit, overlap, refine_pose, silhouette_iou
from host.photointerp.regionfeatures import DEFAULT_EDGES, check_kind, concat, region_features
from host.photointerp.renderings import (  # noqa: F401 (the pipeline's names, kept here)
    ROTATIONS,
    SCALE_WINDOW,
    SCALES,
    _Library,
    prepare_library,
    prepared,
)
from host.photointerp.segment import segment
from host.scenes.models import Pose

#: A rendering is tried on a region whose area is at most AREA_RANGE[1] times its own
#: and whose area left unexplained (less the objects found in it) at least AREA_RANGE[0].
AREA_RANGE = (0.45, 1.3)
#: The silhouette check: of the hypotheses within VERIFY_BITS of the least size, those
#: whose silhouette at their pose fits the region with an IoU of at least MIN_FIT are
#: kept and the best fitting wins (none kept: the region holds no further object).
VERIFY_BITS = 8.0
MIN_FIT = 0.7
#: The outline check (with the silhouette check): a detection is dropped when more than
#: MAX_MISFIT of its outline lies more than MISFIT_PX off its region's edge (outside it,
#: or inside it where no other detection of the region is; :func:`outline_misfit`).
MAX_MISFIT = 0.18
#: ... and a detection whose IoU is under WEAK_FIT must have at most WEAK_FIT_MISFIT of
#: its outline off the edge: a partly hidden or merged object fits loosely but keeps its
#: seen outline on the edge; a wrong model that fits loosely has its outline across it.
WEAK_FIT = 0.8
WEAK_FIT_MISFIT = 0.1
#: A model whose rendering at a region's scale has at most FEW_FEATURES skeleton features
#: (a small vehicle's bare axis: two ends and a branch) cannot pay for a transform and its
#: name in the MRM; with the silhouette check, a region the MRM explains by nothing is
#: tried with such models by their silhouette alone (:func:`_silhouette_only`), kept when
#: the IoU is at least SILHOUETTE_ONLY_FIT and at most SILHOUETTE_ONLY_MISFIT of its
#: outline is off the region's edge (stricter than the checks after the MRM: there are
#: no matched features to back the hypothesis).
FEW_FEATURES = 3
SILHOUETTE_ONLY_FIT = 0.85
SILHOUETTE_ONLY_MISFIT = 0.06
#: ... or, when the IoU is at least JUNCTION_FIT, at most JUNCTION_MISFIT off the edge
#: of which at most JUNCTION_OUTSIDE outside the region: an outline inside the region is
#: where the object meets another merged with it that is not found (the junction), an
#: outline outside is on the ground.
JUNCTION_FIT = 0.9
JUNCTION_MISFIT = 0.09
JUNCTION_OUTSIDE = 0.02


def pose_of(m: Match, offset, pairs_xy=None, scale: float = 1.0,
            rotation: float = 0.0) -> Pose:
    """The model -> image pose of a match of a model rendering to scene features.

    ``m.transform`` maps scene pixels into the rendering's pixels, which are
    ``scale * R(rotation) model_xy + offset``; with ``pairs_xy`` (model rendering positions,
    scene positions of the matched pairs, three or more) the pose is refined by least
    squares over the pairs, dropping pairs more than 2.5 times the median residual away.

    Parameters
    ----------
    m : Match
    offset : (2,) array
    pairs_xy : (P, 2) array, (P, 2) array, optional
    scale : float
        The rendering's pixels per model unit.
    rotation : float
        The angle (radians) the model was turned by in the rendering.

    Returns
    -------
    Pose

    Examples
    --------
    >>> from host.matching.mrm import Transform
    >>> m = Match(Transform(-10.0, 0.0, 0.0, 1.0), [], 0.0)
    >>> pose_of(m, np.array([2.0, 3.0])).as_dict()
    {'x': 12.0, 'y': 3.0, 'theta': 0.0, 'scale': 1.0}
    """
    inv = m.transform.inverse()
    z = inv.z * complex(math.cos(rotation), math.sin(rotation))
    t = inv.z * complex(offset[0], offset[1]) + complex(inv.tu, inv.tv)
    pose = Pose(t.real, t.imag, math.atan2(z.imag, z.real), abs(z) * scale)
    if pairs_xy is None or len(pairs_xy[0]) < 3:
        return pose
    src = (np.asarray(pairs_xy[0], float) - np.asarray(offset, float)) / scale
    if rotation:
        c, s = math.cos(rotation), math.sin(rotation)
        src = src @ np.array([[c, -s], [s, c]])     # R(-rotation) applied to each row
    dst = np.asarray(pairs_xy[1], float)
    keep = np.ones(len(src), bool)
    for _ in range(2):
        p = similarity_lsq(src[keep], dst[keep])
        res = np.linalg.norm(p.apply(src) - dst, axis=1)
        new = res <= max(2.5 * np.median(res), 1.5)
        if new.sum() < 3 or (new == keep).all():
            break
        keep = new
    return similarity_lsq(src[keep], dst[keep])


def similarity_lsq(src, dst) -> Pose:
    """The least-squares similarity taking ``src`` to ``dst`` (two or more points).

    Parameters
    ----------
    src, dst : (P, 2) array_like

    Returns
    -------
    Pose

    Examples
    --------
    >>> p = Pose(3.0, -1.0, 0.4, 1.3)
    >>> q = similarity_lsq([[0, 0], [5, 0], [0, 4]], p.apply([[0, 0], [5, 0], [0, 4]]))
    >>> round(q.theta, 6), round(q.scale, 6)
    (0.4, 1.3)
    """
    a = np.asarray(src, float) @ [1, 1j]
    b = np.asarray(dst, float) @ [1, 1j]
    am, bm = a.mean(), b.mean()
    da, db = a - am, b - bm
    z = np.vdot(da, db) / max(np.vdot(da, da).real, 1e-12)
    t = bm - z * am
    return Pose(float(t.real), float(t.imag), float(math.atan2(z.imag, z.real)), float(abs(z)))


def _cap(fs: FeatureSet, n: int) -> FeatureSet:
    """At most ``n`` features: the longest branches/segments and the highest-degree nodes."""
    if len(fs) <= n:
        return fs
    att = fs.attributes
    score = np.where(np.isnan(att[:, -2]), att[:, 0] * 10.0, att[:, -2])
    keep = np.sort(np.argsort(-np.nan_to_num(score), kind="stable")[:n])
    return fs.subset(keep)


def _explain_region(lib: _Library, fs: FeatureSet, area: float, opts: dict):
    """Successive ((model, scale, rotation), Match, data indices, bits, no-model bits,
    fit, pose or None) explaining a region's features."""
    lo, hi = opts["scale"]
    scales = [key for key in lib.features if lo / SCALE_WINDOW <= key[1] <= hi * SCALE_WINDOW]
    name_bits = math.log2(len(lib.models)) if len(lib.models) > 1 else 0.0
    left = np.arange(len(fs))
    out: list[tuple] = []
    # after each object the area left for the next is the region's less what was
    # explained: a small object merged with a large one is tried once the large is found
    area_left = area
    opts = dict(opts, placed=[])
    while len(out) < opts["max_instances"] and len(left) >= 3:
        keys = [(n, g, r) for (n, g, r) in scales
                if AREA_RANGE[0] * area_left <= lib.areas[n] * g * g <= AREA_RANGE[1] * area]
        if not keys:
            break
        sub = fs.subset(left)
        no_model = len(sub) * opts["s_a"]
        cands, weak = [], []
        for key in keys:
            try:
                m = match(lib.features[key], sub, s_a=opts["s_a"], method=opts["method"],
                          scale=(1.0 / SCALE_WINDOW, SCALE_WINDOW), **_method_options(opts))
            except UserError:       # no two-on-two transform within the scale bounds
                continue
            size = m.bits + opts["transform_bits"] + name_bits
            if size < no_model and m.n_matched >= 3:
                cands.append((key, m, size))
            elif m.n_matched >= 2:
                weak.append((key, m, size))
        strict = False
        chosen = _choose(lib, sub, cands, opts) if cands else None
        if chosen is None and opts["min_fit"] is not None and weak:
            chosen = _choose_weak(lib, sub, weak, opts)
            strict = True
        if chosen is None:
            break
        key, m, size, fit, pose = chosen
        out.append((key, m, left.copy(), size, no_model, fit, pose, strict))
        if pose is not None:
            opts["placed"].append((lib.models[key[0]], pose))
        area_left = max(0.0, area_left - lib.areas[key[0]] * key[1] ** 2)
        used = {d for _, d in m.pairs}
        left = np.array([x for q, x in enumerate(left) if q not in used], dtype=int)
    if not out and opts["min_fit"] is not None:
        alone = _silhouette_only(lib, area, opts)
        if alone is not None:
            out.append((alone[0], None, left, math.nan, len(fs) * opts["s_a"], *alone[1:],
                        True))
    return out


#: Hypotheses that match two or more features but do not pay for their transform and
#: name (a hangar's 5 skeleton features, a region merged with another object) are tried
#: by their silhouette when nothing pays: the WEAK_TRIES least sizes of each model, kept
#: under the checks of a silhouette-only detection (:func:`_choose_weak`).
WEAK_TRIES = 3


#: A hypothesis whose silhouette lies more than MAX_OVERLAP on the silhouettes of the
#: objects already found in its region is not another object (the same one again).
MAX_OVERLAP = 0.75


def _free(lib: _Library, key: tuple, pose: Pose, opts: dict) -> bool:
    """Whether a hypothesis's pose keeps the scale of its rendering (within twice
    :data:`SCALE_WINDOW`: fitting a pose to the region's edge may not stretch it) and its
    silhouette overlaps the region's objects found so far by at most
    :data:`MAX_OVERLAP`."""
    if abs(math.log(pose.scale / key[1])) > 2 * math.log(SCALE_WINDOW):
        return False
    placed = opts.get("placed", ())
    return not placed or overlap(lib.models[key[0]], pose, placed,
                                 opts["region"]) <= MAX_OVERLAP


def _choose_weak(lib: _Library, sub: FeatureSet, weak: list, opts: dict):
    """Of the hypotheses that match two or more features but do not pay for their
    transform and name, the best fitting of each model's :data:`WEAK_TRIES` least sizes
    (as :func:`_choose` returns it), when its IoU is at least
    :data:`SILHOUETTE_ONLY_FIT` (None otherwise); the outline check of a silhouette-only
    detection follows in :func:`_region_detections`."""
    weak.sort(key=lambda c: c[2])
    per_model: dict = {}
    for c in weak:
        per_model.setdefault(c[0][0], []).append(c)
    tries = [c for cs in per_model.values() for c in cs[:WEAK_TRIES]]
    return _best_fitting(lib, sub, tries, SILHOUETTE_ONLY_FIT, opts)


def _silhouette_only(lib: _Library, area: float, opts: dict, every: bool = False):
    """((model, scale, 0), fit, pose) of the best fitting model of those with at most
    :data:`FEW_FEATURES` features at the scale of the region's area (``every``: of all
    models), placed by the region's moments (:func:`moment_poses`) and fitted to its edge
    (:func:`refine_pose`); None when the best has an IoU under
    :data:`SILHOUETTE_ONLY_FIT` or more than :data:`SILHOUETTE_ONLY_MISFIT` of its
    outline off the region's edge."""
    lo, hi = opts["scale"]
    best = None
    for name, model in lib.models.items():
        s = math.sqrt(area / lib.areas[name])
        g = min(SCALES, key=lambda x: abs(math.log(x / s)))
        if not lo <= s <= hi or (not every and len(lib.features.get((name, g, 0.0), ()))
                                  > FEW_FEATURES):
            continue
        for start in moment_poses(model, opts["region"]):
            pose = refine_pose(model, start, opts["region"], image_shape=opts["image_shape"])
            fit = silhouette_iou(model, pose, opts["region"], opts["image_shape"])
            if (best is None or fit > best[1]) and _free(lib, (name, g, 0.0), pose, opts):
                best = ((name, g, 0.0), fit, pose)
    if best is None or best[1] < SILHOUETTE_ONLY_FIT:
        return None
    outside, inside = outline_misfit([lib.models[best[0][0]]], [best[2]], opts["region"],
                                     opts["image_shape"], split=True)[0]
    return best if _few_ok(best[1], outside, outside + inside) else None


def _choose(lib: _Library, sub: FeatureSet, cands: list, opts: dict):
    """The hypothesis of least size; with ``min_fit``, of those within :data:`VERIFY_BITS`
    of the least whose silhouette at its (refined) pose fits the region with an IoU of at
    least ``min_fit``, the best fitting (None when none fits).  Returns the candidate
    with its fit and its pose (None: the pose of its pairs)."""
    cands.sort(key=lambda c: c[2])
    if opts["min_fit"] is None:
        return (*cands[0], math.nan, None)
    near = [c for c in cands if c[2] <= cands[0][2] + VERIFY_BITS]
    return _best_fitting(lib, sub, near, opts["min_fit"], opts)


def _best_fitting(lib: _Library, sub: FeatureSet, cands: list, least_fit: float,
                  opts: dict):
    """Of ``cands``, the one whose silhouette at its (refined) pose fits the region best,
    with an IoU of at least ``least_fit`` and a pose :func:`_free` admits (the first of
    equal fits), with its fit and pose; None when none does."""
    fits = [_silhouette_fit(lib, sub, c, opts["region"], opts["refine"], opts["image_shape"],
                            opts.get("placed", ())) for c in cands]
    ok = [(f[0], -k) for k, f in enumerate(fits) if f[0] >= least_fit
          and _free(lib, cands[k][0], f[1], opts)]
    if not ok:
        return None
    _, k = max(ok)
    return (*cands[-k], *fits[-k])


def _silhouette_fit(lib: _Library, sub: FeatureSet, cand: tuple, region, refine: bool,
                    image_shape, placed=()) -> tuple[float, Pose]:
    """(IoU, pose) of a hypothesis: the pose of its pairs or, with ``refine``, that pose
    fitted to the region's outline (:func:`refine_pose`) when the fit is better (the
    silhouette's part outside the image and the silhouettes of the objects ``placed`` in
    the region before it not counted)."""
    key, m, _ = cand
    name, g, r = key
    mxy = lib.features[key].xy[[i for i, _ in m.pairs]]
    sxy = sub.xy[[d for _, d in m.pairs]]
    pose = pose_of(m, lib.offsets[key], (mxy, sxy), scale=g, rotation=r)
    model = lib.models[name]
    fit = silhouette_iou(model, pose, region, image_shape, placed)
    if refine:
        better = refine_pose(model, pose, region, image_shape=image_shape)
        fit2 = silhouette_iou(model, better, region, image_shape, placed)
        if fit2 > fit:
            return fit2, better
    return fit, pose


def _method_options(opts: dict) -> dict:
    """The options of ``match`` that only its ``method`` takes."""
    if opts["method"] == "approximate":
        return {"prescreen": opts["prescreen"]}
    if opts["method"] == "global":
        return {"seed": opts["seed"]}
    return {}


def detect(image, library="default", *, features: str = "skeleton", s_a: float = 5.5,
           transform_bits: float = 12.0, scale=(0.55, 1.75), max_instances: int = 3,
           max_features: int = 60, min_area: int = 40, level: float | None = None,
           method: str = "approximate", prescreen: int = 40, seed: int = 0,
           min_fit: float | None = MIN_FIT, refine: bool = True,
           max_misfit: float | None = MAX_MISFIT, edges: str = DEFAULT_EDGES) -> Detections:
    """Find the library's objects in a grey-level aerial image.

    Steps: contrast enhancement, a threshold, the opening and the skeleton on the array
    (:func:`host.photointerp.segment.segment`), per region skeleton graph and/or edge
    features (:func:`host.photointerp.regionfeatures.region_features`), minimum
    representation matching of every model rendering, one object at a time (see the
    module docstring), the silhouette and outline checks (:mod:`host.photointerp.fit`).

    Parameters
    ----------
    image : (H, W) array_like
        Grey-level scene, objects brighter than the ground.
    library : str, os.PathLike or mapping
        ``"default"``, a folder of model files, a mapping of names to models, polygons or
        binary silhouettes, or the result of :func:`prepare_library`.
    features : {"skeleton", "edges", "both"}
    s_a : float
        S_a, bits of an unmodelled feature.
    transform_bits : float
        Bits to state a transform; a detection must save more than this plus the model's
        name.  Smaller than ``recognize``'s 24: the scale is known to within
        ``SCALE_WINDOW`` from the rendering that matched.
    scale : (low, high)
        Range of object scales searched.
    max_instances, max_features, min_area : int
        Objects sought and features kept per region; the smallest region (pixels).
    level : float, optional
        Threshold on the enhanced image (default: automatic).
    method : {"exact", "approximate", "global"}
        The MRM search (``host.matching.mrm.match``; ``prescreen`` for approximate).
    prescreen, seed : int
        Seed of the edge extractor's Hough transform and of the global search.
    min_fit : float or None
        Least IoU of a detection's silhouette with its region (:data:`MIN_FIT`); None
        takes the least size alone, without the check.
    refine : bool
        With the check, fit poses to the region's edge (:func:`refine_pose`).
    max_misfit : float or None
        With the check, the largest fraction of a detection's outline off its region's
        edge (:func:`outline_misfit`, :data:`MAX_MISFIT`); None: no outline check.
    edges : {"popeye", "hough"}
        Edge extractor for "edges" and "both" (:data:`~.regionfeatures.EDGE_METHODS`).

    Returns
    -------
    Detections
        A list of :class:`Detection`; ``.stats`` has ``cycles`` (array compute cycles),
        ``regions``, ``features``, ``segment_s``, ``features_s``, ``match_s``, ``total_s``.
        Raises UserError for a bad image, library or option.

    Examples
    --------
    >>> from host.scenes import generate
    >>> img, truth = generate(5, size=(160, 160), objects=1, clutter=0, difficulty="easy")
    >>> [d.model for d in detect(img)] == [o.model for o in truth.objects]
    True
    """
    t0 = time.perf_counter()
    _check_options(features, scale, method, min_fit, max_misfit)
    lib, t1 = prepared(library, features, edges), time.perf_counter()
    seg, t2 = segment(image, level=level, min_area=min_area), time.perf_counter()
    region_sets = _region_sets(seg, features, seed, max_features, edges)
    scene, t3 = concat(region_sets, None), time.perf_counter()
    found = _match_regions(lib, seg, region_sets, dict(
        scale=scale, max_instances=max_instances, transform_bits=transform_bits, s_a=s_a,
        method=method, prescreen=prescreen, seed=seed, min_fit=min_fit, refine=refine,
        max_misfit=max_misfit))
    t4 = time.perf_counter()
    found.scene_features = scene
    found.stats = dict(seg.stats, regions=len(seg.regions), features=len(scene),
                       level=seg.level, library_s=t1 - t0, segment_s=t2 - t1,
                       features_s=t3 - t2, match_s=t4 - t3, total_s=t4 - t0)
    return found


def _check_options(features: str, scale, method: str, min_fit, max_misfit) -> None:
    """UserError for a bad feature kind, scale range, matching method, least fit or most
    misfit of :func:`detect`."""
    check_kind(features)
    if max_misfit is not None and not 0.0 <= max_misfit <= 1.0:
        raise UserError(f"max_misfit must be None or 0..1 (a fraction), got {max_misfit!r}")
    if min_fit is not None and not 0.0 <= min_fit <= 1.0:
        raise UserError(f"min_fit must be None or 0..1 (an IoU), got {min_fit!r}")
    if not (0 < scale[0] < scale[1]):
        raise UserError(f"scale range {scale!r} must satisfy 0 < low < high")
    if method not in ("exact", "approximate", "global"):
        raise UserError(f"method must be 'exact', 'approximate' or 'global', got {method!r}")


def _region_sets(seg, features: str, seed: int, max_features: int, edges: str) -> list:
    """The features of every region of the segmentation, at most ``max_features`` each."""
    return [_cap(region_features(seg, k, features, seed=seed, edges=edges), max_features)
            for k in range(1, len(seg.regions) + 1)]


def _match_regions(lib, seg, region_sets: list, opts: dict) -> Detections:
    """Match the library against every region with at least 3 features, in region order."""
    starts = np.cumsum([0] + [len(f) for f in region_sets])
    found = Detections()
    for k, fs in enumerate(region_sets, start=1):
        area = float((seg.labels[seg.regions[k - 1]] == k).sum())
        if len(fs) >= 3 or opts["min_fit"] is not None:
            box = seg.regions[k - 1]
            region = (seg.labels[box] == k, (box[0].start, box[1].start))
            found.extend(_region_detections(
                lib, fs, area, dict(opts, region=region, image_shape=seg.labels.shape), k,
                int(starts[k - 1])))
    return found


def _region_detections(lib, fs, area: float, opts: dict, k: int, start: int
                       ) -> list[Detection]:
    """The objects found in region ``k`` (features ``fs``, the scene's from ``start``)."""
    out, few = [], []
    for key, m, left, bits, nobits, fit, pose, strict in _explain_region(lib, fs, area, opts):
        name, g, r = key
        few.append(strict or len(lib.features.get(key, ())) <= FEW_FEATURES)
        pairs = [] if m is None else [(i, int(left[d])) for i, d in m.pairs]
        if pose is None:
            mxy = lib.features[key].xy[[i for i, _ in pairs]]
            sxy = fs.xy[[d for _, d in pairs]]
            pose = pose_of(m, lib.offsets[key], (mxy, sxy), scale=g, rotation=r)
        out.append(Detection(name, pose, float(bits), [(i, int(start + d)) for i, d in pairs],
                             float(nobits), k, fit))
    while out and opts["min_fit"] is not None and opts["max_misfit"] is not None:
        # an outline inside the region is excused only by a detection that is kept:
        # once one is refused, the others are checked again without it
        misfit = outline_misfit([lib.models[d.model] for d in out], [d.pose for d in out],
                                opts["region"], opts["image_shape"], split=True)
        for d, (outside, inside) in zip(out, misfit):
            d.misfit, d.misfit_outside = outside + inside, outside
        ok = [outline_ok(d, opts["max_misfit"], f) for d, f in zip(out, few)]
        if all(ok):
            break
        out = [d for d, keep in zip(out, ok) if keep]
        few = [f for f, keep in zip(few, ok) if keep]
    if not out and opts["min_fit"] is not None and opts["max_misfit"] is not None:
        # nothing kept: the region may still be one object the features did not find
        alone = _silhouette_only(lib, area, opts, every=True)
        if alone is not None:
            (name, _g, _r), fit, pose = alone
            d = Detection(name, pose, math.nan, [], len(fs) * opts["s_a"], k, fit)
            outside, inside = outline_misfit([lib.models[name]], [pose], opts["region"],
                                             opts["image_shape"], split=True)[0]
            d.misfit, d.misfit_outside = outside + inside, outside
            out.append(d)
    return out


def outline_ok(d: Detection, max_misfit: float, few: bool = False) -> bool:
    """The outline check of a detection with its ``fit`` and ``misfit``: at most
    ``max_misfit`` of the outline off the region's edge, and at most
    :data:`WEAK_FIT_MISFIT` when the IoU is under :data:`WEAK_FIT`; with ``few`` (a
    rendering of at most :data:`FEW_FEATURES` features, or none: the silhouette is the
    evidence), the checks of :func:`_few_ok` (``misfit_outside``: the part outside the
    region).

    Examples
    --------
    >>> d = Detection("light", Pose(0.0, 0.0, 0.0, 1.0), 1.0, [], fit=0.9, misfit=0.15)
    >>> outline_ok(d, 0.18), outline_ok(Detection(**{**d.__dict__, "fit": 0.75}), 0.18)
    (True, False)
    >>> outline_ok(d, 0.18, few=True)
    False
    """
    if few and not _few_ok(d.fit, d.misfit_outside, d.misfit):
        return False
    return d.misfit <= max_misfit and (d.fit >= WEAK_FIT or d.misfit <= min(WEAK_FIT_MISFIT,
                                                                          max_misfit))


def _few_ok(fit: float, outside: float, misfit: float) -> bool:
    """The silhouette and outline checks of a detection its features do not back: an
    IoU of at least :data:`SILHOUETTE_ONLY_FIT` and at most
    :data:`SILHOUETTE_ONLY_MISFIT` of the outline off the edge, or an IoU of at least
    :data:`JUNCTION_FIT` and at most :data:`JUNCTION_MISFIT` off it, of which at most
    :data:`JUNCTION_OUTSIDE` outside the region (NaN ``outside``: the whole misfit).

    Examples
    --------
    >>> _few_ok(0.9, 0.0, 0.05), _few_ok(0.93, 0.0, 0.08), _few_ok(0.93, 0.05, 0.08)
    (True, True, False)
    """
    if fit < SILHOUETTE_ONLY_FIT:
        return False
    if misfit <= SILHOUETTE_ONLY_MISFIT:
        return True
    outside = misfit if math.isnan(outside) else outside
    return fit >= JUNCTION_FIT and misfit <= JUNCTION_MISFIT and outside <= JUNCTION_OUTSIDE
