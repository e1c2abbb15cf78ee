"""Feature extraction from scikit-image's bundled images under known similarity transforms:
the features of the transformed image match the transformed features."""

import math

import numpy as np
import pytest
from scipy import ndimage
from skimage import data, transform
from skimage.morphology import skeletonize as skimage_skeletonize
from skimage.morphology import thin

from host.errors import UserError
from host.matching.features import (
    ATTRIBUTES,
    edge_features,
    enhance_contrast,
    graph_features,
    skeleton_features,
    skeleton_graph,
    threshold,
)
from host.matching.mrm import match

TRUTH = transform.SimilarityTransform(scale=0.85, rotation=math.radians(25),
                                      translation=(40, -10))


def rescaled(img, factor):
    return transform.rescale(img.astype(float), factor, anti_aliasing=True)


def warped(img):
    shape = (int(img.shape[0] * 1.3), int(img.shape[1] * 1.3))
    return transform.warp(img, TRUTH.inverse, output_shape=shape,
                          cval=float(np.median(img[:3])))


def transform_errors(found, nodes):
    """Scale error (relative), rotation error (degrees), mean error (pixels) of the found
    scene -> model transform against TRUTH, on the model's feature positions."""
    inv = np.linalg.inv(TRUTH.params)
    s_true = math.hypot(inv[0, 0], inv[1, 0])
    th_true = math.atan2(inv[1, 0], inv[0, 0])
    on_scene = transform.matrix_transform(nodes, TRUTH.params)
    err = np.linalg.norm(found.apply(on_scene) - nodes, axis=1).mean()
    return (found.s / s_true - 1, math.degrees(math.remainder(found.theta - th_true,
                                                              2 * math.pi)), err)


@pytest.fixture(scope="module")
def horse():
    return (rescaled(data.horse(), 0.5) * 255)


def test_horse_skeleton_features_recover_the_similarity(horse):
    model = skeleton_features(horse, skeletonize=skimage_skeletonize)
    scene = skeleton_features(warped(horse), skeletonize=skimage_skeletonize)
    assert {"node", "branch"} <= set(model.kinds)
    m = match(model, scene)
    ds, dth, err = transform_errors(m.transform, model.xy)
    assert abs(ds) < 0.03 and abs(dth) < 2.0 and err < 3.0
    assert m.n_matched >= 0.6 * len(model)


def test_horse_skeleton_on_the_emulated_array_matches_its_transformed_copy(horse):
    # the default skeletoniser runs on the emulated array (host.morphology)
    model = skeleton_features(horse)
    scene = skeleton_features(warped(horse))
    m = match(model, scene)
    ds, dth, err = transform_errors(m.transform, model.xy)
    assert abs(ds) < 0.03 and abs(dth) < 2.0 and err < 3.0


def test_coins_skeleton_features_recover_the_similarity():
    coins = rescaled(data.coins(), 0.4)
    model = skeleton_features(coins, skeletonize=skimage_skeletonize, dark=False, min_area=30)
    scene = skeleton_features(warped(coins), skeletonize=skimage_skeletonize, dark=False,
                              min_area=30)
    assert len(model) >= 10
    # a scale prior (the paper's restricted transform space) keeps this test quick
    m = match(model.without_attributes(), scene.without_attributes(), scale=(1.0, 1.4))
    ds, dth, err = transform_errors(m.transform, model.xy)
    assert abs(ds) < 0.05 and abs(dth) < 3.0 and err < 4.0


def test_camera_edge_features_recover_the_similarity():
    camera = rescaled(data.camera(), 0.3)
    model = edge_features(camera, line_length=15)
    scene = edge_features(warped(camera), line_length=15)
    assert {"vertex", "segment"} <= set(model.kinds)
    m = match(model.without_attributes(), scene.without_attributes(), scale=(1.0, 1.4))
    ds, dth, err = transform_errors(m.transform, model.xy)
    assert abs(ds) < 0.03 and abs(dth) < 2.0 and err < 3.0


def test_edge_segments_carry_their_length_and_slope():
    img = np.full((60, 80), 255, np.uint8)
    img[20:40, 20:60] = 0                                       # a dark 40 x 20 rectangle
    fs = edge_features(img, sigma=1.0, line_length=10)
    names = fs.attribute_names
    seg = np.array([k == "segment" for k in fs.kinds])
    lengths = fs.attributes[seg, names.index("length")]
    slopes = fs.attributes[seg, names.index("slope")]
    assert np.isclose(lengths.max(), 39, atol=3)
    assert np.all(np.isclose(slopes, 0, atol=0.05) | np.isclose(slopes, np.pi, atol=0.05)
                  | np.isclose(slopes, np.pi / 2, atol=0.05))
    vert = ~seg
    assert (fs.attributes[vert, names.index("degree")] == 2).sum() >= 4


def test_a_plus_shaped_skeleton_has_one_junction_of_degree_four():
    skel = np.zeros((21, 21), bool)
    skel[10, 2:19] = True
    skel[2:19, 10] = True
    g = skeleton_graph(skel, min_branch=0)
    fs = graph_features(g.nodes, g.branches)
    deg = fs.attributes[:, fs.attribute_names.index("degree")]
    node = np.array([k == "node" for k in fs.kinds])
    assert sorted(deg[node].tolist()) == [1, 1, 1, 1, 4]
    centre = fs.xy[node][deg[node] == 4][0]
    np.testing.assert_allclose(centre, [10, 10], atol=0.5)
    angles = np.sort(fs.attributes[node][deg[node] == 4][0, 1:5])
    np.testing.assert_allclose(angles, [0, np.pi / 2, np.pi, 3 * np.pi / 2], atol=0.05)
    lengths = fs.attributes[~node, fs.attribute_names.index("length")]
    np.testing.assert_allclose(lengths, 8, atol=0.6)


@pytest.mark.parametrize("shape", ["square", "disc"])
def test_a_closed_loop_is_one_node_and_one_branch_back_to_it(shape):
    """A loop with no junction and no end (a ring's skeleton, an object's outline) used to
    lose its branch: the walk ends beside the start pixel, which is no junction."""
    yy, xx = np.mgrid[:24, :26]
    if shape == "square":
        solid = (abs(yy - 11.5) <= 8) & (abs(xx - 12.5) <= 8)
        perimeter = 4 * 16.0
    else:
        solid = (yy - 11.5) ** 2 + (xx - 12.5) ** 2 <= 64
        perimeter = 2 * np.pi * 8
    plane = thin(solid & ~ndimage.binary_erosion(solid))    # an 8-connected outline
    g = skeleton_graph(plane, min_branch=0)
    assert len(g.nodes) == 1 and len(g.branches) == 1
    a, b, path = g.branches[0]
    assert a == b == 0
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    assert abs(length - perimeter) < 0.15 * perimeter
    fs = graph_features(g.nodes, g.branches)
    assert fs.kinds.count("branch") == 1


def test_short_spurs_are_pruned():
    skel = np.zeros((21, 31), bool)
    skel[10, 2:29] = True
    skel[8:10, 15] = True                                       # a 2-pixel spur
    g = skeleton_graph(skel, min_branch=4)
    assert len(g.branches) == 1
    assert len(g.nodes) == 2


def test_contrast_enhancement_and_threshold():
    img = np.array([[100, 110], [120, 130]], dtype=np.uint8)
    out = enhance_contrast(img, 0, 100)
    assert out.min() == 0 and out.max() == 255
    assert threshold(out).tolist() == [[True, True], [False, False]]
    assert not enhance_contrast(np.full((3, 3), 7)).any()


def test_feature_sets_use_the_published_attribute_columns(horse):
    fs = skeleton_features(horse, skeletonize=skimage_skeletonize)
    assert fs.attribute_info == ATTRIBUTES
    assert len(np.unique(fs.xy, axis=0)) == len(fs)


@pytest.mark.parametrize("bad", [np.zeros((0, 0)), np.zeros((3, 3, 3, 3)),
                                 np.array([[np.nan, 1.0]])])
def test_bad_images_are_user_errors(bad):
    with pytest.raises(UserError):
        skeleton_features(bad, skeletonize=skimage_skeletonize)


def test_the_default_skeletoniser_is_the_array_one_and_equals_scikit_image(horse, monkeypatch):
    import host.morphology as morphology

    calls = []
    real = morphology.skeletonize

    def spy(plane, **kw):
        out, stats = real(plane, return_stats=True, **kw)
        calls.append(stats["cycles"])
        return out

    monkeypatch.setattr(morphology, "skeletonize", spy)
    on_array = skeleton_features(horse)
    assert len(calls) == 1 and calls[0] > 0
    reference = skeleton_features(horse, skeletonize=skimage_skeletonize)
    assert on_array == reference
