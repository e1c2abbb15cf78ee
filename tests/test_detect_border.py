"""Objects cut by the image border: the silhouette check and the fit count only the
part inside the image (host.photointerp.fit)."""

import numpy as np

from host.photointerp import detect
from host.photointerp.evaluate import outline_error
from host.photointerp.fit import refine_pose, silhouette_iou
from host.scenes import fill_polygons, generate, load_library
from host.scenes.models import Pose


def _mask(model, pose, shape):
    polys = [pose.apply(np.asarray(q, float)) for q in model.parts.values()]
    return fill_polygons(shape, polys) > 0.5


def test_the_part_outside_the_image_does_not_lower_the_fit():
    light = load_library()["light"]
    truth = Pose(8.0, 60.0, 0.3, 1.2)               # about a third beyond the left edge
    shape = (120, 100)
    mask = _mask(light, truth, shape)
    region = (mask, (0, 0))
    assert silhouette_iou(light, truth, region) < 0.85
    assert silhouette_iou(light, truth, region, shape) > 0.97


def test_refine_pose_ignores_the_outline_beyond_the_border():
    light = load_library()["light"]
    truth = Pose(8.0, 60.0, 0.3, 1.2)
    shape = (120, 100)
    region = (_mask(light, truth, shape), (0, 0))
    start = Pose(10.0, 58.5, 0.36, 1.12)
    with_shape = refine_pose(light, start, region, image_shape=shape)
    assert outline_error(light, with_shape, truth) < 0.5
    assert outline_error(light, with_shape, truth) < outline_error(
        light, refine_pose(light, start, region), truth)


def test_an_aircraft_cut_by_the_border_is_found():
    lib = {n: load_library()[n] for n in ("light", "transport", "hangar")}
    img, _ = generate(7, size=(160, 160), objects=0, clutter=0, difficulty="easy",
                      library=lib)
    truth = Pose(4.0, 80.0, 0.3, 1.2)
    cov = fill_polygons(img.shape, [truth.apply(np.asarray(q, float))
                                    for q in lib["light"].parts.values()])
    img = np.clip(img * (1 - cov) + 230 * cov, 0, 255).astype(np.uint8)
    found = detect(img, lib)
    assert [d.model for d in found] == ["light"]
    assert outline_error(lib["light"], found[0].pose, truth) < 3.0
