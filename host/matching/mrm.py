"""Minimum representation matching (the 1989 report's first part, sections 2-5).

A :class:`FeatureSet` holds N features: positions, numeric attributes (NaN where a feature
lacks one) and symbolic kinds.  :func:`match` finds the similarity transform T and the
one-to-one correspondence between model and data features that give the smallest
representation size (in bits)::

    s(p) = L + N_m log2 M + sum over matched pairs [ log2(|(x', y') - (x, y)| + 1)
           + sum_j log2(w_j E_j + 1) ] + (N - N_m) S_a

where (x', y') = s R(theta) (u, v) + (t_u, t_v) is a data position mapped into the model
frame.  A pair's cost is capped at S_a (leaving the data feature unmodelled is cheaper), and
features of different kinds never match.  For a fixed T the correspondence is the 1989 report's
padded assignment (section 4.2), solved with :func:`scipy.optimize.linear_sum_assignment`.

The transform is searched over the 1989 report's two-on-two transforms (section 4.1): every
unordered pair of model features mapped exactly onto every ordered pair of data features of
the same kinds.  ``method="naive"`` solves an assignment for every one of them (the 1989 report's
algorithm as written, the reference); ``method="exact"`` returns the same minimum with far
fewer assignments, using a precomputed lookup of lower bounds on the distance to the nearest
data feature (the 1989 report's section 4.4, item 1), a valid lower bound on each candidate's
representation size evaluated feature by feature with early exit, long-baseline model pairs
first, and exact pruning against the best size found so far.  ``method="approximate"``
prescreens candidates (section 4.4, item 3) and reports how many bits it may be above the
optimum.

The work is split into modules: :mod:`host.matching.featureset` (feature sets),
:mod:`host.matching.transform` (similarities), :mod:`host.matching.cost` (the cost model),
:mod:`host.matching.bounds` (lower bounds), :mod:`host.matching.search` (the searches) and
:mod:`host.matching.results`; this module is the public API and re-exports their names.

Limits (docs/limits.md, "Matching"): at most ``max_features`` (:data:`MAX_FEATURES`) features
per set, a memory estimate checked before anything large is allocated
(:data:`MAX_MEMORY_FRACTION` of the available memory), and an optional ``timeout`` after
which the best match found so far is returned with ``complete=False``.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from host.errors import UserError
from host.matching.bounds import (
    ATTRIBUTE_BINS,
    CLASS_SPLIT_MIN_PAIRS,
    MAX_PLAIN_CLASSES,
    _bound_kernel,
    _Bounder,
    _Candidates,
    _check_range,
    _class_key,
    _NearestLookup,
)
from host.matching.cost import (
    _EPS,
    _bits,
    _check_coincident,
    _match_at,
    _Problem,
    _wrap,
    padded_assignment,
    pair_costs,
    representation_size,
)
from host.matching.featureset import FORMAT_NAME, FORMAT_VERSION, ROLES, Attribute, FeatureSet
from host.matching.global_search import (
    DEFAULT_MAX_BOXES,
    DEFAULT_TOLERANCE,
    GlobalMatch,
    check_global_options,
    global_result,
)
from host.matching.results import Match, Recognition
from host.matching.search import (
    CLASS_SPLIT_MAX_DEMAND,
    _Deadline,
    _exact_evaluate,
    _Found,
    _refine,
    _search_approximate,
    _search_exact,
    _search_naive,
)
from host.matching.transform import Transform, two_on_two

__all__ = [
    "MAX_FEATURES",
    "MAX_MEMORY_FRACTION",
    "ROLES",
    "Attribute",
    "FeatureSet",
    "GlobalMatch",
    "Match",
    "Recognition",
    "Transform",
    "match",
    "match_all",
    "memory_needed",
    "padded_assignment",
    "pair_costs",
    "recognize",
    "representation_size",
    "two_on_two",
]

# names of the split modules that tests, benchmarks and older code reach through mrm
_REEXPORTED = (ATTRIBUTE_BINS, CLASS_SPLIT_MIN_PAIRS, MAX_PLAIN_CLASSES, _Bounder,
               _bound_kernel, _check_range, _class_key, _NearestLookup, _EPS, _bits,
               _check_coincident, _wrap, FORMAT_NAME, FORMAT_VERSION, CLASS_SPLIT_MAX_DEMAND,
               _exact_evaluate)

#: The most features a model or a data set may have by default (``max_features``): the
#: two-on-two search meets M(M-1)/2 N(N-1) candidate transforms and its arrays grow as N^2.
MAX_FEATURES = 2000

#: A match refuses to start when its memory estimate (:func:`memory_needed`) exceeds this
#: fraction of the memory available.
MAX_MEMORY_FRACTION = 0.5


def memory_needed(model: FeatureSet, data: FeatureSet, method: str = "exact") -> int:
    """An upper estimate, in bytes, of the memory :func:`match` allocates at its peak.

    The candidate tables hold about 110 bytes per ordered data pair (N^2), the cost model
    about 64 bytes per model-data pair plus 9 per pair and turning attribute and 40 per pair
    and squared angle-set size; ``naive`` adds a padded max(M, N)^2 matrix.

    Parameters
    ----------
    model, data : FeatureSet
    method : str

    Returns
    -------
    int

    Examples
    --------
    >>> two = FeatureSet([[0, 0], [1, 1]])
    >>> memory_needed(two, two)      # 110 * 2^2 + 64 * 2 * 2
    696
    """
    m, n = len(model), len(data)
    per_pair = 64
    groups: dict[str, int] = {}
    for a in data.attribute_info:
        if a.group is not None:
            groups[a.group] = groups.get(a.group, 0) + 1
        elif a.role in ("angle", "slope", "length"):
            per_pair += 9
    per_pair += sum(40 * k * k for k in groups.values())
    total = 110 * n * n + per_pair * m * n
    if method == "naive":
        total += 8 * max(m, n) ** 2
    return int(total)


def _available_memory() -> int:
    """Bytes of memory available now (MemAvailable; else free physical pages)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    try:  # pragma: no cover - not Linux
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 2 ** 62


def _gib(b: float) -> str:
    return f"{b / 2 ** 30:.1f} GiB"


def _check_limits(model: Any, data: Any, max_features: Any, method: str) -> None:
    """Feature counts within ``max_features`` and the memory estimate within reach."""
    if not (isinstance(max_features, int) and max_features >= 2):
        raise UserError(f"max_features must be a whole number >= 2, got {max_features!r}")
    if not (isinstance(model, FeatureSet) and isinstance(data, FeatureSet)):
        return                      # _Problem names the wrong type
    for name, fs in (("model", model), ("data", data)):
        if len(fs) > max_features:
            raise UserError(f"the {name} has {len(fs)} features, more than the limit of "
                            f"{max_features}; raise it with max_features= (ais5000 match "
                            "--max-features N) or thin the features")
    need, have = memory_needed(model, data, method), _available_memory()
    if need > MAX_MEMORY_FRACTION * have:
        raise UserError(f"matching {len(model)} model features against {len(data)} data "
                        f"features needs about {_gib(need)} of memory, more than "
                        f"{MAX_MEMORY_FRACTION:.0%} of the {_gib(have)} available; use "
                        "fewer features")


def _deadline(timeout: Any, start: float) -> _Deadline:
    if timeout is not None and not (isinstance(timeout, (int, float)) and timeout > 0
                                    and math.isfinite(timeout)):
        raise UserError(f"timeout must be None or a finite number of seconds > 0, "
                        f"got {timeout!r}")
    return _Deadline(None if timeout is None else float(timeout), start)


def _run_search(p: _Problem, cands: _Candidates, method: str, prescreen: Any,
                prescreen_features: int, class_bound: bool | None,
                deadline: _Deadline) -> _Found:
    if method == "naive":
        return _search_naive(p, cands, deadline)
    if method in ("exact", "global"):      # global starts from the best two-on-two
        return _search_exact(p, cands, class_bound, deadline)
    if method == "approximate":
        if not (isinstance(prescreen, int) and prescreen >= 1):
            raise UserError(f"prescreen must be a whole number >= 1, got {prescreen!r}")
        return _search_approximate(p, cands, prescreen, prescreen_features, class_bound,
                                   deadline)
    raise UserError(f"method must be 'exact', 'naive', 'approximate' or 'global', got "
                    f"{method!r}")


def _result(p: _Problem, found: _Found, method: str, restricted: bool) -> Match:
    """The match at the transform found (the "nothing modelled" match when none is)."""
    zt = found.zt
    if zt is None:
        if found.complete and found.candidates == 0 and restricted:
            raise UserError("no two-on-two transform lies within the given bounds (or no "
                            "two model features share kinds with two data features)")
        # no candidate (no two model features share kinds with two data features), every
        # candidate pruned against the no-match size, or the time ran out first: nothing
        # is modelled, T is moot
        zt = (1.0 + 0j, 0j)
    if not found.complete:
        gap = math.inf
    elif method == "approximate":
        gap = max(0.0, found.bits - found.skipped) if found.zt is not None else math.inf
    else:
        gap = 0.0
    out = _match_at(p, Transform.from_complex(*zt), method=method,
                    candidates=found.candidates, assignments=found.assignments,
                    gap_bits=gap, complete=found.complete)
    out.two_on_two_bits = out.bits
    return out


def _refined(p: _Problem, result: Match, deadline: _Deadline) -> Match:
    """``result`` improved by local minimisation over T, when that lowers the size."""
    T2, b2 = _refine(p, result.transform, result.bits, deadline)
    if b2 >= result.bits:
        return result
    refined = _match_at(p, T2, method=result.method, candidates=result.candidates,
                        assignments=result.assignments, gap_bits=result.gap_bits,
                        complete=result.complete)
    refined.refined = True
    refined.two_on_two_bits = result.bits
    return refined


def _finish(p: _Problem, cands: _Candidates, result: Match, method: str, refine: bool,
            deadline: _Deadline, global_options: dict, t0: float) -> Match:
    """The search's result, refined (``refine``) or searched globally (``global``), with
    the wall time since ``t0``."""
    if method == "global" and result.complete:
        result = global_result(p, result, cands.scale, cands.rotation, cands.translation,
                               deadline=deadline, **global_options)
    elif refine and result.pairs and result.complete:
        result = _refined(p, result, deadline)
    result.wall_s = time.perf_counter() - t0
    return result


def match(model: FeatureSet, data: FeatureSet, *, s_a: float = 5.5, weights: Any = None,
          method: str = "exact", scale: Any = None, rotation: Any = None,
          translation: Any = None, length: float = 0.0, model_term: bool = False,
          refine: bool = False, prescreen: int = 200, prescreen_features: int = 6,
          criterion: str = "mrm", class_bound: bool | None = None,
          max_features: int = MAX_FEATURES, timeout: float | None = None, seed: int = 0,
          max_boxes: int = DEFAULT_MAX_BOXES, tolerance: float = DEFAULT_TOLERANCE) -> Match:
    """The minimum representation match of ``model`` to ``data``.

    Parameters
    ----------
    model, data : FeatureSet
        M and N features (at least two each, no two at the same position, at most
        ``max_features`` each).
    s_a : float
        S_a, the size in bits of an unmodelled data feature (the 1989 report uses 5.5).
    weights : mapping name -> float or sequence, optional
        Attribute weights w_j (default: each column's own weight); 0 ignores a column.
    method : {"exact", "naive", "approximate", "global"}
        ``exact`` (default): the best two-on-two transform, found with exact pruning;
        ``naive``: every two-on-two transform with the 1989 report's padded assignment each
        (the reference, slow); ``approximate``: the ``prescreen`` most promising candidates
        by a partial bound over ``prescreen_features`` model features (``gap_bits`` bounds
        the shortfall); ``global``: every similarity, a :class:`GlobalMatch`.
    scale, rotation, translation : (low, high), (low, high), ((tu...), (tv...)), optional
        Bounds on s, on theta (radians, modulo 2 pi from low) and on (tu, tv).
    length : float
        The constant L in s(p).
    model_term, refine : bool
        Include N_m log2 M (log2 M per matched pair; the 1989 report holds it constant);
        minimise s(p) locally over T from the best two-on-two transform.
    prescreen, prescreen_features : int
        ``approximate``: candidates evaluated, model features in the partial bound.
    criterion : {"mrm", "mse"}
        ``mse`` replaces log2(d + 1) by S_a (d / d_cap)^2 with the same cap distance
        d_cap = 2^S_a - 1: the least-squares criterion the 1989 report argues against, kept
        for comparison.
    class_bound : bool or None
        Split the data features into classes by a key attribute for the exact search's
        lower bound; None (default): chosen per search (host.matching.search says how:
        by counts of survivors, never timings).  The result is the same either way.
    max_features : int
        The most features either set may have.
    timeout : float or None
        Seconds of wall time for the search (None: no limit).  When it runs out the best
        match found so far is returned with ``complete=False`` and ``gap_bits=inf``: its
        ``bits`` are an upper bound on the optimum, not necessarily the optimum.
    seed, max_boxes, tolerance : int, int, float
        ``global``: seed, box budget, bits of the proof (:mod:`host.matching.global_search`).

    Returns
    -------
    Match

    Raises
    ------
    UserError
        Degenerate or oversized input, bad options, bounds excluding every candidate, a
        memory estimate beyond what is available.

    Examples
    --------
    >>> model = FeatureSet([[0, 0], [10, 0], [10, 5], [0, 5]])
    >>> T = Transform(3.0, -2.0, 0.5, 2.0)
    >>> scene = FeatureSet(np.vstack([T.inverse().apply(model.xy), [[40, 40], [-30, 7]]]))
    >>> m = match(model, scene)
    >>> sorted(m.pairs), round(m.transform.s, 6), round(m.bits, 6), m.complete
    ([(0, 0), (1, 1), (2, 2), (3, 3)], 2.0, 11.0, True)
    """
    deadline = _deadline(timeout, t0 := time.perf_counter())    # limits before allocating
    glob = check_global_options(seed, max_boxes, tolerance)
    _check_limits(model, data, max_features, method)
    p = _Problem(model, data, s_a=s_a, weights=weights, length=length,
                 model_term=model_term, criterion=criterion)
    cands = _Candidates(p, scale=scale, rotation=rotation, translation=translation)
    found = _run_search(p, cands, method, prescreen, prescreen_features, class_bound,
                        deadline)
    result = _result(p, found, method, cands.restricted)
    return _finish(p, cands, result, method, refine, deadline, glob, t0)


def match_all(model: FeatureSet, data: FeatureSet, k: int, *, timeout: float | None = None,
              **options: Any) -> list[Match]:
    """Up to ``k`` successive instances of ``model`` in ``data`` (the 1989 report's airport
    scene).

    Each match removes its data features, and the model is matched again to what is left,
    giving the next instance at a higher representation size.  Data indices in the returned
    pairs refer to the original ``data``, and ``bits`` is the size of the whole data under
    that instance's hypothesis (the earlier instances' features left unmodelled, at S_a
    each), so sizes never decrease along the list.  Stops early when fewer than two data
    features remain or a match models fewer than two of them.

    Parameters
    ----------
    model, data : FeatureSet
    k : int
        The most instances to find.
    timeout : float or None
        Seconds for the whole call (None: no limit); the instance during which it runs out
        is returned with ``complete=False`` and the search stops there.
    **options
        Passed to :func:`match` (``max_features`` included).

    Returns
    -------
    list of Match

    Raises
    ------
    UserError
        ``k`` not a whole number >= 1, or anything :func:`match` raises.

    Examples
    --------
    >>> model = FeatureSet([[0, 0], [10, 0], [10, 5], [0, 5]])
    >>> scene = FeatureSet(np.vstack([model.xy, model.xy + 100]))
    >>> [sorted(d for _, d in m.pairs) for m in match_all(model, scene, 3)]
    [[0, 1, 2, 3], [4, 5, 6, 7]]
    """
    if not (isinstance(k, int) and k >= 1):
        raise UserError(f"k must be a whole number >= 1, got {k!r}")
    deadline = _deadline(timeout, time.perf_counter())
    left = np.arange(len(data))
    found: list[Match] = []
    while len(found) < k and len(left) >= 2:
        m = match(model, data.subset(left), timeout=_remaining(deadline), **options)
        if m.n_matched < 2 and m.complete:
            break
        used = {d for _, d in m.pairs}
        m.pairs = [(i, int(left[d])) for i, d in m.pairs]
        # the size on the whole data: the earlier instances' features stay unmodelled
        removed = (len(data) - len(left)) * options.get("s_a", 5.5)
        m.bits += removed
        m.two_on_two_bits += removed
        m.no_match_bits += removed
        found.append(m)
        if not m.complete:
            break
        left = np.array([x for q, x in enumerate(left) if q not in used], dtype=int)
    return found


def _remaining(deadline: _Deadline) -> float | None:
    """Seconds left before ``deadline`` (None: no limit; a tiny positive number when past)."""
    if deadline.end == math.inf:
        return None
    return max(deadline.end - time.perf_counter(), 1e-6)


def recognize(models: Any, data: FeatureSet, *, transform_bits: float = 24.0,
              timeout: float | None = None, **options: Any) -> Recognition:
    """Which model of a library is present in ``data``, by minimum representation size.

    Each model's hypothesis costs its match's size plus ``transform_bits`` (stating T) plus
    log2 of the number of models (naming it); "no model" costs N S_a (every data feature
    unmodelled).  The smallest wins; ``name`` is None when no model pays for itself.

    Parameters
    ----------
    models : mapping name -> FeatureSet, or sequence of FeatureSet (names are indices)
    data : FeatureSet
    transform_bits : float
        Bits to state a transform (4 parameters); a model must save more than this.
    timeout : float or None
        Seconds for the whole library (None: no limit); when it runs out the models not yet
        matched are skipped and ``complete`` is False.
    **options
        Passed to :func:`match` (``max_features`` included).

    Returns
    -------
    Recognition

    Raises
    ------
    UserError
        An empty library, or anything :func:`match` raises.

    Examples
    --------
    >>> ring = FeatureSet([[50 * np.cos(a), 50 * np.sin(a)] for a in np.arange(8) * 0.8])
    >>> bar = FeatureSet([[0, 0], [40, 0], [80, 0]])
    >>> rec = recognize({"ring": ring, "bar": bar}, FeatureSet(ring.xy * 2 + 7))
    >>> rec.name, rec.bits < rec.no_model_bits
    ('ring', True)
    """
    items = list(models.items()) if isinstance(models, Mapping) else list(enumerate(models))
    if not items:
        raise UserError("recognize needs at least one model")
    deadline = _deadline(timeout, time.perf_counter())
    no_model = float(options.get("length", 0.0) + len(data) * options.get("s_a", 5.5))
    name_bits = math.log2(len(items)) if len(items) > 1 else 0.0
    hyps, matches, complete = {}, {}, True
    for name, mdl in items:
        if deadline.expired():
            complete = False
            break
        m = match(mdl, data, timeout=_remaining(deadline), **options)
        complete &= m.complete
        matches[name] = m
        hyps[name] = m.bits + transform_bits + name_bits
    best = min(hyps, key=lambda n: hyps[n]) if hyps else None
    if best is not None and hyps[best] < no_model:
        return Recognition(best, hyps[best], no_model, hyps, matches[best], complete)
    return Recognition(None, no_model, no_model, hyps, None, complete)
