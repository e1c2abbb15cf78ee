"""host.morphology.strips: column strips on one or two threads, and one-session subsections.

Every result is compared with the NumPy / SciPy / scikit-image reference and, for the
threads, with the same call on one thread (outputs and every statistic but wall times).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host import morphology, reference
from host.errors import UserError
from host.morphology import operations, strips
from tests.strategies import binary_images, footprints

WALL = {"wall_s", "run_wall_s"}


@pytest.fixture
def workers():
    old = strips.WORKERS
    yield strips.set_workers
    strips.set_workers(old)


def _exact(stats: dict) -> dict:
    return {k: v for k, v in stats.items() if k not in WALL}


def test_operations_keeps_its_old_names() -> None:
    assert operations._run_strips is strips.run_strips
    assert operations.strip_bounds is strips.strip_bounds
    assert operations._merge is strips.merge
    assert operations._run is strips.run_once
    assert morphology.strip_bounds is strips.strip_bounds


@given(image=binary_images(max_rows=10, max_cols=200, min_cols=40), fp=footprints(max_size=5),
       pes=st.sampled_from([16, 24, 32]))
def test_strips_on_two_threads_equal_one_thread_and_scipy(image, fp, pes) -> None:
    old, small = strips.set_workers(1), strips.PARALLEL_MIN_PIXELS
    try:
        one, s1 = morphology.erode(image, fp, pes=pes, return_stats=True)
        strips.set_workers(2)
        strips.PARALLEL_MIN_PIXELS = 0
        two, s2 = morphology.erode(image, fp, pes=pes, return_stats=True)
    finally:
        strips.set_workers(old)
        strips.PARALLEL_MIN_PIXELS = small
    np.testing.assert_array_equal(one, two)
    np.testing.assert_array_equal(two, reference.erode(image, fp))
    assert _exact(s1) == _exact(s2)


def test_two_workers_run_strips_on_two_threads_and_small_images_on_one(workers,
                                                                      monkeypatch) -> None:
    import threading

    seen: list[str] = []
    real = strips.run_once

    def spy(*args, **kw):
        seen.append(threading.current_thread().name)
        return real(*args, **kw)

    monkeypatch.setattr(strips, "run_once", spy)
    workers(2)
    image = np.random.default_rng(3).random((300, 300)) < 0.5  # above the threshold
    assert strips.PARALLEL_MIN_PIXELS <= 300 * 300
    np.testing.assert_array_equal(morphology.dilate(image, pes=64),
                                  reference.dilate(image, "square:3"))
    assert len(seen) == 5 and all(n.startswith("ais5000-strip") for n in seen)
    seen.clear()
    morphology.dilate(image[:20], pes=64)  # below it: the calling thread
    assert seen == [threading.current_thread().name] * 5


def test_set_workers_refuses_nonsense(workers) -> None:
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(UserError, match="strip workers"):
            workers(bad)


@pytest.mark.parametrize("op", ["thin", "skeletonize"])
def test_a_wide_image_iterates_in_one_session_to_the_wide_machine_result(op) -> None:
    rng = np.random.default_rng(11)
    image = reference.dilate(rng.random((24, 150)) < 0.06, "square:3")
    wide, ws = getattr(morphology, op)(image, pes=152, return_stats=True)
    out, stats = getattr(morphology, op)(image, pes=40, return_stats=True)
    np.testing.assert_array_equal(out, wide)
    np.testing.assert_array_equal(out, getattr(reference, op)(image))
    assert stats["subsections"] == stats["strips"] == 4 and stats["runs"] == 1
    # an array instruction costs its cycles once per subsection (plus the exchanges)
    assert stats["cycles"] > ws["cycles"]


@pytest.mark.parametrize("metric", ["chessboard", "taxicab", "octagonal"])
def test_a_wide_distance_runs_in_one_session(metric) -> None:
    rng = np.random.default_rng(12)
    image = rng.random((16, 300)) < 0.995  # distances far beyond any small halo
    out, stats = morphology.distance(image, metric, pes=64, return_stats=True)
    np.testing.assert_array_equal(out, reference.distance(image, metric))
    assert stats["subsections"] == 5 and stats["runs"] == 1 and "halo" not in stats


def test_an_image_too_wide_for_a_session_still_runs_in_host_strips() -> None:
    image = np.zeros((3, 600), bool)
    image[1, 5:590] = True
    assert strips.session_subsections(600, 8) is None
    out, stats = morphology.thin(image, pes=8, return_stats=True)
    np.testing.assert_array_equal(out, reference.thin(image))
    assert "subsections" not in stats and stats["strips"] > 64


def test_run_session_refuses_an_image_too_wide() -> None:
    with pytest.raises(UserError, match="does not fit one machine session"):
        strips.run_session(".param ROWS\nhalt", {"SRC": np.zeros((1, 9000), bool)}, [], 1024)


@given(width=st.integers(1, 5000), pes=st.sampled_from([8, 64, 1024, 8192]),
       halo=st.integers(0, 3))
def test_strip_bounds_cover_the_image_once(width, pes, halo) -> None:
    bounds = strips.strip_bounds(width, pes, halo)
    cores = [c for _, _, c0, c1 in bounds for c in range(c0, c1)]
    assert cores == list(range(width))
    for i0, i1, c0, c1 in bounds:
        assert i1 - i0 <= pes and i0 <= c0 and c1 <= i1
        assert c0 - i0 == min(halo, c0) or width <= pes
