"""Property tests of the SciPy-named drop-in (host.morphology.ndimage, ndimage_grey): each
function against scipy.ndimage on edge images (single pixels at every border, widths around
the PE count, one-row images), structures of any size (off-centre, one-sided, even), and
every keyword: origin, border_value, mask, iterations, grey modes, cval, output."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage as ndi

from host import morphology
from host.morphology.ndimage import offsets
from tests.strategies_morphology import (
    grey_images,
    machine_and_edge_image,
    origins_for,
    scipy_structures,
)

#: reach (up to the structure side, 5) must leave a core column: pes > 2 * 5
MACHINES = (16, 24, 32)
MODES = ["reflect", "mirror", "nearest", "wrap", "constant"]


def _safe(kw: dict) -> dict:
    # SciPy 1.17's iterated non-brute-force binary_dilation can corrupt the heap
    return dict(kw, brute_force=True) if kw.get("iterations", 1) != 1 else kw


@st.composite
def binary_case(draw, op: str):
    pes, img = draw(machine_and_edge_image(max_rows=5, machines=MACHINES))
    struct = draw(scipy_structures())
    origin = draw(origins_for(struct.shape))
    # until-stable iterations only where they converge (the origin pixel is read)
    stable = (0, 0) in offsets(struct, origin, "and" if op == "erosion" else "or")
    iterations = draw(st.sampled_from([1, 2, 3] + ([-1, 0] if stable else [])))
    mask = None
    if draw(st.booleans()):
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        mask = rng.random(img.shape) < 0.7
    return pes, img, dict(structure=struct, origin=origin, iterations=iterations, mask=mask,
                          border_value=draw(st.integers(0, 1)))


@pytest.mark.parametrize("op", ["erosion", "dilation"])
@given(data=st.data())
def test_binary_erosion_and_dilation_equal_scipy(op, data):
    pes, img, kw = data.draw(binary_case(op))
    got = getattr(morphology, f"binary_{op}")(img, pes=pes, **kw)
    np.testing.assert_array_equal(got, getattr(ndi, f"binary_{op}")(img, **_safe(kw)))


@pytest.mark.parametrize("op", ["opening", "closing"])
@given(data=st.data())
def test_binary_opening_and_closing_equal_scipy(op, data):
    pes, img, kw = data.draw(binary_case("erosion" if op == "opening" else "dilation"))
    kw["iterations"] = abs(kw["iterations"]) or 1
    got = getattr(morphology, f"binary_{op}")(img, pes=pes, **kw)
    np.testing.assert_array_equal(got, getattr(ndi, f"binary_{op}")(img, **_safe(kw)))


@given(data=st.data())
def test_binary_propagation_equals_scipy(data):
    pes, img = data.draw(machine_and_edge_image(max_rows=5, machines=MACHINES))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    mask = rng.random(img.shape) < 0.6
    struct = data.draw(st.sampled_from([None, np.ones((3, 3), bool)]))
    got = morphology.binary_propagation(img, struct, mask, pes=pes)
    np.testing.assert_array_equal(got, ndi.binary_propagation(img, struct, mask))


@given(data=st.data())
def test_binary_hit_or_miss_equals_scipy(data):
    pes, img = data.draw(machine_and_edge_image(max_rows=5, machines=MACHINES))
    s1 = data.draw(scipy_structures(4))
    o1 = data.draw(origins_for(s1.shape))
    s2 = data.draw(st.one_of(st.none(), scipy_structures(4)))
    o2 = None if s2 is None else data.draw(origins_for(s2.shape))
    if s2 is not None and data.draw(st.booleans()):
        o2 = None if s2.shape != s1.shape else o2
    kw = dict(structure1=s1, structure2=s2, origin1=o1, origin2=o2)
    if s2 is not None and o2 is None and s2.shape != s1.shape:
        kw["origin2"] = 0
    np.testing.assert_array_equal(morphology.binary_hit_or_miss(img, pes=pes, **kw),
                                  ndi.binary_hit_or_miss(img, **kw))


GREY = ["grey_erosion", "grey_dilation", "grey_opening", "grey_closing",
        "morphological_gradient", "white_tophat", "black_tophat"]


@pytest.mark.parametrize("name", GREY)
@given(data=st.data())
def test_grey_functions_equal_scipy_in_every_mode(name, data):
    pes, img = data.draw(grey_images(machines=MACHINES))
    fp = data.draw(scipy_structures(4))
    kw = dict(origin=data.draw(origins_for(fp.shape)), mode=data.draw(st.sampled_from(MODES)),
              cval=data.draw(st.sampled_from([0, 7, 255])))
    if data.draw(st.booleans()):
        kw["footprint"] = fp
    else:
        kw["size"] = fp.shape
    got = getattr(morphology, name)(img, pes=pes, **kw)
    want = getattr(ndi, name)(img, **kw)
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("name", ["grey_erosion", "white_tophat", "morphological_gradient"])
@given(data=st.data())
def test_grey_output_arrays_are_filled_like_scipy(name, data):
    pes, img = data.draw(grey_images(machines=MACHINES))
    # SciPy itself refuses a float image into an integer output (np.subtract's casting)
    dtype = data.draw(st.sampled_from([np.float32] if img.dtype.kind == "f"
                                      else [np.int32, np.float32]))
    out1, out2 = np.zeros(img.shape, dtype), np.zeros(img.shape, dtype)
    getattr(morphology, name)(img, size=(2, 3), output=out1, pes=pes)
    getattr(ndi, name)(img, size=(2, 3), output=out2)
    np.testing.assert_array_equal(out1, out2)


@given(data=st.data())
def test_distance_transform_cdt_equals_scipy(data):
    pes, img = data.draw(machine_and_edge_image(max_rows=5, machines=MACHINES))
    img = ~img if data.draw(st.booleans()) else img
    metric = data.draw(st.sampled_from(["chessboard", "taxicab", "cityblock", "manhattan"]))
    np.testing.assert_array_equal(morphology.distance_transform_cdt(img, metric, pes=4 * pes),
                                  ndi.distance_transform_cdt(img, metric))


def test_a_structure_too_large_for_one_program_runs_as_several_per_step():
    # found with a random 63 x 63 structure: 'the program is too large: more than 25000
    # tokens' (one step was one program whatever the number of offsets)
    from host.morphology.binary_programs import offsets_programs
    rng = np.random.default_rng(8)
    s = rng.random((51, 51)) < 0.5
    img = rng.random((3, 5)) < 0.5
    mask = rng.random((3, 5)) < 0.6
    assert len(offsets_programs("or", offsets(s, (0, 0), "or"), masked=True)) > 1
    got = morphology.binary_dilation(img, structure=s, mask=mask, iterations=2, pes=64)
    np.testing.assert_array_equal(got, ndi.binary_dilation(img, structure=s, mask=mask,
                                                           iterations=2, brute_force=True))
    miss = (rng.random((51, 51)) < 0.02) & ~s
    got = morphology.binary_hit_or_miss(img, s, miss, pes=64)
    np.testing.assert_array_equal(got, ndi.binary_hit_or_miss(img, s, miss))


@pytest.mark.parametrize("name, ref", [("erode", "binary_erosion"), ("closing", "binary_closing"),
                                       ("hit_or_miss", "binary_hit_or_miss")])
def test_the_skimage_style_names_take_a_structure_too_large_for_one_program(name, ref):
    rng = np.random.default_rng(8)
    s = rng.random((51, 51)) < 0.5
    img = rng.random((3, 5)) < 0.5
    args = (s, (rng.random((51, 51)) < 0.02) & ~s) if name == "hit_or_miss" else (s,)
    np.testing.assert_array_equal(getattr(morphology, name)(img, *args, pes=64),
                                  getattr(ndi, ref)(img, *args))
