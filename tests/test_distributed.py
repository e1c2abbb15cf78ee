"""Mosaics and batches on Dask: block by block equals one call, on a 2-worker LocalCluster."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import ndimage

from host import distributed as D
from host.cli import main
from host.errors import UserError
from host.morphology.footprints import as_footprint

pytestmark = pytest.mark.slow

SCIPY = {"erode": ndimage.binary_erosion, "dilate": ndimage.binary_dilation,
         "opening": ndimage.binary_opening, "closing": ndimage.binary_closing}


@pytest.fixture(scope="module")
def session():
    with D.Session(workers=2, quiet=True) as s:
        yield s


@pytest.mark.parametrize("op, fp", [("erode", "disk:3"), ("dilate", "square:5"),
                                    ("opening", "cross:3"), ("closing", "rectangle:3,5")])
def test_a_mosaic_block_by_block_equals_scipy_on_the_whole_image(session, op, fp):
    rng = np.random.default_rng(7)
    img = rng.random((70, 90)) < 0.6
    result = D.morphology(op, img, footprint=fp, pes=32, block=24)
    assert result.npartitions > 9
    out = D.compute(result, session.client, progress=False).compute()
    np.testing.assert_array_equal(out, SCIPY[op](img, as_footprint(fp).array))


def test_grey_erosion_block_by_block_equals_scipy(session):
    img = np.random.default_rng(3).integers(0, 256, (40, 50), dtype=np.uint8)
    out = D.compute(D.morphology("grey_erode", img, footprint="square:3", pes=32, block=16),
                    session.client, progress=False).compute()
    np.testing.assert_array_equal(out, ndimage.grey_erosion(img, footprint=np.ones((3, 3))))


@pytest.mark.parametrize("op", D.NOT_BLOCKWISE)
def test_operations_without_a_bounded_reach_are_refused(op):
    with pytest.raises(UserError, match="cannot run block by block"):
        D.reach(op)


def test_the_halo_is_the_reach_of_the_footprint_on_each_axis():
    assert D.reach("erode", [[1, 1, 1, 1, 1]]) == (0, 2)
    assert D.reach("closing", "square:3") == (2, 2)
    assert D.reach("hit_or_miss", [[1]], [[0, 0, 0, 1, 1]]) == (0, 2)


def test_items_come_back_in_order_one_task_each(session):
    assert D.map_items(abs, [-3, 2, -1, 0], dask_client=session.client, progress=False) == \
        [3, 2, 1, 0]


def test_islands_are_independent_evolutions_with_their_own_seeds(session):
    from host.classifiers import ga

    msgs = list(ga.SEED_ORDER1_MESSAGES)
    runs = D.evolve_islands(msgs, islands=2, dask_client=session.client, seed=5,
                            population=40, generations=5)
    alone = ga.evolve(msgs, seed=5001, population=40, generations=5)
    assert len(runs) == 2
    assert runs[1].best == alone.best


def test_the_batch_command_writes_a_zarr_mosaic_equal_to_scipy(tmp_path, capsys):
    zarr = pytest.importorskip("zarr", reason="the [distributed] extra brings zarr")
    img = np.random.default_rng(11).random((50, 70)) < 0.5
    z = zarr.create_array(str(tmp_path / "in.zarr"), shape=img.shape, chunks=(20, 20),
                          dtype=bool)
    z[:] = img
    code = main(["batch", "morph", "erode", str(tmp_path / "in.zarr"),
                 str(tmp_path / "out.zarr"), "--footprint", "disk:2", "--workers", "2",
                 "--pes", "32", "--quiet"])
    assert code == 0, capsys.readouterr().err
    out = zarr.open_array(str(tmp_path / "out.zarr"))[:]
    np.testing.assert_array_equal(out, ndimage.binary_erosion(img, as_footprint("disk:2").array))
    assert not list(tmp_path.glob("*.partial*"))


def test_the_batch_command_runs_pebble_pond_on_every_point_file(tmp_path, capsys):
    from host import pebble_pond

    sets = [[[2, 3], [9, 4], [5, 11]], [[1, 1], [10, 10]]]
    files = []
    for k, pts in enumerate(sets):
        path = tmp_path / f"p{k}.json"
        path.write_text(json.dumps(pts))
        files.append(str(path))
    out = tmp_path / "messages.json"
    code = main(["batch", "pond", *files, "--shape", "14x12", "--out", str(out),
                 "--workers", "2", "--pes", "16", "--quiet"])
    assert code == 0, capsys.readouterr().err
    results = json.loads(out.read_text())["results"]
    assert [r["file"] for r in results] == files
    for r, pts in zip(results, sets):
        assert r["cycles"] == pebble_pond.run(pts, (14, 12), pes=16).stats["cycles"]


@pytest.mark.parametrize("argv, message", [
    (["batch", "morph", "thin", "{in}", "{out}"], "cannot run block by block"),
    (["batch", "morph", "erode", "{missing}", "{out}"], "no such file"),
    (["batch", "morph", "erode", "{in}", "{bad}"], "must be a .zarr folder or a .npy"),
])
def test_bad_batch_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    np.save(tmp_path / "in.npy", np.ones((8, 8), bool))
    names = {"in": str(tmp_path / "in.npy"), "out": str(tmp_path / "out.zarr"),
             "missing": str(tmp_path / "nope.zarr"), "bad": str(tmp_path / "out.png")}
    code = main([a.format(**names) for a in argv] + ["--workers", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and err.count("\n") == 1
