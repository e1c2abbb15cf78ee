"""The gallery (docs/examples/plot_*.py): every script runs, writes one real PNG, and
prints the numbers the library computes for the same inputs.

Each script is run as a user runs it, ``python docs/examples/plot_X.py OUTDIR``, in a
temporary folder; it prints its key numbers as ``name = value`` lines.  The expected
values are computed here with the library's own calls on the script's inputs (the script's
input helpers are imported; its computation is not).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
GALLERY = ROOT / "docs" / "examples"
TIMEOUT_S = 600
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _script(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, GALLERY / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(name: str, folder: Path) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(GALLERY / f"{name}.py"), str(folder)],
                          cwd=folder, env=env, capture_output=True, text=True,
                          timeout=TIMEOUT_S)
    assert proc.returncode == 0, proc.stderr
    printed = {}
    for line in proc.stdout.splitlines():
        key, sep, value = line.partition(" = ")
        if sep and key.isidentifier():
            printed[key] = value.strip()
    return printed


def _check_png(path: Path) -> None:
    assert path.read_bytes()[:8] == PNG_SIGNATURE, f"{path.name} is not a PNG"
    assert 10_000 < path.stat().st_size < 5_000_000, f"{path.name}: {path.stat().st_size} B"
    with Image.open(path) as im:
        im.verify()
    with Image.open(path) as im:
        width, height = im.size
        pixels = np.asarray(im.convert("L"))
    assert 400 <= width <= 3000 and 200 <= height <= 2000, (width, height)
    assert pixels.std() > 5, "the picture is blank"


def _expect_erode_skeletonize(mod: ModuleType) -> dict[str, object]:
    from host import morphology

    img = mod.horse()
    _, erode_stats = morphology.erode(img, mod.FOOTPRINT, return_stats=True)
    skeleton, skel_stats = morphology.skeletonize(img, return_stats=True)
    return {"erode_cycles": erode_stats["cycles"], "skeletonize_cycles": skel_stats["cycles"],
            "skeleton_pixels": int(skeleton.sum()), "erode_equals_scipy": True,
            "skeletonize_equals_skimage": True}


def _expect_first_program(mod: ModuleType) -> dict[str, object]:
    from host import run_program
    from host.examples import FIRST_ASM
    from host.runner import profile_by_line

    r = run_program(FIRST_ASM, {"SRC": mod.bar()}, pes=8, profile=True)
    out: dict[str, object] = {"cycles": r.stats["cycles"], "io_cycles": r.stats["io_cycles"],
                              "trace_lines": r.stats["instructions"],
                              "output_pixels": int(r.outputs["DST"].sum())}
    out.update({f"line_{line}_cycles": c
                for _, line, _, c in profile_by_line(r.program, r.profile)})
    return out


def _expect_pebble_pond(mod: ModuleType) -> dict[str, object]:
    from host import pebble_pond
    from host.examples import points_json

    r = pebble_pond.run(points_json(), mod.SHAPE, frames=True)  # the same call
    out: dict[str, object] = {"sources": len(r.points), "messages": len(r.messages),
                              "cycles": r.stats["cycles"], "steps": r.stats["steps"],
                              "equals_reference": True}
    out.update({f"gg{k}_edges": len(pebble_pond.gabriel_graph(r.messages, k))
                for k in mod.ORDERS})
    return out


def _expect_find_the_horse(mod: ModuleType) -> dict[str, object]:
    from host.matching.features import skeleton_features
    from host.matching.mrm import match

    model_img, scene_img, _, _ = mod.build(seed=0)
    model, scene = skeleton_features(model_img), skeleton_features(scene_img)
    m = match(model, scene)
    return {"model_features": len(model), "scene_features": len(scene),
            "bits": round(m.bits, 2), "pairs": m.n_matched, "scale": round(m.transform.s, 4)}


def _expect_classifier(mod: ModuleType) -> dict[str, object]:
    from host.classifiers import point_classes as pc

    train = pc.triangles(mod.IMAGES_PER_CLASS, seed=mod.TRAIN_SEED)
    test = pc.triangles(mod.IMAGES_PER_CLASS, seed=mod.TEST_SEED)
    train_msgs = pc.messages_for_images(train, source="reference")
    test_msgs = pc.messages_for_images(test, source="reference")
    model = mod.train(train, train_msgs)
    out: dict[str, object] = {"training_images": len(train), "test_images": len(test),
                              "training_accuracy": model.accuracy(train_msgs, train.labels),
                              "test_accuracy": model.accuracy(test_msgs, test.labels)}
    out.update({f"order_{k}_best": e.best for k, e in enumerate(model.orders, 1)})
    return out


def _expect_grey_morphology(mod: ModuleType) -> dict[str, object]:
    from host import morphology

    img = mod.camera()
    _, e_stats = morphology.grey_erode(img, mod.FOOTPRINT, return_stats=True)
    _, d_stats = morphology.grey_dilate(img, mod.FOOTPRINT, return_stats=True)
    return {"grey_erode_cycles": e_stats["cycles"], "grey_dilate_cycles": d_stats["cycles"],
            "erode_equals_scipy": True, "dilate_equals_scipy": True}


def _expect_detect_scene(mod: ModuleType) -> dict[str, object]:
    from host.photointerp import detect, score
    from host.scenes import load_library

    lib = load_library()
    image, truth = mod.scene()
    found = detect(image, lib)
    sc = score(found, truth, lib)
    return {"truth_objects": len(truth.objects), "detections": len(found), "right": sc["tp"],
            "false_alarms": sc["fp"], "missed": sc["fn"], "cycles": found.stats["cycles"],
            "regions": found.stats["regions"], "features": found.stats["features"]}


#: script -> (the PNG it writes, the function giving the numbers it must print)
SCRIPTS = {
    "plot_erode_skeletonize": ("erode_skeletonize.png", _expect_erode_skeletonize),
    "plot_first_program": ("first_program.png", _expect_first_program),
    "plot_pebble_pond": ("pebble_pond.png", _expect_pebble_pond),
    "plot_find_the_horse": ("find_the_horse.png", _expect_find_the_horse),
    "plot_classifier": ("classifier.png", _expect_classifier),
    "plot_grey_morphology": ("grey_morphology.png", _expect_grey_morphology),
    "plot_detect_scene": ("detect_scene.png", _expect_detect_scene),
}


def test_every_gallery_script_is_tested_and_listed():
    scripts = sorted(p.stem for p in GALLERY.glob("plot_*.py"))
    assert scripts == sorted(SCRIPTS)
    listing = (GALLERY / "README.md").read_text(encoding="utf-8")
    missing = [s for s in scripts if f"{s}.py" not in listing]
    assert not missing, f"docs/examples/README.md does not list {missing}"


def test_every_script_has_a_title_and_a_caption():
    for name in SCRIPTS:
        doc = _script(name).__doc__ or ""
        lines = [line for line in doc.strip().splitlines()]
        assert len(lines) >= 4 and set(lines[1]) == {"="}, f"{name}: no title"
        assert len(lines[0]) == len(lines[1]), f"{name}: title underline length"
        assert f"python docs/examples/{name}.py OUTDIR" in doc, f"{name}: no run command"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_the_script_draws_its_picture_and_prints_the_library_numbers(name, tmp_path):
    png, expect = SCRIPTS[name]
    printed = _run(name, tmp_path)
    _check_png(tmp_path / png)
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [png]
    expected = expect(_script(name))
    wrong = {k: (printed.get(k), v) for k, v in expected.items() if printed.get(k) != str(v)}
    assert not wrong, f"printed vs library (name: (printed, library)): {wrong}"
