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
