"""Edge features by the Popeye steps (host.photointerp.popeye): the array's filter and
thinning against SciPy and scikit-image, and the fit, reconnection and simplification of
the line graph."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage
from skimage.morphology import thin

from host.errors import UserError
from host.photointerp import detect, prepare_library
from host.photointerp.popeye import (
    _Graph,
    _split,
    edge_plane,
    fit_segments,
    popeye_features,
    reconnect,
    simplify,
)
from host.photointerp.regionfeatures import model_features, scene_edges
from host.photointerp.segment import segment
from host.scenes import generate, load_library


@st.composite
def grey_images(draw):
    """Grey images from one row or column up, widths around the PE counts 8 and 16, some
    flat, some with a bright block, some noise."""
    h = draw(st.integers(1, 12))
    w = draw(st.sampled_from([1, 2, 7, 8, 9, 15, 16, 17, 23]))
    kind = draw(st.sampled_from(["noise", "block", "flat"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "noise":
        img = rng.integers(0, 256, (h, w))
    else:
        img = np.full((h, w), draw(st.integers(0, 255)))
        if kind == "block":
            y0, x0 = draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))
            img[y0:y0 + draw(st.integers(1, h)), x0:x0 + draw(st.integers(1, w))] = \
                draw(st.integers(0, 255))
    return img.astype(np.uint8)


@given(grey_images(), st.floats(0, 200), st.floats(0, 120), st.sampled_from([0.25, 0.5, 1.0]))
def test_edge_plane_is_scipy_gradient_thresholded_and_skimage_thin(img, ground, rise,
                                                                   fraction):
    plane, stats = edge_plane(img, ground=ground, level=ground + rise, fraction=fraction)
    grad = ndimage.morphological_gradient(img, size=(3, 3))
    want = thin(grad >= max(fraction * rise, 4.0))
    assert plane.dtype == bool and plane.shape == img.shape
    assert np.array_equal(plane, want)
    assert stats["cycles"] == stats["gradient_cycles"] + stats["thin_cycles"] > 0


@given(st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=2, max_size=40),
       st.floats(0.5, 3.0))
def test_split_keeps_every_pixel_within_tolerance_of_its_chord(steps, tol):
    path = np.cumsum(np.array([(0, 0), *steps], float), axis=0)
    keep = _split(path, tol)
    assert keep[0] == 0 and keep[-1] == len(path) - 1 and keep == sorted(set(keep))
    for i, j in itertools.pairwise(keep):
        a, b = path[i], path[j]
        ab = b - a
        n = math.hypot(*ab)
        for p in path[i + 1:j]:
            d = (abs(ab[0] * (p[1] - a[1]) - ab[1] * (p[0] - a[0])) / n if n > 0
                 else math.hypot(*(p - a)))
            assert d <= tol + 1e-9


def _line(g: _Graph, pts) -> list[int]:
    ids = [g.vertex(p) for p in pts]
    for u, v in itertools.pairwise(ids):
        g.link(u, v)
    return ids


@given(st.floats(0.5, 12.0), st.floats(0, 2 * math.pi), st.floats(2.0, 10.0))
def test_reconnect_bridges_a_gap_on_a_line_exactly_when_it_is_at_most_gap(length, angle,
                                                                          gap):
    d = np.array([math.cos(angle), math.sin(angle)])
    g = _Graph()
    a = _line(g, [np.zeros(2), 10 * d])
    b = _line(g, [(10 + length) * d, (20 + length) * d])
    dist = math.hypot(*(g.xy[b[0]] - g.xy[a[1]]))        # length, to rounding
    joins = reconnect(g, gap=gap)
    bridged = (min(a[1], b[0]), max(a[1], b[0])) in g.segs
    assert bridged == (dist <= gap) and joins == int(bridged)


def test_reconnect_leaves_side_by_side_ends_and_joins_a_t_to_the_segment_it_meets():
    g = _Graph()
    _line(g, [(0, 0), (10, 0)])
    _line(g, [(0, 3), (10, 3)])          # parallel, 3 px off: no end lies ahead of another
    assert reconnect(g, gap=6.0) == 0 and len(g.segs) == 2
    g = _Graph()
    _line(g, [(0, 0), (10, 0)])
    _line(g, [(5, 12), (5, 4)])          # ends 4 px short of the first line, heading to it
    assert reconnect(g, gap=6.0) == 1
    nb = g.neighbours()
    foot = [v for v in nb if np.allclose(g.xy[v], (5, 0))]
    assert len(foot) == 1 and len(nb[foot[0]]) == 3       # the first line split at x = 5
    g = _Graph()
    _line(g, [(0, 0), (10, 0)])
    _line(g, [(5, 13), (5, 7)])          # 7 px short: beyond the gap
    assert reconnect(g, gap=6.0) == 0


def test_simplify_merges_straight_runs_and_drops_short_spurs_at_junctions():
    g = _Graph()
    ids = _line(g, [(0, 0), (5, 0.3), (10, 0), (15, 0.2), (20, 0)])  # turns of under 20 deg
    spur = g.vertex((10, 2))
    g.link(ids[2], spur)                                               # 2 px: dropped
    keep = g.vertex((10, -8))
    g.link(ids[2], keep)                                               # 8 px: kept
    out = simplify(g)
    assert len(out.segs) == 3 and len(out.xy) == 4
    assert sorted(len(n) for n in out.neighbours().values()) == [1, 1, 1, 3]


@given(st.integers(14, 30), st.integers(14, 24), st.integers(0, 3), st.floats(0, 1),
       st.integers(1, 4))
def test_a_rectangle_outline_with_a_break_becomes_four_segments(w, h, side, where, brk):
    """The break at least 3 pixels from a corner (nearer, the cut side's last pixel and the
    corner form a little loop in the 8-connected outline)."""
    p = np.zeros((h + 6, w + 6), bool)
    y0, x0, y1, x1 = 3, 3, h + 2, w + 2
    p[y0, x0:x1 + 1] = p[y1, x0:x1 + 1] = True
    p[y0:y1 + 1, x0] = p[y0:y1 + 1, x1] = True
    if side < 2:
        x = x0 + 3 + round(where * (w - 7 - brk))
        p[(y0, y1)[side], x:x + brk] = False
    else:
        y = y0 + 3 + round(where * (h - 7 - brk))
        p[y:y + brk, (x0, x1)[side - 2]] = False
    fs = popeye_features(p)
    corners = np.array([(x0, y0), (x1, y0), (x0, y1), (x1, y1)], float)
    verts = fs.xy[[k == "vertex" for k in fs.kinds]]
    assert fs.kinds.count("segment") == 4 and len(verts) == 4
    assert all(np.min(np.hypot(*(verts - c).T)) <= 1.5 for c in corners)


@given(st.integers(10, 30), st.integers(10, 24))
def test_a_closed_outline_with_no_junction_is_four_segments_too(w, h):
    """An object's clean outline is a loop with no node (a regression: the loop's branch
    was lost and a rendering had no edge features)."""
    solid = np.zeros((h + 6, w + 6), bool)
    solid[3:h + 3, 3:w + 3] = True
    p = thin(solid & ~ndimage.binary_erosion(solid))
    fs = popeye_features(p)
    assert fs.kinds.count("segment") == 4 and fs.kinds.count("vertex") == 4
    seg = np.array([k == "segment" for k in fs.kinds])
    lengths = np.sort(fs.attributes[seg, fs.attribute_names.index("length")])
    assert np.allclose(lengths, sorted([w - 1, w - 1, h - 1, h - 1]), atol=2.0)


def test_fit_segments_of_an_empty_plane_is_empty_and_features_too():
    assert len(fit_segments(np.zeros((5, 5), bool)).segs) == 0
    assert len(popeye_features(np.zeros((5, 5), bool))) == 0


def test_scene_edges_are_computed_once_and_counted_in_the_cycles():
    img, _ = generate(5, size=(160, 160), objects=1, clutter=0, difficulty="easy")
    seg = segment(img)
    before = seg.stats["cycles"]
    plane = scene_edges(seg)
    assert seg.stats["cycles"] == before + seg.stats["edge_cycles"] > before
    assert scene_edges(seg) is plane and seg.stats["cycles"] == before + \
        seg.stats["edge_cycles"]


def test_a_rendering_padded_to_whole_blocks_has_the_edges_of_the_rendering_alone():
    model = load_library()["fighter"]
    fs, _ = model_features(model, "edges", scale=0.86, edges="popeye")
    mask, _ = model.mask(scale=0.86, margin=8)
    img = ndimage.gaussian_filter(np.where(mask, 220.0, 90.0), 1.0)
    plane, _ = edge_plane(img, ground=90.0, level=155.0)
    want = popeye_features(plane)
    assert np.allclose(fs.xy, want.xy) and fs.kinds == want.kinds


def test_detect_with_popeye_edges_finds_the_object_and_reports_its_cycles():
    img, truth = generate(5, size=(160, 160), objects=1, clutter=0, difficulty="easy")
    found = detect(img, features="edges", edges="popeye")
    assert [d.model for d in found] == [o.model for o in truth.objects]
    assert found.stats["edge_cycles"] > 0
    assert found.stats["cycles"] > found.stats["edge_cycles"]


def test_bad_edge_method_and_a_library_prepared_for_other_features_are_refused():
    img, _ = generate(5, size=(96, 96), objects=1, clutter=0, difficulty="easy")
    with pytest.raises(UserError, match="edges must be one of popeye, hough"):
        detect(img, features="edges", edges="sobel")
    lib = prepare_library("default", "skeleton")
    with pytest.raises(UserError, match="prepared for skeleton features, not "
                       "edges/popeye"):
        detect(img, lib, features="edges", edges="popeye")
