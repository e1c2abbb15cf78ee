"""The byte-mode grey programs (model v2) against their NumPy / SciPy references."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host import grey
from host.errors import UserError
from tests.strategies_grey import grey_cases, lookup_tables


@given(case=grey_cases(), table=lookup_tables())
def test_lut_is_the_table_indexed_by_the_image(case, table):
    image, pes = case
    assert (grey.lut(image, table, pes=pes) == grey.reference("lut", image, table)).all()


@given(case=grey_cases())
def test_histogram_counts_every_grey_level(case):
    image, pes = case
    assert (grey.histogram(image, pes=pes) == grey.reference("histogram", image)).all()


@given(case=grey_cases(), t=st.integers(0, 255))
def test_threshold_is_image_at_least_t(case, t):
    image, pes = case
    assert (grey.threshold(image, t, pes=pes) == grey.reference("threshold", image, t)).all()


@pytest.mark.parametrize("name", ["add", "minimum", "maximum"])
@given(case=grey_cases(), seed=st.integers(0, 2**32 - 1))
def test_byte_add_min_max_follow_their_references(name, case, seed):
    x, pes = case
    y = np.random.default_rng(seed).integers(0, 256, x.shape, dtype=np.uint8)
    got = getattr(grey, name)(x, y, pes=pes)
    assert (got == grey.reference(name, x, y)).all()


@pytest.mark.parametrize("name", ["erode3", "dilate3"])
@given(case=grey_cases())
def test_grey_erosion_and_dilation_3x3_match_scipy(name, case):
    image, pes = case
    assert (getattr(grey, name)(image, pes=pes) == grey.reference(name, image)).all()


def test_the_cycle_counts_are_those_the_programs_state():
    seed = int(np.random.default_rng().integers(0, 2**32))
    print("seed", seed)
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(3, 40)), int(rng.integers(1, 300))
    image = rng.integers(0, 256, (rows, cols), dtype=np.uint8)
    _, st_ = grey.erode3(image, pes=256, return_stats=True, layout="slices")
    slices = -(-cols // (256 // 8 - 2))
    inner = rows       # padded rows - 2
    assert st_["cycles"] == 3 + slices * (5 + 22 * (inner // 4) + 5 * (inner % 4)) + 1
    _, st_ = grey.lut(image, np.arange(256), pes=256, return_stats=True)
    slices = -(-cols // 32)
    assert st_["cycles"] == 2 + slices * (4 + 5 * rows) + 1
    _, st_ = grey.histogram(image, pes=256, return_stats=True)
    assert st_["cycles"] == 2 + slices * (4 + 10 * rows) + 1


@pytest.mark.parametrize("call, message", [
    (lambda: grey.lut(np.zeros((2, 2), np.uint8), np.arange(10)), "256 entries"),
    (lambda: grey.lut(np.zeros((2, 2), np.uint8), np.arange(256) + 1), "0..255"),
    (lambda: grey.erode3(np.zeros((2, 2), float)), "8-bit integer image"),
    (lambda: grey.erode3(np.zeros((2, 2), np.uint8), pes=16, layout="slices"),
     "pes must be a multiple of 8 from 24"),
    (lambda: grey.threshold(np.zeros((2, 2), np.uint8), 256), "t must be an int 0..255"),
    (lambda: grey.add(np.zeros((2, 2), np.uint8), np.zeros((2, 3), np.uint8)), "differ in "
                                                                                "shape"),
    (lambda: grey.lut(np.zeros((2, 200), np.uint8), np.arange(256), pes=8), "at most 16"),
    (lambda: grey.histogram(np.zeros((70000, 1), np.uint8), pes=8), "a group can count"),
])
def test_bad_input_is_one_user_error(call, message):
    with pytest.raises(UserError, match=message) as info:
        call()
    assert "\n" not in str(info.value)
