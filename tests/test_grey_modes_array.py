"""SciPy's boundary modes done by the array program (host.morphology.grey_modes): the index
rule against SciPy itself, the guard region the program fills against np.pad with exact
cycles, the grey functions (flat and non-flat) against scipy.ndimage in every mode with
cval, origins, off-centre and one-sided footprints, widths 1, pes - 1, pes, pes + 1,
2 pes + 1, one-row and one-column images and images smaller than the footprint; and that
the host writes the image, not a padded one."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage as ndi

from host import morphology
from host.errors import UserError
from host.morphology import grey_modes
from host.morphology.footprints import Footprint
from host.morphology.generator import grey_program
from host.morphology.ndimage import PAD_MODES
from host.morphology.source import Source
from host.morphology.strips import run_once, run_session
from tests.scipy_grey_reference import scipy_grey
from tests.strategies_morphology import hard_footprints, origins_for, scipy_structures

MODES = sorted(PAD_MODES)


@st.composite
def shapes(draw, machines=(8, 16)):
    """(pes, rows, cols): one-row, one-column, and widths around the PE count."""
    pes = draw(st.sampled_from(machines))
    rows = draw(st.sampled_from([1, 2, 3, 6]))
    cols = draw(st.sampled_from([1, 2, pes - 1, pes, pes + 1, 2 * pes + 1]))
    return pes, rows, cols


@st.composite
def grey_case(draw):
    """(pes, image, kwargs) for grey_erosion / grey_dilation with a flat footprint."""
    pes, rows, cols = draw(shapes())
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    dtype = draw(st.sampled_from([np.uint8, np.int16, np.float64]))
    img = rng.integers(0, draw(st.sampled_from([3, 256])), (rows, cols))
    img = (img * 1.5 if dtype == np.float64 else img).astype(dtype)
    fp = draw(scipy_structures(7))
    cvals = [0, 7, 255] + ([-3.5, 2.25, 1e6] if dtype == np.float64 else
                           [-3] if dtype == np.int16 else [])
    kw = dict(origin=draw(origins_for(fp.shape)), mode=draw(st.sampled_from(MODES)),
              cval=draw(st.sampled_from(cvals)))
    if draw(st.booleans()):
        kw["footprint"] = fp
    else:
        kw["size"] = fp.shape
    return pes, img, kw


@pytest.mark.parametrize("mode", MODES)
def test_source_index_is_the_index_scipy_reads(mode):
    if PAD_MODES[mode] == "constant":
        with pytest.raises(ValueError):
            grey_modes.source_index(0, 3, mode)
        return
    r = 23
    for n in range(1, 7):
        for d in range(-r, r + 1):
            # correlating with a one at offset d reads input[x + d] through the mode
            w = np.zeros(2 * r + 1)
            w[r + d] = 1
            got = ndi.correlate1d(np.arange(n, dtype=float), w, mode=mode)
            want = [grey_modes.source_index(x + d, n, mode) for x in range(n)]
            assert got.tolist() == want, (n, d)


@given(data=st.data())
def test_the_program_fills_the_guard_region_like_np_pad_in_exact_cycles(data):
    pes = data.draw(st.sampled_from([8, 16]))
    h, w = data.draw(st.integers(1, 7)), data.draw(st.integers(1, 2 * pes + 1))
    ry, rx = data.draw(st.integers(0, 6)), data.draw(st.integers(0, 6))
    mode = data.draw(st.sampled_from(MODES))
    bits = data.draw(st.sampled_from([1, 3, 8, 12]))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    img = rng.integers(0, 2**bits, (h, w)).astype(np.uint16)
    constant = PAD_MODES[mode] == "constant"
    fill = int(rng.integers(0, 2**bits)) if constant else None
    src = Source("extension only")
    src.input("SRC", bits=bits)
    src.output("SRC", bits=bits)
    ext = grey_modes.plan(h, w, ry, rx, mode, fill, bits)
    plane = grey_modes.lay_out(img, ry, rx)
    text = ext.apply(src).text()
    if plane.shape[1] <= pes:
        (out,), stats = run_once(text, {"SRC": plane}, ["SRC"], pes)
        k = 1
    else:
        (out,), stats = run_session(text, {"SRC": plane}, ["SRC"], pes)
        k = stats["subsections"]
    pad = ((ry, ry), (rx, rx))
    want = (np.pad(img, pad, mode="constant", constant_values=fill) if constant
            else np.pad(img, pad, mode=PAD_MODES[mode]))
    np.testing.assert_array_equal(out, want)
    assert stats["cycles"] == ext.cycles(k) + 1          # + halt


@pytest.mark.parametrize("name", ["grey_erosion", "grey_dilation"])
@given(data=st.data())
def test_flat_grey_equals_scipy_in_every_mode(name, data):
    pes, img, kw = data.draw(grey_case())
    if img.dtype.kind in "iu" and not np.iinfo(img.dtype).min <= kw["cval"] <= \
            np.iinfo(img.dtype).max:
        with pytest.raises(UserError, match="cval"):
            getattr(morphology, name)(img, pes=pes, **kw)
        return
    got = getattr(morphology, name)(img, pes=pes, **kw)
    want = getattr(ndi, name)(img, **kw)
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("name", ["grey_erosion", "grey_dilation"])
@settings(max_examples=10)
@given(data=st.data())
def test_flat_grey_by_footprints_up_to_15x15_equals_scipy(name, data):
    # random footprints this large make programs past the assembler's token limit; they
    # run as several programs over bands of the footprint's rows
    pes = data.draw(st.sampled_from([8, 16]))
    rows = data.draw(st.sampled_from([1, 2, 5]))
    cols = data.draw(st.sampled_from([1, pes - 1, pes + 1]))
    fp = data.draw(hard_footprints(15, odd=False))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    img = rng.integers(0, 256, (rows, cols)).astype(np.uint8)
    kw = dict(footprint=fp, origin=data.draw(origins_for(fp.shape)),
              mode=data.draw(st.sampled_from(MODES)), cval=7)
    np.testing.assert_array_equal(getattr(morphology, name)(img, pes=pes, **kw),
                                  scipy_grey(name, img, **kw))


@pytest.mark.parametrize("name", ["grey_erosion", "grey_dilation"])
@pytest.mark.parametrize("rows, height, dy", [(2, 17, -8), (2, 31, -12), (3, 31, -12),
                                              (3, 25, -12)])
def test_the_reflect_rule_far_outside_a_short_image(name, rows, height, dy):
    # SciPy itself reads outside its input here (a footprint's reach at least four times
    # the image's side, offsets a multiple of twice the side: tests/scipy_grey_reference.py);
    # the array gives the reflect rule's value, which SciPy gives on the padded image
    img = np.arange(10, 10 * rows + 10, 10, dtype=np.uint8).reshape(rows, 1)
    fp = np.zeros((height, 1), bool)
    fp[height // 2 + dy, 0] = True
    got = getattr(morphology, name)(img, footprint=fp, pes=8)
    pad = np.pad(img, ((height // 2, height // 2), (0, 0)), mode="symmetric")
    want = getattr(ndi, name)(pad, footprint=fp)[height // 2:height // 2 + rows]
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(got, scipy_grey(name, img, footprint=fp))


@pytest.mark.parametrize("name, ref", [("grey_erosion", "grey_erosion"),
                                       ("grey_erode", "grey_erosion"),
                                       ("grey_dilate", "grey_dilation")])
def test_a_footprint_too_long_for_one_program_runs_as_several(name, ref):
    # found by a random 15x15 footprint: 'the program is too large: more than 25000
    # tokens' (the flat grey program was one program whatever its length)
    rng = np.random.default_rng(5)
    fp = rng.random((15, 15)) < 0.5
    img = rng.integers(0, 256, (5, 10)).astype(np.uint8)
    kw = {} if name.endswith("e") else dict(mode="wrap")
    out, stats = getattr(morphology, name)(img, footprint=fp, pes=32, return_stats=True, **kw)
    np.testing.assert_array_equal(out, getattr(ndi, ref)(img, footprint=fp, **kw))
    # several programs on each strip (wrap: on the one session of subsections)
    parts = 1 if "subsections" in stats else stats["strips"]
    assert stats["runs"] >= 2 * parts


@pytest.mark.parametrize("name", ["grey_opening", "morphological_gradient", "black_tophat"])
@given(data=st.data())
def test_functions_built_on_them_equal_scipy(name, data):
    pes, img, kw = data.draw(grey_case())
    kw["cval"] = 7
    np.testing.assert_array_equal(getattr(morphology, name)(img, pes=pes, **kw),
                                  getattr(ndi, name)(img, **kw))


@pytest.mark.parametrize("op", ["grey_erosion", "grey_dilation"])
@given(data=st.data())
def test_non_flat_grey_equals_scipy_in_every_mode(op, data):
    pes, rows, cols = data.draw(shapes())
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    img = rng.integers(0, 200, (rows, cols)).astype(np.uint8)
    fp = data.draw(scipy_structures(4))
    s = rng.integers(-3, 4, fp.shape).astype(float)
    kw = dict(structure=s, footprint=fp, origin=data.draw(origins_for(fp.shape)),
              mode=data.draw(st.sampled_from(MODES)), cval=data.draw(st.sampled_from([0, 9])))
    np.testing.assert_array_equal(getattr(morphology, op)(img, pes=pes, **kw),
                                  getattr(ndi, op)(img, **kw))


def test_a_float_cval_is_ranked_among_the_image_values():
    img = np.array([[0.5, 2.0, 0.5]])
    # -1.5 is below every value (rank 0), 1.0 between them (rank 1)
    assert morphology.grey_erosion(img, size=3, mode="constant", cval=-1.5,
                                   pes=8).tolist() == [[-1.5] * 3]
    got = morphology.grey_dilation(img, size=(1, 3), mode="constant", cval=1.0, pes=8)
    np.testing.assert_array_equal(got, ndi.grey_dilation(img, size=(1, 3), mode="constant",
                                                         cval=1.0))
    assert morphology.grey_erosion(img, size=(1, 3), mode="constant", cval=1.0,
                                   pes=8).tolist() == [[0.5, 0.5, 0.5]]


@pytest.mark.parametrize("mode", MODES)
def test_the_host_writes_the_image_into_a_zero_plane(mode, monkeypatch):
    rng = np.random.default_rng(5)
    img = rng.integers(1, 250, (4, 5)).astype(np.uint8)
    seen = []

    def spy(source, inputs, outputs, pes, subsections=1):
        seen.append(inputs["SRC"].copy())
        return run_once(source, inputs, outputs, pes, subsections)

    monkeypatch.setattr(grey_modes, "run_once", spy)
    fp = np.zeros((3, 5), bool)
    fp[0, 0] = fp[2, 4] = fp[1, 2] = True            # not symmetric: no neutral border
    got = morphology.grey_erosion(img, footprint=fp, mode=mode, cval=3, pes=16)
    np.testing.assert_array_equal(got, ndi.grey_erosion(img, footprint=fp, mode=mode,
                                                        cval=3))
    (plane,) = seen
    ranks = np.unique(img, return_inverse=True)[1].reshape(img.shape)
    if PAD_MODES[mode] == "constant":
        ranks = np.unique(np.append(img, 3), return_inverse=True)[1][:img.size].reshape(
            img.shape)
    assert plane.shape == (4 + 2, 5 + 4)
    np.testing.assert_array_equal(plane[1:5, 2:7], ranks)
    inner = np.zeros(plane.shape, bool)
    inner[1:5, 2:7] = True
    assert not plane[~inner].any()                    # the guard region is zero


def test_non_flat_keys_are_written_unextended_too(monkeypatch):
    seen = []

    def spy(source, inputs, outputs, pes, subsections=1):
        seen.append(inputs["SRC"].copy())
        return run_once(source, inputs, outputs, pes, subsections)

    monkeypatch.setattr(grey_modes, "run_once", spy)
    img = np.array([[3, 9, 4], [8, 1, 6]], np.uint8)
    s = np.array([[0, 1, 0], [2, 0, 1], [0, 1, 0]], float)
    got = morphology.grey_dilation(img, structure=s, mode="mirror", pes=8)
    np.testing.assert_array_equal(got, ndi.grey_dilation(img, structure=s, mode="mirror"))
    plane = seen[0]
    assert plane.shape == (4, 5) and not plane[0].any() and not plane[:, 0].any()
    assert not plane[-1].any() and not plane[:, -1].any()


def test_extension_cycles_are_the_stats_beyond_the_programs_closed_form():
    img = np.random.default_rng(2).integers(0, 256, (9, 12)).astype(np.uint8)
    for mode in MODES:
        out, st_ = morphology.grey_erosion(img, size=3, mode=mode, pes=16, return_stats=True)
        np.testing.assert_array_equal(out, ndi.grey_erosion(img, size=3, mode=mode))
        base = grey_program(Footprint(np.ones((3, 3), bool), "array", None), "min")
        assert st_["cycles"] == base.total_cycles(9 + 2) + st_["extension_cycles"]
        assert st_["extension_cycles"] > 0


def test_wide_images_run_in_strips_and_wrap_in_one_session():
    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, (5, 2 * 16 + 1)).astype(np.uint8)
    fp = np.ones((3, 5), bool)
    fp[0, 4] = False
    _, st_ = morphology.grey_dilation(img, footprint=fp, mode="reflect", pes=16,
                                      return_stats=True)
    assert st_["strips"] > 1 and "subsections" not in st_
    out, st_ = morphology.grey_dilation(img, footprint=fp, mode="wrap", pes=16,
                                        return_stats=True)
    np.testing.assert_array_equal(out, ndi.grey_dilation(img, footprint=fp, mode="wrap"))
    assert st_["subsections"] == 3


def test_wrap_wider_than_one_session_is_refused_in_one_line():
    img = np.zeros((2, 8 * 64), np.uint8)
    with pytest.raises(UserError, match="does not fit one machine session") as e:
        morphology.grey_erosion(img, size=3, mode="wrap", pes=8)
    assert "\n" not in str(e.value)
    # the other modes take the guard columns from the strip itself
    out = morphology.grey_erosion(img, size=3, mode="mirror", pes=8)
    assert out.shape == img.shape


@pytest.mark.parametrize("mode, pes", [("mirror", 32), ("wrap", 32), ("nearest", 64)])
def test_a_non_flat_program_in_several_runs_hands_the_extended_image_on(mode, pes):
    rng = np.random.default_rng(8)
    img = rng.integers(0, 256, (6, 40)).astype(np.uint8)
    s = rng.integers(-3, 4, (5, 5)).astype(float)
    out, st_ = morphology.grey_dilation(img, structure=s, mode=mode, pes=pes,
                                        return_stats=True)
    np.testing.assert_array_equal(out, ndi.grey_dilation(img, structure=s, mode=mode))
    parts = 1 if "subsections" in st_ else st_["strips"]
    # more than one program run in each strip (or the session): the chunks
    assert st_["runs"] % parts == 0 and st_["runs"] // parts > 1


@pytest.mark.parametrize("name", ["grey_erosion", "grey_erode"])
def test_a_footprint_reaching_more_rows_than_the_spare_ones(name):
    # found with a random 63 x 63 footprint: 'address -1 out of range' (the programs kept
    # 16 spare rows below the planes, whatever the footprint's reach)
    rng = np.random.default_rng(2)
    fp = np.zeros((41, 1), bool)
    fp[0, 0] = fp[40, 0] = True
    img = rng.integers(0, 256, (50, 3)).astype(np.uint8)
    got = getattr(morphology, name)(img, footprint=fp, pes=8)
    np.testing.assert_array_equal(got, ndi.grey_erosion(img, footprint=fp))
