"""Rasterising polygons, and generating grey-level aerial scenes with their ground truth."""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from host.errors import UserError
from host.scenes.models import Model, Pose, load_library
from host.scenes.truth import DIFFICULTIES, Truth, TruthObject

_SS = 4          # supersampling factor of the rasteriser


def _inside_samples(poly: np.ndarray, xs0: float, ys: np.ndarray, n_x: int,
                    ss: int) -> np.ndarray:
    """(len(ys), n_x) bool: which sample centres (xs0 + k / ss, ys[r]) lie inside ``poly``
    (even-odd rule; a centre on a left or lower edge is inside, on a right or upper edge
    outside, so polygons sharing an edge never both take a sample)."""
    p, q = poly, np.roll(poly, -1, axis=0)
    ya, yb = p[:, 1][None, :], q[:, 1][None, :]
    y = ys[:, None]
    cross = ((ya <= y) & (y < yb)) | ((yb <= y) & (y < ya))       # half-open in y
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = p[:, 0] + (y - ya) * (q[:, 0] - p[:, 0]) / (yb - ya)
    xi = np.sort(np.where(cross, xi, np.inf), axis=1)
    if xi.shape[1] % 2:
        xi = np.hstack([xi, np.full((len(ys), 1), np.inf)])
    left, right = xi[:, 0::2], xi[:, 1::2]
    ok = np.isfinite(right)
    # samples with left <= x < right: indices ceil((left - xs0) ss) .. ceil((right - xs0) ss)
    k_lo = np.clip(np.ceil((left - xs0) * ss), 0, n_x)
    k_hi = np.clip(np.ceil((right - xs0) * ss), 0, n_x)
    rows = np.broadcast_to(np.arange(len(ys))[:, None], left.shape)
    diff = np.zeros((len(ys), n_x + 1), np.int32)
    np.add.at(diff, (rows[ok], k_lo[ok].astype(int)), 1)
    np.add.at(diff, (rows[ok], k_hi[ok].astype(int)), -1)
    return np.cumsum(diff[:, :n_x], axis=1) > 0


def fill_polygons(shape, polygons, *, supersample: int = _SS) -> np.ndarray:
    """Coverage (0..1) of each pixel by the union of ``polygons`` (pixel centres at integers).

    Each pixel is sampled at ``supersample`` x ``supersample`` sub-pixel centres, and a
    sample is inside when its centre is inside a polygon (even-odd rule; a centre exactly
    on a left or lower edge counts as inside, on a right or upper edge as outside).  So
    the summed coverage is the polygon's area up to the samples near the boundary: it
    differs from the area by less than ``(sqrt(2) P ss + 3 K) / ss^2`` for a polygon of
    perimeter P and K edges, and with ``supersample=1`` a pixel is inside exactly when
    its centre is.

    Parameters
    ----------
    shape : (rows, columns)
    polygons : sequence of (K, 2) arrays of (x, y) image coordinates
    supersample : int
        Sub-samples per pixel side (>= 1).

    Returns
    -------
    numpy.ndarray of float32, shape ``shape``

    Raises
    ------
    UserError
        ``supersample`` not a whole number >= 1.

    Examples
    --------
    Columns 1-3 lie wholly inside x in [0.5, 3.5], rows 0-3 inside y in [-0.5, 4]:

    >>> cov = fill_polygons((4, 6), [np.array([[0.5, -0.5], [3.5, -0.5], [3.5, 4], [0.5, 4]])])
    >>> cov.sum(axis=0).round(2).tolist()
    [0.0, 4.0, 4.0, 4.0, 0.0, 0.0]
    >>> float(fill_polygons((10, 10), [np.array([[1, 1], [7, 1], [1, 5]])]).sum())  # 6 x 4 / 2
    12.0
    """
    if not (isinstance(supersample, (int, np.integer)) and supersample >= 1):
        raise UserError(f"supersample must be a whole number >= 1, got {supersample!r}")
    h, w = int(shape[0]), int(shape[1])
    ss = int(supersample)
    out = np.zeros((h, w), np.float32)
    polys = [np.asarray(p, float).reshape(-1, 2) for p in polygons]
    polys = [p for p in polys if len(p) >= 3]
    if not polys:
        return out
    allp = np.vstack(polys)
    x0, y0 = (int(max(0, np.floor(v) - 1)) for v in allp.min(axis=0))
    x1 = int(min(w, np.ceil(allp[:, 0].max()) + 2))
    y1 = int(min(h, np.ceil(allp[:, 1].max()) + 2))
    if x1 <= x0 or y1 <= y0:
        return out
    n_x = (x1 - x0) * ss
    # sub-pixel centres: pixel c spans [c - 0.5, c + 0.5]
    xs0 = x0 - 0.5 + 0.5 / ss
    ys = y0 - 0.5 + (np.arange((y1 - y0) * ss) + 0.5) / ss
    inside = np.zeros((len(ys), n_x), bool)
    for p in polys:
        inside |= _inside_samples(p, xs0, ys, n_x, ss)
    out[y0:y1, x0:x1] = inside.reshape(y1 - y0, ss, x1 - x0, ss).mean(axis=(1, 3),
                                                                       dtype=np.float32)
    return out


def model_coverage(model: Model, pose: Pose, shape) -> np.ndarray:
    """Coverage of the image by ``model`` placed at ``pose``.

    Parameters
    ----------
    model : Model
    pose : Pose
    shape : (rows, columns)

    Returns
    -------
    numpy.ndarray of float32

    Examples
    --------
    >>> m = Model("sq", {"a": [[-2, -2], [2, -2], [2, 2], [-2, 2]]})
    >>> float(model_coverage(m, Pose(5.0, 5.0, 0.0, 1.0), (10, 10)).sum())
    16.0
    """
    return fill_polygons(shape, [pose.apply(p) for p in model.parts.values()])


def _ground(rng, shape) -> tuple[np.ndarray, float]:
    h, w = shape
    base = rng.uniform(90, 135)
    tex = ndimage.gaussian_filter(rng.normal(0, 1, shape), rng.uniform(2, 8))
    tex *= rng.uniform(4, 9) / max(tex.std(), 1e-9)
    yy, xx = np.mgrid[0:h, 0:w]
    a = rng.uniform(0, 2 * np.pi)
    grad = (np.cos(a) * xx + np.sin(a) * yy) / max(h, w) * rng.uniform(-15, 15)
    return base + tex + grad, base


def _band(shape, centre, angle, half_width) -> np.ndarray:
    """Signed distance (pixels) of every pixel across a straight band's axis."""
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    return -(xx - centre[0]) * math.sin(angle) + (yy - centre[1]) * math.cos(angle)


def _along(shape, centre, angle) -> np.ndarray:
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    return (xx - centre[0]) * math.cos(angle) + (yy - centre[1]) * math.sin(angle)


def _paved(rng, img, base) -> None:
    """A runway (dashed centreline, edge lines) and a taxiway (centreline), in place."""
    shape = img.shape
    h, w = shape
    if rng.random() < 0.8:
        c = (rng.uniform(0.2, 0.8) * w, rng.uniform(0.2, 0.8) * h)
        ang, hw = rng.uniform(0, np.pi), rng.uniform(30, 48)
        d, s = _band(shape, c, ang, hw), _along(shape, c, ang)
        on = np.abs(d) < hw
        img[on] -= rng.uniform(28, 45)
        line = rng.uniform(22, 35)
        img[(np.abs(d) < 1.0) & ((s % 40) < 24)] += line
        img[on & (np.abs(np.abs(d) - (hw - 4)) < 1.0)] += line
    if rng.random() < 0.7:
        c = (rng.uniform(0.1, 0.9) * w, rng.uniform(0.1, 0.9) * h)
        ang, hw = rng.uniform(0, np.pi), rng.uniform(12, 18)
        d = _band(shape, c, ang, hw)
        img[np.abs(d) < hw] -= rng.uniform(18, 32)
        img[np.abs(d) < 0.9] += rng.uniform(20, 32)


def _clutter(rng, shape, n) -> list[tuple[np.ndarray, float]]:
    """Buildings and blobs that are not library models: (coverage, grey level) each."""
    out = []
    h, w = shape
    for _ in range(n):
        cx, cy = rng.uniform(0, w), rng.uniform(0, h)
        kind = rng.integers(0, 3)
        a = rng.uniform(0, np.pi)
        if kind == 0:                                   # a rectangular building
            lx, ly = rng.uniform(8, 40), rng.uniform(8, 30)
            poly = np.array([[-lx, -ly], [lx, -ly], [lx, ly], [-lx, ly]]) / 2
        elif kind == 1:                                 # an L-shaped building
            lx, ly = rng.uniform(16, 40), rng.uniform(16, 40)
            t = rng.uniform(6, 12)
            poly = np.array([[0, 0], [lx, 0], [lx, t], [t, t], [t, ly], [0, ly]]) - [lx / 3,
                                                                                   ly / 3]
        else:                                           # an irregular blob
            k = rng.integers(5, 9)
            t = np.sort(rng.uniform(0, 2 * np.pi, k))
            r = rng.uniform(5, 16, k)
            poly = np.column_stack([r * np.cos(t), r * np.sin(t)])
        c, s = math.cos(a), math.sin(a)
        poly = poly @ np.array([[c, s], [-s, c]]) + [cx, cy]
        level = rng.uniform(175, 225) if rng.random() < 0.5 else rng.uniform(40, 80)
        out.append((fill_polygons(shape, [poly]), level))
    return out


def _distractor(rng, model: Model) -> Model:
    """A look-alike that is not in the library: a model stretched along one axis."""
    fx, fy = (rng.uniform(1.3, 1.45), 1.0) if rng.random() < 0.5 else \
        (1.0, rng.uniform(0.62, 0.72))
    parts = {k: v * [fx, fy] for k, v in model.parts.items()}
    return Model(f"distractor:{model.name}", parts, category="distractor")


LOOKALIKE_PAIRS = (("airliner", "airliner-stretch"), ("fighter", "fighter-delta"),
                   ("bomber", "airliner"), ("transport", "light"))


def _pose_for(rng, model: Model, shape, scale, occupied, mode: str):
    """A pose for ``model``: ``free`` (no overlap, inside), ``border`` (partly outside) or
    ``overlap`` (covers part of an earlier object); None after 200 tries."""
    h, w = shape
    r = model.radius()
    s_hi = min(scale[1], 0.3 * min(h, w) / r)
    s_lo = min(scale[0], s_hi)
    area = model.area()
    for _ in range(200):
        s = float(rng.uniform(s_lo, s_hi))
        th = float(rng.uniform(-np.pi, np.pi))
        if mode == "border":
            side = rng.integers(0, 4)
            off = rng.uniform(0.15, 0.45) * r * s
            x = off if side == 0 else w - 1 - off if side == 1 else rng.uniform(0, w)
            y = off if side == 2 else h - 1 - off if side == 3 else rng.uniform(0, h)
            if side < 2:
                y = rng.uniform(r * s, h - r * s)
            else:
                x = rng.uniform(r * s, w - r * s)
        else:
            x, y = rng.uniform(r * s * 0.8, w - r * s * 0.8), rng.uniform(r * s * 0.8,
                                                                      h - r * s * 0.8)
        pose = Pose(float(x), float(y), th, s)
        cov = model_coverage(model, pose, shape) >= 0.5
        inside = cov.sum() / (area * s * s)
        hit = (cov & occupied).sum() / max(cov.sum(), 1)
        if mode == "free" and hit == 0 and inside > 0.97:
            return pose, cov
        if mode == "border" and hit == 0 and 0.45 < inside < 0.85:
            return pose, cov
        if mode == "overlap" and 0.06 < hit < 0.3 and inside > 0.97:
            return pose, cov
    return None


def _plan(rng, lib: dict, difficulty: str, n_objects, n_clutter):
    """Which models to place and how: a list of (model, mode, is_distractor)."""
    names = list(lib)
    n = int(rng.integers(1, 5)) if n_objects is None else int(n_objects)
    if difficulty == "empty":
        n = 0
    plan = [(lib[names[int(rng.integers(len(names)))]], "free", False) for _ in range(n)]
    if difficulty == "occlusion" and n:
        plan[0] = (plan[0][0], "border", False)
        if n == 1:
            plan.append((lib[names[int(rng.integers(len(names)))]], "free", False))
        plan[-1] = (plan[-1][0], "overlap", False)
    if difficulty == "look-alikes":
        pairs = [p for p in LOOKALIKE_PAIRS if p[0] in lib and p[1] in lib]
        if pairs:
            a, b = pairs[int(rng.integers(len(pairs)))]
            plan = [(lib[a], "free", False), (lib[b], "free", False), *plan[:max(0, n - 2)]]
        for _ in range(int(rng.integers(1, 3))):
            m = lib[names[int(rng.integers(len(names)))]]
            plan.append((_distractor(rng, m), "free", True))
    if difficulty == "empty" and rng.random() < 0.5:
        m = lib[names[int(rng.integers(len(names)))]]
        plan.append((_distractor(rng, m), "free", True))
    if n_clutter is None:
        n_clutter = int(rng.integers(10, 19)) if difficulty == "clutter" else \
            int(rng.integers(0, 4))
    return plan, int(n_clutter)


def _draw_objects(rng, img, placed, shape):
    """Shadows (one direction for the scene), then the objects, part by part."""
    ang = rng.uniform(0, 2 * np.pi)
    dark = rng.uniform(0.45, 0.65)
    for model, pose, _ in placed:
        d = rng.uniform(3, 6) * pose.scale
        sp = Pose(pose.x + d * math.cos(ang), pose.y + d * math.sin(ang), pose.theta,
                  pose.scale)
        cov = model_coverage(model, sp, shape)
        img *= 1 - (1 - dark) * cov
    tops = []
    for model, pose, _ in placed:
        level = rng.uniform(200, 245)
        for poly in model.parts.values():
            cov = fill_polygons(shape, [pose.apply(poly)])
            shade = level + rng.uniform(-8, 8)
            img[:] = img * (1 - cov) + shade * cov
        tops.append(model_coverage(model, pose, shape) >= 0.5)
    return tops


def generate(seed: int, *, size=(512, 512), objects: int | None = None,
             clutter: int | None = None, difficulty: str | None = None, library="default",
             scale=(0.6, 1.6), noise: float | None = None, blur: float | None = None):
    """A grey-level aerial scene with library objects, and its ground truth.

    Ground texture and an illumination gradient, a runway (dashed centreline, edge lines)
    and a taxiway, buildings and blobs as clutter, objects at any rotation and a scale in
    ``scale`` with shadows on one side, partial occlusion (by a later object, by the image
    border), look-alike distractors (models stretched along one axis, not in the library),
    contrast and brightness variation, blur and sensor noise.

    Parameters
    ----------
    seed : int
        Everything is drawn from ``numpy.random.default_rng(seed)``.
    size : (rows, columns)
    objects : int, optional
        Library objects to place (default 1-4; 0 in ``empty`` scenes).
    clutter : int, optional
        Clutter items (default 0-3, 10-18 in ``clutter`` scenes).
    difficulty : str, optional
        One of :data:`host.scenes.truth.DIFFICULTIES`; default drawn from the seed.
    library : str, folder or mapping
        See :func:`host.scenes.load_library`.
    scale : (low, high)
        Object scale range (capped so an object fits in a third of the image).
    noise, blur : float, optional
        Gaussian noise and blur sigmas (default drawn; larger in ``noise`` scenes).

    Returns
    -------
    image : (rows, columns) uint8 array
    truth : Truth
        ``truth.objects`` (``(model, pose)`` records with visibility), ``truth.distractors``,
        ``truth.difficulty``.

    Raises
    ------
    UserError
        Bad size, difficulty or scale.

    Examples
    --------
    >>> img, truth = generate(3, size=(128, 128), objects=1, difficulty="easy")
    >>> img.shape, img.dtype.name, len(truth.objects)
    ((128, 128), 'uint8', 1)
    """
    shape = _scene_shape(size, difficulty, scale, objects)
    lib = load_library(library)
    rng = np.random.default_rng(seed)
    if difficulty is None:
        difficulty = DIFFICULTIES[int(rng.choice(len(DIFFICULTIES),
                                                 p=[0.2, 0.2, 0.15, 0.15, 0.15, 0.15]))]
    img, _ = _ground(rng, shape)
    _paved(rng, img, 0.0)
    plan, n_clutter = _plan(rng, lib, difficulty, objects, clutter)
    placed, occupied = _place(rng, plan, shape, scale)
    for cov, level in _clutter(rng, shape, n_clutter):
        keep = cov * ~ndimage.binary_dilation(occupied, iterations=4)
        img[:] = img * (1 - keep) + level * keep
    tops = _draw_objects(rng, img, placed, shape)
    image = _camera(rng, img, difficulty == "noise", noise, blur)
    return image, _truth(seed, shape, difficulty, placed, tops, library)


def _scene_shape(size, difficulty, scale, objects) -> tuple[int, int]:
    """The scene's (rows, columns) after checking the arguments; UserError if one is bad."""
    try:
        shape = (int(size[0]), int(size[1]))
    except (TypeError, ValueError, IndexError):
        raise UserError(f"scene size must be (rows, columns), got {size!r}") from None
    if min(shape) < 32 or max(shape) > 4096:
        raise UserError(f"scene size {shape} must be between 32 and 4096 pixels a side")
    if difficulty is not None and difficulty not in DIFFICULTIES:
        raise UserError(f"difficulty {difficulty!r} is not one of {', '.join(DIFFICULTIES)}")
    if not (0 < scale[0] <= scale[1]):
        raise UserError(f"scale range {scale!r} must satisfy 0 < low <= high")
    if objects is not None and objects < 0:
        raise UserError(f"objects must be >= 0, got {objects}")
    return shape


def _place(rng, plan, shape, scale) -> tuple[list, np.ndarray]:
    """Pose every planned object that fits: the placed (model, pose, distractor) records
    and the pixels they occupy."""
    placed, occupied = [], np.zeros(shape, bool)
    for model, mode, dis in plan:
        got = _pose_for(rng, model, shape, scale, ndimage.binary_dilation(occupied,
                                                                          iterations=6),
                        mode if mode != "overlap" else "overlap")
        if got is None and mode != "free":
            got = _pose_for(rng, model, shape, scale, occupied, "free")
        if got is None:
            continue
        placed.append((model, got[0], dis))
        occupied |= got[1]
    return placed, occupied


def _camera(rng, img, hard: bool, noise, blur) -> np.ndarray:
    """The sensor: contrast and brightness, blur and noise, rounded to uint8."""
    gain, offset = rng.uniform(0.7, 1.15), rng.uniform(-20, 15)
    img = (img - 128) * gain + 128 + offset
    b = blur if blur is not None else rng.uniform(1.0, 1.8) if hard else rng.uniform(0.4, 1.0)
    n = noise if noise is not None else rng.uniform(9, 15) if hard else rng.uniform(2, 5)
    if b > 0:
        img = ndimage.gaussian_filter(img, b)
    img = img + rng.normal(0, n, img.shape)
    return np.clip(np.round(img), 0, 255).astype(np.uint8)


def _truth(seed, shape, difficulty, placed, tops, library) -> Truth:
    objs: list[TruthObject] = []
    dis: list[TruthObject] = []
    for k, (model, pose, is_dis) in enumerate(placed):
        later = np.zeros(shape, bool)
        for t in tops[k + 1:]:
            later |= t
        full = model.area() * pose.scale ** 2
        inside = tops[k].sum()
        vis = float((tops[k] & ~later).sum() / full)
        rec = TruthObject(model.name, pose, round(min(vis, 1.0), 4),
                          occluded=bool((tops[k] & later).any()),
                          border=bool(inside < 0.97 * full))
        (dis if is_dis else objs).append(rec)
    lib_name = library if isinstance(library, str) else "custom"
    return Truth(int(seed), shape, difficulty, objs, dis, str(lib_name))
