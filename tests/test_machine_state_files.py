"""Machine state files: every tampered field is refused with one line naming file and field.

A state file is untrusted input: the fast executor indexes its arrays without bounds checks,
so a stack pointer of -17 or 99 must never reach it.
"""

import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest

import asm
from ais5000 import Machine, MachineFault, MachineState, StateFileError, isa
from ais5000.state import MAX_STATE_FILE_BYTES, N_SCALARS, S_SP

PES, MEM_BITS = 72, 8


def fields_of_a_real_state() -> dict[str, np.ndarray]:
    """The arrays :meth:`MachineState.save` writes, for a state after a few instructions."""
    m = Machine(pes=PES, mem_bits=MEM_BITS)
    m.load(asm.assemble("li r3, 9\nld a, [2]\ngor\ncall s\nhalt\ns: sync\nret"))
    m.write_plane(0, np.random.default_rng(0).random((MEM_BITS, PES)) < 0.5)
    assert m.run().stop == "sync"
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.npz"
        m.state.save(path)
        with np.load(path) as z:
            return {k: z[k] for k in z.files}


@pytest.fixture(scope="module")
def good() -> dict[str, np.ndarray]:
    return fields_of_a_real_state()


def write(tmp_path, fields, name="state.npz"):
    path = tmp_path / name
    with open(path, "wb") as f:
        np.savez(f, **fields)
    return path


def refused(path, *phrases):
    with pytest.raises(StateFileError) as info:
        MachineState.load(path)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(f"machine state {path}: "), text
    for p in phrases:
        assert p in text, text
    return info.value


def test_an_untampered_state_loads_and_runs_on(tmp_path, good):
    state = MachineState.load(write(tmp_path, good))
    assert int(state.scalars[S_SP]) == 1 and int(state.ctrl[3]) == 9


@pytest.mark.parametrize("sp", [-17, -100000000, 99, 17])
def test_a_stack_pointer_outside_0_to_the_depth_is_refused(tmp_path, good, sp):
    scalars = good["scalars"].copy()
    scalars[S_SP] = sp
    refused(write(tmp_path, {**good, "scalars": scalars}), "field 'scalars'",
            f"stack pointer = {sp} is outside 0..16")


@pytest.mark.parametrize("slot, value, what", [(0, -1, "pc"), (0, 1 << 40, "pc"),
                                                (1, 2, "flag F"), (2, -1, "edge"),
                                                (4, -3, "cycles"),
                                                (5, (1 << 62) + 1, "instructions")])
def test_scalars_out_of_range_are_refused(tmp_path, good, slot, value, what):
    scalars = good["scalars"].copy()
    scalars[slot] = value
    refused(write(tmp_path, {**good, "scalars": scalars}), "field 'scalars'", f"{what} = ")


def test_a_controller_register_wider_than_32_bits_is_refused(tmp_path, good):
    ctrl = good["ctrl"].copy()
    ctrl[5] = 1 << 31
    refused(write(tmp_path, {**good, "ctrl": ctrl}), "field 'ctrl'", "r5 = 2147483648",
            "32-bit")


def test_a_call_stack_entry_out_of_range_is_refused(tmp_path, good):
    stack = good["stack"].copy()
    stack[3] = -2
    refused(write(tmp_path, {**good, "stack": stack}), "field 'stack'", "entry 3 = -2")


@pytest.mark.parametrize("name", ["scalars", "ctrl", "stack"])
def test_float_and_nan_arrays_are_refused(tmp_path, good, name):
    arr = good[name].astype(float)
    arr[0] = np.nan
    refused(write(tmp_path, {**good, name: arr}), f"field {name!r} must be int64",
            "not float64")


@pytest.mark.parametrize("name, dtype", [("mem", np.int64), ("regs", np.uint32),
                                         ("ctrl", np.int32), ("stack", np.uint64),
                                         ("scalars", np.float32)])
def test_arrays_of_the_wrong_dtype_are_refused(tmp_path, good, name, dtype):
    refused(write(tmp_path, {**good, name: good[name].astype(dtype)}), f"field {name!r}",
            f"not {np.dtype(dtype)}")


@pytest.mark.parametrize("name, shape", [("mem", (MEM_BITS + 1, 2)), ("mem", (MEM_BITS, 1)),
                                         ("regs", (4, 2)), ("ctrl", (15,)), ("stack", (17,)),
                                         ("scalars", (N_SCALARS, 1))])
def test_arrays_of_the_wrong_shape_are_refused(tmp_path, good, name, shape):
    arr = np.zeros(shape, dtype=good[name].dtype)
    refused(write(tmp_path, {**good, name: arr}), f"field {name!r}", f"shape {shape}")


@pytest.mark.parametrize("name, value, phrase", [
    ("pes", 7, "field 'pes' = 7 is outside 8..8192"), ("pes", 12, "not a multiple of 8"),
    ("pes", 1 << 20, "outside 8..8192"), ("mem_bits", 0, "field 'mem_bits' = 0"),
    ("mem_bits", -5, "field 'mem_bits' = -5"), ("io_cycles", -1, "field 'io_cycles' = -1")])
def test_sizes_and_counters_out_of_range_are_refused(tmp_path, good, name, value, phrase):
    refused(write(tmp_path, {**good, name: np.int64(value)}), phrase)


def test_a_memory_bank_that_disagrees_with_pes_and_mem_bits_is_refused(tmp_path, good):
    refused(write(tmp_path, {**good, "pes": np.int64(8)}), "field 'mem'", "shape (8, 1)")
    refused(write(tmp_path, {**good, "mem_bits": np.int64(4)}), "field 'mem'", "shape (4, 2)")


@pytest.mark.parametrize("version", [np.float64(1.0), np.str_("1"), np.bool_(True),
                                     np.int32(1), np.array([1])])
def test_a_format_version_that_is_not_exactly_the_int64_one_is_refused(tmp_path, good,
                                                                      version):
    refused(write(tmp_path, {**good, "format_version": version}), "field 'format_version'")


def test_another_format_version_is_refused(tmp_path, good):
    refused(write(tmp_path, {**good, "format_version": np.int64(3)}),
            "format version 3 is not supported", "reads versions 1, 2")


def test_a_version_1_state_file_loads_as_one_subsection(tmp_path, good):
    v1 = {k: v for k, v in good.items() if k != "subsections"}
    v1["format_version"] = np.int64(1)
    state = MachineState.load(write(tmp_path, v1))
    assert state.subsections == 1 and int(state.ctrl[3]) == 9


def test_a_version_1_state_file_with_the_version_2_field_is_refused(tmp_path, good):
    refused(write(tmp_path, {**good, "format_version": np.int64(1)}),
            "unexpected field 'subsections.npy'")


@pytest.mark.parametrize("value, phrase", [(np.int64(0), "outside 1..64"),
                                           (np.int64(65), "outside 1..64"),
                                           (np.int64(16), "does not divide")])
def test_a_bad_subsection_count_is_refused(tmp_path, good, value, phrase):
    refused(write(tmp_path, {**good, "subsections": value}), "field 'subsections'", phrase)


def test_a_state_with_subsections_saves_and_loads(tmp_path):
    m = Machine(pes=16, mem_bits=4, subsections=3)
    m.write_plane(1, np.ones((1, 48), bool))
    m.save_state(tmp_path / "w.npz")
    back = MachineState.load(tmp_path / "w.npz")
    assert back.subsections == 3 and back.pes == 48
    assert back.first_difference(m.state) is None


@pytest.mark.parametrize("halted", [np.int64(1), np.float64(0.0), np.array([True])])
def test_halted_must_be_one_bool(tmp_path, good, halted):
    refused(write(tmp_path, {**good, "halted": halted}), "field 'halted' must be one bool")


def test_an_extra_field_is_refused(tmp_path, good):
    refused(write(tmp_path, {**good, "payload": np.zeros(3)}), "unexpected field 'payload.npy'")


@pytest.mark.parametrize("name", ["mem", "regs", "ctrl", "stack", "scalars", "io_cycles",
                                  "halted", "pes", "mem_bits", "subsections"])
def test_a_missing_field_is_refused(tmp_path, good, name):
    fields = {k: v for k, v in good.items() if k != name}
    refused(write(tmp_path, fields), f"field {name!r} is missing")


def test_a_missing_format_version_is_refused(tmp_path, good):
    fields = {k: v for k, v in good.items() if k != "format_version"}
    refused(write(tmp_path, fields), "field 'format_version' is missing")


def test_an_object_array_is_refused_without_unpickling(tmp_path, good):
    refused(write(tmp_path, {**good, "ctrl": np.array([object()] * 16, dtype=object)}),
            "field 'ctrl' is not a NumPy array")


def test_a_zip_with_other_content_saved_as_npz_is_refused(tmp_path):
    path = tmp_path / "photos.npz"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("readme.txt", "hello")
    refused(path, "field 'format_version' is missing")


def test_a_zip_member_with_a_npy_name_but_other_bytes_is_refused(tmp_path, good):
    path = write(tmp_path, good)
    with zipfile.ZipFile(path, "a") as z:
        z.writestr("extra.npy", b"not an array")
    refused(path, "unexpected field 'extra.npy'")


def test_a_text_file_is_refused(tmp_path):
    path = tmp_path / "notes.npz"
    path.write_text("just text")
    refused(path, "not an .npz archive")


def test_a_folder_and_a_missing_file_are_refused(tmp_path):
    refused(tmp_path, "is a folder")
    refused(tmp_path / "nope.npz", "no such file")


def test_a_file_larger_than_any_state_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "huge.npz"
    with open(path, "wb") as f:
        f.truncate(MAX_STATE_FILE_BYTES + 1)   # sparse: no disk used
    refused(path, "larger than any machine state")


def test_a_member_larger_than_its_declared_shape_is_refused_before_decompressing(tmp_path,
                                                                               good):
    big = np.zeros((MEM_BITS * 1000, 2), np.uint64)   # compresses to almost nothing
    path = tmp_path / "bomb.npz"
    np.savez_compressed(path, **{**good, "mem": big})
    refused(path, "field 'mem' is", "more than its shape allows")


def test_the_error_is_a_value_error_and_a_machine_fault_for_the_command_line(tmp_path):
    path = tmp_path / "x.npz"
    path.write_text("x")
    with pytest.raises(ValueError):
        MachineState.load(path)
    with pytest.raises(MachineFault):
        MachineState.load(path)


def test_saving_onto_a_folder_or_into_a_missing_folder_is_refused_without_a_temp_file(
        tmp_path):
    state = MachineState(pes=8, mem_bits=2)
    with pytest.raises(StateFileError, match="is a folder"):
        state.save(tmp_path)
    with pytest.raises(StateFileError, match=r"folder .* does not exist"):
        state.save(tmp_path / "missing" / "s.npz")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_leaves_no_temp_file(tmp_path, monkeypatch):
    import os

    def fail(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(StateFileError, match="cannot be written"):
        MachineState(pes=8, mem_bits=2).save(tmp_path / "s.npz")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("executor", ["fast", "traced"])
@pytest.mark.parametrize("sp", [-17, -100000000, 99])
def test_a_bad_stack_pointer_set_in_memory_is_refused_before_running(executor, sp):
    m = Machine(pes=8, mem_bits=2)
    m.load(asm.assemble("ret\nhalt"))
    m.state.scalars[S_SP] = sp
    with pytest.raises(ValueError, match="stack pointer"):
        m.run(executor=executor)


@pytest.mark.parametrize("sp", [-17, -100000000, 99])
def test_the_kernel_itself_refuses_a_bad_stack_pointer(sp):
    from ais5000 import fast

    m = Machine(pes=8, mem_bits=2)
    program = asm.assemble("ret\nhalt")
    s = m.state
    s.scalars[S_SP] = sp
    code = fast.run_kernel(fast.plan(program.decoded, 2), fast.cost_table(), s.bank, 2,
                           s.ctrl, s.stack, s.scalars, 8, 100, np.zeros((2, 1), np.uint64))
    assert code == fast.STOP_STATE
    assert int(s.scalars[S_SP]) == sp and s.cycles == 0


def test_controller_register_values_are_checked_by_the_host_port():
    m = Machine(pes=8, mem_bits=2)
    with pytest.raises(ValueError, match="does not fit the 32-bit controller register"):
        m.set_register(1, isa.CTRL_MAX + 1)
    with pytest.raises(ValueError, match="r16 does not exist"):
        m.set_register(16, 0)
    m.set_register(1, isa.CTRL_MIN)
    assert m.get_register(1) == isa.CTRL_MIN
