"""Fitting a model's silhouette and outline to a segmented region.

Used by the pipeline's checks (:func:`host.photointerp.detect`): the IoU of a hypothesis's
silhouette with its region, the pose refined onto the region's edge, and the fraction of
the outline off that edge.  A region is ``(mask, (row, column))``: its pixels in its
bounding box and the box's image position.
"""

from __future__ import annotations

import math

import numpy as np

from host.scenes.models import Model, Pose

#: Outline points farther than this (pixels) from the region's edge are off it.
MISFIT_PX = 1.5


def _padded(region, pad: int = 12):
    """A region's mask padded by ``pad`` and the image position of its pixel (0, 0)."""
    mask, (r0, c0) = region
    return np.pad(mask, pad), np.array([c0 - pad, r0 - pad], float)


def _signed_distance(reg: np.ndarray) -> np.ndarray:
    """Signed distance (pixels) from a mask's edge: negative inside, zero on the borders
    of its edge pixels."""
    from scipy import ndimage

    return np.where(reg, 0.5 - ndimage.distance_transform_edt(reg),
                    ndimage.distance_transform_edt(~reg) - 0.5)


def _silhouette(model: Model, pose: Pose, shape, shift) -> np.ndarray:
    """A model's silhouette at ``pose`` in a frame whose pixel (0, 0) is at ``shift``."""
    from host.scenes import fill_polygons

    polys = [pose.apply(np.asarray(q, float)) - shift for q in model.parts.values()]
    return fill_polygons(shape, polys) > 0.5


def outline_misfit(models: list, poses: list, region, image_shape,
                   split: bool = False) -> list:
    """For each of a region's detections, the fraction of its outline off the region's
    edge: outline points more than :data:`MISFIT_PX` outside the region, plus those as
    far inside it and not within 3 px of another of the region's detections (points
    outside the image are not counted).  A right pose of a visible object has its outline
    on the edge, except where the object is merged with another that is found too.
    With ``split``, each is the pair (outside, inside) of the two parts.

    Parameters
    ----------
    models, poses : list of Model, list of Pose
        The detections of one region.
    region : (mask, (row, column))
        As for :func:`silhouette_iou`.
    image_shape : (rows, columns)
    split : bool

    Returns
    -------
    list of float, or of (float, float) with ``split``

    Examples
    --------
    >>> m = Model("sq", {"a": [[-5, -5], [5, -5], [5, 5], [-5, 5]]})
    >>> mask = np.zeros((30, 40), bool); mask[10:20, 10:30] = True     # twice as long
    >>> f = outline_misfit([m], [Pose(14.5, 14.5, 0.0, 1.0)], (mask, (0, 0)), (30, 40))
    >>> [round(x, 2) for x in f]
    [0.17]
    >>> [tuple(round(x, 2) for x in f) for f in outline_misfit(
    ...     [m], [Pose(14.5, 14.5, 0.0, 1.0)], (mask, (0, 0)), (30, 40), split=True)]
    [(0.0, 0.17)]
    """
    from scipy import ndimage

    reg, shift = _padded(region)
    sdf = _signed_distance(reg)
    sils = [_silhouette(m, p, reg.shape, shift) for m, p in zip(models, poses)]
    out = []
    for j, (m, p) in enumerate(zip(models, poses)):
        q = p.apply(outline_points(m))
        seen = _seen(q, image_shape)
        at = [q[seen, 1] - shift[1], q[seen, 0] - shift[0]]
        r = ndimage.map_coordinates(sdf, at, order=1, mode="nearest")
        others = np.zeros(reg.shape, bool)
        for k, sil in enumerate(sils):
            if k != j:
                others |= sil
        others = ndimage.binary_dilation(others, iterations=3) if len(sils) > 1 else others
        near = ndimage.map_coordinates(others.astype(float), at, order=0, mode="constant") > 0.5
        n = max(len(r), 1)
        outside = float(np.count_nonzero(r > MISFIT_PX) / n)
        inside = float(np.count_nonzero((r < -MISFIT_PX) & ~near) / n)
        out.append((outside, inside) if split else outside + inside)
    return out


def _in_image(shape, shift, image_shape) -> np.ndarray:
    """Which pixels of a frame (pixel (0, 0) at image position ``shift``) are in the image
    (all when ``image_shape`` is None)."""
    if image_shape is None:
        return np.ones(shape, bool)
    rows = np.arange(shape[0]) + shift[1]
    cols = np.arange(shape[1]) + shift[0]
    return ((rows >= 0) & (rows < image_shape[0]))[:, None] & \
        ((cols >= 0) & (cols < image_shape[1]))[None, :]


def _seen(q: np.ndarray, image_shape) -> np.ndarray:
    """Which image points (x, y) lie inside the image, a pixel clear of its border."""
    if image_shape is None:
        return np.ones(len(q), bool)
    return ((q >= 1) & (q <= np.array(image_shape[::-1], float) - 2)).all(axis=1)


def overlap(model: Model, pose: Pose, others, region) -> float:
    """The fraction of a model's silhouette at ``pose`` covered by the silhouettes of
    ``others`` ((model, pose) pairs) in a region's frame.

    Parameters
    ----------
    model : Model
    pose : Pose
    others : sequence of (Model, Pose)
    region : (mask, (row, column))
        As for :func:`silhouette_iou` (the frame only).

    Returns
    -------
    float
        0 when ``others`` is empty or the silhouette has no pixel.

    Examples
    --------
    >>> m = Model("sq", {"a": [[-5, -5], [5, -5], [5, 5], [-5, 5]]})
    >>> mask = np.zeros((30, 40), bool)
    >>> a, b = Pose(14.5, 14.5, 0.0, 1.0), Pose(19.5, 14.5, 0.0, 1.0)
    >>> round(overlap(m, a, [(m, b)], (mask, (0, 0))), 2), overlap(m, a, [], (mask, (0, 0)))
    (0.5, 0.0)
    """
    if not others:
        return 0.0
    reg, shift = _padded(region)
    sil = _silhouette(model, pose, reg.shape, shift)
    n = np.count_nonzero(sil)
    if not n:
        return 0.0
    taken = np.zeros_like(sil)
    for m, p in others:
        taken |= _silhouette(m, p, reg.shape, shift)
    return float(np.count_nonzero(sil & taken) / n)


def silhouette_iou(model: Model, pose: Pose, region, image_shape=None,
                   others=()) -> float:
    """IoU of a model's silhouette at ``pose`` with a region's pixels near it (within
    4 px of it, so that other objects merged into the region do not count); with
    ``image_shape``, only the part of the silhouette inside the image counts (an object
    cut by the border is not penalised for its part outside); the pixels of the
    silhouettes of ``others`` (objects already found in the region) count for neither
    (an object lying on another, or beside it, is judged on the pixels left).

    Parameters
    ----------
    model : Model
    pose : Pose
    region : (mask, (row, column))
        The region's pixels in its bounding box and the box's image position.
    image_shape : (rows, columns), optional
    others : sequence of (Model, Pose)

    Returns
    -------
    float

    Examples
    --------
    >>> m = Model("sq", {"a": [[-5, -5], [5, -5], [5, 5], [-5, 5]]})
    >>> mask = np.zeros((30, 30), bool); mask[10:20, 10:20] = True
    >>> [round(silhouette_iou(m, Pose(c, c, 0.0, 1.0), (mask, (0, 0))), 2) for c in (14.5, 15)]
    [1.0, 0.81]
    >>> cut = np.zeros((30, 30), bool); cut[0:5, 10:20] = True      # half above the image
    >>> [round(silhouette_iou(m, Pose(14.5, -0.5, 0.0, 1.0), (cut, (0, 0)), s), 2)
    ...  for s in (None, (30, 30))]
    [0.5, 1.0]

    Two squares side by side, one already found: the other is judged without it.

    >>> two = np.zeros((30, 40), bool); two[10:20, 10:30] = True
    >>> a, b = Pose(14.5, 14.5, 0.0, 1.0), Pose(24.5, 14.5, 0.0, 1.0)
    >>> round(silhouette_iou(m, b, (two, (0, 0))), 2), silhouette_iou(m, b, (two, (0, 0)),
    ...                                                               others=[(m, a)])
    (0.71, 1.0)
    """
    from scipy import ndimage

    reg, shift = _padded(region)
    sil = _silhouette(model, pose, reg.shape, shift) & _in_image(reg.shape, shift, image_shape)
    if others:
        taken = np.zeros_like(sil)
        for m, p in others:
            taken |= _silhouette(m, p, reg.shape, shift)
        sil &= ~taken
        reg = reg & ~taken
    near = reg & ndimage.binary_dilation(sil, iterations=4)
    union = np.count_nonzero(sil | near)
    return float(np.count_nonzero(sil & reg) / union) if union else 0.0


_OUTLINES: dict = {}


def _inside(pts: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Whether each point is strictly inside a polygon (even-odd rule)."""
    x, y = pts[:, 0:1], pts[:, 1:2]
    x0, y0 = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return ((crosses & (x < xc)).sum(axis=1) % 2) == 1


def outline_points(model: Model, step: float = 0.5) -> np.ndarray:
    """Points about every ``step`` model units along the exact outer outline of a
    model's parts (their edges where just outside is outside every part).

    Examples
    --------
    >>> m = Model("two", {"a": [[0, 0], [4, 0], [4, 2], [0, 2]],
    ...                   "b": [[4, 0], [6, 0], [6, 2], [4, 2]]})
    >>> pts = outline_points(m, 1.0); bool((np.abs(pts[:, 0] - 4) < 1e-9).any())
    False
    """
    key = (model.name, step, tuple((k, v.tobytes()) for k, v in model.parts.items()))
    if key in _OUTLINES:
        return _OUTLINES[key]
    polys = [np.asarray(v, float) for v in model.parts.values()]
    out = []
    for poly in polys:
        area2 = float(np.sum(poly[:, 0] * np.roll(poly[:, 1], -1)
                             - np.roll(poly[:, 0], -1) * poly[:, 1]))
        for p0, p1 in zip(poly, np.roll(poly, -1, axis=0)):
            n = max(1, math.ceil(float(np.linalg.norm(p1 - p0)) / step))
            t = (np.arange(n) + 0.5)[:, None] / n
            pts = p0 + t * (p1 - p0)
            d = (p1 - p0) / np.linalg.norm(p1 - p0)
            normal = np.array([d[1], -d[0]]) * (1.0 if area2 > 0 else -1.0)
            probe = pts + 1e-6 * normal
            outside = ~np.any([_inside(probe, q) for q in polys], axis=0)
            out.append(pts[outside])
    _OUTLINES[key] = np.vstack(out)
    return _OUTLINES[key]


def refine_pose(model: Model, pose: Pose, region, *, iterations: int = 15,
                image_shape=None) -> Pose:
    """A pose fitted to a region's outline.

    Gauss-Newton on the signed distance from the region's edge (bilinear, zero on the
    pixels' borders) at the model's outline points: each step moves the pose (translation,
    angle, log scale) to bring the points onto the edge, counting only the points within
    2.5 times the median distance (at least 1.5 px), so parts of the outline that are
    hidden or merged with other objects do not pull; with ``image_shape``, the points
    outside the image do not count either.

    Parameters
    ----------
    model : Model
    pose : Pose
        The starting pose (within a few pixels).
    region : (mask, (row, column))
        As for :func:`silhouette_iou`.
    iterations : int
    image_shape : (rows, columns), optional

    Returns
    -------
    Pose

    Examples
    --------
    >>> m = Model("box", {"a": [[-12, -6], [12, -6], [12, 6], [-12, 6]]})
    >>> mask = np.zeros((40, 50), bool); mask[14:26, 13:37] = True
    >>> p = refine_pose(m, Pose(26.5, 21.0, 0.05, 0.9), (mask, (0, 0)))
    >>> abs(p.x - 24.5) < 0.1, abs(p.y - 19.5) < 0.1, abs(p.scale - 1) < 0.01
    (True, True, True)
    """
    from scipy import ndimage

    reg, shift = _padded(region)
    if not reg.any():
        return pose
    sdf = _signed_distance(reg)
    grads = np.gradient(sdf)                        # d/drow, d/dcol
    src = outline_points(model)
    x, y, theta, logs = pose.x, pose.y, pose.theta, math.log(pose.scale)
    for _ in range(iterations):
        q = Pose(x, y, theta, math.exp(logs)).apply(src)
        at = [q[:, 1] - shift[1], q[:, 0] - shift[0]]
        r = ndimage.map_coordinates(sdf, at, order=1, mode="nearest")
        gy, gx = (ndimage.map_coordinates(g, at, order=1, mode="nearest") for g in grads)
        seen = _seen(q, image_shape)
        if not seen.any():
            break
        keep = seen & (np.abs(r) <= max(2.5 * float(np.median(np.abs(r[seen]))), 1.5))
        if keep.sum() < max(4, len(src) // 3):
            break
        d = q - [x, y]
        jac = np.column_stack([gx, gy, gy * d[:, 0] - gx * d[:, 1], gx * d[:, 0] + gy * d[:, 1]])
        jk, rk = jac[keep], r[keep]
        step = np.linalg.solve(jk.T @ jk + 1e-6 * np.eye(4), -jk.T @ rk)
        x, y, theta, logs = x + step[0], y + step[1], theta + step[2], logs + step[3]
        if np.abs(step[:2]).max() < 0.01 and np.abs(step[2:]).max() < 1e-4:
            break
    return Pose(float(x), float(y), float(theta), float(math.exp(logs)))


def _moments(mask: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Centroid (x, y), principal-axis angle (radians) and pixel count of a mask."""
    r, c = np.nonzero(mask)
    x, y = c - c.mean(), r - r.mean()
    angle = 0.5 * math.atan2(2.0 * float((x * y).mean()),
                             float((x * x).mean() - (y * y).mean()))
    return np.array([c.mean(), r.mean()]), angle, float(len(r))


def moment_poses(model: Model, region) -> list[Pose]:
    """The two poses that put a model's centroid on a region's and its principal axis
    along the region's (facing either way), at the scale of equal areas.  A start for
    :func:`refine_pose` where there are no feature pairs.

    Parameters
    ----------
    model : Model
    region : (mask, (row, column))
        As for :func:`silhouette_iou`.

    Returns
    -------
    list of Pose

    Examples
    --------
    >>> m = Model("bar", {"a": [[-10, -3], [10, -3], [10, 3], [-10, 3]]})
    >>> mask = np.zeros((30, 40), bool); mask[5:25, 17:23] = True     # upright
    >>> p = moment_poses(m, (mask, (0, 0)))[0]
    >>> round(p.x, 1), round(p.y, 1), round(abs(p.theta), 2), round(p.scale, 2)
    (19.5, 14.5, 1.57, 1.0)
    """
    mask, (r0, c0) = region
    cr, ar, nr = _moments(mask)
    mm, off = model.mask(scale=4.0, margin=2)
    cm, am, nm = _moments(mm)
    cm = (cm + 0.5 - off) / 4.0     # model units (a pixel is in when its centre is on
    #                                 a left or lower edge, not a right or upper one)
    scale = math.sqrt(nr / (nm / 16.0))
    out = []
    for theta in (ar - am, ar - am + math.pi):
        theta = math.atan2(math.sin(theta), math.cos(theta))
        c, s = math.cos(theta), math.sin(theta)
        turned = np.array([c * cm[0] - s * cm[1], s * cm[0] + c * cm[1]])
        t = cr + np.array([c0, r0], float) - scale * turned
        out.append(Pose(float(t[0]), float(t[1]), theta, scale))
    return out
