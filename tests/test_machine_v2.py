"""Model v2 beyond single instructions: subsections, file versions, the program cache."""

from __future__ import annotations

import json

import numpy as np
import pytest

import asm
from ais5000 import Machine, MachineFault, Program, isa
from tests.strategies import seeded_machine_programs


def _run(m: Machine, executor: str, budget: int = 3000):
    try:
        stats = m.run(max_cycles=budget, executor=executor)
        while stats.stop == "sync":
            stats = m.run(max_cycles=budget, executor=executor)
        return None
    except MachineFault as fault:
        return fault.kind, fault.pc, str(fault).split(" at pc")[0]


def test_random_programs_on_subsections_agree_with_a_wide_machine_and_across_executors():
    seed = int(np.random.default_rng().integers(0, 2**31))
    print("program seed", seed)
    programs = seeded_machine_programs(seed=seed, count=40)
    for k, program in enumerate(programs):
        rng = np.random.default_rng(k)
        data = rng.random((32, 96)) < 0.5
        results = []
        for pes, sub, executor in ((96, 1, "fast"), (32, 3, "fast"), (32, 3, "traced")):
            m = Machine(pes=pes, mem_bits=32, subsections=sub)
            m.load(program)
            m.write_plane(0, data)
            fault = _run(m, executor, budget=10**6)
            results.append((m, fault))
        (wide, f0), (sub3, f1), (sub3t, f2) = results
        assert f1 == f2 and sub3.state.first_difference(sub3t.state) is None, k
        if f0 is None and f1 is None:
            assert (wide.state.mem == sub3.state.mem).all(), k
            assert (wide.state.regs == sub3.state.regs).all(), k
            assert (wide.state.ctrl == sub3.state.ctrl).all(), k
            assert sub3.cycles >= wide.cycles, k


def test_the_program_strategy_draws_the_new_operand_kinds_and_sources():
    seen_kinds, seen_sources = set(), set()
    for program in seeded_machine_programs(seed=4242, count=800):
        for w in program.words:
            f = isa.decode(int(w))
            spec = isa.BY_OPCODE[f["opcode"]]
            for kind, name in zip(spec.operand_kinds, spec.operand_fields):
                seen_kinds.add(kind)
                if kind == "psrc":
                    seen_sources.add(f[name])
    assert set(isa.OPERAND_KINDS) <= seen_kinds
    assert {isa.SRC_BLEFT, isa.SRC_BRIGHT} <= seen_sources


def test_a_version_1_object_file_still_loads_and_one_with_a_v2_opcode_is_refused(tmp_path):
    v1 = asm.assemble("li r1, 3\nhalt").to_dict()
    v1["version"] = 1
    path = tmp_path / "old.aso"
    path.write_text(json.dumps(v1))
    program = asm.read_object(path)
    assert [int(w) for w in program.words] == [int(w, 16) for w in v1["words"]]
    bad = asm.assemble("bli a, 3\nhalt").to_dict()
    assert bad["version"] == 2
    bad["version"] = 1
    with pytest.raises(ValueError, match="model v2 instruction"):
        Program.from_dict(bad)
    path.write_text(json.dumps(bad))
    with pytest.raises(asm.ObjectFileError, match=r"words\[0\].*model v2"):
        asm.read_object(path)
    bad["version"] = 3
    with pytest.raises(ValueError, match="version 3 is not supported"):
        Program.from_dict(bad)


def test_the_assembler_cache_returns_programs_a_caller_cannot_corrupt():
    source = ".param ROWS\n.plane P, ROWS\nstart: ld a, [P]\nhalt\n"
    first = asm.assemble(source, params={"ROWS": 3})
    first.labels["start"] = 99
    first.planes.clear()
    with pytest.raises(ValueError):
        first.words[0] = 0
    again = asm.assemble(source, params={"ROWS": 3})
    assert again.labels["start"] == 0 and "P" in again.planes
    assert again.decoded is first.decoded            # decoded once, shared
    other = asm.assemble(source, params={"ROWS": 4})
    assert other.planes["P"].rows == 4


def test_the_assembler_cache_notices_a_changed_include(tmp_path):
    inc = tmp_path / "k.inc"
    inc.write_text(".equ K, 1\n")
    main = tmp_path / "m.asm"
    main.write_text('.include "k.inc"\nli r1, K\nhalt\n')
    assert asm.assemble_file(main).symbols["K"] == 1
    inc.write_text(".equ K, 22\n")
    assert asm.assemble_file(main).symbols["K"] == 22


def test_the_plan_is_made_once_per_program_and_memory_size():
    program = asm.assemble("ld a, [3]\nhalt")
    m1, m2 = Machine(pes=8, mem_bits=8), Machine(pes=8, mem_bits=8)
    for m in (m1, m2):
        m.load(program)
        m.run()
    assert program.plan(8) is program.plan(8)
    assert program.plan(8, 2) is not program.plan(8)
