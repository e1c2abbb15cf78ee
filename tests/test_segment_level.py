"""The detection threshold (``segment.object_level``) lies between the ground and the objects.

A regression: the spread of the ground was measured from the median to the 90th
percentile, so objects covering more than a tenth of the image put the level above
every grey (over 255) and the scene had no regions at all.
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from host import scenes
from host.photointerp.segment import object_level, segment


@st.composite
def ground_and_object(draw):
    """A flat ground with uniform noise and one brighter block covering up to 45 %."""
    h = draw(st.integers(8, 64))
    w = draw(st.integers(8, 64))
    ground = draw(st.floats(0, 150))
    noise = draw(st.floats(0, 12))
    bright = draw(st.floats(ground + 3.5 * noise + 8, 255))
    cells = h * w
    area = draw(st.integers(1, int(0.45 * cells)))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    img = ground + rng.uniform(-noise, noise, (h, w))
    flat = img.reshape(-1)
    start = draw(st.integers(0, cells - area))
    flat[start:start + area] = bright          # a band of rows, cut at any column
    return img, ground, noise, bright


@settings(max_examples=300, deadline=None)
@given(ground_and_object())
def test_level_between_ground_and_object(case):
    img, ground, noise, bright = case
    level = object_level(img)
    assert ground + noise < level < bright, (level, ground, noise, bright)


def test_half_the_image_one_object_is_one_region():
    img = np.full((48, 64), 80, np.uint8)
    img[6:30, 4:60] = 210                      # 44 % of the image
    seg = segment(img)
    assert seg.level < 210
    assert len(seg.regions) == 1


def test_generated_scenes_with_large_objects_have_regions():
    # Two scenes on which the old level was above 255 (415 and 438): no regions at all.
    for seed, size in ((5241, (512, 512)), (85, (200, 200))):
        image, truth = scenes.generate(seed, size=size)
        assert truth.objects
        seg = segment(image)
        assert seg.level < seg.enhanced.max(), (seed, seg.level)
        assert seg.regions, seed
