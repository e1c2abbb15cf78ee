"""The detection threshold (``segment.object_level``) lies between the ground and the objects.

A regression: the spread of the ground was measured from the median to the 90th
percentile, so objects covering more than a tenth of the image put the level above
every grey (over 255) and the scene had no regions at all; measured then to the 10th
percentile as well (the smaller of the two), a dark runway over a tenth of the image as
well did the same.
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from host import scenes
from host.photointerp.segment import object_level, segment


@st.composite
def ground_and_object(draw):
    """A flat ground with uniform noise, one brighter band and one darker band (a runway),
    the ground at least 55 % of the image and the smaller band at most a fifth."""
    h = draw(st.integers(8, 64))
    w = draw(st.integers(8, 64))
    ground = draw(st.floats(40, 150))
    noise = draw(st.floats(0, 6))
    bright = draw(st.floats(ground + 6.5 * noise + 8, 255))
    dark = draw(st.floats(0, ground - 2 * noise - 8))
    cells = h * w
    area = draw(st.integers(1, int(0.45 * cells)))
    most_dark = int(0.45 * cells) - area
    if area > 0.2 * cells:
        most_dark = min(most_dark, int(0.2 * cells))
    dark_area = draw(st.integers(0, max(0, most_dark)))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    img = ground + rng.uniform(-noise, noise, (h, w))
    flat = img.reshape(-1)
    start = draw(st.integers(0, cells - area))
    flat[start:start + area] = bright          # a band of rows, cut at any column
    free = np.flatnonzero(flat != bright)
    first = draw(st.integers(0, len(free) - dark_area))
    flat[free[first:first + dark_area]] = dark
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
    # Scenes on which the old level was above 255 (415 and 438): no regions at all; on
    # the last, objects and a runway each cover over a tenth (level 252, no regions).
    for seed, size in ((5241, (512, 512)), (85, (200, 200)), (52771506, (512, 512))):
        image, truth = scenes.generate(seed, size=size)
        assert truth.objects
        seg = segment(image)
        assert seg.level < seg.enhanced.max(), (seed, seg.level)
        assert seg.regions, seed
