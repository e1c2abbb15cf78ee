"""Small objects in the pipeline: models found by their silhouette alone
(host.photointerp.pipeline FEW_FEATURES, moment_poses)."""

import math

import numpy as np
import pytest
from scipy import ndimage

from host.photointerp import detect
from host.photointerp import pipeline as pl
from host.photointerp.evaluate import outline_error
from host.photointerp.fit import moment_poses, refine_pose
from host.scenes import fill_polygons, load_library
from host.scenes.models import Model, Pose


def _scene(model, pose, seed=3, shape=(160, 180)):
    """A blurred, noisy scene with one object (grey 225) on a flat ground (95)."""
    polys = [pose.apply(np.asarray(q, float)) for q in model.parts.values()]
    cov = fill_polygons(shape, polys)
    img = ndimage.gaussian_filter(95.0 + 130.0 * cov, 0.8)
    img += np.random.default_rng(seed).normal(0, 3, shape)
    return np.clip(np.round(img), 0, 255).astype(np.uint8)


TRUCK_POSE = Pose(80.0, 70.0, 0.6, 0.72)


def test_small_fuel_truck_has_too_few_features_for_the_mrm():
    lib = pl.prepare_library()
    assert len(lib.features["fuel-truck", 0.72, 0.0]) <= pl.FEW_FEATURES
    truck = load_library()["fuel-truck"]
    assert [d.model for d in detect(_scene(truck, TRUCK_POSE), max_misfit=None,
                                    min_fit=None)] == []


def _found_by_its_silhouette(found, truck):
    assert [d.model for d in found] == ["fuel-truck"]
    d = found[0]
    assert d.fit >= pl.SILHOUETTE_ONLY_FIT and d.misfit <= pl.SILHOUETTE_ONLY_MISFIT
    assert outline_error(truck, d.pose, TRUCK_POSE) < 1.0
    return d


def test_small_fuel_truck_is_found_by_its_silhouette():
    # by a hypothesis that matches features but does not pay (pairs, under the
    # silhouette-only limits) or by its silhouette alone (no pairs)
    truck = load_library()["fuel-truck"]
    d = _found_by_its_silhouette(detect(_scene(truck, TRUCK_POSE)), truck)
    assert d.pairs == [] or len(d.pairs) < 3 or d.bits >= d.no_model_bits


def test_without_the_hypotheses_that_do_not_pay_it_is_found_by_its_silhouette_alone(
        monkeypatch):
    truck = load_library()["fuel-truck"]
    monkeypatch.setattr(pl, "WEAK_TRIES", 0)
    d = _found_by_its_silhouette(detect(_scene(truck, TRUCK_POSE)), truck)
    assert d.pairs == [] and math.isnan(d.bits)


def test_without_the_silhouette_fallbacks_the_small_truck_is_missed(monkeypatch):
    truck = load_library()["fuel-truck"]
    monkeypatch.setattr(pl, "WEAK_TRIES", 0)
    monkeypatch.setattr(pl, "_silhouette_only", lambda *a, **k: None)
    assert detect(_scene(truck, TRUCK_POSE)) == []


@pytest.mark.parametrize("stretch", [(1.4, 1.0), (1.0, 0.65)])
def test_stretched_truck_is_not_a_fuel_truck(stretch):
    truck = load_library()["fuel-truck"]
    fake = Model("distractor", {k: v * list(stretch) for k, v in truck.parts.items()})
    assert [d.model for d in detect(_scene(fake, TRUCK_POSE))] == []


def test_moment_poses_start_refine_pose_near_the_truth():
    truck = load_library()["fuel-truck"]
    truth = Pose(60.0, 50.0, -2.2, 0.8)
    polys = [truth.apply(np.asarray(q, float)) for q in truck.parts.values()]
    mask = fill_polygons((100, 120), polys) > 0.5
    errs = [outline_error(truck, refine_pose(truck, p, (mask, (0, 0))), truth)
            for p in moment_poses(truck, (mask, (0, 0)))]
    assert len(errs) == 2
    assert min(errs) < 0.5 < max(errs)          # one faces the right way, one not


@pytest.mark.parametrize("fit,misfit,ok", [
    (0.9, 0.17, True), (0.9, 0.19, False), (0.79, 0.09, True), (0.79, 0.11, False),
    (0.8, 0.15, True), (0.72, 0.0, True)])
def test_outline_check_is_stricter_on_weak_fits(fit, misfit, ok):
    d = pl.Detection("light", Pose(0.0, 0.0, 0.0, 1.0), 1.0, [], fit=fit, misfit=misfit)
    assert pl.outline_ok(d, pl.MAX_MISFIT) is ok
    assert pl.outline_ok(d, 0.05) is (misfit <= 0.05)


@pytest.mark.parametrize("fit,misfit,ok", [
    (0.9, 0.05, True), (0.84, 0.0, False), (0.9, 0.07, False), (0.95, 0.12, False)])
def test_renderings_of_few_features_are_held_to_the_silhouette_only_checks(fit, misfit, ok):
    d = pl.Detection("fuel-truck", Pose(0.0, 0.0, 0.0, 1.0), 1.0, [], fit=fit, misfit=misfit)
    assert pl.outline_ok(d, pl.MAX_MISFIT, few=True) is ok
    assert pl.outline_ok(d, pl.MAX_MISFIT) is True
