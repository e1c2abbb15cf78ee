"""scipy.ndimage.distance_transform_cdt exactly, indices included: the plain-Python reference
of SciPy's pass, the array program (host.morphology.chamfer) and the SciPy-named function
(host.morphology.ndimage_cdt)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.ndimage as ndi
from hypothesis import given
from hypothesis import strategies as st

from host import morphology
from host.errors import UserError
from host.morphology import chamfer
from host.morphology.ndimage_cdt import distance_transform_cdt, metric_structure
from host.morphology.stacks import each
from tests.strategies_cdt import boolean_metrics, cdt_cases, number_metrics

ALL_ELEMENTS = [tuple(bool((k >> i) & 1) for i in range(4)) for k in range(16)]


def _metric_of(elements) -> np.ndarray:
    m = np.zeros(9, bool)
    m[:4] = elements
    m[4] = True
    return m.reshape(3, 3)


# --- the reference ------------------------------------------------------------------------
@given(case=cdt_cases(), metric=boolean_metrics())
def test_the_reference_equals_scipy(case, metric):
    img, _ = case
    d, i = ndi.distance_transform_cdt(img, metric, return_indices=True)
    rd, ri = chamfer.reference_cdt(img, chamfer.metric_elements(metric))
    np.testing.assert_array_equal(rd, d)
    np.testing.assert_array_equal(ri, i)


def test_the_reference_equals_scipy_for_every_boolean_metric():
    seed = int(np.random.SeedSequence().entropy % 2**32)
    print("seed", seed)
    rng = np.random.default_rng(seed)
    img = rng.random((6, 7)) < 0.8
    for k in range(512):
        metric = np.array([(k >> b) & 1 for b in range(9)], bool).reshape(3, 3)
        d, i = ndi.distance_transform_cdt(img, metric, return_indices=True)
        rd, ri = chamfer.reference_cdt(img, chamfer.metric_elements(metric))
        assert np.array_equal(rd, d) and np.array_equal(ri, i), (k, seed)


# --- the array ------------------------------------------------------------------------------
@pytest.mark.parametrize("elements", ALL_ELEMENTS, ids=lambda e: "".join("01"[x] for x in e))
@given(case=cdt_cases())
def test_the_array_equals_scipy_for_every_element_set(elements, case):
    img, pes = case
    metric = _metric_of(elements)
    d, i = ndi.distance_transform_cdt(img, metric, return_indices=True)
    (ad, ai), stats = distance_transform_cdt(img, metric, return_indices=True, pes=pes,
                                             return_stats=True)
    np.testing.assert_array_equal(ad, d)
    np.testing.assert_array_equal(ai, i)
    assert ad.dtype == np.int32 and ai.dtype == np.int32
    assert stats["cycles"] > 0


@given(case=cdt_cases(), metric=boolean_metrics() | number_metrics(),
       which=st.sampled_from(["distances", "indices", "both"]))
def test_the_array_equals_scipy_for_any_metric(case, metric, which):
    img, pes = case
    kw = {"return_distances": which != "indices", "return_indices": which != "distances"}
    want = ndi.distance_transform_cdt(img, metric, **kw)
    got = distance_transform_cdt(img, metric, pes=pes, **kw)
    if which == "both":
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])
    else:
        np.testing.assert_array_equal(got, want)


def test_every_boolean_metric_on_the_array():
    seed = int(np.random.SeedSequence().entropy % 2**32)
    print("seed", seed)
    rng = np.random.default_rng(seed)
    img = rng.random((3, 9)) < 0.75
    for k in range(512):
        metric = np.array([(k >> b) & 1 for b in range(9)], bool).reshape(3, 3)
        d, i = ndi.distance_transform_cdt(img, metric, return_indices=True)
        ad, ai = distance_transform_cdt(img, metric, return_indices=True, pes=8)
        assert np.array_equal(ad, d) and np.array_equal(ai, i), (k, seed)


def test_a_float_metric_and_an_int_metric_are_read_as_scipy_reads_them():
    # float 1.0: the first four bytes are 0; int16 1: bytes 1, 0, 1, 0; int16 256: 0, 1, 0, 1
    assert metric_structure(np.ones((3, 3))).ravel()[:4].tolist() == [False] * 4
    assert metric_structure(np.ones((3, 3), np.int16)).ravel()[:4].tolist() == [
        True, False, True, False]
    assert metric_structure(np.full((3, 3), 256, ">i2")).ravel()[:4].tolist() == [
        False, True, False, True]
    img = np.ones((5, 6), bool)
    img[2, 3] = False
    for metric in (np.ones((3, 3)), np.ones((3, 3), np.int16), np.full((3, 3), 256, np.int16),
                   np.asfortranarray(np.arange(9, dtype=np.int8).reshape(3, 3))):
        d, i = ndi.distance_transform_cdt(img, metric, return_indices=True)
        ad, ai = distance_transform_cdt(img, metric, return_indices=True, pes=8)
        np.testing.assert_array_equal(ad, d)
        np.testing.assert_array_equal(ai, i)


def test_one_row_one_column_and_wide_images():
    seed = int(np.random.SeedSequence().entropy % 2**32)
    print("seed", seed)
    rng = np.random.default_rng(seed)
    for shape, pes in (((1, 17), 8), ((11, 1), 8), ((1, 1), 8), ((2, 40), 8), ((3, 33), 16)):
        img = rng.random(shape) < 0.7
        for metric in ("chessboard", "taxicab", rng.random((3, 3)) < 0.5):
            d, i = ndi.distance_transform_cdt(img, metric, return_indices=True)
            ad, ai = distance_transform_cdt(img, metric, return_indices=True, pes=pes)
            assert np.array_equal(ad, d) and np.array_equal(ai, i), (shape, seed)


# --- keywords, outputs in place, errors ----------------------------------------------------
def test_distances_and_indices_in_place_like_scipy():
    img = np.ones((4, 6), bool)
    img[1, 4] = False
    dist, ind = np.zeros((4, 6), np.int32), np.zeros((2, 4, 6), np.int32)
    want_d, want_i = ndi.distance_transform_cdt(img, "taxicab", return_indices=True)
    assert distance_transform_cdt(img, "taxicab", return_indices=True, distances=dist,
                                  indices=ind, pes=8) is None
    np.testing.assert_array_equal(dist, want_d)
    np.testing.assert_array_equal(ind, want_i)
    ind2 = np.zeros((2, 4, 6), np.int32)
    out = distance_transform_cdt(img, "taxicab", return_indices=True, indices=ind2, pes=8)
    np.testing.assert_array_equal(out, want_d)
    np.testing.assert_array_equal(ind2, want_i)
    only = distance_transform_cdt(img, return_distances=False, return_indices=True, pes=8)
    np.testing.assert_array_equal(
        only, ndi.distance_transform_cdt(img, return_distances=False, return_indices=True))


@pytest.mark.parametrize("kwargs, message", [
    ({"return_distances": False}, "at least one of return_distances/return_indices"),
    ({"distances": np.zeros((3, 4), np.int32), "return_distances": False},
     "return_distances must be True if distances is supplied"),
    ({"indices": np.zeros((2, 3, 4), np.int32)},
     "return_indices must be True if indices is supplied"),
    ({"distances": np.zeros((3, 4))}, "distances must be of int32 type"),
    ({"distances": np.zeros((3, 5), np.int32)}, "distances has wrong shape"),
    ({"indices": np.zeros((2, 3, 4)), "return_indices": True}, "indices array must be int32"),
    ({"indices": np.zeros((3, 3, 4), np.int32), "return_indices": True},
     "indices array has wrong shape"),
    ({"metric": "euclid"}, "invalid metric provided"),
    ({"metric": np.ones((2, 3))}, "metric sizes must be equal to 3"),
    ({"metric": np.ones(3)}, "1-D metric for a 2-D image"),
    ({"metric": np.ones((3, 3), object)}, "not a number type"),
])
def test_scipys_errors_are_one_line_user_errors(kwargs, message):
    img = np.ones((3, 4), bool)
    img[0, 0] = False
    with pytest.raises(UserError, match=message):
        distance_transform_cdt(img, pes=8, **kwargs)
    if "1-D" not in message and "number type" not in message:
        with pytest.raises((RuntimeError, ValueError), match=message.split(" (")[0]):
            ndi.distance_transform_cdt(img, **kwargs)


def test_a_3d_input_is_refused_and_a_stack_runs_image_by_image():
    stack = np.ones((2, 4, 5), bool)
    stack[0, 1, 1] = False
    stack[1, 3, 4] = False
    with pytest.raises(UserError, match="3-D"):
        distance_transform_cdt(stack, pes=8)
    metric = np.array([[1, 0, 1], [1, 1, 0], [0, 0, 0]], bool)
    d, i = each(distance_transform_cdt, stack, metric, return_indices=True, pes=16)
    for k in range(2):
        want_d, want_i = ndi.distance_transform_cdt(stack[k], metric, return_indices=True)
        np.testing.assert_array_equal(d[k], want_d)
        np.testing.assert_array_equal(i[k], want_i)


# --- cycles ----------------------------------------------------------------------------------
@given(case=cdt_cases(), elements=st.sampled_from(ALL_ELEMENTS), indices=st.booleans())
def test_cycles_are_the_formula_and_deterministic(case, elements, indices):
    img, pes = case
    d1, f1, s1 = chamfer.run_chamfer(img, elements, pes=pes, indices=indices)
    d2, f2, s2 = chamfer.run_chamfer(img, elements, pes=pes, indices=indices)
    assert s1["cycles"] == s2["cycles"]
    np.testing.assert_array_equal(d1, d2)
    assert (f1 is None) == (f2 is None) == (not indices)
    if indices:
        np.testing.assert_array_equal(np.stack(f1), np.stack(f2))
    const, per_row = s1["cycles_formula"]
    if img.shape[1] <= pes:
        assert s1["cycles"] == chamfer.predicted_cycles(img, elements, indices)
        assert s1["cycles"] <= const + per_row * img.shape[0]
    else:  # one session of subsections: every array instruction runs once per subsection
        assert s1["subsections"] == -(-img.shape[1] // pes)
        assert s1["cycles"] > 0


def test_the_public_names_are_the_same_function():
    from host.morphology import ndimage_grey

    assert morphology.distance_transform_cdt is distance_transform_cdt
    assert ndimage_grey.distance_transform_cdt is distance_transform_cdt


def test_an_image_wider_than_one_machine_session_is_refused():
    # 8 PEs: at most 64 subsections, 512 columns; the erosion program would use host strips
    img = np.ones((2, 513), bool)
    img[0, 0] = False
    with pytest.raises(UserError, match="does not fit one machine session"):
        distance_transform_cdt(img, return_indices=True, pes=8)
