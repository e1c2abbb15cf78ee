"""run_program reuses a released machine and a bundled program's text, and changes nothing.

A call used to build a 32768-row machine and search and read the program file every time;
now a machine nothing holds is reset in place and a bundled file is read again only when
it changed.  These tests compare every output, every statistic that is not a wall time
and the whole machine state with runs on new machines.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ais5000 import Machine
from host import program_files, runner
from tests.strategies import binary_images

EXACT_STATS = ("cycles", "instructions", "io_cycles", "hw_s", "io_hw_s", "syncs", "executor",
               "pes", "subsections")
PROGRAMS = ("erode3_square", "dilate3_cross", "invert", "shift_down", "copy")


def _fresh() -> None:
    runner._POOL.clear()


def _run_fresh(name: str, image: np.ndarray, pes: int) -> runner.Result:
    """The run on a machine built for it (the pool is bypassed)."""
    saved = runner.POOL_MAX_BYTES
    runner.POOL_MAX_BYTES = -1
    try:
        return runner.run_program(name, {"SRC": image}, pes=pes)
    finally:
        runner.POOL_MAX_BYTES = saved


def _same(a: runner.Result, b: runner.Result) -> None:
    assert a.outputs.keys() == b.outputs.keys()
    for k in a.outputs:
        np.testing.assert_array_equal(a.outputs[k], b.outputs[k])
    assert {k: a.stats[k] for k in EXACT_STATS} == {k: b.stats[k] for k in EXACT_STATS}
    assert a.machine.state == b.machine.state


def test_reset_in_place_equals_a_new_machine_after_every_row_was_written() -> None:
    m = Machine(pes=1024, mem_bits=32768)
    m.state.bank[:] = np.uint64(0xDEADBEEFDEADBEEF)
    m.state.ctrl[:] = 3
    m.state.io_cycles = 11
    m.reset_in_place()
    new = Machine(pes=1024, mem_bits=32768)
    assert m.state == new.state
    np.testing.assert_array_equal(m.state.bank, new.state.bank)
    assert sorted(vars(m.state)) == sorted(vars(new.state))


def test_reset_in_place_of_a_small_memory_clears_it() -> None:
    m = Machine(pes=8, mem_bits=16)
    m.state.bank[:] = np.uint64(7)
    m.reset_in_place()
    np.testing.assert_array_equal(m.state.bank, Machine(pes=8, mem_bits=16).state.bank)


def test_a_released_machine_is_reused_and_a_held_one_is_not() -> None:
    _fresh()
    image = np.eye(16, dtype=bool)
    first = runner.run_program("invert", {"SRC": image})
    kept_id = id(first.machine)
    del first
    second = runner.run_program("invert", {"SRC": image})
    assert id(second.machine) == kept_id
    third = runner.run_program("invert", {"SRC": ~image})
    assert third.machine is not second.machine
    np.testing.assert_array_equal(second.outputs["DST"], ~image)  # not overwritten


@given(images=st.lists(binary_images(max_rows=12, max_cols=64), min_size=1, max_size=4),
       names=st.lists(st.sampled_from(PROGRAMS), min_size=4, max_size=4))
def test_reused_runs_equal_runs_on_new_machines(images: list[np.ndarray],
                                                names: list[str]) -> None:
    _fresh()
    for k, name in enumerate(names):
        image = images[k % len(images)]
        reused = runner.run_program(name, {"SRC": image}, pes=64)
        _same(reused, _run_fresh(name, image, 64))
        del reused


def test_a_machine_whose_state_was_replaced_is_not_reused() -> None:
    _fresh()
    image = np.eye(8, dtype=bool)
    r = runner.run_program("invert", {"SRC": image}, pes=8)
    r.machine.state = Machine(pes=16, mem_bits=32768).state
    del r
    again = runner.run_program("invert", {"SRC": image}, pes=8)
    assert again.machine.pes == 8
    _same(again, _run_fresh("invert", image, 8))


def test_a_changed_bundled_file_is_read_again(tmp_path, monkeypatch) -> None:
    src = tmp_path / "mine.asm"
    text = runner.read_program_text(str(program_files.bundled.path("invert")))
    src.write_text(text)
    monkeypatch.setattr(program_files.bundled, "path",
                        lambda name: src if name == "mine" and src.is_file() else None)
    program_files._BUNDLED.pop("mine", None)
    image = np.eye(8, dtype=bool)
    before = runner.run_program("mine", {"SRC": image}, pes=8)
    np.testing.assert_array_equal(before.outputs["DST"], ~image)
    assert "not  a," in text
    old = src.stat().st_mtime_ns
    src.write_text(text.replace("not  a,", "ld   a,"))  # the same size
    os.utime(src, ns=(old + 10**9, old + 10**9))
    after = runner.run_program("mine", {"SRC": image}, pes=8)
    np.testing.assert_array_equal(after.outputs["DST"], image)
    src.unlink()
    with pytest.raises(runner.UserError, match="no program file or bundled program"):
        runner.run_program("mine", {"SRC": image}, pes=8)


def test_the_pool_keeps_at_most_its_total_bytes(monkeypatch) -> None:
    _fresh()
    one = runner._machine_bytes((8, 32768, 1))
    monkeypatch.setattr(runner, "POOL_TOTAL_BYTES", one)
    image = np.eye(8, dtype=bool)
    runner.run_program("invert", {"SRC": image}, pes=8)
    runner.run_program("invert", {"SRC": image}, pes=16)
    assert list(runner._POOL) == [(16, 32768, 1)]
    assert sum(runner._machine_bytes(k) * len(v) for k, v in runner._POOL.items()) <= 2 * one
