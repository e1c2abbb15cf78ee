"""The searches over two-on-two transforms: naive (the reference), exact (pruned by the
lower bounds of :mod:`host.matching.bounds`), approximate (prescreened), and the local
refinement of a transform.
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from host.matching.bounds import CLASS_SPLIT_MIN_PAIRS, _Bounder, _Candidates
from host.matching.cost import _EPS, _bits, _Problem, padded_assignment
from host.matching.transform import Transform


class _Deadline:
    """A wall-clock limit: ``expired()`` is True once ``seconds`` have passed (never when
    ``seconds`` is None)."""

    def __init__(self, seconds: float | None, start: float | None = None) -> None:
        t0 = time.perf_counter() if start is None else start
        self.end = math.inf if seconds is None else t0 + seconds

    def expired(self) -> bool:
        return self.end != math.inf and time.perf_counter() >= self.end


NO_DEADLINE = _Deadline(None)


@dataclass
class _Found:
    """What a search found: the best size and its (z, t), how many candidates it met and
    how many assignments it solved, the least bound among skipped candidates
    (approximate), and whether it ran to the end."""

    bits: float
    zt: tuple[complex, complex] | None
    candidates: int
    assignments: int
    skipped: float = math.inf
    complete: bool = True

def _search_naive(p: _Problem, cands: _Candidates,
                  deadline: _Deadline = NO_DEADLINE) -> _Found:
    """Every two-on-two transform, an assignment each (the 1989 report's padded form)."""
    best: tuple[float, Any] = (math.inf, None)
    n = 0
    for k in range(len(cands.ii)):
        if deadline.expired():
            return _Found(best[0], best[1], n, n, complete=False)
        _sel, z, t = cands.for_model_pair(k)
        for zz, tt in zip(z.tolist(), t.tolist()):
            total, _ = padded_assignment(p.cost_matrix(zz, tt), p.s_a)
            n += 1
            bits = p.length + total
            if bits < best[0]:
                best = (bits, (zz, tt))
    return _Found(best[0], best[1], n, n)


def _exact_evaluate(p: _Problem, z: complex, t: complex,
                    budget: float) -> tuple[float | None, bool]:
    """The exact size of one candidate, or None when a cheap exact bound shows it cannot
    beat ``budget``; also reports whether an assignment had to be solved."""
    costs = p.cost_matrix_within(z, t, budget + _EPS)
    if costs is None:                   # the rows computed already exceed the budget
        return None, False
    saving = p.s_a - costs                                   # >= 0
    row_best = saving.max(axis=1)
    col_best = saving.max(axis=0)
    lb = p.no_match_bits - min(row_best.sum(), col_best.sum())
    if lb > budget + _EPS:
        return None, False
    # if every model feature's best data feature is distinct, greedy is the assignment
    rows = np.flatnonzero(row_best > 0)
    cols = saving[rows].argmax(axis=1)
    if len(np.unique(cols)) == len(cols):
        return _bits(p, costs, rows, cols), False
    bits, _, _ = p.assignment(costs)
    return bits, True


#: With ``class_bound=None`` the exact search splits the data into classes when the seeded
#: budget demands less than this fraction of the largest possible saving: then the position
#: bound alone prunes late and the tighter bound pays for its extra lookups (measured:
#: camera edge features, demand 0.28, 17 times faster with it; polygons of bench/mrm_speed.py
#: M = 30, demand 0.6, 3 times slower).
CLASS_SPLIT_MAX_DEMAND = 0.45


class _Incumbent:
    """The best candidate so far and the counters of the exact search."""

    def __init__(self, p: _Problem) -> None:
        self.p = p
        self.bits = math.inf
        self.zt: tuple[complex, complex] | None = None
        self.budget = p.no_match_bits
        self.assignments = 0
        self.done: set[tuple[int, int, int]] = set()

    def offer(self, z: complex, t: complex) -> None:
        """Evaluate one candidate exactly; keep it if it beats the best so far."""
        bits, solved = _exact_evaluate(self.p, z, t, self.budget)
        self.assignments += solved
        if bits is not None and bits < self.bits:
            self.bits, self.zt = bits, (z, t)
            self.budget = bits

    def offer_pair(self, cands: _Candidates, k: int, a: int, b: int) -> None:
        """Evaluate candidate (model pair k, data pair (a, b)) unless already done."""
        if (k, a, b) in self.done:
            return
        p = self.p
        z = complex(cands.dm[k] / (p.dz[b] - p.dz[a]))
        self.offer(z, complex(p.mz[cands.ii[k]] - z * p.dz[a]))


def _seed(inc: _Incumbent, bounder: _Bounder, cands: _Candidates) -> None:
    """Seed the budget: full bounds for the four longest model pairs, best 16 first."""
    seeds: list[tuple] = []
    for k in cands.pair_order[:min(4, len(cands.ii))]:
        sel, z, t = cands.for_model_pair(k)
        if len(z):
            lb = bounder.bounds(k, sel, math.inf)
            top = np.argsort(lb, kind="stable")[:8]
            seeds.extend((lb[q], int(k), int(sel[q]), z[q], t[q]) for q in top)
    seeds.sort(key=lambda x: x[0])
    for lb, k, q, zz, tt in seeds[:16]:
        if lb > inc.budget + _EPS:
            break
        inc.done.add((k, int(cands.aa[q]), int(cands.bb[q])))
        inc.offer(complex(zz), complex(tt))


def _scan_restricted(inc: _Incumbent, bounder: _Bounder, cands: _Candidates,
                     deadline: _Deadline) -> tuple[int, bool]:
    """Every model pair, longest first, candidates restricted by bounds on T."""
    n_cand = 0
    for k in cands.pair_order:
        if deadline.expired():
            return n_cand, False
        sel, z, t = cands.for_model_pair(k)
        n_cand += len(z)
        if len(z) == 0:
            continue
        lb = bounder.bounds(k, sel, inc.budget + _EPS)
        live = np.flatnonzero(lb <= inc.budget + _EPS)
        for q in live[np.argsort(lb[live], kind="stable")]:
            if lb[q] > inc.budget + _EPS:
                break
            if (int(k), int(cands.aa[sel[q]]), int(cands.bb[sel[q]])) not in inc.done:
                inc.offer(complex(z[q]), complex(t[q]))
    return n_cand, True


#: Model pairs per scan call: a chunk grows by doubling up to this (counts, not timings,
#: so the order of evaluation, and the transform kept among equal optima, repeat exactly)
SCAN_CHUNK_MAX = 512


#: Candidates scanned with each lookup when the search tries both (class split or not).
TRIAL_CANDIDATES = 20_000
#: The split lookup scans when it leaves fewer than this fraction of the plain lookup's
#: survivors on the trial candidates (its lookups cost several times more; a count, not
#: a timing, so that the search does the same work on every run).
TRIAL_SPLIT_FRACTION = 0.5


def _trial(bounder: _Bounder, alt: _Bounder, cands: _Candidates,
           budget: float) -> tuple[_Bounder, _Bounder | None, tuple]:
    """Scan the first model pairs with both lookups and keep the split one (``alt``) when
    it prunes far better (``TRIAL_SPLIT_FRACTION``); both bounds are valid, so the
    survivors of either are correct.  Returns (the scanning lookup, the split lookup as a
    second filter of the survivors when the plain one scans, the first chunk's
    survivors)."""
    per_pair = max(1.0, cands.count_hint() / max(len(cands.ii), 1))
    stop = int(min(len(cands.ii), max(1, TRIAL_CANDIDATES // per_pair)))
    first = bounder.scan(0, stop, budget)
    second = alt.scan(0, first[0], budget)
    if len(second[1]) < TRIAL_SPLIT_FRACTION * len(first[1]):
        return alt, None, second
    return bounder, alt, first


def _filter(second: _Bounder | None, cands: _Candidates, out: tuple, budget: float) -> tuple:
    """The scan's survivors whose bound by the ``second`` lookup (tighter: attribute
    classes) is also within ``budget``; each bound kept is the larger of the two."""
    pos, ks, aa, bb, lb, met = out
    if second is None or len(ks) == 0:
        return out
    lb2 = second.bounds_ab(cands.pair_order[ks], aa, bb, budget)
    lb = np.maximum(lb, lb2)
    keep = lb <= budget
    return pos, ks[keep], aa[keep], bb[keep], lb[keep], met


def _scan_all(inc: _Incumbent, bounder: _Bounder, cands: _Candidates,
              deadline: _Deadline, alt: _Bounder | None = None) -> tuple[int, bool]:
    """Every model pair, longest first, in the numba scan kernel; survivors (bound within
    the budget) are evaluated exactly, best bound first, after each chunk.  With ``alt``
    the first chunk is scanned with both lookups and one is kept (:func:`_trial`); when
    that is the plain one, the split one bounds the survivors again before they are
    evaluated."""
    n_pairs = len(cands.ii)
    chunk = 1
    pos = n_cand = 0
    second: _Bounder | None = None
    while pos < n_pairs:
        if deadline.expired():
            return n_cand, False
        if alt is not None and pos == 0:
            bounder, second, out = _trial(bounder, alt, cands, inc.budget + _EPS)
            alt = None
        else:
            out = bounder.scan(pos, min(pos + chunk, n_pairs), inc.budget + _EPS)
        pos, ks, aa, bb, lb, met = _filter(second, cands, out, inc.budget + _EPS)
        n_cand += met
        chunk = min(2 * chunk, SCAN_CHUNK_MAX)
        for n, q in enumerate(np.argsort(lb, kind="stable")):
            if lb[q] > inc.budget + _EPS:
                break
            if n % 64 == 63 and deadline.expired():
                return n_cand, False
            inc.offer_pair(cands, int(cands.pair_order[ks[q]]), int(aa[q]), int(bb[q]))
    return n_cand, True


def _search_exact(p: _Problem, cands: _Candidates, class_bound: bool | None = None,
                  deadline: _Deadline = NO_DEADLINE) -> _Found:
    """The best two-on-two transform, every candidate pruned only by a valid bound.

    With ``class_bound=None`` and attributes, a problem of at least
    ``CLASS_SPLIT_MIN_PAIRS`` model-data pairs scans its first candidates with both
    lookups (plain and split by a key attribute) and keeps one (:func:`_trial`);
    restricted searches keep the rule of ``CLASS_SPLIT_MAX_DEMAND``.
    """
    bounder = _Bounder(p, cands, bool(class_bound))
    inc = _Incumbent(p)
    _seed(inc, bounder, cands)
    if cands.restricted:
        if class_bound is None and p.has_attributes:
            demand = ((p.no_match_bits - inc.budget)
                      / max(float(bounder.maxsav.sum()), 1e-12))
            if demand < CLASS_SPLIT_MAX_DEMAND:
                bounder = _Bounder(p, cands, True)
        n_cand, complete = _scan_restricted(inc, bounder, cands, deadline)
    else:
        alt = None
        if class_bound is None and p.has_attributes and p.M * p.N >= CLASS_SPLIT_MIN_PAIRS:
            alt = _Bounder(p, cands, True)
        n_cand, complete = _scan_all(inc, bounder, cands, deadline, alt)
    return _Found(inc.bits, inc.zt, n_cand, inc.assignments, complete=complete)


def _search_approximate(p: _Problem, cands: _Candidates, prescreen: int, features: int,
                        class_bound: bool | None = None,
                        deadline: _Deadline = NO_DEADLINE) -> _Found:
    """Prescreening: rank candidates by a partial bound over ``features`` model features,
    evaluate only the best ``prescreen``; the rest's partial bound says how far off we
    may be."""
    bounder = _Bounder(p, cands, class_bound)
    order = bounder.order[:max(1, min(features, p.M))]
    if deadline.expired():
        return _Found(math.inf, None, 0, 0, complete=False)
    ks, sel, z, t = cands.every()
    if len(z) == 0:
        return _Found(math.inf, None, 0, 0, complete=True)
    complete = True
    # only the best ``prescreen`` bounds must be exact: the others may stop early (their
    # partial bounds are still lower bounds, so ``skipped`` stays a valid bound)
    lb = bounder.bounds_list(ks, sel, math.inf, order=order, best_k=prescreen)
    # the unprocessed features could each save at most maxsav
    rest = np.setdiff1d(np.arange(p.M), order)
    lb = lb - bounder.maxsav[rest].sum()
    ordr = np.argsort(lb, kind="stable")
    chosen, rest_idx = ordr[:prescreen], ordr[prescreen:]
    inc = _Incumbent(p)
    inc.budget = math.inf
    for q in chosen:
        if deadline.expired():
            complete = False
            break
        inc.offer(complex(z[q]), complex(t[q]))
    skipped = float(lb[rest_idx].min()) if len(rest_idx) else math.inf
    return _Found(inc.bits, inc.zt, len(z), inc.assignments, skipped, complete)


class _OutOfTime(Exception):
    """The deadline passed during refinement."""


def _refine(p: _Problem, T: Transform, bits: float,
            deadline: _Deadline = NO_DEADLINE) -> tuple[Transform, float]:
    """Local minimisation of s(p) over (tu, tv, theta, log s) from T (Nelder-Mead); stops
    with the best point so far when ``deadline`` passes."""
    from scipy.optimize import minimize

    best_bits = [bits]
    best_x: list[np.ndarray] = []

    def size(x: np.ndarray) -> float:
        if deadline.expired():
            raise _OutOfTime
        z = math.exp(x[3]) * complex(math.cos(x[2]), math.sin(x[2]))
        b, _, _ = p.assignment(p.cost_matrix(z, complex(x[0], x[1])))
        if b < best_bits[0]:
            best_bits[0] = b
            best_x[:] = [np.array(x)]
        return b

    x0 = np.array([T.tu, T.tv, T.theta, math.log(T.s)])
    span = np.ptp(p.model.xy, axis=0).max()
    simplex = [x0] + [x0 + np.eye(4)[k] * (0.01 * span if k < 2 else 0.01) for k in range(4)]
    with contextlib.suppress(_OutOfTime):
        minimize(size, x0, method="Nelder-Mead",
                 options={"initial_simplex": np.array(simplex), "maxiter": 400,
                          "xatol": 1e-6, "fatol": 1e-9})
    if best_x and best_bits[0] < bits - _EPS:
        x = best_x[0]
        return Transform(float(x[0]), float(x[1]), float(math.remainder(x[2], 2 * math.pi)),
                         float(math.exp(x[3]))), float(best_bits[0])
    return T, bits
