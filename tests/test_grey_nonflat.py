"""Grey morphology with non-flat structures on the emulated array equals scipy.ndimage:
the seven SciPy names, every mode, origins, one-sided footprints, image types, output=."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.ndimage as ndi
from hypothesis import given
from hypothesis import strategies as st

from host import morphology
from host.errors import UserError
from host.morphology.nonflat_reference import c_cast, reference_nonflat
from tests.strategies_nonflat import MODES, nonflat_images, structures

FUNCTIONS = ("grey_erosion", "grey_dilation", "grey_opening", "grey_closing",
             "morphological_gradient", "white_tophat", "black_tophat")


def _bytes(a: np.ndarray) -> np.ndarray:
    """bool results compared as their bytes (SciPy's C code stores 2 or 255 in them)."""
    return a.view(np.uint8) if a.dtype == bool else a


def _call(fn, lib, image, fp, s, origin, mode, cval, output, **kw):
    out = output.copy() if isinstance(output, np.ndarray) else output
    try:
        res = getattr(lib, fn)(image.copy(), footprint=fp, structure=s, output=out, mode=mode,
                               cval=cval, origin=origin, **kw)
    except TypeError as e:               # numpy refuses bool subtraction: both sides do
        return type(e), None
    return (res if out is None or not isinstance(out, np.ndarray) else out), out


@pytest.mark.parametrize("fn", FUNCTIONS)
@given(pes=st.sampled_from([8, 16]), data=st.data(), mode=st.sampled_from(MODES),
       cval=st.sampled_from([0.0, 1.0, 3.0, -2.0]),
       out_kind=st.sampled_from(["none", "dtype", "array"]))
def test_nonflat_structures_equal_scipy(fn, pes, data, mode, cval, out_kind):
    image = data.draw(nonflat_images(pes))
    # strips on 8 PEs leave a core for a reach of up to 3 columns (structures 3 wide)
    fp, s, origin = data.draw(structures(max_cols=3 if pes == 8 else 5))
    if image.dtype.kind == "u" and cval < 0:
        cval = 0.0                        # SciPy's C cast of a negative cval is undefined
    output = {"none": None, "dtype": np.float64,
              "array": np.zeros(image.shape, image.dtype)}[out_kind]
    want, _ = _call(fn, ndi, image, fp, s, origin, mode, cval, output)
    got, _ = _call(fn, morphology, image, fp, s, origin, mode, cval, output, pes=pes)
    if isinstance(want, type):
        assert got is want
        return
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(_bytes(got), _bytes(want))


@given(data=st.data(), case=structures(), mode=st.sampled_from(MODES),
       op=st.sampled_from(["min", "max"]))
def test_the_numpy_reference_equals_scipy(data, case, mode, op):
    image = data.draw(nonflat_images(8))
    fp, s, origin = case
    fn = ndi.grey_erosion if op == "min" else ndi.grey_dilation
    want = fn(image, footprint=fp, structure=s, mode=mode, cval=1.0, origin=origin)
    got = reference_nonflat(op, image, fp, np.asarray(s, np.float64), mode, 1.0, origin,
                            image.dtype)
    np.testing.assert_array_equal(_bytes(got), _bytes(want))


@pytest.mark.parametrize("op", ["grey_erosion", "grey_dilation"])
def test_cycles_are_the_programs_closed_form_once_per_strip(op):
    rng = np.random.default_rng(11)
    image = rng.integers(0, 200, (7, 40)).astype(np.uint8)
    s = rng.integers(-2, 3, (3, 3)).astype(float)
    out, stats = getattr(morphology, op)(image, structure=s, pes=16, return_stats=True)
    np.testing.assert_array_equal(out, getattr(ndi, op)(image, structure=s))
    constant, per_row = stats["cycles_formula"]
    assert stats["strips"] > 1
    # the extension of the image by the mode (in the first and last strips) apart
    assert stats["cycles"] == stats["strips"] * (constant + 1 + per_row * (7 + 2)) + \
        stats["extension_cycles"]


def test_wider_sums_run_in_wider_planes():
    image = np.array([[0, 200, 255], [7, 9, 100]], np.int16)
    s = np.array([[0, 300, -40]], float)
    out, stats = morphology.grey_dilation(image, structure=s, pes=8, return_stats=True)
    np.testing.assert_array_equal(out, ndi.grey_dilation(image, structure=s))
    assert stats["bits"] == 10               # sums span -40 .. 555


def test_a_long_program_with_the_modes_extension_is_split_within_the_token_limit():
    # found by a fresh run's random seed: 16 wrapping translates of 17-bit sums came to
    # 24,924 tokens, under the estimate's split but over the assembler's 25,000 once the
    # reflect extension was put in front
    image = np.array([[3]], np.uint16)
    s = np.array([[4, -4, -3, 2], [-4, 3, 0, -3], [1, -3, 1, -3], [4, -4, 1, -3]], float)
    kw = dict(footprint=np.ones((4, 4), bool), structure=s, origin=(-1, -2), mode="reflect")
    out, stats = morphology.grey_erosion(image, pes=16, return_stats=True, **kw)
    np.testing.assert_array_equal(out, ndi.grey_erosion(image, **kw))
    assert stats["bits"] == 17


def test_the_token_count_is_the_assemblers():
    from asm import AsmError, assemble
    from asm.source_text import MAX_TOKENS, count_tokens
    line = "        ld   a, 0\n"               # 5 tokens: ld, a, the comma, 0, the line end
    n = (MAX_TOKENS - count_tokens("        halt\n")) // 5
    fits = line * n + "        halt\n"
    assert MAX_TOKENS - 5 < count_tokens(fits) <= MAX_TOKENS
    assemble(fits)
    over = line * (n + 1) + "        halt\n"
    assert count_tokens(over) > MAX_TOKENS
    with pytest.raises(AsmError, match="tokens"):
        assemble(over)


@pytest.mark.parametrize("image, s, why", [
    (np.array([[2**31 - 2, 0]], np.int32), [[5, 0]], "range"),
    (np.array([[1e8, 3.0]], np.float32), [[1.0, 3.0]], "round"),
    (np.array([[0, 2**24]], np.int64), [[0, 1]], "24-bit"),
    (np.array([[0.1, 0.2]]), [[1.0, 0.0]], "multiples"),
])
def test_sums_the_array_cannot_hold_exactly_are_refused_with_the_reason(image, s, why):
    with pytest.raises(UserError, match=why):
        morphology.grey_dilation(image, structure=np.array(s, float), pes=8)


def test_a_structure_of_another_shape_than_the_footprint_is_refused():
    with pytest.raises(UserError, match="differs"):
        morphology.grey_erosion(np.zeros((3, 3), np.uint8), footprint=np.ones((3, 3)),
                                structure=np.ones((2, 2)), pes=8)


@pytest.mark.parametrize("dtype", [bool, np.uint8, np.int8, np.int16, np.uint16, np.int32,
                                   np.uint32, np.int64, np.uint64, np.float32])
def test_c_cast_converts_out_of_range_doubles_as_scipys_output_does(dtype):
    x = np.array([[-1.0, -256.0, 256.0, 70000.0, 2.5, -2.5, -3e9, 5e9, 0.0]])
    # a 1 x 1 zero structure: SciPy's kernel returns the double and converts it
    want = ndi.grey_dilation(x, structure=np.zeros((1, 1)), output=dtype)
    np.testing.assert_array_equal(_bytes(c_cast(x, dtype)), _bytes(want))
