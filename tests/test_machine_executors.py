"""The fast and the traced executor agree; faults, state and the host port behave."""

import io

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import asm
from ais5000 import Machine, MachineFault, MachineState, Program, SourceLocation, isa
from tests.strategies import machine_programs, machine_sizes, seeded_machine_programs


def machine_with(program: Program, pes: int, mem_bits: int, seed: int) -> Machine:
    m = Machine(pes=pes, mem_bits=mem_bits)
    m.load(program)
    rng = np.random.default_rng(seed)
    m.write_plane(0, rng.random((mem_bits, pes)) < 0.5)
    return m


def run_to_the_end(m: Machine, executor: str, budget: int):
    """Run (again after every sync) until halt, a fault or the budget; what happened."""
    runs = []
    while True:
        try:
            stats = m.run(max_cycles=budget - (m.cycles), executor=executor)
        except MachineFault as fault:
            return runs, (fault.kind, fault.pc, fault.cycle, str(fault))
        runs.append((stats.stop, stats.cycles, stats.instructions))
        if stats.stop == "halt":
            return runs, None


@given(program=machine_programs(), pes=machine_sizes(max_pes=256), seed=st.integers(0, 99),
       budget=st.integers(0, 2000))
def test_fast_and_traced_executors_give_identical_states_cycle_counts_and_faults(
        program, pes, seed, budget):
    mem_bits = 32
    fast = machine_with(program, pes, mem_bits, seed)
    traced = machine_with(program, pes, mem_bits, seed)
    a = run_to_the_end(fast, "fast", budget)
    b = run_to_the_end(traced, "traced", budget)
    assert a == b
    assert fast.state.first_difference(traced.state) is None


def test_the_program_strategy_draws_every_instruction_of_the_table():
    drawn = set()
    for program in seeded_machine_programs(seed=5000, count=2000):
        drawn.update(isa.BY_OPCODE[int(w) >> isa.OPCODE.lo].mnemonic for w in program.words)
    assert drawn == set(isa.BY_MNEMONIC)


def test_seeded_random_programs_agree_on_both_executors_and_often_halt():
    outcomes = []
    for k, program in enumerate(seeded_machine_programs(seed=7, count=60)):
        fast = machine_with(program, 72, 32, k)
        traced = machine_with(program, 72, 32, k)
        a = run_to_the_end(fast, "fast", 3000)
        assert a == run_to_the_end(traced, "traced", 3000), k
        assert fast.state.first_difference(traced.state) is None, k
        outcomes.append("halt" if a[1] is None else a[1][0])
    assert outcomes.count("halt") >= 20 and len(set(outcomes)) >= 3


@pytest.mark.parametrize("executor", ["fast", "traced"])
@pytest.mark.parametrize("source, register, value", [
    (("li r1, 0x7fffff\nli r2, 256\nadd r3, r1, r1\nadd r3, r3, r3\nadd r3, r3, r3\n"
     "add r3, r3, r3\nadd r3, r3, r3\nadd r3, r3, r3\nadd r3, r3, r3\nadd r3, r3, r3\n"
     "add r3, r3, r3\nhalt"), 3, (0x7FFFFF << 9) - (1 << 32)),
    ("li r1, 1\nsub r2, r0, r1\nhalt", 2, -1),
    ("li r4, 0\nloop r4, next\nnext: halt", 4, -1)])
def test_controller_register_arithmetic_wraps_at_32_bits_on_both_executors(executor, source,
                                                                           register, value):
    m = Machine(pes=8, mem_bits=2)
    m.load(asm.assemble(source))
    m.run(executor=executor)
    assert m.get_register(register) == value


@pytest.mark.parametrize("executor", ["fast", "traced"])
def test_adding_past_the_largest_register_value_wraps_to_the_smallest(executor):
    m = Machine(pes=8, mem_bits=2)
    m.load(asm.assemble("sync\naddi r1, r1, 1\nadd r2, r1, r1\nsub r3, r1, r4\nhalt"))
    assert m.run(executor=executor).stop == "sync"
    m.set_register(1, isa.CTRL_MAX)
    m.set_register(4, 1)
    m.run(executor=executor)
    assert m.get_register(1) == isa.CTRL_MIN
    assert m.get_register(2) == 0
    assert m.get_register(3) == isa.CTRL_MAX


@pytest.mark.parametrize("executor", ["fast", "traced"])
@pytest.mark.parametrize("budget", [-5, -1, 2**62 + 1, 2**63, 2**64, 1.5, "10", True])
def test_a_cycle_budget_outside_0_to_2_62_is_refused_before_running(executor, budget):
    m = Machine(pes=8, mem_bits=2)
    m.load(asm.assemble("halt"))
    with pytest.raises(ValueError, match=r"max_cycles must be an int from 0 to 2\*\*62, not"):
        m.run(max_cycles=budget, executor=executor)
    assert m.cycles == 0


@pytest.mark.parametrize("executor", ["fast", "traced"])
def test_the_largest_budget_and_a_zero_budget_behave_alike_on_both_executors(executor):
    m = Machine(pes=8, mem_bits=2)
    m.load(asm.assemble("li r1, 3\nhalt"))
    assert m.run(max_cycles=2**62, executor=executor).cycles == 2
    m.load(asm.assemble("li r1, 3\nhalt"))
    with pytest.raises(MachineFault, match="cycle budget of 0 cycles exceeded") as info:
        m.run(max_cycles=0, executor=executor)
    assert (info.value.kind, info.value.pc) == ("budget", 0)


@pytest.mark.parametrize("executor", ["fast", "traced"])
@pytest.mark.parametrize("fields, text", [({"dst": 9, "s1": 0}, "bad destination register code 9"),
                                          ({"dst": 0, "s1": 12}, "bad source operand code 12")])
def test_an_operand_code_no_assembler_writes_is_an_opcode_fault(executor, fields, text):
    words = [isa.encode("li", ra=1, imm=1), isa.encode("ld", **fields), isa.encode("halt")]
    program = Program(words=words, locations=[SourceLocation("obj", i + 1) for i in range(3)])
    m = Machine(pes=8, mem_bits=2)
    m.load(program)
    with pytest.raises(MachineFault) as info:
        m.run(executor=executor)
    assert str(info.value) == f"machine fault: {text} at pc 1 (obj:2), cycle 1"
    assert info.value.kind == "opcode"


def fault_of(source: str, executor: str, **run_args) -> MachineFault:
    program = asm.assemble(source, path="prog.asm")
    m = Machine(pes=8, mem_bits=16)
    m.load(program)
    with pytest.raises(MachineFault) as info:
        m.run(executor=executor, **run_args)
    return info.value


@pytest.mark.parametrize("executor", ["fast", "traced"])
def test_an_address_out_of_range_faults_naming_pc_line_and_cycle(executor):
    fault = fault_of("li r1, 10\nld a, [r1 + 6]\nhalt", executor)
    assert str(fault) == ("machine fault: address 16 out of range 0..15 at pc 1 (prog.asm:2), "
                          "cycle 1")
    assert (fault.kind, fault.pc, fault.cycle) == ("address", 1, 1)


@pytest.mark.parametrize("executor", ["fast", "traced"])
def test_running_off_the_end_of_the_program_faults(executor):
    fault = fault_of("li r1, 1\nli r2, 2", executor)
    assert str(fault) == "machine fault: pc 2 outside the program (0..1) at pc 2, cycle 2"


@pytest.mark.parametrize("executor", ["fast", "traced"])
def test_a_program_that_never_halts_is_stopped_by_the_cycle_budget(executor):
    fault = fault_of("spin: addi r1, r1, 1\nb spin", executor, max_cycles=1001)
    assert fault.kind == "budget" and fault.cycle == 1001
    assert "cycle budget of 1001 cycles exceeded" in str(fault)
    assert "prog.asm:" in str(fault)


@pytest.mark.parametrize("executor", ["fast", "traced"])
def test_call_stack_overflow_and_underflow_fault(executor):
    over = fault_of("deep: call deep", executor)
    assert over.kind == "stack" and "overflow (depth 16)" in str(over) and over.cycle == 16
    under = fault_of("ret", executor)
    assert under.kind == "stack" and "empty call stack" in str(under)


def test_the_traced_executor_writes_one_greppable_line_per_instruction():
    program = asm.assemble("li r1, 2\nagain: ld a, [r1]\nloop r1, again\nhalt", path="t.asm")
    m = Machine(pes=8, mem_bits=8)
    m.load(program)
    out = io.StringIO()
    stats = m.run(trace=out)
    lines = out.getvalue().splitlines()
    assert len(lines) == stats.instructions == 6
    assert lines[0].startswith("cycle=0 ") and "pc=0 " in lines[0] and "t.asm:1" in lines[0]
    assert "r1=2" in lines[0]
    assert "loop r1, again" in lines[2] and "pc->1" in lines[2]
    assert lines[-1].split()[0] == "cycle=5" and "halt" in lines[-1]


def test_cycle_counts_do_not_depend_on_the_data_or_the_run():
    program = asm.assemble("li r1, 30\nl: ld a, [1]\ngor\nbf x\nx: loop r1, l\nhalt")
    counts = set()
    for seed in range(3):
        m = machine_with(program, 64, 8, seed)
        counts.add(m.run().cycles)
    assert counts == {1 + 30 * 4 + 1}


def test_state_copies_compare_and_name_the_first_difference():
    m = Machine(pes=128, mem_bits=16)
    copy = m.state.copy()
    assert m.state.first_difference(copy) is None and m.state == copy
    row = np.zeros((1, 128), bool)
    row[0, 70] = True
    m.write_plane(5, row)
    diff = m.state.first_difference(copy)
    assert (diff.what, diff.address, diff.pe) == ("memory", 5, 70)


def test_state_saves_and_loads_with_its_format_version(tmp_path):
    program = asm.assemble("li r3, 9\nld a, [2]\nsync\nhalt")
    m = machine_with(program, 200, 8, seed=1)
    m.run()
    path = tmp_path / "state.npz"
    m.save_state(path)
    loaded = MachineState.load(path)
    assert loaded.first_difference(m.state) is None
    with np.load(path) as z:
        assert int(z["format_version"]) == 2 and int(z["subsections"]) == 1


def test_state_of_another_format_version_is_refused(tmp_path):
    path = tmp_path / "old.npz"
    np.savez(path, format_version=np.int64(99))
    with pytest.raises(ValueError, match="format version 99 is not supported"):
        MachineState.load(path)


def test_the_host_port_costs_one_io_cycle_per_row_and_none_of_compute():
    m = Machine(pes=24, mem_bits=64)
    img = np.random.default_rng(0).random((10, 20)) < 0.5
    m.write_plane(3, img)
    back = m.read_plane(3, 10, 20)
    assert (back == img).all()
    assert m.io_cycles == 20 and m.cycles == 0
    grey = np.random.default_rng(1).integers(0, 256, (4, 24), dtype=np.uint8)
    m.write_planes(0, 6, grey, 8)
    assert (m.read_planes(0, 6, 4, 24, 8) == grey).all()
    assert m.io_cycles == 20 + 2 * 8 * 4


def test_columns_past_the_image_read_zero():
    m = Machine(pes=16, mem_bits=4)
    m.write_plane(0, np.ones((1, 16), bool))
    m.write_plane(0, np.ones((1, 5), bool))
    assert m.read_plane(0, 1, 16)[0].tolist() == [True] * 5 + [False] * 11


@pytest.mark.parametrize("pes", [0, 7, 12, 8200, 16384])
def test_machine_sizes_must_be_multiples_of_8_up_to_8192(pes):
    with pytest.raises(ValueError, match="multiple of 8"):
        Machine(pes=pes)


def test_a_plane_wider_than_the_machine_is_refused():
    with pytest.raises(ValueError, match="20 wide but the machine has 16 PEs"):
        Machine(pes=16, mem_bits=4).write_plane(0, np.ones((1, 20), bool))


def test_a_halted_machine_must_be_reloaded_to_run_again():
    program = Program(words=[isa.encode("halt")], locations=[SourceLocation("x", 1)])
    m = Machine(pes=8, mem_bits=4)
    m.load(program)
    m.run()
    with pytest.raises(ValueError, match="halted"):
        m.run()
    m.load(program)
    assert m.run().cycles == 1
