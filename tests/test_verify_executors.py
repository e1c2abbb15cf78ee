"""The executors' differential check: random programs agree on both executors, and a
planted difference is found, minimised and replayable."""

import contextlib
import io
import random

import pytest

from ais5000 import Machine, RunStats, isa
from ais5000.random_programs import Pick, build_machine_program, seeded_programs
from host import verify_executors as ve


def test_random_programs_agree_on_both_executors_for_a_seed_drawn_now():
    seed = random.randrange(2**31)
    print("executors seed", seed)
    repros: list = []
    report = ve.check_executors(cases=150, seed=seed, pes=64, repros=repros)
    assert report == {"cases": 150, "mismatches": 0}, repros[:1]


def test_the_generator_draws_every_instruction_of_the_table_from_the_package():
    drawn = {isa.BY_OPCODE[int(w) >> isa.OPCODE.lo].mnemonic
             for p in seeded_programs(seed=random.randrange(2**31), count=2000) for w in p.words}
    assert drawn == set(isa.BY_MNEMONIC)


@pytest.fixture
def traced_counts_one_cycle_more(monkeypatch):
    """A planted executor bug: the traced executor reports one cycle more per run."""
    real = Machine.run

    def run(self, max_cycles=None, *, executor=None, **kw):
        stats = real(self, max_cycles, executor=executor, **kw)
        if executor == "traced":
            stats = RunStats(**{**stats.__dict__, "cycles": stats.cycles + 1})
        return stats
    monkeypatch.setattr(Machine, "run", run)


def test_a_planted_difference_is_found_minimised_and_replayable(traced_counts_one_cycle_more):
    repros: list = []
    report = ve.check_executors(cases=20, seed=4, pes=16, repros=repros)
    assert report["mismatches"] > 0 and repros
    program = build_machine_program(Pick(random.Random(1)))
    small = ve.shrink(program, 16, 0)
    neutral = sum(int(w) == ve._neutral(pc) for pc, w in enumerate(small.words))
    assert neutral > 0 and len(small.words) == len(program.words)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(repros[0], {})
    assert out.getvalue().startswith("runs differ")
