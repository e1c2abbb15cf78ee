"""The generated programs shipped in programs/ are current, and run by name they equal
their references."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given

import programs
from host import reference, run_program
from host.morphology import generator as morphgen
from tests.strategies import machine_and_binary_image


@pytest.mark.parametrize("name", sorted(morphgen.shipped_programs()))
def test_the_shipped_file_is_what_the_generator_writes(name):
    text = programs.path(name).read_text(encoding="utf-8")
    assert text == morphgen.shipped_programs()[name], (
        f"programs/generated/{name}.asm is stale: run "
        "PYTHONPATH=. python -m host.morphology.generator")


@given(case=machine_and_binary_image(max_rows=12, max_pes=64))
def test_thin_and_skeletonize_by_name_equal_skimage(case):
    pes, image = case
    for name in ("thin", "skeletonize"):
        out = run_program(name, {"SRC": image}, pes=pes).outputs["DST"]
        np.testing.assert_array_equal(out, getattr(reference, name)(image))


@given(case=machine_and_binary_image(max_rows=12, max_pes=64))
def test_reconstruct_by_name_equals_skimage(case):
    pes, mask = case
    marker = mask & (np.random.default_rng(0).random(mask.shape) < 0.1)
    for name, fp in (("reconstruct8", "square:3"), ("reconstruct4", "cross:3")):
        out = run_program(name, {"MARKER": marker, "MASK": mask}, pes=pes).outputs["DST"]
        np.testing.assert_array_equal(out, reference.reconstruct(marker, mask, fp))
