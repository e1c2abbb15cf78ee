"""Hypotheses the MRM proposes but cannot pay for, checked by their silhouette: a small
vehicle or a hangar whose few skeleton features do not pay for a transform and a name is
found when its silhouette fits; the same object is not found twice in a region, and a
pose fitted to the region's edge may not leave its rendering's scale."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage

from host.photointerp import detect, outline_error
from host.photointerp import pipeline as P
from host.photointerp.fit import overlap
from host.scenes import Pose, fill_polygons, load_library

LIB = load_library()


def _scene(placed, shape=(200, 200), seed=0):
    """A plain scene: ground 70, objects 190, blurred, with a little noise."""
    polys = [pose.apply(np.asarray(q, float)) for name, pose in placed
             for q in LIB[name].parts.values()]
    img = 70.0 + 120.0 * np.clip(fill_polygons(shape, polys), 0, 1)
    img = ndimage.gaussian_filter(img, 1.0)
    img += np.random.default_rng(seed).normal(0, 3, shape)
    return np.clip(img, 0, 255).astype(np.uint8)


@pytest.mark.slow
@pytest.mark.parametrize("name,theta,scale", [
    ("fuel-truck", -2.12, 1.27),      # its 5 skeleton features do not pay for a transform
    ("fuel-truck", -2.27, 1.58),
])
def test_an_object_whose_features_do_not_pay_is_found_by_its_silhouette(name, theta, scale):
    pose = Pose(100.0, 100.0, theta, scale)
    found = detect(_scene([(name, pose)]), "default")
    right = [d for d in found if d.model == name
             and outline_error(LIB[name], d.pose, pose) < 3.0]
    assert len(right) == 1, [(d.model, d.pose) for d in found]
    assert len(found) == 1


@given(st.floats(-math.pi, math.pi), st.floats(0.6, 1.6), st.floats(-3, 3), st.floats(-3, 3))
def test_overlap_is_one_on_itself_and_zero_far_away(theta, scale, dx, dy):
    mask = np.zeros((120, 160), bool)
    region = (mask, (0, 0))
    m = LIB["fuel-truck"]
    a = Pose(60.0 + dx, 60.0 + dy, theta, scale)
    assert overlap(m, a, [(m, a)], region) == 1.0
    assert overlap(m, a, [(m, Pose(140.0, 60.0, theta, scale))], region) == 0.0
    assert overlap(m, a, [], region) == 0.0


def test_a_hypothesis_is_refused_off_its_renderings_scale_or_on_an_object_found():
    mask = np.zeros((120, 160), bool)
    lib = P.prepared("default", "skeleton", "popeye")
    opts = {"region": (mask, (0, 0)), "placed": []}
    key = ("fuel-truck", 1.49, 0.0)
    assert P._free(lib, key, Pose(60.0, 60.0, 0.3, 1.49), opts)
    assert not P._free(lib, key, Pose(60.0, 60.0, 0.3, 1.49 * 1.3), opts)   # > 1.12^2
    assert not P._free(lib, key, Pose(60.0, 60.0, 0.3, 1.49 / 1.3), opts)
    opts["placed"] = [(LIB["fuel-truck"], Pose(61.0, 60.0, 0.3, 1.49))]
    assert not P._free(lib, key, Pose(60.0, 60.0, 0.3, 1.49), opts)       # the same again
    assert P._free(lib, key, Pose(60.0, 90.0, 0.3, 1.49), opts)           # beside it


def test_an_object_lying_on_one_found_is_judged_without_it():
    # a fighter whose tail lies on a hangar: the hangar's pixels near the fighter counted
    # against it (IoU 0.71-0.80), now they count for neither (IoU at least 0.85)
    hangar = Pose(96.0, 120.0, math.radians(-162), 1.32)
    for dx, dy in [(0, 0), (2, 3), (-3, 2), (0, 6)]:
        fighter = Pose(126.0 + dx, 61.0 + dy, math.radians(62), 1.01)
        found = detect(_scene([("hangar", hangar), ("fighter", fighter)], shape=(210, 200)),
                       "default")
        right = {d.model: d for d in found if outline_error(
            LIB[d.model], d.pose, hangar if d.model == "hangar" else fighter) < 3.0}
        assert set(right) == {"hangar", "fighter"} and len(found) == 2, found
        assert right["fighter"].fit >= 0.85, (dx, dy, right["fighter"].fit)


@pytest.mark.slow
def test_a_fighter_on_a_hangar_in_a_generated_scene_is_found():
    # its left wing tip is lost to the threshold, so its outline is 14 % off the region's
    # edge: with the hangar's pixels counted against it (IoU 0.74) it was refused
    from host.scenes import generate

    image, truth = generate(5039)
    found = detect(image, "default")
    fighter = next(o for o in truth.objects if o.model == "fighter")
    assert any(d.model == "fighter" and outline_error(LIB["fighter"], d.pose, fighter.pose)
               < 3.0 for d in found), found


@pytest.mark.slow
def test_a_refused_detection_excuses_no_outline_of_another():
    # a look-alike taken for two hangars: the second was refused, but the first kept the
    # misfit computed with the second's silhouette excusing its outline (a false alarm)
    from host.scenes import generate

    image, truth = generate(5034)
    found = detect(image, "default")
    assert not [d for d in found if d.model == "hangar"], found
    assert not any(o.model == "hangar" for o in truth.objects)


@pytest.mark.slow
def test_a_hangar_merged_with_an_object_not_found_is_found():
    # a hangar (IoU 0.96) merged with a border-cut airliner that is not found: 7 % of its
    # outline lies inside the region, at the junction, none outside; a detection its
    # features do not back allowed 6 % in all, now 9 % when at most 2 % is outside
    from host.scenes import generate

    image, truth = generate(5055)
    found = detect(image, "default")
    hangar = next(o for o in truth.objects if o.model == "hangar")
    right = [d for d in found if d.model == "hangar"
             and outline_error(LIB["hangar"], d.pose, hangar.pose) < 3.0]
    assert right, found
    assert right[0].misfit > P.SILHOUETTE_ONLY_MISFIT >= right[0].misfit_outside


def test_the_junction_allowance_needs_a_close_fit_and_an_outline_inside():
    ok = P._few_ok
    assert ok(P.SILHOUETTE_ONLY_FIT, 0.0, P.SILHOUETTE_ONLY_MISFIT)
    assert not ok(P.SILHOUETTE_ONLY_FIT - 0.01, 0.0, 0.0)
    assert ok(P.JUNCTION_FIT, 0.0, P.JUNCTION_MISFIT)
    assert not ok(P.JUNCTION_FIT - 0.01, 0.0, P.JUNCTION_MISFIT)
    assert not ok(0.99, P.JUNCTION_OUTSIDE + 0.01, P.JUNCTION_MISFIT)
    assert not ok(0.99, 0.0, P.JUNCTION_MISFIT + 0.01)
    assert not ok(0.99, float("nan"), P.JUNCTION_MISFIT)   # the whole misfit outside
