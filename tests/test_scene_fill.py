"""The scene rasteriser samples pixel centres: rendered areas equal polygon areas up to the
boundary, and the docstring examples of host.scenes and host.photointerp hold (the
project's pytest settings do not collect doctests from modules, so they run here)."""

import doctest
import importlib
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.errors import UserError
from host.scenes import Model, Pose, fill_polygons, model_coverage


@st.composite
def star_polygons(draw):
    """A simple (star-shaped) polygon of 3-12 vertices somewhere in a 64 x 64 image.

    Vertex k lies at an angle in the first half of the k-th of n equal sectors around the
    centre, so consecutive angles are less than pi apart: each edge stays in its own wedge
    and no two edges cross. (Sorted uniform angles could leave a gap of more than pi, and
    the polygon then crossed itself: a random seed found one whose area was not the
    shoelace area.)"""
    n = draw(st.integers(3, 12))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    angles = 2 * np.pi * (np.arange(n) + 0.5 * rng.random(n)) / n
    radii = rng.uniform(0.5, draw(st.floats(1.0, 25.0)), n)
    centre = rng.uniform(20, 44, 2)
    return centre + np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


def shoelace(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def boundary_bound(poly, ss):
    """Samples whose cell the boundary passes through, in pixel area: an edge of length l
    crosses at most sqrt(2) l ss + 3 cells of side 1 / ss."""
    perimeter = float(np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1).sum())
    return (math.sqrt(2) * perimeter * ss + 3 * len(poly)) / ss**2


def _crossing(a, b, c, d) -> bool:
    def side(p, q, r):
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
    return side(a, b, c) != side(a, b, d) and side(c, d, a) != side(c, d, b)


@given(star_polygons())
def test_the_star_polygons_are_simple(poly):
    n = len(poly)
    for i in range(n):
        for j in range(i + 2, n):
            if (i, j) != (0, n - 1):
                assert not _crossing(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n])


def test_the_crossing_check_finds_the_polygon_a_random_seed_drew():
    """Regression: the self-crossing pentagon the old strategy drew (its rendered area was
    7.5, its shoelace area 3.0)."""
    poly = np.array([[31.32629272, 32.08572633], [25.93002724, 24.58493914],
                     [27.90779415, 25.37284041], [30.11323747, 26.30900022],
                     [27.83632584, 28.78337104]])
    assert _crossing(poly[0], poly[1], poly[3], poly[4])


@given(star_polygons(), st.sampled_from([1, 2, 4, 8]))
def test_the_rendered_area_is_the_polygon_area_within_the_boundary_cells(poly, ss):
    cov = fill_polygons((64, 64), [poly], supersample=ss)
    assert abs(float(cov.sum()) - shoelace(poly)) <= boundary_bound(poly, ss)


@given(star_polygons())
def test_a_pixel_is_inside_exactly_when_its_centre_is(poly):
    from matplotlib.path import Path

    cov = fill_polygons((64, 64), [poly], supersample=1)
    rows, cols = np.mgrid[0:64, 0:64]
    centres = np.column_stack([cols.ravel(), rows.ravel()]).astype(float)
    inside = Path(poly).contains_points(centres).reshape(64, 64)
    # matplotlib leaves points on the boundary undecided: compare away from it only
    p, q = poly, np.roll(poly, -1, axis=0)
    d = np.full(len(centres), np.inf)
    for a, b in zip(p, q):
        t = np.clip(((centres - a) @ (b - a)) / max(float((b - a) @ (b - a)), 1e-300), 0, 1)
        d = np.minimum(d, np.linalg.norm(centres - (a + t[:, None] * (b - a)), axis=1))
    far = (d > 1e-6).reshape(64, 64)
    assert np.array_equal((cov > 0)[far], inside[far])
    assert set(np.unique(cov)) <= {0.0, 1.0}


@given(st.integers(1, 20), st.integers(1, 20), st.integers(0, 30), st.integers(0, 30))
def test_an_axis_aligned_rectangle_on_pixel_edges_covers_exactly_its_pixels(w, h, x, y):
    rect = np.array([[x - 0.5, y - 0.5], [x + w - 0.5, y - 0.5], [x + w - 0.5, y + h - 0.5],
                     [x - 0.5, y + h - 0.5]])
    cov = fill_polygons((64, 64), [rect])
    expected = np.zeros((64, 64))
    expected[y:y + h, x:x + w] = 1
    np.testing.assert_array_equal(cov, expected)


def test_two_polygons_sharing_an_edge_do_not_both_take_its_samples():
    left = np.array([[2.0, 2.0], [10.0, 2.0], [10.0, 12.0], [2.0, 12.0]])
    right = left + np.array([8.0, 0.0])
    both = fill_polygons((20, 30), [left, right], supersample=1)
    assert both.sum() == fill_polygons((20, 30), [left], supersample=1).sum() * 2 == 160


def test_a_model_square_covers_its_area():
    m = Model("sq", {"a": [[-2, -2], [2, -2], [2, 2], [-2, 2]]})
    for theta in (0.0, 0.3, 1.1):
        cov = model_coverage(m, Pose(20.0, 20.0, theta, 3.0), (40, 40))
        assert abs(float(cov.sum()) - 144.0) <= boundary_bound(np.array(
            [[-6.0, -6], [6, -6], [6, 6], [-6, 6]]), 4)


def test_a_bad_supersample_is_a_user_error():
    with pytest.raises(UserError, match="supersample"):
        fill_polygons((4, 4), [np.array([[0, 0], [2, 0], [0, 2]])], supersample=0)


@pytest.mark.parametrize("name", [
    "host.scenes.models", "host.scenes.render", "host.scenes.truth",
    "host.scenes.build_library", "host.photointerp.pipeline", "host.photointerp.segment",
    "host.photointerp.regionfeatures", "host.photointerp.evaluate", "host.photointerp.plot",
    "host.photointerp.renderings", "host.photointerp.popeye",
])
def test_docstring_examples_hold(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
