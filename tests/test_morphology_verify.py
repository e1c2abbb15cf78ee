"""ais5000 verify: a seeded small slice finds no mismatch, and the subcommand prints the
table; the seed is drawn at random and printed."""

from __future__ import annotations

import numpy as np

from host import verify as hv


def test_a_random_slice_of_verify_has_no_mismatch():
    seed = int(np.random.SeedSequence().entropy % (2**31))
    print("verify seed", seed)
    report = hv.verify(cases=25, seed=seed, pes=64, progress=False)
    assert report["seed"] == seed
    assert {r["op"] for r in report["rows"]} == set(hv.OPS)
    bad = {r["op"]: r["mismatches"] for r in report["rows"] if r["mismatches"]}
    assert not bad, (bad, report["reproducers"])


def test_the_table_names_every_operation():
    report = hv.verify(cases=2, seed=7, ops=["erode", "thin"], pes=64, progress=False)
    text = hv.table(report)
    assert "seed 7" in text and "erode" in text and "thin" in text


def test_operations_run_side_by_side_in_worker_processes_with_the_same_report():
    seed = int(np.random.SeedSequence().entropy % (2**31))
    print("verify seed", seed)
    ops = ["dilate", "executors", "grey_erosion"]
    one = hv.verify(cases=20, seed=seed, ops=ops, pes=64, progress=False)
    two = hv.verify(cases=20, seed=seed, ops=ops, pes=64, progress=False, jobs=2)
    strip = [{k: v for k, v in r.items() if k != "seconds"} for r in one["rows"]]
    assert [{k: v for k, v in r.items() if k != "seconds"} for r in two["rows"]] == strip
    assert [r["op"] for r in two["rows"]] == ops
    assert not any(r["mismatches"] for r in two["rows"]), two["reproducers"]


def test_an_operation_draws_the_same_cases_alone_as_in_a_full_run(monkeypatch):
    """Each operation has its own stream: ``--ops dilate`` repeats the full run's cases."""
    drawn: list[tuple] = []
    real = hv._draw_group

    def spy(op, rng, n):
        group = real(op, rng, n)
        if op == "binary_dilation":
            drawn.append(tuple(c["image"].tobytes() for c in group))
        return group

    monkeypatch.setattr(hv, "_draw_group", spy)
    hv.verify(cases=6, seed=11, ops=["binary_erosion", "binary_dilation"], pes=64,
              progress=False, batch=3)
    alone = len(drawn)
    hv.verify(cases=6, seed=11, ops=["binary_dilation"], pes=64, progress=False, batch=3)
    assert alone == 2 and drawn[:alone] == drawn[alone:]


def test_the_executors_flag_is_the_executors_row(capsys):
    from host.cli import main

    assert main(["verify", "--executors", "--cases", "5", "--seed", "3", "--pes", "64"]) == 0
    out = capsys.readouterr().out
    assert "executors" in out and "erode" not in out
