"""host.run_program: programs from anywhere, NumPy in and out, stats."""

import json

import numpy as np
import pytest

import asm
from host import UserError, run_program
from host.runner import load_program

ADD1 = """
.param ROWS
.plane X, ROWS, 8
.plane Y, ROWS, 8
.input X
.output Y
.equ P, ROWS + 2
        li   r1, ROWS
row:    ld   c, 1                    ; carry in = 1: Y = X + 1 (mod 256)
        .rept 8, J
        ld   b, [X - 1 + J * P + r1]
        fadd b, 0
        st   [Y - 1 + J * P + r1], a
        .endr
        loop r1, row
        halt
"""


def test_uint8_images_go_in_and_come_out_as_eight_bit_planes():
    img = np.random.default_rng(3).integers(0, 256, (7, 20), dtype=np.uint8)
    result = run_program(ADD1, {"X": img}, pes=24)
    assert result.outputs["Y"].dtype == np.uint8
    assert (result.outputs["Y"] == (img.astype(int) + 1) % 256).all()
    assert result.stats["cycles"] == 1 + 7 * (1 + 8 * 3 + 1) + 1
    assert result.stats["io_cycles"] == 2 * 8 * 7
    assert result.stats["hw_s"] == pytest.approx(result.stats["cycles"] / 1e7)


def test_rows_come_from_the_input_shape_unless_given():
    img = np.ones((5, 8), bool)
    assert run_program("copy", {"SRC": img}, pes=8).program.params["ROWS"] == 5
    with pytest.raises(UserError, match="has 5 rows but the program's plane SRC has 4"):
        run_program("copy", {"SRC": img}, params={"ROWS": 4}, pes=8)


def test_a_program_can_be_a_path_an_object_file_source_text_or_a_program(tmp_path):
    img = np.eye(8, dtype=bool)
    src = tmp_path / "inv.asm"
    src.write_text(ADD1)
    prog = asm.assemble(ADD1, params={"ROWS": 8})
    obj = tmp_path / "inv.aso"
    obj.write_text(json.dumps(prog.to_dict()))
    grey = img.astype(np.uint8) * 7
    outs = [run_program(p, {"X": grey}, pes=8).outputs["Y"]
            for p in (str(src), src, str(obj), ADD1, prog)]
    assert all((o == grey + 1).all() for o in outs)


def test_an_unknown_program_name_lists_the_bundled_programs():
    with pytest.raises(UserError, match=r"no program file or bundled program named 'nope'.*copy"):
        load_program("nope")


def test_the_same_run_gives_the_same_cycles_and_outputs():
    img = np.random.default_rng(0).random((30, 50)) < 0.5
    a = run_program("erode3_square", {"SRC": img}, pes=64)
    b = run_program("erode3_square", {"SRC": img}, pes=64, executor="traced")
    assert a.stats["cycles"] == b.stats["cycles"]
    assert (a.outputs["DST"] == b.outputs["DST"]).all()


def test_on_sync_hands_the_machine_to_the_host_between_steps():
    seen = []
    source = "li r1, 3\nagain: sync\nloop r1, again\nhalt\n"
    result = run_program(source, {}, pes=8, on_sync=lambda m: seen.append(m.get_register(1)))
    assert seen == [3, 2, 1]
    assert result.stats["syncs"] == 3 and result.stats["cycles"] == 1 + 3 * 2 + 1


def test_a_profile_counts_every_cycle_once_on_the_line_that_spent_it():
    from host.runner import profile_by_line
    img = np.random.default_rng(1).random((9, 16)) < 0.5
    result = run_program("erode3_square", {"SRC": img}, pes=16, profile=True)
    assert int(result.profile.sum()) == result.stats["cycles"]
    lines = profile_by_line(result.program, result.profile)
    assert sum(c for *_, c in lines) == result.stats["cycles"]
    assert result.stats["executor"] == "traced"


@pytest.mark.parametrize("name", ["erode3_square", "dilate3_cross", "shift_left", "shift_right"])
def test_an_image_wider_than_the_pes_runs_as_subsections_with_the_wide_machines_result(name):
    img = np.random.default_rng(4).random((9, 45)) < 0.5
    wide = run_program(name, {"SRC": img}, pes=48)
    sub = run_program(name, {"SRC": img}, pes=16, subsections="auto")
    assert sub.stats["subsections"] == 3
    np.testing.assert_array_equal(sub.outputs["DST"], wide.outputs["DST"])
    assert sub.stats["cycles"] > wide.stats["cycles"]


def test_subsections_are_refused_past_what_the_model_holds():
    img = np.zeros((2, 8 * 65), bool)
    with pytest.raises(UserError, match="65 subsections of 8 PEs would be needed"):
        run_program("copy", {"SRC": img}, pes=8, subsections="auto")
    with pytest.raises(UserError, match="subsections must be 'auto' or an int"):
        run_program("copy", {"SRC": img[:, :8]}, pes=8, subsections="two")


@pytest.mark.parametrize("source, origin", [
    ("li r1, 3\nb 1000\nhalt\n", "jumped there from pc 1 (<source>:2: b 1000)"),
    ("li r1, 3\n", "fell off the end after pc 0 (<source>:1: li r1, 3)"),
])
def test_a_pc_outside_the_program_names_the_instruction_that_sent_it_there(source, origin):
    from ais5000 import MachineFault

    with pytest.raises(MachineFault) as info:
        run_program(source, {}, pes=8)
    assert "outside the program" in str(info.value) and origin in str(info.value)
