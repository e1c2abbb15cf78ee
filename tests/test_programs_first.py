"""The first array programs (issue 2): each equals its NumPy reference on random images and
machine sizes, and costs the number of cycles per row its source comment states."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host import reference, run_program
from tests.strategies import grey_image_pairs, machine_and_binary_image, machine_sizes

#: program -> (cycles per row, constant cycles): the derivation is in each program's header
#: comment and in docs/programs.md.
CYCLES = {
    "copy": (3, 2), "invert": (3, 2),
    "shift_left": (3, 2), "shift_right": (3, 2), "shift_up": (3, 2), "shift_down": (3, 2),
    "erode3_square": (5, 6), "dilate3_square": (5, 6),
    "erode3_square_unrolled": (4, 4), "dilate3_square_unrolled": (4, 4),
    "erode3_cross": (5, 3), "dilate3_cross": (5, 3),
    "add8_wrap": (26, 2), "add8_sat": (36, 2), "min8": (43, 2), "max8": (43, 2),
}

BINARY = [n for n, (_, ins, _) in reference.PROGRAMS.items() if ins == ("SRC",)]
GREY = [n for n, (_, ins, _) in reference.PROGRAMS.items() if ins == ("X", "Y")]


@pytest.mark.parametrize("name", BINARY)
@given(case=machine_and_binary_image(max_rows=24))
def test_binary_program_equals_its_reference_and_costs_its_cycles_per_row(name, case):
    pes, image = case
    fn, _, out = reference.PROGRAMS[name]
    result = run_program(name, {"SRC": image}, pes=pes)
    np.testing.assert_array_equal(result.outputs[out], fn(image))
    per_row, constant = CYCLES[name]
    assert result.stats["cycles"] == per_row * image.shape[0] + constant


@pytest.mark.parametrize("name", GREY)
@given(pes=machine_sizes(), data=st.data())
def test_eight_bit_program_equals_its_reference_and_costs_its_cycles_per_row(name, pes, data):
    x, y = data.draw(grey_image_pairs(max_cols=pes))
    fn, _, out = reference.PROGRAMS[name]
    result = run_program(name, {"X": x, "Y": y}, pes=pes)
    assert result.outputs[out].dtype == np.uint8
    np.testing.assert_array_equal(result.outputs[out], fn(x, y))
    per_row, constant = CYCLES[name]
    assert result.stats["cycles"] == per_row * x.shape[0] + constant


def test_saturating_add_saturates_exactly_at_255():
    x = np.array([[255, 128, 127, 0, 200]], np.uint8)
    y = np.array([[1, 128, 128, 0, 55]], np.uint8)
    result = run_program("add8_sat", {"X": x, "Y": y}, pes=8)
    np.testing.assert_array_equal(result.outputs["DST"], [[255, 255, 255, 0, 255]])
    wrapped = run_program("add8_wrap", {"X": x, "Y": y}, pes=8)
    np.testing.assert_array_equal(wrapped.outputs["DST"], [[0, 0, 255, 0, 255]])


def test_min_and_max_of_equal_images_are_the_image():
    x = np.arange(256, dtype=np.uint8).reshape(2, 128)
    for name in ("min8", "max8"):
        result = run_program(name, {"X": x, "Y": x.copy()}, pes=128)
        np.testing.assert_array_equal(result.outputs["DST"], x)


def test_a_full_width_image_reads_the_zero_edge_value_at_both_ends():
    image = np.ones((3, 8), bool)
    left = run_program("shift_left", {"SRC": image}, pes=8).outputs["DST"]
    right = run_program("shift_right", {"SRC": image}, pes=8).outputs["DST"]
    assert not left[:, -1].any() and left[:, :-1].all()
    assert not right[:, 0].any() and right[:, 1:].all()
