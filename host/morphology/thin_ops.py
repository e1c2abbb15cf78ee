"""Thinning and skeletonisation on the emulated AIS-5000 (split from
:mod:`host.morphology.operations`, which documents the common statistics).

Examples
--------
>>> import numpy as np
>>> img = np.zeros((5, 7), bool); img[1:4, 1:6] = True
>>> int(skeletonize(img, pes=8).sum()) > 0
True
"""

from __future__ import annotations

import time

import numpy as np

from host.morphology import stacks_ops
from host.morphology.operations import (
    DEFAULT_PES,
    _finish,
    _merge,
    _pes,
    _run,
    _shipped,
    binary_image,
    strip_bounds,
)
from host.morphology.stacks import is_stack
from host.morphology.strips import run_session, session_subsections


# --- thinning ------------------------------------------------------------------------------
def _thin_source() -> tuple[str, tuple[int, int]]:
    return _shipped("thin")


def thin(image, *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """Thinning, equal to ``skimage.morphology.thin(image)``.

    Guo and Hall's two parallel sub-iterations: scikit-image's two 256-entry deletion
    tables (``G123_LUT``, ``G123P_LUT``, kept in :mod:`host.morphology.thin_tables`) become Boolean
    functions of the 8 neighbours evaluated by luts on the array, row by row; iterations
    repeat until one removes nothing, which the global OR reports. An image wider than the
    machine runs in one session of subsections (see ``_run_sub_iterations``).

    Returns
    -------
    out : bool array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((5, 7), bool); img[1:4, 1:6] = True
    >>> int(thin(img, pes=8).sum())
    3
    """
    return _run_sub_iterations("thin", "thinning", _thin_source, image, pes, return_stats)


def _skeletonize_source() -> tuple[str, tuple[int, int]]:
    return _shipped("skeletonize")


def skeletonize(image, *, pes: int = DEFAULT_PES, return_stats: bool = False):
    """Skeletonisation, equal to ``skimage.morphology.skeletonize(image)`` for 2-D images
    (Zhang and Suen's method).

    Like :func:`thin`: two parallel 3x3 sub-iterations whose deletion tables
    (:data:`host.morphology.generator.SKELETONIZE_TABLE`) run as luts on the neighbour links,
    repeated until the global OR says an iteration removed nothing. An image wider than the
    machine runs in one session of subsections, like :func:`thin`.

    Returns
    -------
    out : bool array, or ``(out, stats)``.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((5, 9), bool); img[1:4, 1:8] = True
    >>> int(skeletonize(img, pes=16).sum())
    6
    """
    return _run_sub_iterations("skeletonize", "skeletonisation", _skeletonize_source, image,
                               pes, return_stats)


def _run_sub_iterations(name: str, what: str, source, image, pes, return_stats):
    """Run a program of parallel 3x3 sub-iterations (thin, skeletonize).

    An image that fits the machine runs in one pass, iterating on the array until the
    global OR says an iteration removed nothing. A wider one runs the same way in one
    machine session of subsections (:func:`host.morphology.strips.run_session`); only one
    too wide for a session runs in column strips, one
    iteration at a time: an iteration (two sub-iterations) reaches two columns each side,
    so strips with two-column halos compute exactly one iteration of the whole image; the
    host repeats until an iteration changes nothing, which is the same fixed point reached
    by the same sequence of images.
    """
    if is_stack(image):
        return stacks_ops.thinning(name, image, pes, return_stats)
    t0 = time.perf_counter()
    image = binary_image(image)
    pes = _pes(pes)
    text, cost = source()
    if image.shape[1] <= pes:
        (out,), stats = _run(text, {"SRC": image}, ["DST"], pes)
        stats = _merge(None, stats)
        stats["strips"] = 1
        stats["cycles_formula"] = cost
        return _finish(out, stats, return_stats, t0)
    if session_subsections(image.shape[1], pes) is not None:
        # one machine session of subsections iterates on the array (host.morphology.strips)
        (out,), stats = run_session(text, {"SRC": image}, ["DST"], pes)
        return _finish(out, stats, return_stats, t0)
    once = _one_iteration(text)
    strips = strip_bounds(image.shape[1], pes, 2)
    current = image
    total = None
    iterations = 0
    while True:
        iterations += 1
        new = np.empty_like(current)
        for i0, i1, c0, c1 in strips:
            (out,), stats = _run(once, {"SRC": np.ascontiguousarray(current[:, i0:i1])},
                                 ["DST"], pes)
            new[:, c0:c1] = out[:, c0 - i0:c1 - i0]
            total = _merge(total, stats)
        if (new == current).all():
            break
        current = new
    assert total is not None
    total["strips"] = len(strips)
    total["passes"] = iterations
    return _finish(current, total, return_stats, t0)


def _one_iteration(text: str) -> str:
    """The sub-iteration program with its repeat branch removed: one iteration, then halt."""
    lines = text.splitlines(keepends=True)
    for k in range(len(lines) - 1, -1, -1):
        if lines[k].split()[:1] == ["bf"]:
            return "".join(lines[:k] + lines[k + 1:])
    raise AssertionError("the sub-iteration program has no repeat branch")
