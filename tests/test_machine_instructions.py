"""One test per instruction: its effect and its cycle count, on both executors.

Each test shows the assembly it runs. ``COVERED`` records which mnemonic each test covers;
``test_every_instruction_of_the_table_has_a_test`` fails when the table grows without one.
"""

import numpy as np
import pytest

import asm
from ais5000 import Machine, isa

COVERED: set[str] = set()
EXECUTORS = ["fast", "traced"]
PES = 72  # two words, the second one partly used: exercises the padding bits


def covers(*mnemonics):
    COVERED.update(mnemonics)
    return lambda f: f


def bits(pattern: str) -> np.ndarray:
    """A row of PES bits from a short pattern, repeated."""
    p = np.array([c == "1" for c in pattern], bool)
    return np.resize(p, PES)


ROW1 = bits("1100101")
ROW2 = bits("1010011001")
ROW3 = bits("0110")


def run(source: str, executor: str, planes: dict | None = None, pes: int = PES):
    program = asm.assemble(".plane P, 4\n.plane Q, 4\n" + source)
    m = Machine(pes=pes, mem_bits=64)
    m.load(program)
    for name, rows in (planes or {}).items():
        m.write_plane(program.planes[name].address, np.array(rows))
    stats = m.run(executor=executor)
    return m, program, stats


def read(m, program, name, row=0):
    return m.read_plane(program.planes[name].address + row, 1, m.pes)[0]


def reg(m, name):
    from ais5000.state import REGISTER_NAMES, unpack_plane
    k = REGISTER_NAMES.index(name.upper())
    return unpack_plane(m.state.regs[k:k + 1], m.pes)[0]


@covers("ld", "halt")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_ld_loads_a_register_from_memory_in_one_cycle(executor):
    m, _p, st = run("ld b, [P]\nhalt", executor, {"P": [ROW1]})
    assert (reg(m, "b") == ROW1).all()
    assert st.cycles == 2 and st.stop == "halt"


@covers("st")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_st_writes_only_where_e_is_one(executor):
    m, p, st = run("ld e, [Q]\nld a, [P]\nst [Q + 1], a\nhalt", executor,
                   {"P": [ROW1], "Q": [ROW2]})
    assert (read(m, p, "Q", 1) == (ROW1 & ROW2)).all()
    assert st.cycles == 4


@covers("not")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_not_inverts_every_pe(executor):
    m, p, st = run("ld a, [P]\nnot d, a\nst [Q], d\nhalt", executor, {"P": [ROW1]})
    assert (read(m, p, "Q") == ~ROW1).all()
    assert st.cycles == 4


@covers("and", "or", "xor", "andn", "orn", "nand", "nor", "xnor")
@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("mnemonic", sorted(isa.BOOLEAN2))
def test_two_input_boolean_functions_follow_their_truth_table(executor, mnemonic):
    m, p, st = run(f"ld a, [P]\n{mnemonic} c, a, [P + 1]\nst [Q], c\nhalt", executor,
                   {"P": [ROW1, ROW2]})
    t = isa.BOOLEAN2[mnemonic]
    expected = np.where(ROW1, np.where(ROW2, t[3], t[2]), np.where(ROW2, t[1], t[0])).astype(bool)
    assert (read(m, p, "Q") == expected).all()
    assert st.cycles == 4


@covers("lut")
@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("table", [0x80, 0xFE, 0x96, 0xE8, 0x00, 0xFF, 0x1B, 0xCA])
def test_lut_takes_bit_s1_s2_s3_of_the_truth_table(executor, table):
    m, p, st = run(f"ld b, [P]\nld c, [P + 1]\nld d, [P + 2]\nlut a, {table}, b, c, d\n"
                   "st [Q], a\nhalt", executor, {"P": [ROW1, ROW2, ROW3]})
    index = ROW1 * 4 + ROW2 * 2 + ROW3
    expected = ((table >> index) & 1).astype(bool)
    assert (read(m, p, "Q") == expected).all()
    assert st.cycles == 6


@covers("fadd")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_fadd_is_one_full_adder_step_with_carry_in_c(executor):
    m, p, st = run("ld c, [P + 2]\nld b, [P + 1]\nfadd [P], b\nst [Q], a\nst [Q + 1], c\nhalt",
                   executor, {"P": [ROW1, ROW2, ROW3]})
    total = ROW1.astype(int) + ROW2 + ROW3
    assert (read(m, p, "Q") == (total & 1).astype(bool)).all()
    assert (read(m, p, "Q", 1) == (total >= 2)).all()
    assert st.cycles == 6


@covers("gor", "bf", "bnf")
@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("pe", [None, 0, 63, 64, PES - 1])
def test_gor_latches_the_wired_or_of_a_and_bf_bnf_branch_on_it(executor, pe):
    row = np.zeros(PES, bool)
    if pe is not None:
        row[pe] = True
    m, _p, st = run("ld a, [P]\ngor\nbf set\nli r1, 0\nbnf done\nset: li r1, 1\ndone: halt",
                   executor, {"P": [row]})
    assert m.get_register(1) == (0 if pe is None else 1)
    assert m.flag == (0 if pe is None else 1)
    # ld gor bf (li bnf | li) halt
    assert st.cycles == (6 if pe is None else 5)


@covers("edge")
@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("value", [0, 1])
def test_edge_sets_what_the_end_pes_read_as_left_and_right(executor, value):
    m, p, st = run(f"edge {value}\nld a, [P]\nld b, left\nld d, right\nst [Q], b\nst [Q + 1], d\n"
                   "halt", executor, {"P": [ROW1]})
    left = np.concatenate(([bool(value)], ROW1[:-1]))
    right = np.concatenate((ROW1[1:], [bool(value)]))
    assert (read(m, p, "Q") == left).all()
    assert (read(m, p, "Q", 1) == right).all()
    assert st.cycles == 7


@covers("li", "mov", "addi", "add", "sub")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_controller_arithmetic(executor):
    m, _p, st = run("li r1, 40\nmov r2, r1\naddi r3, r2, -5\nadd r4, r1, r3\nsub r5, r3, r4\n"
                   "li r6, -8388608\nhalt", executor)
    assert [m.get_register(k) for k in range(1, 7)] == [40, 40, 35, 75, -40, -8388608]
    assert st.cycles == 7


@covers("b")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_b_jumps(executor):
    m, _p, st = run("b over\nli r1, 1\nover: halt", executor)
    assert m.get_register(1) == 0
    assert st.cycles == 2


@covers("beq", "bne", "blt", "bge")
@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("mnemonic,x,y,taken", [
    ("beq", 3, 3, True), ("beq", 3, 4, False), ("bne", 3, 4, True), ("bne", 3, 3, False),
    ("blt", -2, 3, True), ("blt", 3, 3, False), ("bge", 3, 3, True), ("bge", 2, 3, False)])
@pytest.mark.parametrize("form", ["register", "constant"])
def test_compare_and_branch(executor, mnemonic, x, y, taken, form):
    operand = "r2" if form == "register" else str(y)
    m, _p, st = run(f"li r1, {x}\nli r2, {y}\n{mnemonic} r1, {operand}, yes\nli r3, 1\nhalt\n"
                   "yes: li r3, 2\nhalt", executor)
    assert m.get_register(3) == (2 if taken else 1)
    assert st.cycles == 5


@covers("loop")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_loop_decrements_and_branches_until_zero(executor):
    m, _p, st = run("li r1, 5\nagain: addi r2, r2, 1\nloop r1, again\nhalt", executor)
    assert m.get_register(2) == 5 and m.get_register(1) == 0
    assert st.cycles == 1 + 5 * 2 + 1


@covers("call", "ret")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_call_and_ret(executor):
    m, _p, st = run("call sub\ncall sub\nhalt\nsub: addi r1, r1, 1\nret", executor)
    assert m.get_register(1) == 2
    assert st.cycles == 2 * 3 + 1


@covers("sync")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_sync_pauses_for_the_host_and_resumes_at_the_next_instruction(executor):
    program = asm.assemble("li r1, 7\nsync\naddi r1, r1, 1\nhalt")
    m = Machine(pes=8, mem_bits=8)
    m.load(program)
    first = m.run(executor=executor)
    assert first.stop == "sync" and first.cycles == 2 and m.get_register(1) == 7
    m.set_register(1, 100)
    second = m.run(executor=executor)
    assert second.stop == "halt" and second.cycles == 2 and m.get_register(1) == 101
    assert m.cycles == 4


def test_every_instruction_of_the_table_has_a_test():
    assert set(isa.BY_MNEMONIC) == COVERED


def test_every_instruction_has_semantics_and_a_positive_cost():
    from ais5000.semantics import SEMANTICS
    for ins in isa.INSTRUCTIONS:
        assert ins.semantics in SEMANTICS, ins.mnemonic
        assert ins.cycles >= 1, ins.mnemonic
        assert ins.summary, ins.mnemonic


@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("table", [0x80, 0xFE, 0x96, 0xE8, 0x1B])
@pytest.mark.parametrize("edge", [0, 1])
def test_lut_whose_destination_is_one_of_its_operands_reads_it_before_writing(executor, table,
                                                                              edge):
    # lut c, T, b, c, d and the horizontal window lut a, T, left, a, right
    m, p, st = run(f"edge {edge}\nld b, [P]\nld c, [P + 1]\nld d, [P + 2]\n"
                   f"lut c, {table}, b, c, d\n"
                   f"ld a, [P + 1]\nlut a, {table}, left, a, right\nst [Q], c\nst [Q + 1], a\n"
                   "halt", executor, {"P": [ROW1, ROW2, ROW3]})
    inner = ((table >> (ROW1 * 4 + ROW2 * 2 + ROW3)) & 1).astype(bool)
    left = np.concatenate(([bool(edge)], ROW2[:-1])).astype(int)
    right = np.concatenate((ROW2[1:], [bool(edge)])).astype(int)
    window = ((table >> (left * 4 + ROW2 * 2 + right)) & 1).astype(bool)
    assert (read(m, p, "Q") == inner).all()
    assert (read(m, p, "Q", 1) == window).all()
    assert st.cycles == 10


@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("operands", ["b, [P + 1]", "a, [P + 1]", "c, b", "a, c", "c, c"])
def test_fadd_with_a_or_c_as_an_operand_reads_them_before_writing(executor, operands):
    m, p, st = run(f"ld c, [P + 2]\nld b, [P + 1]\nld a, [P]\nfadd {operands}\nst [Q], a\n"
                   "st [Q + 1], c\nhalt", executor, {"P": [ROW1, ROW2, ROW3]})
    regs = {"a": ROW1, "b": ROW2, "c": ROW3, "[P + 1]": ROW2}
    x, y = (regs[o.strip()] for o in operands.split(", "))
    total = x.astype(int) + y + ROW3
    assert (read(m, p, "Q") == (total & 1).astype(bool)).all()
    assert (read(m, p, "Q", 1) == (total >= 2)).all()
    assert st.cycles == 7


# --- model v2: byte mode, indirect addressing, the transpose, subsections -----------------

GROUPS = PES // 8
_RNG = np.random.default_rng(2026)
BYTES1 = _RNG.integers(0, 256, GROUPS, dtype=np.uint8)
BYTES2 = _RNG.integers(0, 256, GROUPS, dtype=np.uint8)
BYTES3 = _RNG.integers(0, 256, GROUPS, dtype=np.uint8)
BYTES2[:3] = BYTES1[:3]   # some equal pairs, for bceq and bcge


def byte_run(source: str, executor: str, rows: dict, pes: int = PES, mem_bits: int = 600,
             subsections: int = 1):
    program = asm.assemble(".plane P, 4\n.plane Q, 4\n.plane T, 256\n" + source)
    m = Machine(pes=pes, mem_bits=mem_bits, subsections=subsections)
    m.load(program)
    for name, values in rows.items():
        m.write_bytes(program.planes[name].address, np.array(values, np.uint8))
    stats = m.run(executor=executor)
    return m, program, stats


def read_bytes(m, program, name, row=0):
    return m.read_bytes(program.planes[name].address + row, 1)[0]


_B1, _B2, _B3 = (b.astype(int) for b in (BYTES1, BYTES2, BYTES3))
BYTE_REFERENCE = {
    "badd": (_B1 + _B2) % 256, "bsub": (_B1 - _B2) % 256, "badds": np.minimum(_B1 + _B2, 255),
    "bmin": np.minimum(_B1, _B2), "bmax": np.maximum(_B1, _B2),
    "bcge": np.where(_B1 >= _B2, 255, 0), "bceq": np.where(_B1 == _B2, 255, 0),
}


@covers(*BYTE_REFERENCE)
@pytest.mark.parametrize("executor", EXECUTORS)
@pytest.mark.parametrize("mnemonic", sorted(BYTE_REFERENCE))
def test_two_input_byte_instructions_work_on_the_byte_of_every_group(executor, mnemonic):
    m, p, st = byte_run(f"ld a, [P]\n{mnemonic} c, a, [P + 1]\nst [Q], c\nhalt", executor,
                        {"P": [BYTES1, BYTES2]})
    assert read_bytes(m, p, "Q").tolist() == BYTE_REFERENCE[mnemonic].tolist()
    assert st.cycles == 4


@covers("bmin3", "bmax3", "bany", "bli")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_three_input_min_max_any_and_byte_constants(executor):
    rows = {"P": [BYTES1, BYTES2, BYTES3 * (np.arange(GROUPS) % 2).astype(np.uint8)]}
    m, p, st = byte_run("ld b, [P]\nld c, [P + 1]\nbmin3 a, b, c, [P + 2]\nst [Q], a\n"
                        "bmax3 a, b, c, [P + 2]\nst [Q + 1], a\nbany d, [P + 2]\nst [Q + 2], d\n"
                        "bli e, 0x5a\nld a, e\nld e, 1\nst [Q + 3], a\nhalt", executor, rows)
    three = np.array(rows["P"]).astype(int)
    assert read_bytes(m, p, "Q").tolist() == three.min(axis=0).tolist()
    assert read_bytes(m, p, "Q", 1).tolist() == three.max(axis=0).tolist()
    assert read_bytes(m, p, "Q", 2).tolist() == np.where(three[2] != 0, 255, 0).tolist()
    assert read_bytes(m, p, "Q", 3).tolist() == [0x5A] * GROUPS
    assert st.cycles == 13


@covers("ldx", "stx")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_ldx_and_stx_address_each_groups_memory_with_its_own_byte(executor):
    table = np.arange(256, dtype=np.uint8)[::-1] ^ 0x33
    rows = {"T": np.repeat(table[:, None], GROUPS, axis=1), "P": [BYTES1]}
    m, p, st = byte_run("li r2, 0\nld a, [P]\nldx b, [T + r2 + a]\nst [Q], b\n"
                        "bli c, 7\nstx [T + a], c\nhalt", executor, rows)
    assert read_bytes(m, p, "Q").tolist() == table[BYTES1].tolist()
    after = m.read_bytes(p.planes["T"].address, 256)
    expected = np.repeat(table[:, None], GROUPS, axis=1)
    expected[BYTES1, np.arange(GROUPS)] = 7
    assert (after == expected).all()
    assert st.cycles == 7


@pytest.mark.parametrize("executor", EXECUTORS)
def test_an_indirect_address_outside_memory_is_a_fault_naming_the_first_group(executor):
    from ais5000 import MachineFault

    index = np.zeros(GROUPS, np.uint8)
    index[4] = 200
    with pytest.raises(MachineFault, match=r"address 700 out of range 0..599 at pc 1"):
        byte_run("ld a, [P]\nldx b, [500 + a]\nhalt", executor, {"P": [index]})


@covers("tp")
@pytest.mark.parametrize("executor", EXECUTORS)
def test_tp_transposes_the_8x8_block_of_every_group(executor):
    grey = _RNG.integers(0, 256, (1, PES), dtype=np.uint8)
    program = asm.assemble(".plane G, 1, 8\nli r1, 3\ntp [G], r1\nhalt")
    m = Machine(pes=PES, mem_bits=64)
    m.load(program)
    m.write_planes(program.planes["G"].address, 3, grey, 8)
    st = m.run(executor=executor)
    # after the transpose, row k of the block holds, in group g, the pixel of column 8g + k
    got = np.array([m.read_bytes(program.planes["G"].plane_address(k), 1)[0]
                    for k in range(8)])
    assert (got.T.reshape(-1) == grey[0]).all()
    assert st.cycles == 1 + 16 + 1


@pytest.mark.parametrize("executor", EXECUTORS)
def test_bleft_and_bright_read_the_neighbour_groups_byte_of_a(executor):
    m, p, st = byte_run("edge 1\nld a, [P]\nld b, bleft\nst [Q], b\nld c, bright\n"
                        "st [Q + 1], c\nhalt", executor, {"P": [BYTES1]})
    assert read_bytes(m, p, "Q").tolist() == [255, *BYTES1[:-1].tolist()]
    assert read_bytes(m, p, "Q", 1).tolist() == [*BYTES1[1:].tolist(), 255]
    assert st.cycles == 7


@pytest.mark.parametrize("executor", EXECUTORS)
def test_subsections_give_the_wide_machines_result_and_count_the_exchanges(executor):
    wide = _RNG.random((1, 96)) < 0.5
    src = ".plane P, 1\n.plane Q, 1\nld a, [P]\nand b, a, left\nst [Q], b\nhalt"
    results = []
    for pes, k in ((96, 1), (32, 3)):
        m = Machine(pes=pes, mem_bits=8, subsections=k)
        program = asm.assemble(src)
        m.load(program)
        m.write_plane(program.planes["P"].address, wide)
        st = m.run(executor=executor)
        results.append((m.read_plane(program.planes["Q"].address, 1, 96), st.cycles))
    assert (results[0][0] == results[1][0]).all()
    # ld, and, st: one cycle per subsection each, plus one per subsection for the exchange
    # of edge columns before `and ... left`; halt is the controller's, 1 cycle
    assert results[0][1] == 4 and results[1][1] == 3 + 6 + 3 + 1
