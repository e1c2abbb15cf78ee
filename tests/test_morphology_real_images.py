"""Real images from scikit-image's data sets, each operation, exact equality with SciPy /
scikit-image on the emulated 1024-PE machine (512 for the camera).

All images are used at full size."""

from __future__ import annotations

import numpy as np
import pytest
from skimage import data

from host import morphology, reference


@pytest.fixture(scope="module")
def horse():
    return ~data.horse()  # the silhouette is the foreground


@pytest.fixture(scope="module")
def camera_binary():
    return data.camera() > 127


@pytest.fixture(scope="module")
def text_binary():
    return data.text() < 100  # dark strokes on a light page


@pytest.mark.parametrize("op, footprint", [
    ("erode", "square:3"), ("dilate", "disk:3"), ("opening", "octagon:1,1"),
    ("closing", "cross:5"), ("erode", "line:9,45"),
])
def test_binary_operations_on_the_horse_silhouette(horse, op, footprint):
    np.testing.assert_array_equal(getattr(morphology, op)(horse, footprint),
                                  getattr(reference, op)(horse, footprint))


def test_hit_or_miss_finds_the_horses_upper_left_corners(horse):
    hit = [[0, 0, 0], [0, 1, 1], [0, 1, 0]]
    miss = [[1, 1, 1], [1, 0, 0], [1, 0, 0]]
    out = morphology.hit_or_miss(horse, hit, miss)
    np.testing.assert_array_equal(out, reference.hit_or_miss(horse, hit, miss))
    assert out.any()


def test_thinning_the_horse(horse):
    np.testing.assert_array_equal(morphology.thin(horse), reference.thin(horse))


@pytest.mark.parametrize("metric", ["chessboard", "taxicab", "octagonal"])
def test_distance_transforms_of_the_horse(horse, metric):
    np.testing.assert_array_equal(morphology.distance(horse, metric),
                                  reference.distance(horse, metric))


def test_reconstruction_of_the_thresholded_camera_from_its_top_row(camera_binary):
    marker = np.zeros_like(camera_binary)
    marker[0] = camera_binary[0]
    np.testing.assert_array_equal(morphology.reconstruct(marker, camera_binary, pes=512),
                                  reference.reconstruct(marker, camera_binary))


@pytest.mark.parametrize("op, footprint", [("erode", "square:5"), ("dilate", "diamond:2"),
                                           ("opening", "disk:2"), ("closing", "square:3")])
def test_binary_operations_on_the_thresholded_camera(camera_binary, op, footprint):
    np.testing.assert_array_equal(getattr(morphology, op)(camera_binary, footprint, pes=512),
                                  getattr(reference, op)(camera_binary, footprint))


def test_thinning_the_thresholded_camera(camera_binary):
    np.testing.assert_array_equal(morphology.thin(camera_binary, pes=512),
                                  reference.thin(camera_binary))


def test_distance_transform_of_the_thresholded_camera(camera_binary):
    np.testing.assert_array_equal(morphology.distance(camera_binary, "chessboard", pes=512),
                                  reference.distance(camera_binary, "chessboard"))


@pytest.mark.parametrize("op, footprint", [("grey_erode", "square:3"),
                                           ("grey_dilate", "disk:2")])
def test_grey_operations_on_the_coins(op, footprint):
    coins = data.coins()
    np.testing.assert_array_equal(getattr(morphology, op)(coins, footprint),
                                  getattr(reference, op)(coins, footprint))


def test_opening_and_thinning_of_the_text_image(text_binary):
    np.testing.assert_array_equal(morphology.opening(text_binary, "square:3"),
                                  reference.opening(text_binary, "square:3"))
    np.testing.assert_array_equal(morphology.thin(text_binary), reference.thin(text_binary))


def test_grey_erosion_of_the_text_image_by_a_line():
    text = data.text()
    np.testing.assert_array_equal(morphology.grey_erode(text, "line:5,0"),
                                  reference.grey_erode(text, "line:5,0"))


def test_binary_operations_and_thinning_of_the_thresholded_coins():
    coins = data.coins() > 100
    np.testing.assert_array_equal(morphology.erode(coins, "disk:2"),
                                  reference.erode(coins, "disk:2"))
    np.testing.assert_array_equal(morphology.thin(coins), reference.thin(coins))
