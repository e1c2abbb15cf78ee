"""The cost model: pair costs and the representation size s(p) for a given transform.

:class:`_Problem` is a model and a data set prepared for matching (validated, weights
resolved, the transform-independent part of the attribute costs computed once);
:func:`pair_costs`, :func:`padded_assignment` and :func:`representation_size` are the
public faces of the cost model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numba
import numpy as np
from scipy.optimize import linear_sum_assignment

from host.errors import UserError
from host.matching.featureset import ROLES, FeatureSet
from host.matching.results import Match
from host.matching.transform import Transform

__all__ = ["padded_assignment", "pair_costs", "representation_size"]

_EPS = 1e-9


# ----------------------------------------------------------------------------------------
# Validation, one function per concern
# ----------------------------------------------------------------------------------------
def _check_feature_sets(model: Any, data: Any) -> None:
    """Both are FeatureSets of >= 2 distinct positions with compatible schemas."""
    for name, fs in (("model", model), ("data", data)):
        if not isinstance(fs, FeatureSet):
            raise UserError(f"the {name} must be a FeatureSet, got {type(fs).__name__}")
        if len(fs) < 2:
            raise UserError(f"the {name} has {len(fs)} feature(s); matching needs at "
                            "least two")
        _check_coincident(fs, name)
    if model.attribute_info != data.attribute_info:
        if model.attribute_names != data.attribute_names:
            raise UserError(f"model attributes {list(model.attribute_names)} differ from "
                            f"data attributes {list(data.attribute_names)}")
        roles_m = [(a.role, a.group) for a in model.attribute_info]
        roles_d = [(a.role, a.group) for a in data.attribute_info]
        if roles_m != roles_d:
            raise UserError("model and data give the same attributes different roles")


def _check_options(s_a: Any, length: Any, criterion: Any) -> None:
    if not (isinstance(s_a, (int, float)) and math.isfinite(s_a) and s_a > 0):
        raise UserError(f"S_a must be a finite number of bits > 0, got {s_a!r}")
    if not (isinstance(length, (int, float)) and math.isfinite(length)):
        raise UserError(f"L must be finite, got {length!r}")
    if criterion not in ("mrm", "mse"):
        raise UserError(f"criterion must be 'mrm' or 'mse', got {criterion!r}")


def _resolve_weights(model: FeatureSet, weights: Any) -> np.ndarray:
    """Each column's weight: its own, overridden by ``weights`` (mapping or sequence)."""
    w = np.array([a.weight for a in model.attribute_info], dtype=float)
    if weights is None:
        return w
    if isinstance(weights, Mapping):
        for k, v in weights.items():
            if k not in model.attribute_names:
                raise UserError(f"weight for unknown attribute {k!r}")
            w[model.attribute_names.index(k)] = v
    else:
        ww = np.asarray(weights, dtype=float).ravel()
        if ww.size != w.size:
            raise UserError(f"{ww.size} weights for {w.size} attributes")
        w = ww
    if not np.isfinite(w).all() or (w < 0).any():
        raise UserError(f"weights must be finite and >= 0, got {w.tolist()}")
    return w


def _check_weighted_columns(model: FeatureSet, data: FeatureSet, w: np.ndarray) -> None:
    """A weighted column (or angle set) must have a value on both sides."""
    info = model.attribute_info
    for c, a in enumerate(info):
        cols = [q for q, b in enumerate(info) if b.group == a.group] if a.group else [c]
        m_empty = np.isnan(model.attributes[:, cols]).all()
        d_empty = np.isnan(data.attributes[:, cols]).all()
        if w[c] > 0 and (m_empty or d_empty):
            side = "model" if m_empty else "data"
            raise UserError(f"attribute {a.group or a.name!r} has no values in the "
                            f"{side}; drop it or give it weight 0")


def _check_coincident(fs: FeatureSet, name: str) -> None:
    order = np.lexsort((fs.xy[:, 1], fs.xy[:, 0]))
    xy = fs.xy[order]
    same = (np.diff(xy, axis=0) == 0).all(axis=1)
    if same.any():
        k = int(np.argmax(same))
        i, j = sorted((int(order[k]), int(order[k + 1])))
        raise UserError(f"the {name} has coincident features {i} and {j} at "
                        f"{fs.xy[i].tolist()}; merge or drop one")


def _wrap(x: Any, period: float) -> Any:
    """x reduced to [-period/2, period/2] (NaN stays NaN)."""
    return x - period * np.rint(x / period)


# ----------------------------------------------------------------------------------------
# The prepared problem
# ----------------------------------------------------------------------------------------
class _Attributes:
    """Everything of the attribute cost that does not depend on T, computed once."""

    def __init__(self, model: FeatureSet, data: FeatureSet, w: np.ndarray,
                 cols: dict, groups: list) -> None:
        A, B = model.attributes, data.attributes
        self.A, self.B, self.w, self.cols = A, B, w, cols
        fixed = np.zeros((len(A), len(B)))
        for c in cols["plain"]:
            term = np.log2(w[c] * np.abs(A[:, c, None] - B[None, :, c]) + 1.0)
            fixed += np.where(np.isnan(term), 0.0, term)
        self.fixed = fixed
        self.turning = []          # (difference model - data, period, weight, valid mask)
        for role, period in (("angle", 2 * np.pi), ("slope", np.pi)):
            for c in cols[role]:
                diff = A[:, c, None] - B[None, :, c]
                ok = ~np.isnan(diff)
                self.turning.append((np.where(ok, diff, 0.0), period, w[c], ok))
        self.groups = []
        for gcols, wg in groups:
            a, b = A[:, gcols], B[:, gcols]
            diff = a[:, None, :, None] - b[None, :, None, :]            # (M, N, k, k)
            ok = ~np.isnan(diff)
            lacks = np.isnan(a).all(axis=1)[:, None] | np.isnan(b).all(axis=1)[None, :]
            self.groups.append((np.where(ok, diff, 0.0), ok, np.isnan(a)[:, None, :],
                                np.isnan(b)[None, :, :], lacks, wg))
        self._pack()

    def _pack(self) -> None:
        """The same terms as dense arrays for :func:`_cost_kernel` (angle sets padded to
        the largest set: padded model angles count as lacking, padded pairs as invalid)."""
        M, N = self.fixed.shape
        lc = self.cols["length"]
        self.len_a = np.ascontiguousarray(self.A[:, lc])
        self.len_b = np.ascontiguousarray(self.B[:, lc])
        self.len_w = np.array([self.w[c] for c in lc], dtype=float)
        nt = len(self.turning)
        self.t_diff = np.zeros((nt, M, N))
        self.t_ok = np.zeros((nt, M, N), dtype=np.bool_)
        self.t_per = np.array([t[1] for t in self.turning], dtype=float)
        self.t_w = np.array([t[2] for t in self.turning], dtype=float)
        for q, (diff, _, _, ok) in enumerate(self.turning):
            self.t_diff[q], self.t_ok[q] = diff, ok
        ng = len(self.groups)
        K = max([g[0].shape[2] for g in self.groups], default=0)
        self.g_diff = np.zeros((ng, M, N, K, K))
        self.g_ok = np.zeros((ng, M, N, K, K), dtype=np.bool_)
        self.g_anan = np.ones((ng, M, K), dtype=np.bool_)
        self.g_bnan = np.ones((ng, N, K), dtype=np.bool_)
        self.g_lacks = np.zeros((ng, M, N), dtype=np.bool_)
        self.g_w = np.array([g[5] for g in self.groups], dtype=float)
        for q, (diff, ok, a_nan, b_nan, lacks, _) in enumerate(self.groups):
            k = diff.shape[2]
            self.g_diff[q, :, :, :k, :k], self.g_ok[q, :, :, :k, :k] = diff, ok
            self.g_anan[q, :, :k], self.g_bnan[q, :, :k] = a_nan[:, 0], b_nan[0]
            self.g_lacks[q] = lacks

    def cost(self, s: float, theta: float) -> np.ndarray:
        """The (M, N) sum over attributes of log2(w_j E_j + 1) under (s, theta)."""
        A, B, w = self.A, self.B, self.w
        total = self.fixed.copy()
        for c in self.cols["length"]:
            term = np.log2(w[c] * np.abs(A[:, c, None] - s * B[None, :, c]) + 1.0)
            total += np.where(np.isnan(term), 0.0, term)
        for diff, period, wj, ok in self.turning:
            err = np.abs(_wrap(diff - theta, period))
            total += np.where(ok, np.log2(wj * err + 1.0), 0.0)
        for diff, ok, a_nan, b_nan, lacks, wg in self.groups:
            d = np.where(ok, np.abs(_wrap(diff - theta, 2 * np.pi)), np.inf)
            ab = np.where(a_nan, 0.0, d.min(axis=3))             # each model angle's nearest
            ba = np.where(b_nan, 0.0, d.min(axis=2))             # each data angle's nearest
            err = 0.5 * (ab.sum(axis=2) + ba.sum(axis=2))
            total += np.where(lacks, 0.0, np.log2(wg * err + 1.0))
        return total


class _Problem:
    """A model and a data set prepared for matching: validated, with weights resolved.

    Examples
    --------
    >>> p = _Problem(FeatureSet([[0, 0], [1, 0]]), FeatureSet([[0, 0], [5, 5]]), s_a=5.5,
    ...              weights=None, length=0.0, model_term=False, criterion="mrm")
    >>> p.M, p.N, p.no_match_bits
    (2, 2, 11.0)
    """

    def __init__(self, model: FeatureSet, data: FeatureSet, *, s_a: float, weights: Any,
                 length: float, model_term: bool, criterion: str) -> None:
        _check_feature_sets(model, data)
        _check_options(s_a, length, criterion)
        w = _resolve_weights(model, weights)
        _check_weighted_columns(model, data, w)
        self.model, self.data = model, data
        self.s_a, self.length, self.criterion = float(s_a), float(length), criterion
        self.M, self.N = len(model), len(data)
        # the cost of naming which model feature a data feature is (N_m log2 M), per pair
        self.pair_constant = math.log2(self.M) if model_term else 0.0
        # distance at which a pair's position cost alone reaches S_a
        self.d_cap = 2.0 ** self.s_a - 1.0
        self.weights = w
        self._set_columns(model, w)
        self._set_kinds(model, data)
        self.mz = model.xy[:, 0] + 1j * model.xy[:, 1]
        self.dz = data.xy[:, 0] + 1j * data.xy[:, 1]
        self.no_match_bits = self.length + self.N * self.s_a
        self.attrs = (_Attributes(model, data, w, self.cols, self.groups)
                      if self.has_attributes else None)
        self._mx, self._my = self.mz.real.copy(), self.mz.imag.copy()
        self._dx, self._dy = self.dz.real.copy(), self.dz.imag.copy()
        self._no_attrs: _Attributes | None = None

    def _set_columns(self, model: FeatureSet, w: np.ndarray) -> None:
        """Columns by role and angle sets (weight-0 columns dropped: they cost nothing)."""
        info = model.attribute_info
        self.cols = {r: [c for c, a in enumerate(info) if a.role == r and a.group is None
                         and w[c] > 0] for r in ROLES}
        groups: dict[str, list[int]] = {}
        for c, a in enumerate(info):
            if a.group is not None:
                groups.setdefault(a.group, []).append(c)
        self.groups = [(cols, float(w[cols].max())) for cols in groups.values()
                       if w[cols].max() > 0]
        self.has_attributes = any(self.cols[r] for r in ROLES) or bool(self.groups)

    def _set_kinds(self, model: FeatureSet, data: FeatureSet) -> None:
        kinds = sorted(set(model.kinds) | set(data.kinds))
        code = {k: i for i, k in enumerate(kinds)}
        self.mkind = np.array([code[k] for k in model.kinds], dtype=np.int64)
        self.dkind = np.array([code[k] for k in data.kinds], dtype=np.int64)
        self.same_kind = self.mkind[:, None] == self.dkind[None, :]

    def position_cost(self, dist: Any) -> Any:
        """The position term of a pair's cost at distance ``dist`` (model units)."""
        if self.criterion == "mrm":
            return np.log2(dist + 1.0)
        return self.s_a * (dist / self.d_cap) ** 2

    def attribute_cost(self, s: float, theta: float) -> np.ndarray | float:
        """The (M, N) sum over attributes of log2(w_j E_j + 1) under T = (s, theta)."""
        if self.attrs is None:
            return 0.0
        return self.attrs.cost(s, theta)

    def cost_matrix(self, z: complex, t: complex) -> np.ndarray:
        """Pair costs min(S_p, S_a) for the transform x' = z u + t (capped; kinds respected)."""
        out = self.cost_matrix_within(z, t, math.inf)
        assert out is not None
        return out

    def cost_matrix_within(self, z: complex, t: complex, budget: float) -> np.ndarray | None:
        """:meth:`cost_matrix`, or None as soon as the rows computed show that the size
        under this transform exceeds ``budget`` (each row saves at most its best pair's
        saving, the rest at most S_a each)."""
        at = self.attrs
        if at is None and budget == math.inf:
            return self.cost_matrix_numpy(z, t)
        if at is None:
            at = self._empty_attributes()
        out = np.empty((self.M, self.N))
        kernel: Any = _cost_kernel
        ok = kernel(self._mx, self._my, self._dx, self._dy, z.real, z.imag, t.real, t.imag,
                    self.same_kind, self.criterion == "mrm", self.s_a, self.d_cap,
                    self.pair_constant, at.fixed, at.len_a, at.len_b, at.len_w, at.t_diff,
                    at.t_ok, at.t_per, at.t_w, at.g_diff, at.g_ok, at.g_anan, at.g_bnan,
                    at.g_lacks, at.g_w, out, self.no_match_bits, float(budget))
        return out if ok else None

    def _empty_attributes(self) -> _Attributes:
        """The attribute terms of a problem without attributes (all zero), for the kernel."""
        if self._no_attrs is None:
            self._no_attrs = _Attributes(self.model, self.data, self.weights,
                                         {r: [] for r in ROLES}, [])
        return self._no_attrs

    def cost_matrix_numpy(self, z: complex, t: complex) -> np.ndarray:
        """:meth:`cost_matrix` in NumPy (the reference for the numba kernel)."""
        mapped = z * self.dz + t
        dist = np.abs(mapped[None, :] - self.mz[:, None])
        c = self.position_cost(dist) + self.pair_constant
        if self.attrs is not None:
            c = c + self.attrs.cost(abs(z), math.atan2(z.imag, z.real))
        c = np.where(self.same_kind, c, self.s_a)
        return np.minimum(c, self.s_a)

    def assignment(self, costs: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """The optimal correspondence for capped costs: (bits, rows, cols) (rectangular)."""
        saving = costs - self.s_a                      # <= 0; 0 means "better unmatched"
        rows, cols = linear_sum_assignment(saving)
        keep = costs[rows, cols] < self.s_a
        rows, cols = rows[keep], cols[keep]
        return _bits(self, costs, rows, cols), rows, cols


@numba.njit(cache=True, nogil=True)
def _wrap1(x: float, period: float) -> float:
    return x - period * np.rint(x / period)


@numba.njit(cache=True, nogil=True)
def _group_error(g, m, n, theta, g_diff, g_ok, g_anan, g_bnan):
    """Half the sum, both ways, of each angle's distance to the other set's nearest."""
    K = g_diff.shape[3]
    err = 0.0
    for qa in range(K):
        if g_anan[g, m, qa]:
            continue
        best = np.inf
        for qb in range(K):
            if g_ok[g, m, n, qa, qb]:
                best = min(best, abs(_wrap1(g_diff[g, m, n, qa, qb] - theta, 2 * np.pi)))
        err += best
    for qb in range(K):
        if g_bnan[g, n, qb]:
            continue
        best = np.inf
        for qa in range(K):
            if g_ok[g, m, n, qa, qb]:
                best = min(best, abs(_wrap1(g_diff[g, m, n, qa, qb] - theta, 2 * np.pi)))
        err += best
    return 0.5 * err


@numba.njit(cache=True, nogil=True)
def _cost_kernel(mx, my, dx, dy, zr, zi, tr, ti, same_kind, mrm, s_a, d_cap, pair_constant,
                 fixed, len_a, len_b, len_w, t_diff, t_ok, t_per, t_w, g_diff, g_ok, g_anan,
                 g_bnan, g_lacks, g_w, out, base=0.0, budget=np.inf):
    """The capped pair costs of :meth:`_Problem.cost_matrix_numpy`, term for term.

    Every term is >= 0, so a pair whose position cost (plus the constant and the fixed
    attribute cost) already reaches S_a is capped without computing the turning ones.
    Rows are filled in order; once ``base`` minus the savings of the rows done and the
    most the other rows could save exceeds ``budget`` the kernel stops and returns False
    (the rest of ``out`` is undefined); otherwise it returns True.
    """
    M, N = len(mx), len(dx)
    s = math.sqrt(zr * zr + zi * zi)
    theta = math.atan2(zi, zr)
    px = np.empty(N)
    py = np.empty(N)
    for n in range(N):
        px[n] = zr * dx[n] - zi * dy[n] + tr
        py[n] = zr * dy[n] + zi * dx[n] + ti
    most = max(s_a - pair_constant, 0.0)
    saved = 0.0
    for m in range(M):
        best = s_a
        for n in range(N):
            if not same_kind[m, n]:
                out[m, n] = s_a
                continue
            dist = math.hypot(px[n] - mx[m], py[n] - my[m])
            c = math.log2(dist + 1.0) if mrm else s_a * (dist / d_cap) ** 2
            c += pair_constant + fixed[m, n]
            if c >= s_a:
                out[m, n] = s_a
                continue
            for q in range(len(len_w)):
                v = len_w[q] * abs(len_a[m, q] - s * len_b[n, q]) + 1.0
                if v == v:
                    c += math.log2(v)
            for q in range(len(t_w)):
                if t_ok[q, m, n]:
                    c += math.log2(t_w[q] * abs(_wrap1(t_diff[q, m, n] - theta, t_per[q]))
                                   + 1.0)
            for g in range(len(g_w)):
                if not g_lacks[g, m, n]:
                    c += math.log2(g_w[g] * _group_error(g, m, n, theta, g_diff, g_ok,
                                                         g_anan, g_bnan) + 1.0)
            out[m, n] = min(c, s_a)
            best = min(best, out[m, n])
        saved += s_a - best
        if base - saved - (M - 1 - m) * most > budget:
            return False
    return True


def _bits(problem: _Problem, costs: np.ndarray, rows: Any, cols: Any) -> float:
    """L + sum of matched pair costs + (N - N_m) S_a (pair costs include N_m log2 M)."""
    return float(problem.length + costs[rows, cols].sum()
                 + (problem.N - len(rows)) * problem.s_a)


def _match_at(p: _Problem, transform: Transform, **info: Any) -> Match:
    costs = p.cost_matrix(transform.z, complex(transform.tu, transform.tv))
    bits, rows, cols = p.assignment(costs)
    return Match(transform=transform, pairs=[(int(r), int(k)) for r, k in zip(rows, cols)],
                 bits=bits, pair_bits=[float(costs[r, k]) for r, k in zip(rows, cols)],
                 no_match_bits=p.no_match_bits, **info)


# ----------------------------------------------------------------------------------------
# Public faces of the cost model
# ----------------------------------------------------------------------------------------
def pair_costs(model: FeatureSet, data: FeatureSet, transform: Transform, *, s_a: float = 5.5,
               weights: Any = None, model_term: bool = False,
               criterion: str = "mrm") -> np.ndarray:
    """The (M, N) capped pair costs min(S_p, S_a) in bits under ``transform``.

    Parameters
    ----------
    model, data : FeatureSet
    transform : Transform
        Data frame -> model frame.
    s_a, weights, model_term, criterion
        As for :func:`host.matching.mrm.match`.

    Returns
    -------
    numpy.ndarray, shape (M, N)

    Raises
    ------
    UserError
        Degenerate feature sets or options (as for ``match``).

    Examples
    --------
    >>> m = FeatureSet([[0, 0], [3, 4]]); d = FeatureSet([[0, 0], [3, 4]])
    >>> pair_costs(m, d, Transform(0, 0, 0, 1)).round(3).tolist()
    [[0.0, 2.585], [2.585, 0.0]]
    """
    p = _Problem(model, data, s_a=s_a, weights=weights, length=0.0, model_term=model_term,
                 criterion=criterion)
    return p.cost_matrix(transform.z, complex(transform.tu, transform.tv))


def padded_assignment(costs: Any, s_a: float) -> tuple[float, list[tuple[int, int]]]:
    """The 1989 report's padded assignment (section 4.2) of an (M, N) matrix of pair costs.

    Costs are capped at ``s_a``; the graph is padded to N' = max(M, N) with extra model
    nodes at weight ``s_a`` (unmodelled data) and extra data nodes at weight 0 (missing
    model features); the assignment is solved with
    :func:`scipy.optimize.linear_sum_assignment`.

    Parameters
    ----------
    costs : array_like, shape (M, N)
    s_a : float

    Returns
    -------
    total : float
        Sum of the chosen arc weights (the representation size up to the constant terms).
    pairs : list of (int, int)
        The arcs of weight < ``s_a``: the correspondences (model index, data index).

    Examples
    --------
    Three model features, two data features: model 0 takes data 0 (1.0), model 2 takes
    data 1 (0.4) and model 1 is missing (an extra data node, 0):

    >>> padded_assignment([[1.0, 9.0], [9.0, 2.0], [0.5, 0.4]], 5.5)
    (1.4, [(0, 0), (2, 1)])
    """
    c = np.minimum(np.asarray(costs, dtype=float), s_a)
    m, n = c.shape
    size = max(m, n)
    padded = np.zeros((size, size))
    padded[:m, :n] = c
    padded[m:, :n] = s_a            # extra model nodes: the data feature is unmodelled
    padded[:m, n:] = 0.0            # extra data nodes: the model feature is missing
    rows, cols = linear_sum_assignment(padded)
    total = float(padded[rows, cols].sum())
    pairs = [(int(r), int(k)) for r, k in zip(rows, cols) if r < m and k < n and c[r, k] < s_a]
    return total, pairs


def representation_size(model: FeatureSet, data: FeatureSet, transform: Transform, *,
                        s_a: float = 5.5, weights: Any = None, length: float = 0.0,
                        model_term: bool = False, criterion: str = "mrm") -> Match:
    """s(p) for a given transform, with its optimal correspondence, as a :class:`Match`.

    Parameters
    ----------
    model, data : FeatureSet
    transform : Transform
        Data frame -> model frame.
    s_a, weights, length, model_term, criterion
        As for :func:`host.matching.mrm.match`.

    Returns
    -------
    Match
        ``method`` is ``"given"``.

    Raises
    ------
    UserError
        Degenerate feature sets or options (as for ``match``).

    Examples
    --------
    >>> m = representation_size(FeatureSet([[0, 0], [10, 0]]),
    ...                         FeatureSet([[0, 0], [10, 3], [50, 50]]), Transform(0, 0, 0, 1))
    >>> m.bits, sorted(m.pairs)
    (7.5, [(0, 0), (1, 1)])
    """
    p = _Problem(model, data, s_a=s_a, weights=weights, length=length,
                 model_term=model_term, criterion=criterion)
    return _match_at(p, transform, method="given")
