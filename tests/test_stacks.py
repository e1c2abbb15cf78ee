"""Stacks packed across the PEs (host.morphology.stacks): for every operation the stack's
result equals the loop of single calls and SciPy / scikit-image, at the images' borders,
for one-row images, stacks of one, and packed widths around the machine's PEs."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage as ndi
from skimage import morphology as skm

from host import morphology as hm
from host.errors import UserError
from host.morphology import stacks
from tests.strategies_stacks import (
    binary_stacks,
    grey_stacks,
    odd_footprints,
    structures,
    widths_around,
)

PES = st.sampled_from([16, 64])
CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool)


def _same(stack, out, loop, ref) -> None:
    """The stack's result has the stack's form and equals the loop and the reference."""
    if isinstance(stack, np.ndarray):
        assert isinstance(out, np.ndarray) and out.shape[0] == len(stack)
    else:
        assert isinstance(out, list) and len(out) == len(stack)
    for k, (o, s, r) in enumerate(zip(out, loop, ref)):
        assert o.shape == s.shape == r.shape, k
        assert o.dtype == s.dtype, k
        assert (o == s).all(), f"image {k}: stack differs from its single call"
        assert (o == r).all(), f"image {k}: stack differs from the reference"


BINARY_REF = {"erode": ndi.binary_erosion, "dilate": ndi.binary_dilation,
              "opening": ndi.binary_opening, "closing": ndi.binary_closing}


@pytest.mark.parametrize("op", sorted(BINARY_REF))
@given(stack=binary_stacks(), fp=odd_footprints(), pes=PES)
def test_binary_stack_equals_loop_and_scipy(op, stack, fp, pes):
    fn = functools.partial(stacks.each, getattr(hm, op))
    out, stats = fn(stack, fp, pes=pes, return_stats=True)
    _same(stack, out, [fn(a, fp, pes=pes) for a in stack],
          [BINARY_REF[op](a, fp) for a in stack])
    assert stats["images"] == len(stack) and stats["packed_runs"] >= 1


@given(stack=binary_stacks(), fp=odd_footprints(), seed=st.integers(0, 2**32 - 1),
       pes=PES, given_miss=st.booleans())
def test_hit_or_miss_stack(stack, fp, seed, pes, given_miss):
    miss = None
    if given_miss:
        miss = (np.random.default_rng(seed).random(fp.shape) < 0.5) & ~fp
    _same(stack, hm.hit_or_miss(stack, fp, miss, pes=pes),
          [hm.hit_or_miss(a, fp, miss, pes=pes) for a in stack],
          [ndi.binary_hit_or_miss(a, fp, miss) for a in stack])


GREY_FP = st.one_of(st.just(np.ones((3, 3), bool)), st.just(CROSS), odd_footprints())


@pytest.mark.parametrize("op", ["grey_erode", "grey_dilate"])
@given(stack=grey_stacks(), fp=GREY_FP, pes=PES)
def test_grey_stack_equals_loop_and_scipy(op, stack, fp, pes):
    fn = functools.partial(stacks.each, getattr(hm, op))
    ref = ndi.grey_erosion if op == "grey_erode" else ndi.grey_dilation
    _same(stack, fn(stack, fp, pes=pes), [fn(a, fp, pes=pes) for a in stack],
          [ref(a, footprint=fp) for a in stack])


@pytest.mark.parametrize("op", ["thin", "skeletonize"])
@given(stack=binary_stacks(), pes=PES)
def test_thinning_stack(op, stack, pes):
    fn = functools.partial(stacks.each, getattr(hm, op))
    _same(stack, fn(stack, pes=pes), [fn(a, pes=pes) for a in stack],
          [getattr(skm, op)(a) for a in stack])


@given(stack=binary_stacks(), metric=st.sampled_from(["chessboard", "taxicab"]), pes=PES)
def test_distance_stack(stack, metric, pes):
    _same(stack, hm.distance(stack, metric, pes=pes),
          [hm.distance(a, metric, pes=pes) for a in stack],
          [ndi.distance_transform_cdt(a, metric) for a in stack])
    _same(stack, stacks.each(hm.distance_transform_cdt, stack, metric, pes=pes),
          [hm.distance(a, metric, pes=pes) for a in stack],
          [ndi.distance_transform_cdt(a, metric) for a in stack])


@given(widths=st.lists(st.integers(9, 40), min_size=2, max_size=3),
       metric=st.sampled_from(["chessboard", "taxicab"]))
def test_distance_beyond_the_first_guard(widths, metric):
    # one 0 pixel at the left end: distances up to the width, past the first guards (8),
    # so the stack runs again with wider guards
    images = [np.ones((2, w), bool) for w in widths]
    for a in images:
        a[0, 0] = False
    out, stats = hm.distance(images, metric, pes=128, return_stats=True)
    _same(images, out, [hm.distance(a, metric, pes=128) for a in images],
          [ndi.distance_transform_cdt(a, metric) for a in images])
    assert stats["images"] == len(images)


@given(stack=binary_stacks(), seed=st.integers(0, 2**32 - 1), pes=PES,
       fp=st.sampled_from(["square:3", "cross:3"]))
def test_reconstruct_stack(stack, seed, pes, fp):
    rng = np.random.default_rng(seed)
    masks = stacks.like(stack, [a for a in stack])
    markers = stacks.like(stack, [a & (rng.random(a.shape) < 0.2) for a in stack])
    ref_fp = np.ones((3, 3)) if fp == "square:3" else CROSS
    _same(stack, hm.reconstruct(markers, masks, fp, pes=pes),
          [hm.reconstruct(m, a, fp, pes=pes) for m, a in zip(markers, masks)],
          [skm.reconstruction(m.astype(np.uint8), a.astype(np.uint8), footprint=ref_fp
                              ).astype(bool) for m, a in zip(markers, masks)])


@pytest.mark.parametrize("op", ["binary_erosion", "binary_dilation"])
@given(stack=binary_stacks(), so=structures(), border=st.integers(0, 1),
       iterations=st.sampled_from([1, 2, 3, -1]), masked=st.booleans(),
       seed=st.integers(0, 2**32 - 1), pes=PES)
def test_ndimage_binary_stack(op, stack, so, border, iterations, masked, seed, pes):
    s, origin = so
    if iterations == -1 and (0, 0) not in hm.ndimage.offsets(s, origin, "and" if "ero" in op
                                                              else "or"):
        iterations = 2      # without its centre the result may oscillate (SciPy: for ever)
    rng = np.random.default_rng(seed)
    mask = stacks.like(stack, [rng.random(a.shape) < 0.7 for a in stack]) if masked else None
    kw = dict(structure=s, origin=origin, border_value=border, iterations=iterations)
    fn = functools.partial(stacks.each, getattr(hm, op))
    masks = list(mask) if mask is not None else [None] * len(stack)
    _same(stack, fn(stack, mask=mask, pes=pes, **kw),
          [fn(a, mask=m, pes=pes, **kw) for a, m in zip(stack, masks)],
          [getattr(ndi, op)(a, mask=m, brute_force=True, **kw) for a, m in zip(stack, masks)])


@pytest.mark.parametrize("op", ["binary_opening", "binary_closing", "binary_hit_or_miss"])
@given(stack=binary_stacks(), so=structures(), pes=PES)
def test_ndimage_binary_two_stage_stack(op, stack, so, pes):
    s, origin = so
    kw = {"origin1": origin} if op == "binary_hit_or_miss" else {"origin": origin}
    fn = functools.partial(stacks.each, getattr(hm, op))
    _same(stack, fn(stack, s, pes=pes, **kw), [fn(a, s, pes=pes, **kw) for a in stack],
          [getattr(ndi, op)(a, s, **kw) for a in stack])


MODES = st.sampled_from(["reflect", "mirror", "nearest", "wrap", "constant"])


@pytest.mark.parametrize("op", ["grey_erosion", "grey_dilation"])
@given(stack=grey_stacks(), so=structures(), mode=MODES, cval=st.integers(0, 255), pes=PES)
def test_ndimage_grey_stack(op, stack, so, mode, cval, pes):
    fp, origin = so
    kw = dict(footprint=fp, origin=origin, mode=mode, cval=cval)
    fn = functools.partial(stacks.each, getattr(hm, op))
    _same(stack, fn(stack, pes=pes, **kw), [fn(a, pes=pes, **kw) for a in stack],
          [getattr(ndi, op)(a, **kw) for a in stack])


@pytest.mark.parametrize("op", ["grey_opening", "grey_closing", "morphological_gradient",
                                "white_tophat", "black_tophat"])
@given(stack=grey_stacks(same_shape=True), size=st.tuples(st.integers(1, 3),
                                                           st.integers(1, 3)), pes=PES)
def test_ndimage_grey_compound_stack(op, stack, size, pes):
    fn = functools.partial(stacks.each, getattr(hm, op))
    _same(stack, fn(stack, size=size, pes=pes), [fn(a, size=size, pes=pes) for a in stack],
          [getattr(ndi, op)(a, size=size) for a in stack])


@pytest.mark.parametrize("op", ["erode", "closing", "thin", "grey_erode", "distance"])
@given(data=st.data(), pes=st.sampled_from([16, 24, 32]))
def test_packed_widths_around_pes(op, data, pes):
    # "square:3" reaches one column (grey: a symmetric footprint, guards of 255); the
    # distance transform starts with guards of 8
    gap = 8 if op == "distance" else 1
    widths = data.draw(widths_around(pes, gap))
    rows = data.draw(st.integers(1, 3))
    seed = data.draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    images = [rng.random((rows, w)) < 0.7 for w in widths]
    if op == "grey_erode":
        images = [rng.integers(0, 256, (rows, w)).astype(np.uint8) for w in widths]
    args = {"erode": ("square:3",), "closing": ("square:3",), "grey_erode": ("square:3",),
            "thin": (), "distance": ("chessboard",)}[op]
    fn = functools.partial(stacks.each, getattr(hm, op))
    out, stats = fn(images, *args, pes=pes, return_stats=True)
    ref = {"erode": lambda a: ndi.binary_erosion(a, np.ones((3, 3))),
           "closing": lambda a: ndi.binary_closing(a, np.ones((3, 3))),
           "grey_erode": lambda a: ndi.grey_erosion(a, size=(3, 3)),
           "thin": skm.thin, "distance": lambda a: ndi.distance_transform_cdt(a)}[op]
    _same(images, out, [fn(a, *args, pes=pes) for a in images], [ref(a) for a in images])
    if op != "distance":     # (the distance's guards also depend on the distances)
        total = sum(widths) + gap * (len(widths) - 1)
        stages = 2 if op == "closing" else 1
        assert stats["packed_runs"] == stages * (1 if total <= pes else 2)


def test_a_stack_of_one_and_of_wide_images():
    rng = np.random.default_rng(0)
    one = rng.random((1, 4, 9)) < 0.5
    assert (hm.dilate(one, pes=16)[0] == ndi.binary_dilation(one[0], np.ones((3, 3)))).all()
    wide = [rng.random((3, 40)) < 0.5, rng.random((2, 5)) < 0.5]   # 40 > 16 PEs: strips
    out, stats = hm.closing(wide, "square:3", pes=16, return_stats=True)
    for o, a in zip(out, wide):
        assert (o == ndi.binary_closing(a, np.ones((3, 3)))).all()
    assert stats["strips"] > stats["packed_runs"]


def test_pebble_pond_stack_runs_each_image_where_it_cannot_pack():
    from host.pebble_pond import run

    imgs = np.zeros((2, 8, 8), bool)
    imgs[0, 1, 1] = imgs[0, 6, 5] = imgs[0, 3, 7] = True
    imgs[1, 0, 0] = imgs[1, 7, 7] = True
    results = run(imgs, pes=8)          # two 8-wide images do not fit 8 PEs side by side
    assert [r.messages for r in results] == [run(a, pes=8).messages for a in imgs]
    assert results[0].stats["images"] == 2 and results[0].stats["packed_runs"] == 0
    framed = run(imgs, pes=64, frames=True)      # frames come from single-image runs
    assert framed[0].stats["packed_runs"] == 0 and framed[1].frames is not None
    assert [r.messages for r in framed] == [r.messages for r in results]


def test_pebble_pond_stack_packs_across_the_pes():
    from host.pebble_pond import run

    rng = np.random.default_rng()
    imgs = rng.random((7, 9, 11)) < 0.08
    progress: list[str] = []
    for order in (None, 0, 1):
        results = run(imgs, pes=64, max_order=order, progress=progress.append)
        alone = [run(a, pes=64, max_order=order) for a in imgs]
        assert [r.messages for r in results] == [r.messages for r in alone]
        assert all(r.stats["images"] == 7 and r.stats["packed_runs"] >= 1 for r in results)
    assert progress and progress[-1] == "images 7/7 done"
    # seven copies of one image with a pair or more (with 0 or 1 sources there is no pair
    # to test and a pack's setup costs more than the runs): two packs cost less than 7 runs
    same = np.repeat(imgs[:1], 7, axis=0)
    same[:, 0, 0] = same[:, 8, 10] = True
    packed = run(same, pes=64)
    once = run(same[0], pes=64).stats["cycles"]
    assert sum(r.stats["cycles"] for r in packed if r.stats["slot"] == 0) < 7 * once


def test_bad_stacks_are_refused_with_a_message():
    with pytest.raises(UserError, match="stack is empty"):
        hm.erode(np.zeros((0, 3, 3), bool))
    with pytest.raises(UserError, match=r"image\[1\]"):
        hm.erode([np.zeros((2, 2), bool), np.full((2, 2), 7)], pes=16)
    with pytest.raises(UserError, match="mask"):
        stacks.each(hm.binary_erosion, np.zeros((2, 3, 3), bool), mask=np.ones((1, 3, 3), bool),
                    pes=16)
    with pytest.raises(UserError, match="markers"):
        hm.reconstruct(np.zeros((2, 3, 3), bool), np.ones((3, 3), bool), pes=16)


SCIPY_NAMED = ("binary_erosion", "binary_dilation", "binary_opening", "binary_closing",
               "binary_hit_or_miss", "binary_propagation", "grey_erosion", "grey_dilation",
               "grey_opening", "grey_closing", "morphological_gradient", "white_tophat",
               "black_tophat", "distance_transform_cdt")


@pytest.mark.parametrize("name", SCIPY_NAMED)
@pytest.mark.parametrize("as_list", [False, True])
def test_the_scipy_named_functions_refuse_a_volume_outside_each(name, as_list):
    """Regression: a 3-D input to the SciPy names ran image by image, where SciPy computes
    the volume's 3-D morphology (a different answer, silently)."""
    volume = np.zeros((2, 5, 5), np.uint8)
    volume[:, 1:4, 1:4] = 1
    volume[1, 2, 2] = 0
    kw = {"size": (3, 3)} if not name.startswith(("binary", "distance")) else {}
    fn = getattr(hm, name)
    with pytest.raises(UserError, match=f"{name}: a 3-D input is a volume to SciPy"):
        fn(list(volume) if as_list else volume, pes=16, **kw)
    out = stacks.each(fn, list(volume) if as_list else volume, pes=16, **kw)
    assert [(o == fn(a, pes=16, **kw)).all() for o, a in zip(out, volume)] == [True, True]
