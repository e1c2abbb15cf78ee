"""Skeletonisation on the emulated machine equals skimage.morphology.skeletonize (2-D), and
the measured deletion table reproduces scikit-image's algorithm."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from scipy import ndimage as ndi
from skimage import data
from skimage.morphology import skeletonize as sk_skeletonize

from host import morphology, reference
from host.morphology import generator as morphgen
from tests.strategies import binary_images, machine_and_binary_image

_WEIGHTS = np.array([[8, 4, 2], [16, 0, 1], [32, 64, 128]])


def _numpy_skeletonize(image):
    """Two parallel sub-iterations with the table, until an iteration removes nothing."""
    table = np.array(morphgen.SKELETONIZE_TABLE)
    x = image.copy()
    while True:
        removed_any = False
        for bit in (1, 2):
            codes = ndi.correlate(x.astype(np.int64), _WEIGHTS, mode="constant")
            removed = x & ((table[codes] & bit) > 0)
            removed_any |= bool(removed.any())
            x &= ~removed
        if not removed_any:
            return x


@given(image=binary_images(max_rows=32, max_cols=32))
def test_the_measured_table_reproduces_scikit_images_skeletonize(image):
    np.testing.assert_array_equal(_numpy_skeletonize(image), sk_skeletonize(image))


@given(case=machine_and_binary_image(max_rows=16, max_pes=128))
def test_skeletonize_equals_skimage(case):
    pes, image = case
    out, stats = morphology.skeletonize(image, pes=pes, return_stats=True)
    np.testing.assert_array_equal(out, reference.skeletonize(image))
    # copy pass (3 a row + li + exit), then whole iterations: clear the changed row, the
    # two sub-iterations (each li + body a row + exit), the test (ld, gor, bf); halt
    rows = image.shape[0]
    per_iteration_row = stats["cycles_formula"][1] - 3
    iterations, rest = divmod(stats["cycles"] - (3 * rows + 2) - 1,
                              per_iteration_row * rows + 8)
    assert rest == 0 and iterations >= 1


@given(case=machine_and_binary_image(max_rows=16, max_pes=128))
def test_skeletonize_preserves_the_number_of_8_connected_components(case):
    pes, image = case
    out = morphology.skeletonize(image, pes=pes)
    eight = np.ones((3, 3), bool)
    assert ndi.label(out, eight)[1] == ndi.label(image, eight)[1]
    assert not (out & ~image).any()


def test_skeleton_of_the_horse_and_the_thresholded_camera():
    horse = ~data.horse()
    np.testing.assert_array_equal(morphology.skeletonize(horse), reference.skeletonize(horse))
    camera = data.camera() > 127
    np.testing.assert_array_equal(morphology.skeletonize(camera, pes=512),
                                  reference.skeletonize(camera))


def _wide_blobs() -> np.ndarray:
    rng = np.random.default_rng(7)
    return ndi.binary_dilation(rng.random((20, 70)) < 0.08, np.ones((3, 3), bool))


def test_an_image_wider_than_the_machine_thins_in_strips_to_the_same_result():
    from skimage.morphology import thin as sk_thin
    image = _wide_blobs()
    out, stats = morphology.thin(image, pes=24, return_stats=True)
    assert stats["strips"] > 1
    assert (out == sk_thin(image)).all()


def test_an_image_wider_than_the_machine_skeletonizes_in_strips_to_the_same_result():
    image = _wide_blobs()
    out, stats = morphology.skeletonize(image, pes=24, return_stats=True)
    assert stats["strips"] > 1
    assert (out == sk_skeletonize(image)).all()


def test_the_embedded_thinning_tables_build_programs_that_thin_like_skimage():
    # the tables are data in the package (no import of scikit-image's private module);
    # a program built from them now must thin random images exactly as skimage does
    from skimage.morphology import thin as sk_thin

    from host.morphology import generator
    from host.morphology.thin_tables import G123_LUT, G123P_LUT

    text = generator.thin_program([G123_LUT, G123P_LUT]).text()
    assert text == generator.shipped_programs()["thin"]
    seed = int(np.random.SeedSequence().entropy % (2**31))
    print("thin seed", seed)
    rng = np.random.default_rng(seed)
    for _ in range(6):
        img = rng.random((int(rng.integers(1, 12)), int(rng.integers(1, 40)))) < 0.6
        np.testing.assert_array_equal(morphology.thin(img, pes=64), sk_thin(img))
