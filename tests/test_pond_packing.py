"""host.pebble_pond.run_many: many images packed side by side in one array run."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from host.classifiers.point_classes import messages_for_images, triangles
from host.errors import UserError
from host.pebble_pond import max_sources, reference_messages, run, run_many
from host.pebble_pond.packing import (
    SIMD_MAX_ROWS,
    _run_pack,
    is_simd,
    pack_memory_needed,
    pack_width,
    packed_program,
    plan_packs,
    stats_total,
)
from host.pebble_pond.reference import as_points
from tests.strategies_pond_packing import (
    ARRAY_METRICS,
    array_metrics,
    image_batches,
    image_points,
)


def _fields(messages):
    return [(m.t, m.i, m.j, m.x, m.y, m.waves, m.theta) for m in messages]


# --- the messages -------------------------------------------------------------------------
@given(image_batches(), array_metrics(), st.one_of(st.none(), st.integers(1, 10)))
def test_every_image_gets_exactly_the_messages_of_its_own_run_and_of_the_reference(
        batch, metric, horizon):
    sets, shape, pes = batch
    results = run_many(sets, shape, metric=metric, horizon=horizon, pes=pes)
    assert len(results) == len(sets)
    for pts, r in zip(sets, results):
        alone = run(pts, shape, metric=metric, horizon=horizon, pes=pes)
        assert _fields(r.messages) == _fields(alone.messages)
        assert r.messages == reference_messages(pts, shape, metric=metric, horizon=horizon)
        assert np.array_equal(r.points, alone.points)


@settings(max_examples=8)
@given(st.integers(0, 2**32 - 1))
def test_every_schedule_the_array_runs_packs_exactly(seed):
    # images touching each other: sources on the first and last columns of every image
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(3, 12)), int(rng.integers(2, 10)))
    rows, cols = shape
    sets = []
    for _ in range(5):
        ys = rng.choice(rows, size=2, replace=False)
        pts = {(0, int(ys[0])), (cols - 1, int(ys[1]))}
        pts |= {(int(rng.integers(cols)), int(rng.integers(rows))) for _ in range(3)}
        sets.append(np.array(sorted(pts), dtype=np.int64))
    pes = -(-pack_width(5, shape) // 8) * 8
    for metric in ARRAY_METRICS:
        results = run_many(sets, shape, metric=metric, pes=pes)
        assert results[0].stats["images_in_pack"] == 5
        for pts, r in zip(sets, results):
            assert r.messages == reference_messages(pts, shape, metric=metric)


def test_waves_do_not_cross_into_the_neighbour_image():
    # image A's pair meets on its last column, image B's on its first: with waves leaking
    # across, B's count (and A's) would see the other image's waves, and the lone sources
    # next door would meet A's or B's
    shape = (9, 6)
    a = [(5, 0), (5, 8), (4, 4)]
    b = [(0, 0), (0, 8), (1, 4)]
    lone_right, lone_left = [(0, 4)], [(5, 4)]
    sets = [a, b, lone_right, lone_left]
    results = run_many(sets, shape, pes=-(-pack_width(4, shape) // 8) * 8)
    assert results[0].stats["images_in_pack"] == 4
    for pts, r in zip(sets, results):
        assert r.messages == run(pts, shape, pes=8).messages
    assert results[2].messages == [] and results[3].messages == []


@settings(max_examples=4)
@given(st.integers(0, 2**32 - 1), array_metrics())
def test_images_taller_than_the_simd_limit_pack_with_one_pair_test_per_image(seed, metric):
    rng = np.random.default_rng(seed)
    shape = (SIMD_MAX_ROWS + int(rng.integers(1, 6)), int(rng.integers(1, 7)))
    assert not is_simd(shape)
    sets = []
    for _ in range(3):
        flat = rng.choice(shape[0] * shape[1], size=int(rng.integers(0, 5)), replace=False)
        sets.append(np.stack([flat % shape[1], flat // shape[1]], axis=1))
    results = run_many(sets, shape, metric=metric, pes=64)
    assert results[0].stats["images_in_pack"] == 3 and not results[0].stats["simd"]
    for pts, r in zip(sets, results):
        assert r.messages == reference_messages(pts, shape, metric=metric)


def test_a_binary_image_stack_gives_the_same_messages_as_its_point_lists():
    rng = np.random.default_rng()
    imgs = rng.random((5, 10, 12)) < 0.06
    by_image = run_many(list(imgs), pes=64)
    by_points = run_many([np.argwhere(im)[:, ::-1] for im in imgs], (10, 12), pes=64)
    assert [r.messages for r in by_image] == [r.messages for r in by_points]


# --- packs, memory and cycles ---------------------------------------------------------------
@given(image_batches(max_images=8))
def test_packs_hold_every_image_once_and_fit_the_pes_and_the_memory(batch):
    sets, shape, pes = batch
    counts = [len(s) for s in sets]
    packs = plan_packs(counts, shape, pes=pes)
    assert sorted(j for p in packs for j in p) == list(range(len(sets)))
    for p in packs:
        assert pack_width(len(p), shape) <= pes
        assert pack_memory_needed(max(counts[j] for j in p), shape, len(p)) <= 32768
    # greedy: the next image (largest first) did not fit the pack before it
    for p in packs[:-1]:
        assert pack_width(len(p) + 1, shape) > pes or pack_memory_needed(
            counts[p[0]], shape, len(p) + 1) > 32768


@given(st.integers(0, 40), st.integers(1, 70), st.integers(1, 70), st.integers(1, 20),
       st.sampled_from(ARRAY_METRICS))
def test_the_memory_formula_is_the_assembled_programs(nsrc, rows, cols, k, metric):
    prog = packed_program(nsrc, (rows, cols), k, metric=metric)
    assert pack_memory_needed(nsrc, (rows, cols), k, metric=metric) == prog.mem_required


def test_fourteen_64x64_images_fill_1024_pes_in_one_pack():
    rng = np.random.default_rng()
    sets = [np.stack([rng.choice(64, 4, replace=False), rng.choice(64, 4, replace=False)], 1)
            for _ in range(16)]
    results = run_many(sets, (64, 64), pes=1024)
    packs = {r.stats["pack"] for r in results}
    # 64 columns and a gap, in whole 8-PE groups: 72 PEs a slot, 14 slots
    assert len(packs) == 2 and sorted(r.stats["images_in_pack"] for r in results)[-1] == 14
    full = next(r for r in results if r.stats["images_in_pack"] == 14).stats
    assert full["pes_used"] == 14 * 64 and full["pes_idle"] == 1024 - 14 * 64
    assert full["pes_gap"] == 13 * 8 and full["simd"]


@pytest.mark.parametrize("k", [2, 3, 7])
def test_a_pack_without_pairs_costs_the_one_hot_rows_of_its_width(k):
    # as a single source (tests/test_pebble_pond_array.py): 14 + 4 cycles per PE spanned
    shape = (5, 9)
    sets = [[(j % 9, j % 5)] if j % 2 else [] for j in range(k)]
    r = run_many(sets, shape, pes=128)[0]
    assert r.stats["images_in_pack"] == k and r.stats["cycles"] == 14 + 4 * pack_width(k, shape)


@settings(max_examples=5)
@given(image_batches(max_rows=8, max_cols=8, max_images=3, max_points=4))
def test_the_cycle_count_is_the_traced_executors(batch):
    sets, shape, _ = batch
    xys = [as_points(s, shape)[0] for s in sets]
    pes = -(-pack_width(len(xys), shape) // 8) * 8
    fast = _run_pack(xys, shape, "octagonal", None, pes, 32768, None, "fast")
    traced = _run_pack(xys, shape, "octagonal", None, pes, 32768, None, "traced")
    assert fast[0].stats["cycles"] == traced[0].stats["cycles"]
    assert fast[0].stats["instructions"] == traced[0].stats["instructions"]
    assert [r.messages for r in fast] == [r.messages for r in traced]


def test_cycles_do_not_depend_on_the_machine_width_and_totals_count_packs_once():
    rng = np.random.default_rng()
    sets = [np.stack([rng.choice(12, 5, replace=False), rng.choice(10, 5, replace=False)], 1)
            for _ in range(4)]
    a = run_many(sets, (10, 12), pes=64)
    b = run_many(sets, (10, 12), pes=256)
    assert {r.stats["pack"] for r in a} == {0}
    assert a[0].stats["cycles"] == b[0].stats["cycles"]
    assert stats_total(a)["cycles"] == a[0].stats["cycles"]
    c = run_many(sets, (10, 12), pes=32)      # two per pack
    assert stats_total(c)["packs"] == 2
    assert stats_total(c)["cycles"] == sum({r.stats["pack"]: r.stats["cycles"]
                                            for r in c}.values())


def test_an_image_that_fits_no_pack_runs_alone_like_run():
    shape = (30, 30)
    fit = max_sources(shape, mem_bits=4096)
    big = [(x % 30, 2 * (x // 30)) for x in range(fit)]
    small = [(1, 1), (5, 9)]
    results = run_many([small, big], shape, pes=64, mem_bits=4096)
    alone = run(big, shape, pes=64, mem_bits=4096)
    assert results[1].stats["packed"] is False and results[1].messages == alone.messages
    assert results[1].stats["cycles"] == alone.stats["cycles"]
    assert results[0].messages == reference_messages(small, shape)


def test_progress_is_called_once_per_pack_with_the_images_done():
    calls = []
    sets = [[(0, 0), (3, 3)]] * 5
    run_many(sets, (4, 4), pes=16, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(2, 5), (4, 5), (5, 5)]    # slots of 8 PEs: 2 images in 16 PEs


# --- bad input ----------------------------------------------------------------------------
def _one_line_error(call) -> str:
    with pytest.raises(UserError) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg and msg
    return msg


def test_images_of_different_shapes_are_a_user_error():
    imgs = [np.zeros((6, 6), bool), np.zeros((6, 7), bool)]
    assert "image 1 is 6x7" in _one_line_error(lambda: run_many(imgs, pes=16))


def test_points_outside_the_shared_shape_are_a_user_error_naming_the_image():
    msg = _one_line_error(lambda: run_many([[(1, 1)], [(9, 1)]], (4, 4), pes=8))
    assert msg.startswith("image 1:")


def test_an_image_wider_than_the_pes_is_a_user_error():
    assert "40 columns wide but the array has 32 PEs" in _one_line_error(
        lambda: run_many([[(0, 0)]], (4, 40), pes=32))


def test_too_many_sources_for_memory_in_one_image_is_a_user_error():
    shape = (20, 20)
    fit = max_sources(shape, mem_bits=2048)
    pts = [(x % 20, x // 20) for x in range(fit + 1)]
    msg = _one_line_error(lambda: run_many([[(0, 0)], pts], shape, pes=32, mem_bits=2048))
    assert f"image 1 has {fit + 1} sources but at most {fit} fit" in msg


@pytest.mark.parametrize("call", [
    lambda: run_many([], (4, 4)),
    lambda: run_many([[(0, 0)]], (4, 4), metric="hexadecagonal"),
    lambda: run_many([[(0, 0)]], (4, 4), metric="hexadecagonal-x4"),
    lambda: run_many([[(0, 0)]], (4, 4), horizon=0),
    lambda: run_many([[(0, 0), (0, 0)]], (4, 4), pes=8),
    lambda: run_many([[(0, 0)]], None, pes=8),
])
def test_other_bad_input_is_a_one_line_user_error(call):
    _one_line_error(call)


# --- the classifier's messages --------------------------------------------------------------
@settings(max_examples=3)
@given(st.integers(0, 2**32 - 1), st.integers(1, 9))
def test_messages_for_images_on_the_array_equal_the_reference(seed, n):
    classes = triangles(n, seed=seed)
    calls = []
    array = messages_for_images(classes, source="array",
                                progress=lambda d, t: calls.append((d, t)))
    assert array == messages_for_images(classes, source="reference")
    assert calls[-1] == (len(classes), len(classes))
    assert len(calls) == -(-len(classes) // 14)   # 64x64 images: 14 per run on 1024 PEs


@given(st.data())
def test_image_points_draws_distinct_sources_inside_the_shape(data):
    shape = (data.draw(st.integers(1, 9)), data.draw(st.integers(1, 9)))
    pts = data.draw(image_points(shape))
    assert len({tuple(p) for p in pts.tolist()}) == len(pts)
    assert ((pts >= 0) & (pts < np.array([shape[1], shape[0]]))).all()
