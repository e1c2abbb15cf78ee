"""The blocked-layout grey 3x3 erosion / dilation (model v2) against SciPy, and its cycles."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage

import asm
from host import grey
from host.errors import UserError
from host.grey_blocked import (
    blocked_cycles,
    blocked_layout,
    blocked_slices,
    dilate3_blocked,
    erode3_blocked,
    image_from_blocked,
)
from tests.strategies_grey_blocked import blocked_cases

OPS = {"erode3": (erode3_blocked, ndimage.grey_erosion),
       "dilate3": (dilate3_blocked, ndimage.grey_dilation)}


@pytest.mark.parametrize("name", sorted(OPS))
@given(case=blocked_cases())
def test_blocked_erosion_and_dilation_equal_scipy_and_the_cycle_formula(name, case):
    image, pes, unroll = case
    run, ref = OPS[name]
    out, stats = run(image, pes=pes, unroll=unroll, return_stats=True)
    assert out.dtype == np.uint8 and out.shape == image.shape
    assert (out == ref(image, size=3)).all()
    slices = blocked_slices(image.shape[1], pes // 8)
    assert stats["cycles"] == blocked_cycles(image.shape[0], slices, unroll)


@pytest.mark.parametrize("shape", [(1, 1), (1, 9), (9, 1), (2, 2), (3, 257), (47, 8)])
@pytest.mark.parametrize("name", sorted(OPS))
def test_one_row_one_column_and_tiny_images(name, shape):
    seed = int(np.random.default_rng().integers(0, 2**32))
    print("seed", seed)
    image = np.random.default_rng(seed).integers(0, 256, shape, dtype=np.uint8)
    run, ref = OPS[name]
    assert (run(image, pes=256) == ref(image, size=3)).all()


@given(rows=st.integers(1, 6), cols=st.integers(1, 200), groups=st.integers(1, 40),
       fill=st.integers(0, 255), seed=st.integers(0, 2**32 - 1))
def test_the_layout_puts_column_x_in_group_x_div_s_slice_x_mod_s(rows, cols, groups, fill,
                                                                 seed):
    image = np.random.default_rng(seed).integers(0, 256, (rows, cols), dtype=np.uint8)
    slices = -(-cols // groups)
    if slices > grey.MAX_SLICES:
        with pytest.raises(UserError, match="at most 16"):
            blocked_layout(image, groups, fill)
        return
    lay = blocked_layout(image, groups, fill)
    assert lay.shape == (slices, rows, groups)
    x = np.arange(groups * slices)
    inside = x < cols
    assert (lay[x[inside] % slices, :, x[inside] // slices] == image.T).all()
    assert (lay[x[~inside] % slices, :, x[~inside] // slices] == fill).all()
    assert (image_from_blocked(lay, cols) == image).all()


def test_host_grey_uses_the_blocked_layout_by_default_and_keeps_the_slice_layout():
    seed = int(np.random.default_rng().integers(0, 2**32))
    print("seed", seed)
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(3, 30)), int(rng.integers(1, 400))
    image = rng.integers(0, 256, (rows, cols), dtype=np.uint8)
    ref = ndimage.grey_erosion(image, size=3)
    out, stats = grey.erode3(image, pes=256, return_stats=True)
    assert (out == ref).all()
    assert stats["cycles"] == blocked_cycles(rows, -(-cols // 32))
    out, stats = grey.erode3(image, pes=256, return_stats=True, layout="slices")
    assert (out == ref).all()
    slices = -(-cols // 30)
    assert stats["cycles"] == 3 + slices * (5 + 22 * (rows // 4) + 5 * (rows % 4)) + 1
    out, stats = grey.dilate3(image, pes=256, return_stats=True)
    assert (out == ndimage.grey_dilation(image, size=3)).all()
    assert stats["cycles"] == blocked_cycles(rows, -(-cols // 32))


def test_512_by_512_on_512_pes():
    seed = int(np.random.default_rng().integers(0, 2**32))
    image = np.random.default_rng(seed).integers(0, 256, (512, 512), dtype=np.uint8)
    for name, (run, ref) in sorted(OPS.items()):
        out, stats = run(image, pes=512, return_stats=True)
        assert (out == ref(image, size=3)).all()
        assert stats["cycles"] == blocked_cycles(512, 8)
        print(f"seed {seed}: {name} 512 x 512 on 512 PEs, blocked layout: "
              f"{stats['cycles']} cycles ({stats['cycles'] / 512:.1f} a row)")


@pytest.mark.parametrize("program", ["grey_erode3_blocked", "grey_dilate3_blocked"])
@pytest.mark.parametrize("rows", [97, 98, 99])
def test_the_largest_unroll_assembles(program, rows):
    # unroll 18 with three slice variants and 0 to 2 rows after the block loop: the most
    # code the programs write, within the assembler's token limit
    prog = asm.assemble_file(f"programs/{program}.asm",
                             params={"ROWS": rows, "SLICES": 5, "UNROLL": 18})
    assert len(prog.words) > 3 * 18 * 15


@pytest.mark.parametrize("call, message", [
    (lambda: erode3_blocked(np.zeros((2, 2), float)), "8-bit integer image"),
    (lambda: erode3_blocked(np.zeros((2, 2), np.uint8), pes=12), "pes must be a multiple of 8"),
    (lambda: erode3_blocked(np.zeros((2, 2), np.uint8), unroll=19), "unroll must be an int "
                                                                     "from 1 to 18"),
    (lambda: dilate3_blocked(np.zeros((2, 2), np.uint8), unroll=True), "unroll must be"),
    (lambda: erode3_blocked(np.zeros((2, 17), np.uint8), pes=8), "17 slices"),
    (lambda: grey.erode3(np.zeros((2, 2), np.uint8), layout="halo"), "layout must be"),
    (lambda: grey.dilate3(np.zeros((0, 2), np.uint8)), "non-empty"),
])
def test_bad_input_is_one_user_error(call, message):
    with pytest.raises(UserError, match=message) as info:
        call()
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("program", ["grey_erode3_blocked", "grey_dilate3_blocked"])
@given(rows=st.integers(1, 8), slices=st.integers(1, 4), unroll=st.integers(1, 2),
       seed=st.integers(0, 2**32 - 1))
def test_the_traced_executor_agrees_with_the_fast_one(program, rows, slices, unroll, seed):
    from host.grey import planes_from_slices
    from host.runner import run_program

    lay = np.random.default_rng(seed).integers(0, 256, (slices, rows, 3), dtype=np.uint8)
    params = {"ROWS": rows, "SLICES": slices, "UNROLL": unroll}
    runs = [run_program(program, {"SRC": planes_from_slices(lay)}, params=params, pes=24,
                        executor=ex) for ex in ("fast", "traced")]
    assert (runs[0].outputs["DST"] == runs[1].outputs["DST"]).all()
    assert runs[0].stats["cycles"] == runs[1].stats["cycles"] == blocked_cycles(rows, slices,
                                                                                unroll)
