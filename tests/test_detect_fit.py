"""The pipeline's outline fit and checks (host.photointerp.fit) and rotated renderings."""

import math

import numpy as np

from host.matching.mrm import Match, Transform
from host.photointerp import detect, pose_of
from host.photointerp.evaluate import outline_error
from host.photointerp.fit import outline_misfit, outline_points, refine_pose, silhouette_iou
from host.photointerp.pipeline import ROTATIONS, prepare_library
from host.scenes import fill_polygons, generate, load_library
from host.scenes.models import Pose


def _region(model, pose, shape=(200, 220)):
    polys = [pose.apply(np.asarray(q, float)) for q in model.parts.values()]
    return fill_polygons(shape, polys) > 0.5


def test_outline_points_lie_on_the_outline_only():
    hangar = load_library()["hangar"]
    pts = outline_points(hangar)
    # the hall's lower edge where the annex joins it (x -30..5, y 30) is inside the union
    inner = (np.abs(pts[:, 1] - 30) < 1e-9) & (pts[:, 0] > -29) & (pts[:, 0] < 4)
    assert not inner.any()
    assert len(pts) > 2 * 300          # perimeter about 400 units, a point every 0.5


def test_refine_pose_recovers_a_turned_and_scaled_hangar():
    hangar = load_library()["hangar"]
    truth = Pose(110.0, 95.0, 0.7, 1.2)
    mask = _region(hangar, truth)
    start = Pose(114.0, 92.0, 0.75, 1.08)
    assert outline_error(hangar, start, truth) > 3.0
    p = refine_pose(hangar, start, (mask, (0, 0)))
    assert outline_error(hangar, p, truth) < 0.5
    assert silhouette_iou(hangar, p, (mask, (0, 0))) > silhouette_iou(hangar, start,
                                                                     (mask, (0, 0)))


def test_outline_misfit_flags_a_stretched_object_not_a_merged_one():
    lib = load_library()
    hangar, truck = lib["hangar"], lib["fuel-truck"]
    pose = Pose(100.0, 90.0, 0.3, 1.0)
    right = _region(hangar, pose)
    assert outline_misfit([hangar], [pose], (right, (0, 0)), right.shape)[0] < 0.05
    stretched = hangar.parts.copy()
    stretched = {k: np.asarray(v) * [1.35, 1.0] for k, v in stretched.items()}
    from host.scenes.models import Model
    long = _region(Model("long", stretched), pose)
    assert outline_misfit([hangar], [pose], (long, (0, 0)), long.shape)[0] > 0.18
    # a truck parked against the hangar: merged, each explained where the other is
    cx, cy = pose.apply([[45.0, -20.0]])[0]          # straddling the hall's wall
    tpose = Pose(float(cx), float(cy), 1.2, 1.3)
    merged = right | _region(truck, tpose)
    alone = outline_misfit([hangar], [pose], (merged, (0, 0)), merged.shape)[0]
    both = outline_misfit([hangar, truck], [pose, tpose], (merged, (0, 0)), merged.shape)
    assert max(both) < 0.05 < alone


def test_pose_of_a_turned_rendering_gives_the_model_pose():
    # a rendering turned by r: pixel = s R(r) xy + off; a match taking scene pixels onto
    # the rendering's by the inverse of (z, t) must give the pose (z R(r) s, z off + t)
    r, s, off = math.radians(20.0), 1.24, np.array([30.0, 41.0])
    scene = Pose(200.0, 150.0, 1.1, 1.05)
    z = complex(math.cos(scene.theta), math.sin(scene.theta)) * scene.scale
    t = complex(scene.x, scene.y)
    inv = Transform.from_complex(1 / z, -t / z)
    pose = pose_of(Match(inv, [], 0.0), off, scale=s, rotation=r)
    xy = np.array([[3.0, -7.0], [12.0, 5.0]])
    rot = np.array([[math.cos(r), -math.sin(r)], [math.sin(r), math.cos(r)]])
    pix = s * xy @ rot.T + off
    want = scene.apply(pix)
    assert np.allclose(pose.apply(xy), want, atol=1e-9)


def test_the_library_has_turned_renderings_and_finds_a_turned_hangar():
    lib = prepare_library("default", "skeleton")
    assert {k[2] for k in lib.features} == set(ROTATIONS) and len(ROTATIONS) > 1
    hangar = {"hangar": load_library()["hangar"]}
    img, truth = generate(7, size=(256, 256), objects=1, clutter=0, difficulty="easy",
                          library=hangar)
    obj = truth.objects[0]
    assert obj.model == "hangar" and abs(math.remainder(obj.pose.theta, math.pi / 2)) > 0.1
    found = detect(img, lib)
    assert any(d.model == "hangar" and outline_error(load_library()["hangar"], d.pose,
                                                     obj.pose) < 3.0 for d in found)
    assert all(0.0 <= d.misfit <= 0.18 for d in found)
