"""ais5000 verify on stacks: groups share one program, closing is batched, a structure
whose iteration oscillates is no crash, and mismatches still give minimised reproducers."""

from __future__ import annotations

import types

import numpy as np
from scipy import ndimage as ndi

from host import morphology as hm
from host import verify as hv
from host.cli import main


def test_closing_and_opening_batched_have_no_mismatch():
    seed = hv.draw_seed()
    print("verify seed", seed)
    report = hv.verify(cases=60, seed=seed, ops=["opening", "closing"], pes=256, batch=20,
                       progress=False)
    assert [r["cases"] for r in report["rows"]] == [60, 60]
    assert not any(r["mismatches"] for r in report["rows"]), report["reproducers"]


def test_default_batch_grows_with_the_cases_within_bounds():
    sizes = [hv.default_batch(n) for n in (1, 300, 5000, 100000, 10**9)]
    assert sizes == sorted(sizes)
    assert min(sizes) == 16 and max(sizes) == 2048


def test_an_oscillating_iteration_is_refused_like_scipy_never_settles():
    # regression: the 100000-case run (seed 1642496266) stopped on the array's refusal
    # of an erosion that oscillates; SciPy loops for ever there, so the refusal agrees
    im = np.array([[1, 0, 1, 0]], bool)
    case = {"image": im, "structure": np.array([[1, 0, 1]], bool), "origin": (0, 0),
            "border_value": 1, "iterations": -1, "mask": None}
    assert hv._scipy_oscillates("binary_erosion", im, {k: case[k] for k in case
                                                       if k != "image"})
    assert hv._single("binary_erosion", case, 64)
    settles = dict(case, structure=np.array([[1, 1, 1]], bool))
    assert not hv._scipy_oscillates("binary_erosion", im, {k: settles[k] for k in settles
                                                           if k != "image"})


def test_a_mismatch_still_gives_a_minimised_reproducer(monkeypatch):
    def broken_erode(image, fp, pes=64):
        if isinstance(image, list):
            return [broken_erode(a, fp, pes) for a in image]
        out = hm.erode(image, fp, pes=pes)
        if image.shape[1] >= 3:            # wrong from three columns on
            out = out.copy()
            out[0, 0] = ~out[0, 0]
        return out

    monkeypatch.setattr(hv, "hm", types.SimpleNamespace(erode=broken_erode))
    report = hv.verify(cases=16, seed=hv.draw_seed(), ops=["erode"], pes=64, batch=16,
                       progress=False)
    assert report["rows"][0]["mismatches"] > 0
    repro = report["reproducers"][0]
    img_line = next(line for line in repro.splitlines() if line.startswith("img = "))
    img = eval(img_line[len("img = "):], {"np": np})
    assert img.shape == (1, 3)
    fp_text = repro.splitlines()[2].split("(img, ")[1].rsplit(").astype", 1)[0]
    fp = eval(fp_text, {"np": np})
    assert (broken_erode(img, fp) != ndi.binary_erosion(img, fp)).any()


def test_a_bad_batch_is_one_line_and_status_2(capsys):
    assert main(["verify", "--cases", "3", "--batch", "0", "--ops", "erode"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("ais5000: error: verify: --batch")
