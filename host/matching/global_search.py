"""``method="global"``: the 1989 report's global optimisation of the representation size.

The report's section "Numerical optimization": "Partitioning of the search space using
bounds on the volumes was implemented and combined with a random adaptive search for local
minima."  Here s(T) is minimised over the continuous similarity space, not only over the
two-on-two transforms:

- **Parameters.**  x = (log s, theta, t'u, t'v) with x' = z (u - c) + t' (z = s e^{i theta},
  c the centre of the data's bounding box, so that t' and z are nearly independent; c = 0
  when bounds on the translation are given, so that the box is exactly the window).
- **Branch and bound.**  A box of x maps data feature n into the disc of centre
  z_c (u_n - c) + t'_c and radius ``|u_n - c| r_z`` moved by the box's translation rectangle,
  where r_z = max over s in {s_lo, s_hi} of ``|s e^{i h_theta} - s_c|`` is the largest
  ``|z - z_c|`` over the box's annular sector of z (at a corner).  Every pair's position
  error is at least its model feature's distance to that region (the distance to the
  rectangle centred on the disc's centre, less the radius); attribute errors are bounded
  likewise from the box's scale and rotation intervals (a length against the interval
  s l_n, a turning angle by its error at the centre less the half width).  The capped
  lower-bound costs give a lower bound of s(p) over the box: the cheap one (each model
  row's or data column's best saving counted once) and, when that does not prune, the
  optimal assignment of the lower-bound costs (the one-to-one constraint kept: each T's
  correspondence is one of those assignments).  Boxes whose bound is not below the
  incumbent less ``tolerance`` are pruned; the rest are split in half along the dimension
  that moves the data most (log s and theta weighted by s R_max, translations by 1), best
  bound first.
- **Random adaptive search.**  The first incumbent is the best two-on-two transform
  (``method="exact"``) improved by ``refine=True``'s Nelder-Mead (when that stays in the
  window) and by Nelder-Mead in x; every box's centre is evaluated; every
  ``LOCAL_EVERY``-th box, and every box whose centre beats the incumbent, starts a random
  adaptive search (Gaussian steps, grown by 1.5 after a success, shrunk by 0.6 after
  ``FAILS_TO_SHRINK`` failures) from its centre and a seeded random point of the box,
  finished by Nelder-Mead when it improves the incumbent.

Everything is counted (boxes, evaluations), never timed, so a ``seed`` repeats the result
exactly; ``timeout`` may cut the search short (``complete=False``).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from host.errors import UserError
from host.matching.cost import _EPS, _Problem, _wrap1
from host.matching.results import Match
from host.matching.search import NO_DEADLINE, _Deadline
from host.matching.transform import Transform

__all__ = ["DEFAULT_MAX_BOXES", "DEFAULT_TOLERANCE", "MAX_BOXES", "GlobalMatch"]

#: the most boxes one search may open (each open box is kept until it is split or
#: pruned: this bounds the search's memory, about 0.1 KB a box, as its time)
MAX_BOXES = 5_000_000
#: Boxes the branch and bound may bound by default (a count, so a seed repeats the result).
DEFAULT_MAX_BOXES = 20_000
#: Bits within which the search stops once every open box's bound is this close.
DEFAULT_TOLERANCE = 0.01
#: A random adaptive search starts from every ``LOCAL_EVERY``-th box popped.
LOCAL_EVERY = 64
#: Evaluations of one random adaptive search.
LOCAL_EVALUATIONS = 60
#: Failures in a row after which the random search's step shrinks.
FAILS_TO_SHRINK = 3
#: The scale window, when not given, is the two-on-two scales' range widened by this factor.
SCALE_WIDEN = 2.0


@dataclass
class GlobalMatch(Match):
    """A :class:`Match` found by ``method="global"``, with what the search did.

    Attributes
    ----------
    boxes : int
        Boxes of transform space bounded.
    pruned : int
        Boxes discarded because their lower bound was not below the incumbent.
    open_boxes : int
        Boxes left unexplored when the search stopped (0 when it proved optimality).
    evaluations : int
        Representation sizes computed at a fixed transform (box centres, random and
        Nelder-Mead steps).
    local_searches : int
        Random adaptive searches run.
    lower_bound_bits : float
        A proven lower bound on the global optimum of s(p) over the window (the least
        bound of the open boxes, or ``bits`` when none is left); ``gap_bits`` is
        ``bits - lower_bound_bits``.
    proved : bool
        Whether ``gap_bits`` is within ``tolerance``: the result is the global optimum to
        within that many bits.
    tolerance : float
    seed : int

    Examples
    --------
    >>> m = GlobalMatch(Transform(0, 0, 0, 1), [(0, 0)], 2.0, boxes=5, proved=True)
    >>> m.as_dict()["boxes"], m.as_dict()["proved"]
    (5, True)
    """

    boxes: int = 0
    pruned: int = 0
    open_boxes: int = 0
    evaluations: int = 0
    local_searches: int = 0
    lower_bound_bits: float = -math.inf
    proved: bool = False
    tolerance: float = DEFAULT_TOLERANCE
    seed: int = 0

    def as_dict(self) -> dict:
        """:meth:`Match.as_dict` plus the search's counts.

        Returns
        -------
        dict

        Examples
        --------
        >>> sorted(GlobalMatch(Transform(0, 0, 0, 1), [], 2.0).as_dict())[:3]
        ['assignments', 'bits', 'boxes']
        """
        out = super().as_dict()
        lb = self.lower_bound_bits
        out.update(boxes=self.boxes, pruned=self.pruned, open_boxes=self.open_boxes,
                   evaluations=self.evaluations, local_searches=self.local_searches,
                   lower_bound_bits=lb if math.isfinite(lb) else None, proved=self.proved,
                   tolerance=self.tolerance, seed=self.seed)
        return out


def check_global_options(seed: Any, max_boxes: Any, tolerance: Any) -> dict:
    """The global search's options as keywords, or :class:`UserError` when unusable.

    Parameters
    ----------
    seed, max_boxes, tolerance
        As for :func:`host.matching.mrm.match`.

    Returns
    -------
    dict

    Raises
    ------
    UserError
        ``seed`` not a whole number >= 0, ``max_boxes`` not a whole number >= 1,
        ``tolerance`` not a finite number >= 0.

    Examples
    --------
    >>> check_global_options(0, 100, 0.01)
    {'seed': 0, 'max_boxes': 100, 'tolerance': 0.01}
    >>> check_global_options(-1, 100, 0.01)
    Traceback (most recent call last):
    ...
    host.errors.UserError: seed must be a whole number >= 0, got -1
    """
    if isinstance(seed, bool) or not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise UserError(f"seed must be a whole number >= 0, got {seed!r}")
    if isinstance(max_boxes, bool) or not (isinstance(max_boxes, (int, np.integer))
                                           and 1 <= max_boxes <= MAX_BOXES):
        raise UserError(f"max_boxes must be a whole number from 1 to {MAX_BOXES}, "
                        f"got {max_boxes!r}")
    if isinstance(tolerance, bool) or not (isinstance(tolerance, (int, float))
                                           and math.isfinite(tolerance) and tolerance >= 0):
        raise UserError(f"tolerance must be a finite number of bits >= 0, got {tolerance!r}")
    return {"seed": int(seed), "max_boxes": int(max_boxes), "tolerance": float(tolerance)}


# ----------------------------------------------------------------------------------------
# The lower bound over a box (numba)
# ----------------------------------------------------------------------------------------
@numba.njit(cache=True, nogil=True)
def _turn_lb(diff: float, theta_c: float, h: float, period: float) -> float:
    """The least |wrap(diff - theta)| over |theta - theta_c| <= h."""
    return max(0.0, abs(_wrap1(diff - theta_c, period)) - h)


@numba.njit(cache=True, nogil=True)
def _group_lb(g, m, n, theta_c, h, g_diff, g_ok, g_anan, g_bnan):
    """A lower bound of the angle-set error over |theta - theta_c| <= h: each nearest
    distance is at least its value at the centre less h."""
    K = g_diff.shape[3]
    err = 0.0
    for qa in range(K):
        if g_anan[g, m, qa]:
            continue
        best = np.inf
        for qb in range(K):
            if g_ok[g, m, n, qa, qb]:
                best = min(best, _turn_lb(g_diff[g, m, n, qa, qb], theta_c, h, 2 * np.pi))
        err += best
    for qb in range(K):
        if g_bnan[g, n, qb]:
            continue
        best = np.inf
        for qa in range(K):
            if g_ok[g, m, n, qa, qb]:
                best = min(best, _turn_lb(g_diff[g, m, n, qa, qb], theta_c, h, 2 * np.pi))
        err += best
    return 0.5 * err


@numba.njit(cache=True, nogil=True)
def _box_cost_kernel(mx, my, px, py, radius, htx, hty, s0, s1, theta_c, h_theta, same_kind,
                     mrm, s_a, d_cap, pair_constant, fixed, len_a, len_b, len_w, t_diff,
                     t_ok, t_per, t_w, g_diff, g_ok, g_anan, g_bnan, g_lacks, g_w, out):
    """Lower bounds of the capped pair costs over a box: data feature n maps into the
    disc (px[n], py[n]) of radius ``radius[n]`` moved by the translation rectangle of half
    sides (htx, hty), the scale lies in [s0, s1] and the rotation within ``h_theta`` of
    ``theta_c``; term for term :func:`_cost_kernel` with every error replaced by its
    least value over the box."""
    M, N = len(mx), len(px)
    for m in range(M):
        for n in range(N):
            if not same_kind[m, n]:
                out[m, n] = s_a
                continue
            ex = max(0.0, abs(px[n] - mx[m]) - htx)        # to the rectangle, then
            ey = max(0.0, abs(py[n] - my[m]) - hty)        # less the disc's radius
            dist = max(0.0, math.hypot(ex, ey) - radius[n])
            c = math.log2(dist + 1.0) if mrm else s_a * (dist / d_cap) ** 2
            c += pair_constant + fixed[m, n]
            if c >= s_a:
                out[m, n] = s_a
                continue
            for q in range(len(len_w)):
                lo = min(s0 * len_b[n, q], s1 * len_b[n, q])
                hi = max(s0 * len_b[n, q], s1 * len_b[n, q])
                a = len_a[m, q]
                e = lo - a if a < lo else (a - hi if a > hi else 0.0)
                v = len_w[q] * e + 1.0
                if v == v:
                    c += math.log2(v)
            for q in range(len(t_w)):
                if t_ok[q, m, n]:
                    c += math.log2(t_w[q] * _turn_lb(t_diff[q, m, n], theta_c, h_theta,
                                                     t_per[q]) + 1.0)
            for g in range(len(g_w)):
                if not g_lacks[g, m, n]:
                    c += math.log2(g_w[g] * _group_lb(g, m, n, theta_c, h_theta, g_diff,
                                                      g_ok, g_anan, g_bnan) + 1.0)
            out[m, n] = min(c, s_a)


# ----------------------------------------------------------------------------------------
# Transform space
# ----------------------------------------------------------------------------------------
class _Space:
    """The window of x = (log s, theta, t'u, t'v) and the map x -> (z, t)."""

    def __init__(self, p: _Problem, scale: tuple | None, rotation: tuple | None,
                 translation: tuple | None) -> None:
        self.p = p
        dxy = p.data.xy
        self.c = 0j if translation is not None else complex(*(dxy.min(0) + dxy.max(0)) / 2)
        self.du = p.dz - self.c                               # centred data positions
        self.r_max = float(np.abs(self.du).max())
        s_lo, s_hi = scale if scale is not None else _scale_span(p)
        self.window_scale, self.window_rotation = scale, rotation
        self.translation = translation
        th_lo, th_hi = rotation if rotation is not None else (-math.pi, math.pi)
        th_hi = min(th_hi, th_lo + 2 * math.pi)
        if translation is not None:
            (a, b), (cc, d) = translation
        else:
            reach = s_hi * self.r_max + p.d_cap      # a matched pair lies within d_cap
            mxy = p.model.xy
            a, b = mxy[:, 0].min() - reach, mxy[:, 0].max() + reach
            cc, d = mxy[:, 1].min() - reach, mxy[:, 1].max() + reach
        self.lo = np.array([math.log(s_lo), th_lo, a, cc], dtype=float)
        self.hi = np.array([math.log(s_hi), th_hi, b, d], dtype=float)
        at = p.attrs if p.attrs is not None else p._empty_attributes()
        self.attr_args = (at.fixed, at.len_a, at.len_b, at.len_w, at.t_diff, at.t_ok,
                          at.t_per, at.t_w, at.g_diff, at.g_ok, at.g_anan, at.g_bnan,
                          at.g_lacks, at.g_w)
        self._mx = np.ascontiguousarray(p.model.xy[:, 0])
        self._my = np.ascontiguousarray(p.model.xy[:, 1])
        self._r = np.abs(self.du)

    def zt(self, x: np.ndarray) -> tuple[complex, complex]:
        """(z, t) of x' = z u + t."""
        z = math.exp(x[0]) * complex(math.cos(x[1]), math.sin(x[1]))
        return z, complex(x[2], x[3]) - z * self.c

    def transform(self, x: np.ndarray) -> Transform:
        """x as a :class:`Transform`."""
        z, t = self.zt(x)
        return Transform.from_complex(z, t)

    def x_of(self, T: Transform) -> np.ndarray:
        """The point x of a transform (theta moved into the window when it fits)."""
        tp = complex(T.tu, T.tv) + T.z * self.c
        th = T.theta
        lo = self.lo[1]
        th = lo + math.fmod(th - lo, 2 * math.pi) % (2 * math.pi)
        return np.array([math.log(T.s), th, tp.real, tp.imag])

    def inside(self, x: np.ndarray) -> bool:
        """Whether x lies in the window the user gave (scale, rotation, translation)."""
        if self.window_scale is not None and not (self.lo[0] - 1e-12 <= x[0]
                                                  <= self.hi[0] + 1e-12):
            return False
        if self.window_rotation is not None:
            lo, hi = self.window_rotation
            if math.fmod(x[1] - lo, 2 * math.pi) % (2 * math.pi) > (hi - lo) + 1e-12:
                return False
        if self.translation is not None:
            _z, t = self.zt(x)
            (a, b), (c, d) = self.translation
            if not (a <= t.real <= b and c <= t.imag <= d):
                return False
        return True

    def weights(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """How far each dimension's width moves a data feature (model units)."""
        move = math.exp(hi[0]) * self.r_max
        return (hi - lo) * np.array([move, move, 1.0, 1.0])

    def box_costs(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The (M, N) lower bounds of the capped pair costs over the box [lo, hi]."""
        p = self.p
        mid = (lo + hi) / 2
        s0, s1, s_c = math.exp(lo[0]), math.exp(hi[0]), math.exp(mid[0])
        h_th = (hi[1] - lo[1]) / 2
        # |z - z_c| over the annular sector is largest at a corner (convex in s, growing
        # with |theta - theta_c| up to pi)
        cos_h = math.cos(min(h_th, math.pi))
        r_z = max(math.sqrt(max(0.0, s * s + s_c * s_c - 2 * s * s_c * cos_h))
                  for s in (s0, s1))
        zc = s_c * complex(math.cos(mid[1]), math.sin(mid[1]))
        q = zc * self.du + complex(mid[2], mid[3])
        radius = self._r * r_z * (1 + 1e-12) + 1e-12    # rounding cannot shrink it
        htx = (hi[2] - lo[2]) / 2 * (1 + 1e-12) + 1e-12
        hty = (hi[3] - lo[3]) / 2 * (1 + 1e-12) + 1e-12
        out = np.empty((p.M, p.N))
        kernel: Any = _box_cost_kernel
        kernel(self._mx, self._my, np.ascontiguousarray(q.real),
               np.ascontiguousarray(q.imag), radius, htx, hty, s0, s1, float(mid[1]), h_th,
               p.same_kind, p.criterion == "mrm", p.s_a, p.d_cap, p.pair_constant,
               *self.attr_args, out)
        return out


def _scale_span(p: _Problem) -> tuple[float, float]:
    """The range of scales of every model pair onto every data pair, widened."""
    dm = np.abs(p.mz[:, None] - p.mz[None, :])[np.triu_indices(p.M, 1)]
    du = np.abs(p.dz[:, None] - p.dz[None, :])[np.triu_indices(p.N, 1)]
    return float(dm.min() / du.max() / SCALE_WIDEN), float(dm.max() / du.min() * SCALE_WIDEN)


def box_bound(p: _Problem, space: _Space, lo: np.ndarray, hi: np.ndarray,
              cutoff: float) -> float:
    """A lower bound of s(p) over every transform of the box [lo, hi].

    The cheap relaxation first (each model row's, or data column's, best saving counted
    once); when it is below ``cutoff``, the optimal assignment of the lower-bound costs.
    """
    costs = space.box_costs(lo, hi)
    saving = p.s_a - costs
    cheap = p.no_match_bits - min(saving.max(axis=1).sum(), saving.max(axis=0).sum())
    if cheap >= cutoff:
        return float(cheap)
    bits, _, _ = p.assignment(costs)
    return float(max(bits, cheap))


# ----------------------------------------------------------------------------------------
# The search
# ----------------------------------------------------------------------------------------
class _OutOfTime(Exception):
    """The deadline passed."""


class _Objective:
    """s(p) at a point x (counted; +inf outside the window), and the best point so far."""

    def __init__(self, p: _Problem, space: _Space, deadline: _Deadline, x0: np.ndarray,
                 bits0: float) -> None:
        self.p, self.space, self.deadline = p, space, deadline
        self.best_x, self.best_bits = np.array(x0, dtype=float), float(bits0)
        self.evaluations = 0

    def __call__(self, x: np.ndarray, budget: float = math.inf) -> float:
        """The size at x; +inf when a cheap bound shows it exceeds ``budget``."""
        if self.deadline.expired():
            raise _OutOfTime
        if not self.space.inside(x):
            return math.inf
        z, t = self.space.zt(x)
        self.evaluations += 1
        costs = self.p.cost_matrix_within(z, t, budget + _EPS)
        if costs is None:
            return math.inf
        bits = self.p.assignment(costs)[0]
        if bits < self.best_bits:
            self.best_bits, self.best_x = bits, np.array(x, dtype=float)
        return bits


def _polish(f: _Objective, x0: np.ndarray) -> None:
    """Nelder-Mead on s(p) from x0 (steps 0.01 in log s and theta, 1 % of the model's
    extent in translation), as :func:`host.matching.search._refine`."""
    from scipy.optimize import minimize

    span = float(np.ptp(f.p.model.xy, axis=0).max())
    steps = np.array([0.01, 0.01, 0.01 * span, 0.01 * span])
    simplex = np.array([x0] + [x0 + np.eye(4)[k] * steps[k] for k in range(4)])
    minimize(f, x0, method="Nelder-Mead",
             options={"initial_simplex": simplex, "maxiter": 400, "xatol": 1e-6,
                      "fatol": 1e-9})


def _adaptive(f: _Objective, rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray,
              x0: np.ndarray) -> None:
    """A random adaptive search from x0: Gaussian steps of a quarter of the box, grown
    after a success, shrunk after ``FAILS_TO_SHRINK`` failures; Nelder-Mead from its end
    when that beats the incumbent."""
    before = f.best_bits
    x, fx = np.array(x0, dtype=float), f(x0)
    sigma = (hi - lo) / 4
    floor = sigma * 1e-4
    fails = 0
    for _ in range(LOCAL_EVALUATIONS):
        y = x + sigma * rng.standard_normal(4)
        fy = f(y, fx)
        if fy < fx:
            x, fx, fails = y, fy, 0
            sigma = np.minimum(sigma * 1.5, hi - lo)
        else:
            fails += 1
            if fails >= FAILS_TO_SHRINK:
                sigma, fails = sigma * 0.6, 0
        if (sigma < floor).all():
            break
    if fx < before - _EPS:
        _polish(f, x)


@dataclass
class _Tally:
    """The counts the search reports."""

    boxes: int = 0
    pruned: int = 0
    local: int = 0
    pruned_min: float = math.inf
    complete: bool = True


def _branch_and_bound(f: _Objective, space: _Space, rng: np.random.Generator,
                      max_boxes: int, tolerance: float, tally: _Tally) -> list:
    """Best-first branch and bound over the window; returns the open boxes
    (bound, counter, lo, hi) when it stops."""
    p = f.p
    heap: list = []

    def offer(lo: np.ndarray, hi: np.ndarray, parent: float) -> None:
        lb = max(parent, box_bound(p, space, lo, hi, f.best_bits - tolerance))
        tally.boxes += 1
        if lb < f.best_bits - tolerance:
            heapq.heappush(heap, (lb, tally.boxes, lo, hi))
        else:
            tally.pruned += 1
            tally.pruned_min = min(tally.pruned_min, lb)

    offer(space.lo.copy(), space.hi.copy(), -math.inf)
    popped = 0
    while heap and tally.boxes < max_boxes:
        if heap[0][0] >= f.best_bits - tolerance:
            break
        lb, _, lo, hi = heapq.heappop(heap)
        popped += 1
        mid = (lo + hi) / 2
        before = f.best_bits
        if f(mid) < before - _EPS or popped % LOCAL_EVERY == 0:
            tally.local += 1
            _adaptive(f, rng, lo, hi, mid)
            _adaptive(f, rng, lo, hi, rng.uniform(lo, hi))
        k = int(np.argmax(space.weights(lo, hi)))
        for a, b in ((lo[k], mid[k]), (mid[k], hi[k])):
            clo, chi = lo.copy(), hi.copy()
            clo[k], chi[k] = a, b
            offer(clo, chi, lb)
    return heap


def search_global(p: _Problem, space: _Space, T0: Transform, bits0: float, *, seed: int,
                  max_boxes: int, tolerance: float,
                  deadline: _Deadline = NO_DEADLINE) -> tuple[Transform, float, dict]:
    """Minimise s(p) over the window of ``space`` from the incumbent (T0, bits0).

    Returns the best transform, its size and the counts: boxes, pruned, open_boxes,
    evaluations, local_searches, lower_bound_bits, complete (False: ``deadline`` passed).
    """
    rng = np.random.default_rng(seed)
    f = _Objective(p, space, deadline, space.x_of(T0), bits0)
    tally = _Tally()
    heap: list = []
    try:
        _polish(f, f.best_x)
        heap = _branch_and_bound(f, space, rng, max_boxes, tolerance, tally)
    except _OutOfTime:
        tally.complete = False
    open_lbs = [b[0] for b in heap if b[0] < f.best_bits]
    lower = min([f.best_bits, tally.pruned_min, *open_lbs]) if tally.boxes else -math.inf
    if not tally.complete:
        lower = -math.inf                 # boxes cut short are not bounded
    T = space.transform(f.best_x) if f.best_bits < bits0 else T0
    info = {"boxes": tally.boxes, "pruned": tally.pruned + len(heap) - len(open_lbs),
            "open_boxes": len(open_lbs), "evaluations": f.evaluations,
            "local_searches": tally.local, "lower_bound_bits": lower,
            "complete": tally.complete}
    return T, min(f.best_bits, bits0), info


def global_result(p: _Problem, first: Match, scale: tuple | None, rotation: tuple | None,
                  translation: tuple | None, *, seed: int, max_boxes: int,
                  tolerance: float, deadline: _Deadline = NO_DEADLINE) -> GlobalMatch:
    """The global search from ``first`` (the exact two-on-two match) as a
    :class:`GlobalMatch` whose ``bits`` are recomputed at its transform.

    The first incumbent is ``refine=True``'s result, so ``bits`` never exceed it (nor
    ``first.bits``); ``gap_bits`` is ``bits - lower_bound_bits``
    (``inf`` when the time limit cut either search short).
    """
    from host.matching.cost import _match_at
    from host.matching.search import _refine

    space = _Space(p, scale, rotation, translation)
    T0, bits0 = first.transform, first.bits
    if first.pairs:
        T_r, bits_r = _refine(p, T0, bits0, deadline)     # refine=True's result, first
        if space.inside(space.x_of(T_r)):
            T0, bits0 = T_r, bits_r
    T, _bits, info = search_global(p, space, T0, bits0, seed=seed,
                                   max_boxes=max_boxes, tolerance=tolerance,
                                   deadline=deadline)
    complete = bool(first.complete and info.pop("complete"))
    best = _match_at(p, T, method="global", candidates=first.candidates,
                     assignments=first.assignments, complete=complete)
    if best.bits >= first.bits:               # rounding: never worse than the seed
        best = _match_at(p, first.transform, method="global", candidates=first.candidates,
                         assignments=first.assignments, complete=complete)
    lower = min(info["lower_bound_bits"], best.bits) if complete else -math.inf
    fields = {k: getattr(best, k) for k in Match.__dataclass_fields__}
    fields.update(gap_bits=best.bits - lower, two_on_two_bits=first.two_on_two_bits,
                  refined=best.bits < first.two_on_two_bits - _EPS)
    info["lower_bound_bits"] = lower
    return GlobalMatch(**fields, **info, proved=best.bits - lower <= tolerance,
                       tolerance=float(tolerance), seed=int(seed))
