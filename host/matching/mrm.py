"""Minimum representation matching (the seed paper's first part, sections 2-5).

A :class:`FeatureSet` holds N features: positions, numeric attributes (NaN where a feature
lacks one) and symbolic kinds.  :func:`match` finds the similarity transform T and the
one-to-one correspondence between model and data features that give the smallest
representation size (in bits)::

    s(p) = L + N_m log2 M + sum over matched pairs [ log2(|(x', y') - (x, y)| + 1)
           + sum_j log2(w_j E_j + 1) ] + (N - N_m) S_a

where (x', y') = s R(theta) (u, v) + (t_u, t_v) is a data position mapped into the model
frame.  A pair's cost is capped at S_a (leaving the data feature unmodelled is cheaper), and
features of different kinds never match.  For a fixed T the correspondence is the paper's
padded assignment (section 4.2), solved with :func:`scipy.optimize.linear_sum_assignment`.

The transform is searched over the paper's two-on-two transforms (section 4.1): every
unordered pair of model features mapped exactly onto every ordered pair of data features of
the same kinds.  ``method="naive"`` solves an assignment for every one of them (the paper's
algorithm as written, the reference); ``method="exact"`` returns the same minimum with far
fewer assignments, using a precomputed lookup of lower bounds on the distance to the nearest
data feature (the paper's section 4.4, item 1), a valid lower bound on each candidate's
representation size evaluated feature by feature with early exit, long-baseline model pairs
first, and exact pruning against the best size found so far.  ``method="approximate"``
prescreens candidates (section 4.4, item 3) and reports how many bits it may be above the
optimum.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from host.errors import UserError

__all__ = [
    "ROLES",
    "Attribute",
    "FeatureSet",
    "Match",
    "Recognition",
    "Transform",
    "match",
    "match_all",
    "padded_assignment",
    "pair_costs",
    "recognize",
    "representation_size",
    "two_on_two",
]

#: Attribute roles: how an attribute behaves under the transform T (data -> model frame).
#: ``plain`` is invariant (e.g. the number of segments entering a vertex), ``length``
#: scales by s, ``angle`` turns by theta (period 2 pi; angles sharing a ``group`` are one
#: set, e.g. the directions of the segments entering a vertex), ``slope`` turns by theta
#: (period pi).
ROLES = ("plain", "length", "angle", "slope")

FORMAT_NAME = "ais5000-features"
FORMAT_VERSION = 1
_EPS = 1e-9


# ----------------------------------------------------------------------------------------
# Feature sets
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Attribute:
    """What one attribute column is.

    Parameters
    ----------
    name : str
        Column name (unique within a feature set).
    role : {"plain", "length", "angle", "slope"}
        How it transforms with T (see :data:`ROLES`).
    weight : float
        The default weight w_j in ``log2(w_j E_j + 1)``; :func:`match` may override it.
    group : str or None
        Angle columns with the same group form one set of entering angles, compared as a
        set (each angle against the nearest angle of the other feature, both ways, halved).
    """

    name: str
    role: str = "plain"
    weight: float = 1.0
    group: str | None = None

    def __post_init__(self):
        if self.role not in ROLES:
            raise UserError(f"attribute {self.name!r}: role {self.role!r} is not one of "
                            f"{', '.join(ROLES)}")
        if not (isinstance(self.weight, (int, float)) and math.isfinite(self.weight)
                and self.weight >= 0):
            raise UserError(f"attribute {self.name!r}: weight {self.weight!r} must be a "
                            "finite number >= 0")
        if self.group is not None and self.role != "angle":
            raise UserError(f"attribute {self.name!r}: only angle attributes form groups")


class FeatureSet:
    """N attributed features: positions, numeric attributes and kinds.

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Positions; must be finite.
    attributes : array_like, shape (N, K), optional
        Numeric attributes; NaN where a feature lacks one (a lacking attribute adds nothing
        to a pair's cost); infinities are rejected.
    kinds : sequence of str, optional
        One label per feature (default ``"feature"``); different kinds never match.
    attribute_info : sequence of Attribute or dict, optional
        One per column: name, role, weight, group.  Default: plain columns ``a0, a1, ...``
        with weight 1.

    Examples
    --------
    >>> fs = FeatureSet([[0, 0], [10, 0], [0, 5]], attributes=[[4.0], [float("nan")], [2.0]],
    ...                 kinds=["vertex", "segment", "vertex"],
    ...                 attribute_info=[Attribute("length", "length", 0.5)])
    >>> len(fs), fs.attribute_names
    (3, ('length',))
    """

    def __init__(self, xy, *, attributes=None, kinds=None, attribute_info=None,
                 _check_columns: bool = True):
        try:
            xy = np.array(xy, dtype=float)
        except (TypeError, ValueError) as exc:
            raise UserError(f"feature positions are not numbers ({exc})") from None
        if xy.size == 0:
            xy = xy.reshape(0, 2)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise UserError(f"feature positions must be an (N, 2) array, got shape {xy.shape}")
        bad = ~np.isfinite(xy).all(axis=1)
        if bad.any():
            raise UserError(f"feature {int(np.argmax(bad))}: position {xy[bad][0].tolist()} "
                            "is not finite")
        n = len(xy)
        if attributes is None:
            attributes = np.zeros((n, 0))
        try:
            attributes = np.array(attributes, dtype=float)
        except (TypeError, ValueError) as exc:
            raise UserError(f"feature attributes are not numbers ({exc})") from None
        if attributes.ndim == 1 and n > 0 and attributes.size == n:
            attributes = attributes.reshape(n, 1)
        if attributes.size == 0 and not (attributes.ndim == 2 and attributes.shape[0] == n):
            attributes = np.zeros((n, 0))
        if attributes.ndim != 2 or attributes.shape[0] != n:
            raise UserError(f"feature attributes must be an ({n}, K) array, got shape "
                            f"{attributes.shape}")
        if np.isinf(attributes).any():
            r, c = np.argwhere(np.isinf(attributes))[0]
            raise UserError(f"feature {r}: attribute column {c} is infinite")
        k = attributes.shape[1]
        if attribute_info is None:
            info = tuple(Attribute(f"a{c}") for c in range(k))
        else:
            info = tuple(a if isinstance(a, Attribute) else Attribute(**a)
                         for a in attribute_info)
        if len(info) != k:
            raise UserError(f"{k} attribute columns but {len(info)} attribute descriptions")
        names = [a.name for a in info]
        if len(set(names)) != len(names):
            raise UserError(f"attribute names repeat: {names}")
        if _check_columns and n > 0:
            empty = np.isnan(attributes).all(axis=0)
            for c in range(k):
                group = info[c].group
                if group is None and empty[c]:
                    raise UserError(f"attribute column {names[c]!r} has no values "
                                    "(all NaN); drop it")
                # one column of a set of angles may be empty (no vertex has that many)
                if group is not None and all(empty[q] for q in range(k)
                                             if info[q].group == group):
                    raise UserError(f"attribute group {group!r} has no values (all NaN); "
                                    "drop it")
        if kinds is None:
            kinds = ["feature"] * n
        kinds = [str(x) for x in kinds]
        if len(kinds) != n:
            raise UserError(f"{n} features but {len(kinds)} kinds")
        self.xy = xy
        self.xy.setflags(write=False)
        self.attributes = attributes
        self.attributes.setflags(write=False)
        self.kinds = tuple(kinds)
        self.attribute_info = info

    # -- basic protocol --------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.xy)

    def __repr__(self) -> str:
        kinds = sorted(set(self.kinds))
        return (f"FeatureSet({len(self)} features, kinds {kinds}, attributes "
                f"{list(self.attribute_names)})")

    def __eq__(self, other) -> bool:
        if not isinstance(other, FeatureSet):
            return NotImplemented
        return (np.array_equal(self.xy, other.xy)
                and np.array_equal(self.attributes, other.attributes, equal_nan=True)
                and self.kinds == other.kinds and self.attribute_info == other.attribute_info)

    @property
    def attribute_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.attribute_info)

    def subset(self, index) -> FeatureSet:
        """The features at ``index`` (an index array or boolean mask), same attribute schema."""
        index = np.asarray(index)
        if index.dtype == bool:
            index = np.flatnonzero(index)
        return FeatureSet(self.xy[index], attributes=self.attributes[index],
                          kinds=[self.kinds[i] for i in index],
                          attribute_info=self.attribute_info, _check_columns=False)

    def select_attributes(self, names: Iterable[str]) -> FeatureSet:
        """The same features with only the named attribute columns (in that order)."""
        names = list(names)
        cols = []
        for n in names:
            if n not in self.attribute_names:
                raise UserError(f"no attribute named {n!r} (have {list(self.attribute_names)})")
            cols.append(self.attribute_names.index(n))
        return FeatureSet(self.xy, attributes=self.attributes[:, cols], kinds=self.kinds,
                          attribute_info=[self.attribute_info[c] for c in cols],
                          _check_columns=False)

    def without_attributes(self) -> FeatureSet:
        """Positions and kinds only."""
        return self.select_attributes([])

    def of_kinds(self, kinds: Iterable[str]) -> FeatureSet:
        """Only the features whose kind is in ``kinds``."""
        kinds = set(kinds)
        return self.subset(np.array([k in kinds for k in self.kinds], dtype=bool))

    def transformed(self, transform: Transform) -> FeatureSet:
        """The features mapped by ``transform`` (positions, lengths and angles alike)."""
        z = transform.z
        p = self.xy[:, 0] + 1j * self.xy[:, 1]
        q = z * p + complex(transform.tu, transform.tv)
        attrs = self.attributes.copy()
        for c, a in enumerate(self.attribute_info):
            if a.role == "length":
                attrs[:, c] *= transform.s
            elif a.role == "angle":
                attrs[:, c] = np.mod(attrs[:, c] + transform.theta, 2 * np.pi)
            elif a.role == "slope":
                attrs[:, c] = np.mod(attrs[:, c] + transform.theta, np.pi)
        return FeatureSet(np.column_stack([q.real, q.imag]), attributes=attrs,
                          kinds=self.kinds, attribute_info=self.attribute_info,
                          _check_columns=False)

    # -- JSON ------------------------------------------------------------------------------
    def to_json(self) -> dict:
        """A JSON-ready dict (NaN attributes become ``null``)."""
        values = [[None if math.isnan(v) else float(v) for v in row]
                  for row in self.attributes]
        return {
            "format": FORMAT_NAME, "version": FORMAT_VERSION,
            "xy": self.xy.tolist(), "kinds": list(self.kinds),
            "attributes": {
                "columns": [{"name": a.name, "role": a.role, "weight": a.weight,
                             "group": a.group} for a in self.attribute_info],
                "values": values,
            },
        }

    @classmethod
    def from_json(cls, obj, *, where: str = "feature JSON") -> FeatureSet:
        """Build a feature set from :meth:`to_json` output; bad content is a UserError."""
        if not isinstance(obj, dict) or obj.get("format") != FORMAT_NAME:
            raise UserError(f"{where}: not an {FORMAT_NAME} file (no \"format\": "
                            f"\"{FORMAT_NAME}\")")
        if obj.get("version") != FORMAT_VERSION:
            raise UserError(f"{where}: format version {obj.get('version')!r}, this program "
                            f"reads version {FORMAT_VERSION}")
        try:
            xy = obj["xy"]
            kinds = obj.get("kinds")
            attrs = obj.get("attributes") or {"columns": [], "values": None}
            columns = attrs.get("columns", [])
            values = attrs.get("values")
            info = [Attribute(c["name"], c.get("role", "plain"), c.get("weight", 1.0),
                              c.get("group")) for c in columns]
        except (KeyError, TypeError, AttributeError) as exc:
            raise UserError(f"{where}: malformed feature file ({exc!r})") from None
        if values is None or len(info) == 0:
            arr = None
        else:
            arr = [[math.nan if v is None else v for v in row] for row in values]
        try:
            return cls(xy, attributes=arr if arr is not None else None, kinds=kinds,
                       attribute_info=info if arr is not None else None)
        except UserError as exc:
            raise UserError(f"{where}: {exc}") from None

    def save(self, path: str | os.PathLike) -> None:
        """Write the feature set as JSON, atomically."""
        from host.files import atomic_write_json

        atomic_write_json(path, self.to_json())

    @classmethod
    def load(cls, path: str | os.PathLike) -> FeatureSet:
        """Read a feature set written by :meth:`save`."""
        try:
            with open(path, encoding="utf-8") as f:
                obj = json.load(f)
        except FileNotFoundError:
            raise UserError(f"{path}: no such file") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise UserError(f"{path}: cannot read it as JSON ({exc})") from None
        return cls.from_json(obj, where=str(path))


# ----------------------------------------------------------------------------------------
# Transforms
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Transform:
    """A similarity T mapping data positions (u, v) into the model frame:
    (x', y') = s R(theta) (u, v) + (tu, tv).

    Examples
    --------
    >>> T = Transform(1.0, 2.0, math.pi / 2, 2.0)
    >>> np.round(T.apply([[1.0, 0.0]]), 9).tolist()
    [[1.0, 4.0]]
    """

    tu: float
    tv: float
    theta: float
    s: float

    @property
    def z(self) -> complex:
        return self.s * complex(math.cos(self.theta), math.sin(self.theta))

    @classmethod
    def from_complex(cls, z: complex, t: complex) -> Transform:
        return cls(float(t.real), float(t.imag), float(math.atan2(z.imag, z.real)),
                   float(abs(z)))

    def apply(self, uv) -> np.ndarray:
        """Map (K, 2) data positions into the model frame."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        q = self.z * (uv[:, 0] + 1j * uv[:, 1]) + complex(self.tu, self.tv)
        return np.column_stack([q.real, q.imag])

    def inverse(self) -> Transform:
        zi = 1 / self.z
        ti = -zi * complex(self.tu, self.tv)
        return Transform.from_complex(zi, ti)

    def as_dict(self) -> dict:
        return {"tu": self.tu, "tv": self.tv, "theta": self.theta, "s": self.s}


def two_on_two(model_xy, data_xy) -> Transform:
    """The similarity mapping data points (u_a, u_b) exactly onto model points (x_i, x_j).

    Examples
    --------
    >>> T = two_on_two([[0, 0], [0, 2]], [[1, 1], [2, 1]])
    >>> round(T.s, 9), round(T.theta, 9)
    (2.0, 1.570796327)
    """
    m = np.asarray(model_xy, dtype=float)
    d = np.asarray(data_xy, dtype=float)
    xi, xj = complex(*m[0]), complex(*m[1])
    ua, ub = complex(*d[0]), complex(*d[1])
    if ub == ua or xj == xi:
        raise UserError("a two-on-two transform needs two distinct points on each side")
    z = (xj - xi) / (ub - ua)
    return Transform.from_complex(z, xi - z * ua)


# ----------------------------------------------------------------------------------------
# Representation size
# ----------------------------------------------------------------------------------------
class _Problem:
    """A model and a data set prepared for matching: validated, with weights resolved."""

    def __init__(self, model: FeatureSet, data: FeatureSet, *, s_a: float, weights,
                 length: float, model_term: bool, criterion: str):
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
        if not (isinstance(s_a, (int, float)) and math.isfinite(s_a) and s_a > 0):
            raise UserError(f"S_a must be a finite number of bits > 0, got {s_a!r}")
        if not math.isfinite(length):
            raise UserError(f"L must be finite, got {length!r}")
        if criterion not in ("mrm", "mse"):
            raise UserError(f"criterion must be 'mrm' or 'mse', got {criterion!r}")
        self.model, self.data = model, data
        self.s_a = float(s_a)
        self.length = float(length)
        self.criterion = criterion
        self.M, self.N = len(model), len(data)
        # the cost of naming which model feature a data feature is (N_m log2 M), per pair
        self.pair_constant = math.log2(self.M) if model_term else 0.0
        # distance at which a pair's position cost alone reaches S_a
        self.d_cap = 2.0 ** self.s_a - 1.0
        info = model.attribute_info
        w = np.array([a.weight for a in info], dtype=float)
        if weights is not None:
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
        self.weights = w
        for c, a in enumerate(info):
            if a.group is not None:
                cols_g = [q for q, b in enumerate(info) if b.group == a.group]
                m_empty = np.isnan(model.attributes[:, cols_g]).all()
                d_empty = np.isnan(data.attributes[:, cols_g]).all()
            else:
                m_empty = np.isnan(model.attributes[:, c]).all()
                d_empty = np.isnan(data.attributes[:, c]).all()
            if w[c] > 0 and (m_empty or d_empty):
                side = "model" if m_empty else "data"
                raise UserError(f"attribute {a.group or a.name!r} has no values in the "
                                f"{side}; drop it or give it weight 0")
        # columns by role (weight-0 columns are dropped: they cost nothing)
        self.cols = {r: [c for c, a in enumerate(info) if a.role == r and a.group is None
                         and w[c] > 0] for r in ROLES}
        groups: dict[str, list[int]] = {}
        for c, a in enumerate(info):
            if a.group is not None:
                groups.setdefault(a.group, []).append(c)
        self.groups = [(cols, float(w[cols].max())) for cols in groups.values()
                       if w[cols].max() > 0]
        self.has_attributes = any(self.cols[r] for r in ROLES) or bool(self.groups)
        kinds = sorted(set(model.kinds) | set(data.kinds))
        code = {k: i for i, k in enumerate(kinds)}
        self.mkind = np.array([code[k] for k in model.kinds], dtype=np.int64)
        self.dkind = np.array([code[k] for k in data.kinds], dtype=np.int64)
        self.same_kind = self.mkind[:, None] == self.dkind[None, :]
        self.mz = model.xy[:, 0] + 1j * model.xy[:, 1]
        self.dz = data.xy[:, 0] + 1j * data.xy[:, 1]
        self.no_match_bits = self.length + self.N * self.s_a

    def position_cost(self, dist):
        if self.criterion == "mrm":
            return np.log2(dist + 1.0)
        return self.s_a * (dist / self.d_cap) ** 2

    def _prepare_attributes(self):
        """Everything of the attribute cost that does not depend on T, computed once."""
        A, B, w = self.model.attributes, self.data.attributes, self.weights
        fixed = np.zeros((self.M, self.N))
        for c in self.cols["plain"]:
            term = np.log2(w[c] * np.abs(A[:, c, None] - B[None, :, c]) + 1.0)
            fixed += np.where(np.isnan(term), 0.0, term)
        self._fixed = fixed
        self._turning = []          # (difference model - data, period, weight, valid mask)
        for role, period in (("angle", 2 * np.pi), ("slope", np.pi)):
            for c in self.cols[role]:
                diff = A[:, c, None] - B[None, :, c]
                ok = ~np.isnan(diff)
                self._turning.append((np.where(ok, diff, 0.0), period, w[c], ok))
        self._groups = []
        for cols, wg in self.groups:
            a, b = A[:, cols], B[:, cols]
            diff = a[:, None, :, None] - b[None, :, None, :]            # (M, N, k, k)
            ok = ~np.isnan(diff)
            lacks = np.isnan(a).all(axis=1)[:, None] | np.isnan(b).all(axis=1)[None, :]
            self._groups.append((np.where(ok, diff, 0.0), ok, np.isnan(a)[:, None, :],
                                 np.isnan(b)[None, :, :], lacks, wg))

    def attribute_cost(self, s: float, theta: float) -> np.ndarray | float:
        """The (M, N) sum over attributes of log2(w_j E_j + 1) under T = (s, theta)."""
        if not self.has_attributes:
            return 0.0
        if not hasattr(self, "_fixed"):
            self._prepare_attributes()
        A, B, w = self.model.attributes, self.data.attributes, self.weights
        total = self._fixed.copy()
        for c in self.cols["length"]:
            term = np.log2(w[c] * np.abs(A[:, c, None] - s * B[None, :, c]) + 1.0)
            total += np.where(np.isnan(term), 0.0, term)
        for diff, period, wj, ok in self._turning:
            err = np.abs(_wrap(diff - theta, period))
            total += np.where(ok, np.log2(wj * err + 1.0), 0.0)
        for diff, ok, a_nan, b_nan, lacks, wg in self._groups:
            d = np.where(ok, np.abs(_wrap(diff - theta, 2 * np.pi)), np.inf)
            ab = np.where(a_nan, 0.0, d.min(axis=3))             # each model angle's nearest
            ba = np.where(b_nan, 0.0, d.min(axis=2))             # each data angle's nearest
            err = 0.5 * (ab.sum(axis=2) + ba.sum(axis=2))
            total += np.where(lacks, 0.0, np.log2(wg * err + 1.0))
        return total

    def cost_matrix(self, z: complex, t: complex) -> np.ndarray:
        """Pair costs min(S_p, S_a) for the transform x' = z u + t (capped; kinds respected)."""
        mapped = z * self.dz + t
        dist = np.abs(mapped[None, :] - self.mz[:, None])
        c = self.position_cost(dist) + self.pair_constant
        if self.has_attributes:
            c = c + self.attribute_cost(abs(z), math.atan2(z.imag, z.real))
        c = np.where(self.same_kind, c, self.s_a)
        return np.minimum(c, self.s_a)

    def assignment(self, costs: np.ndarray):
        """The optimal correspondence for capped costs: (bits, pairs) (rectangular form)."""
        saving = costs - self.s_a                      # <= 0; 0 means "better unmatched"
        rows, cols = linear_sum_assignment(saving)
        keep = costs[rows, cols] < self.s_a
        rows, cols = rows[keep], cols[keep]
        bits = _bits(self, costs, rows, cols)
        return bits, rows, cols


def _bits(problem: _Problem, costs, rows, cols) -> float:
    """L + sum of matched pair costs + (N - N_m) S_a (pair costs include N_m log2 M)."""
    return float(problem.length + costs[rows, cols].sum()
                 + (problem.N - len(rows)) * problem.s_a)


def _wrap(x, period):
    """x reduced to [-period/2, period/2] (NaN stays NaN)."""
    return x - period * np.rint(x / period)


def _check_coincident(fs: FeatureSet, name: str) -> None:
    order = np.lexsort((fs.xy[:, 1], fs.xy[:, 0]))
    xy = fs.xy[order]
    same = (np.diff(xy, axis=0) == 0).all(axis=1)
    if same.any():
        k = int(np.argmax(same))
        i, j = sorted((int(order[k]), int(order[k + 1])))
        raise UserError(f"the {name} has coincident features {i} and {j} at "
                        f"{fs.xy[i].tolist()}; merge or drop one")
    span = np.ptp(fs.xy, axis=0).max()
    if span == 0:  # pragma: no cover - caught above for N >= 2
        raise UserError(f"the {name} has zero extent")


def pair_costs(model: FeatureSet, data: FeatureSet, transform: Transform, *, s_a: float = 5.5,
               weights=None, model_term: bool = False, criterion: str = "mrm") -> np.ndarray:
    """The (M, N) capped pair costs min(S_p, S_a) in bits under ``transform``.

    Examples
    --------
    >>> m = FeatureSet([[0, 0], [3, 4]]); d = FeatureSet([[0, 0], [3, 4]])
    >>> pair_costs(m, d, Transform(0, 0, 0, 1)).round(3).tolist()
    [[0.0, 2.585], [2.585, 0.0]]
    """
    p = _Problem(model, data, s_a=s_a, weights=weights, length=0.0, model_term=model_term,
                 criterion=criterion)
    return p.cost_matrix(transform.z, complex(transform.tu, transform.tv))


def padded_assignment(costs, s_a: float):
    """The paper's padded assignment (section 4.2) of an (M, N) matrix of pair costs.

    Costs are capped at ``s_a``; the graph is padded to N' = max(M, N) with extra model
    nodes at weight ``s_a`` (unmodelled data) and extra data nodes at weight 0 (missing
    model features); the assignment is solved with
    :func:`scipy.optimize.linear_sum_assignment`.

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
                        s_a: float = 5.5, weights=None, length: float = 0.0,
                        model_term: bool = False, criterion: str = "mrm") -> Match:
    """s(p) for a given transform, with its optimal correspondence, as a :class:`Match`."""
    p = _Problem(model, data, s_a=s_a, weights=weights, length=length,
                 model_term=model_term, criterion=criterion)
    return _match_at(p, transform, method="given")


def _match_at(p: _Problem, transform: Transform, **info) -> Match:
    costs = p.cost_matrix(transform.z, complex(transform.tu, transform.tv))
    bits, rows, cols = p.assignment(costs)
    return Match(transform=transform, pairs=[(int(r), int(k)) for r, k in zip(rows, cols)],
                 bits=bits, pair_bits=[float(costs[r, k]) for r, k in zip(rows, cols)],
                 no_match_bits=p.no_match_bits, **info)


# ----------------------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------------------
@dataclass
class Match:
    """The result of matching a model to data.

    Attributes
    ----------
    transform : Transform
        Maps data positions into the model frame.
    pairs : list of (int, int)
        Correspondences (model index, data index).
    bits : float
        The representation size s(p).
    pair_bits : list of float
        Each pair's cost (position + attributes [+ log2 M]).
    no_match_bits : float
        L + N S_a: the size with every data feature unmodelled.
    method : str
    candidates : int
        Two-on-two transforms in the (restricted) search space.
    assignments : int
        Assignments actually solved.
    gap_bits : float
        How far ``bits`` may be above the best two-on-two size: 0 for ``exact`` and
        ``naive``; a guaranteed bound for ``approximate``.
    refined : bool
        Whether local minimisation lowered the size below the best two-on-two transform.
    two_on_two_bits : float
        The best two-on-two size before refinement.
    """

    transform: Transform
    pairs: list
    bits: float
    pair_bits: list = field(default_factory=list)
    no_match_bits: float = math.nan
    method: str = "exact"
    candidates: int = 0
    assignments: int = 0
    gap_bits: float = 0.0
    refined: bool = False
    two_on_two_bits: float = math.nan
    wall_s: float = 0.0

    @property
    def n_matched(self) -> int:
        return len(self.pairs)

    def as_dict(self) -> dict:
        return {"transform": self.transform.as_dict(), "pairs": [list(p) for p in self.pairs],
                "bits": self.bits, "pair_bits": self.pair_bits,
                "no_match_bits": self.no_match_bits, "n_matched": self.n_matched,
                "method": self.method, "candidates": self.candidates,
                "assignments": self.assignments, "gap_bits": self.gap_bits,
                "refined": self.refined, "two_on_two_bits": self.two_on_two_bits,
                "wall_s": self.wall_s}


@dataclass
class Recognition:
    """Which model of a library is present (``name`` None: no model), by minimum size."""

    name: object
    bits: float
    no_model_bits: float
    hypotheses: dict
    match: Match | None


# ----------------------------------------------------------------------------------------
# Candidate two-on-two transforms
# ----------------------------------------------------------------------------------------
class _Candidates:
    """The two-on-two transforms, by model pair: z = (x_j - x_i)/(u_b - u_a), t = x_i - z u_a.

    Model pairs are unordered (i < j), data pairs ordered (a != b), kinds must agree
    (kind(i) = kind(a), kind(j) = kind(b)); optional bounds on scale, rotation and
    translation restrict the set (the paper's section 4.4, item 2).
    """

    def __init__(self, p: _Problem, scale=None, rotation=None, translation=None):
        self.p = p
        M, N = p.M, p.N
        ii, jj = np.triu_indices(M, 1)
        aa, bb = np.nonzero(~np.eye(N, dtype=bool))
        self.ii, self.jj = ii, jj
        self.aa, self.bb = aa, bb
        self.du = p.dz[bb] - p.dz[aa]                     # data pair vectors (Q,)
        # model pairs longest first: their transforms are the least sensitive to noise
        dm = p.mz[jj] - p.mz[ii]
        self.pair_order = np.argsort(-np.abs(dm), kind="stable")
        self.dm = dm
        self.scale = _check_range(scale, "scale", positive=True)
        self.rotation = _check_range(rotation, "rotation")
        if translation is not None:
            try:
                (a, b), (c, d) = translation
            except (TypeError, ValueError):
                raise UserError("translation bounds must be ((tu_min, tu_max), "
                                "(tv_min, tv_max))") from None
            self.translation = (_check_range((a, b), "translation tu"),
                                _check_range((c, d), "translation tv"))
        else:
            self.translation = None
        # data pairs by kinds
        self.kind_pairs = {}
        for key in set(zip(p.dkind[aa].tolist(), p.dkind[bb].tolist())):
            sel = np.flatnonzero((p.dkind[aa] == key[0]) & (p.dkind[bb] == key[1]))
            self.kind_pairs[key] = sel

    def for_model_pair(self, k: int):
        """(data pair indices, z, t) of the candidates for model pair k (restricted)."""
        p = self.p
        i, j = self.ii[k], self.jj[k]
        sel = self.kind_pairs.get((int(p.mkind[i]), int(p.mkind[j])))
        if sel is None or len(sel) == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0, complex), np.zeros(0, complex)
        z = self.dm[k] / self.du[sel]
        keep = np.ones(len(sel), dtype=bool)
        if self.scale is not None:
            s = np.abs(z)
            keep &= (s >= self.scale[0]) & (s <= self.scale[1])
        if self.rotation is not None:
            lo, hi = self.rotation
            th = np.angle(z)
            keep &= np.mod(th - lo, 2 * np.pi) <= (hi - lo) + 1e-12
        t = p.mz[i] - z * p.dz[self.aa[sel]]
        if self.translation is not None:
            (a, b), (c, d) = self.translation
            keep &= (t.real >= a) & (t.real <= b) & (t.imag >= c) & (t.imag <= d)
        return sel[keep], z[keep], t[keep]

    def count(self) -> int:
        return int(sum(len(self.for_model_pair(k)[0]) for k in range(len(self.ii))))


def _check_range(r, name, positive=False):
    if r is None:
        return None
    try:
        lo, hi = (float(r[0]), float(r[1]))
    except (TypeError, ValueError, IndexError):
        raise UserError(f"{name} bounds must be (low, high), got {r!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise UserError(f"{name} bounds must be finite with low <= high, got {r!r}")
    if positive and lo <= 0:
        raise UserError(f"{name} bounds must be > 0 (a zero scale maps everything to a "
                        f"point), got {r!r}")
    return (lo, hi)


# ----------------------------------------------------------------------------------------
# The lookup of lower bounds (the paper's precomputed arrays, section 4.4 item 1)
# ----------------------------------------------------------------------------------------
ATTRIBUTE_BINS = 8          # data features are split into classes by a key attribute
MAX_PLAIN_CLASSES = 8
#: Below this many model-data pairs the class split costs more lookups than it saves
#: (measured: polygons of bench/fig7.py, M = 20, N = 43, run 2.6 times slower with it; camera
#: edge features, M = 43, N = 49, over 30 times faster).
CLASS_SPLIT_MIN_PAIRS = 1500


def _class_key(p: _Problem, kind: int):
    """The attribute that splits this kind's data features into classes for the bound:
    a turning attribute (slope, an angle, or a set of entering angles: the set's first
    angle) binned into ATTRIBUTE_BINS, else a plain attribute with few values, else none.
    Returns (column or group columns, role, weight) or None."""
    info, w = p.model.attribute_info, p.weights
    dsel = p.dkind == kind
    B = p.data.attributes[dsel]
    for c, a in enumerate(info):
        if a.group is None and a.role in ("slope", "angle") and w[c] > 0 \
                and not np.isnan(B[:, c]).all():
            return [c], a.role, float(w[c])
    for cols, wg in p.groups:
        if not np.isnan(B[:, cols[0]]).all():
            return list(cols), "group", float(wg)
    for c, a in enumerate(info):
        if a.group is None and a.role == "plain" and w[c] > 0:
            vals = np.unique(B[:, c][~np.isnan(B[:, c])])
            if 0 < len(vals) <= MAX_PLAIN_CLASSES:
                return [c], "plain", float(w[c])
    return None


class _NearestLookup:
    """The paper's precomputed lookup arrays (section 4.4, item 1), as lower bounds.

    The data features are split into classes: by kind, and within a kind by a key
    attribute (:func:`_class_key`).  Per class, a grid over the data's bounding box holds a
    lower bound on the distance from any point of a cell to the class's nearest feature:
    max(0, d(centre) - h/sqrt(2)).  A point outside the box at distance e from it is at
    least max(e, g - e) from every feature, where g is the value of the cell its projection
    onto the box falls in (triangle inequality).

    For every model feature, ``entries`` lists the classes it may pair with, each with a
    lower bound on the attribute cost for any data feature of the class: exact for a plain
    key (one value per class), and for a turning key the distance from the model's turned
    attribute to the class's bin, computed per candidate in the kernel.
    """

    def __init__(self, p: _Problem, cells: int = 160, total_cells: int = 150_000,
                 split: bool = True):
        from scipy.spatial import cKDTree

        xy = p.data.xy
        A = p.model.attributes
        classes = []            # (data indices, kind, key kind, value or bin, key)
        for kind in np.unique(p.dkind):
            idx = np.flatnonzero(p.dkind == kind)
            key = _class_key(p, int(kind)) if p.has_attributes and split else None
            if key is None:
                classes.append((idx, int(kind), None, None, None))
                continue
            cols, role, wk = key
            vals = p.data.attributes[idx, cols[0]]
            unknown = idx[np.isnan(vals)]
            if len(unknown):
                classes.append((unknown, int(kind), None, None, None))
            known, v = idx[~np.isnan(vals)], vals[~np.isnan(vals)]
            if role == "plain":
                for value in np.unique(v):
                    classes.append((known[v == value], int(kind), "plain", float(value), key))
            else:
                period = np.pi if role == "slope" else 2 * np.pi
                width = period / ATTRIBUTE_BINS
                b = np.minimum((np.mod(v, period) / width).astype(int), ATTRIBUTE_BINS - 1)
                for k in np.unique(b):
                    classes.append((known[b == k], int(kind), role,
                                    (k * width, (k + 1) * width, period), key))
        # finer grids for few classes, coarser for many: the lookup stays cheap to build
        cells = int(max(48, min(cells, math.sqrt(total_cells / len(classes)))))
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        span = max(float((hi - lo).max()), 1e-9)
        h = span / cells
        nx = int(math.floor((hi[0] - lo[0]) / h)) + 1
        ny = int(math.floor((hi[1] - lo[1]) / h)) + 1
        self.x0, self.y0, self.x1, self.y1, self.h = lo[0], lo[1], hi[0], hi[1], h
        self.nx, self.ny = nx, ny
        gx = lo[0] + (np.arange(nx) + 0.5) * h
        gy = lo[1] + (np.arange(ny) + 0.5) * h
        centres = np.stack(np.meshgrid(gx, gy), axis=-1).reshape(-1, 2)
        self.grid = np.full((len(classes), ny, nx), np.inf)
        for c, (idx, *_rest) in enumerate(classes):
            d, _ = cKDTree(xy[idx]).query(centres)
            self.grid[c] = np.maximum(0.0, d - h * math.sqrt(0.5) * (1 + 1e-9)
                                      - 1e-12).reshape(ny, nx)
        # per model feature: its entries (class, fixed cost, turning bin, model angles)
        ptr, e_class, e_fixed, e_lo, e_hi, e_period, e_w, e_ang = [0], [], [], [], [], [], \
            [], []
        for m in range(p.M):
            for c, (idx, kind, role, val, key) in enumerate(classes):
                if kind != p.mkind[m]:
                    continue
                fixed, lo_, hi_, per, wk = 0.0, 0.0, 0.0, 0.0, 0.0
                ang = [np.nan] * 4
                if role == "plain":
                    a = A[m, key[0][0]]
                    if not np.isnan(a):
                        fixed = math.log2(key[2] * abs(a - val) + 1.0)
                elif role is not None:
                    vals = A[m, key[0]]
                    vals = vals[~np.isnan(vals)][:4]
                    if len(vals):
                        lo_, hi_, per = val
                        # a set's error is half the sum both ways: at least half of the
                        # first data angle's distance to the nearest model angle
                        wk = key[2] * (0.5 if role == "group" else 1.0)
                        ang[:len(vals)] = vals.tolist()
                e_class.append(c)
                e_fixed.append(fixed)
                e_lo.append(lo_)
                e_hi.append(hi_)
                e_period.append(per)
                e_w.append(wk)
                e_ang.append(ang)
            ptr.append(len(e_class))
        self.ptr = np.array(ptr, dtype=np.int64)
        self.e_class = np.array(e_class, dtype=np.int64)
        self.e_fixed = np.array(e_fixed, dtype=float)
        self.e_lo = np.array(e_lo, dtype=float)
        self.e_hi = np.array(e_hi, dtype=float)
        self.e_period = np.array(e_period, dtype=float)
        self.e_w = np.array(e_w, dtype=float)
        self.e_ang = np.array(e_ang, dtype=float).reshape(-1, 4)
        self.n_classes = len(classes)


def _bound_kernel_py(a_idx, b_idx, dx, dy, rr, ri, model_len, model_angle, order, maxsav,
                     ptr, e_class, e_fixed, e_lo, e_hi, e_period, e_w, e_ang, grid,
                     x0, y0, x1, y1, h, nx, ny, table, inv_step, s_a, pair_constant, base,
                     budget, out):
    """Lower bounds on the representation size of the candidates of one model pair (i, j).

    Candidate q maps data pair (a, b) onto (i, j); model feature m then sits in the data
    frame at u_a + (u_b - u_a) r_m with r_m = (x_m - x_i) / (x_j - x_i), the scale is
    s = |x_j - x_i| / |u_b - u_a| and the rotation theta = arg(x_j - x_i) - arg(u_b - u_a).
    The bound is base - sum over model features of min(max saving, S_a - the least, over
    the data classes the feature may pair with, of cost(s * lower bound on the distance to
    the class's nearest feature) + lower bound on the attribute cost), each feature's
    saving taken at most once (the one-to-one constraint is relaxed, so the bound never
    exceeds the assignment's size).  Features are visited in ``order``; the loop stops
    once the bound exceeds ``budget`` (the partial bound is still valid).  ``table[k]`` is
    the position cost at distance k / inv_step (monotone, so flooring gives a lower bound).
    """
    total_max = 0.0
    for k in range(len(order)):
        total_max += maxsav[order[k]]
    ntab = len(table)
    for q in range(len(a_idx)):
        ax, ay = dx[a_idx[q]], dy[a_idx[q]]
        ex_, ey_ = dx[b_idx[q]] - ax, dy[b_idx[q]] - ay
        s = model_len / math.sqrt(ex_ * ex_ + ey_ * ey_)
        theta = model_angle - math.atan2(ey_, ex_)
        sav = 0.0
        remaining = total_max
        lb = base - remaining
        for k in range(len(order)):
            m = order[k]
            ms = maxsav[m]
            if ms <= 0.0:
                continue
            remaining -= ms
            px = ax + ex_ * rr[m] - ey_ * ri[m]
            py = ay + ex_ * ri[m] + ey_ * rr[m]
            ox = max(x0 - px, 0.0, px - x1)
            oy = max(y0 - py, 0.0, py - y1)
            e = math.sqrt(ox * ox + oy * oy)
            ix = int((min(max(px, x0), x1) - x0) / h)
            iy = int((min(max(py, y0), y1) - y0) / h)
            if ix >= nx:
                ix = nx - 1
            if iy >= ny:
                iy = ny - 1
            best = s_a
            for en in range(ptr[m], ptr[m + 1]):
                g = grid[e_class[en], iy, ix]
                d = max(e, g - e) * s
                t = int(d * inv_step)
                if t >= ntab:
                    continue
                cost = table[t] + e_fixed[en]
                if cost >= best:
                    continue
                if e_w[en] > 0.0:
                    per = e_period[en]
                    lo_, hi_ = e_lo[en], e_hi[en]
                    dmin = per
                    for z in range(4):
                        a = e_ang[en, z]
                        if a != a:          # NaN: no more model angles
                            break
                        x = (a - theta) % per
                        if x < 0.0:
                            x += per
                        if lo_ <= x <= hi_:
                            dist = 0.0
                        else:
                            d1 = abs(x - lo_)
                            d1 = min(d1, per - d1)
                            d2 = abs(x - hi_)
                            d2 = min(d2, per - d2)
                            dist = min(d1, d2)
                        if dist < dmin:
                            dmin = dist
                    # the set error wraps at half the period in the exact cost too
                    if dmin > per / 2:
                        dmin = per - dmin
                    cost += math.log2(e_w[en] * dmin * (1.0 - 1e-12) + 1.0)
                if cost < best:
                    best = cost
            sv = s_a - best - pair_constant
            if sv > ms:
                sv = ms
            if sv > 0.0:
                sav += sv
            lb = base - sav - remaining
            if lb > budget:
                break
        out[q] = lb


try:  # numba turns the bound loop into machine code; the Python loop is the fallback
    import numba as _numba

    _bound_kernel = _numba.njit(cache=True, nogil=True)(_bound_kernel_py)
except ImportError:  # pragma: no cover - numba is a dependency
    _bound_kernel = _bound_kernel_py


class _Bounder:
    """The lookup and the per-model-pair constants for :func:`_bound_kernel`."""

    TABLE_SIZE = 4096

    def __init__(self, p: _Problem, cands: _Candidates, class_bound: bool | None = None):
        self.p, self.cands = p, cands
        if class_bound is None:
            class_bound = p.M * p.N >= CLASS_SPLIT_MIN_PAIRS
        self.lookup = _NearestLookup(p, split=bool(class_bound))
        present = np.isin(p.mkind, p.dkind)
        self.maxsav = np.where(present, max(0.0, p.s_a - p.pair_constant), 0.0)
        # model features far from the centroid first: they move most under a wrong T
        r = np.abs(p.mz - p.mz.mean())
        self.order = np.argsort(-r, kind="stable").astype(np.int64)
        self.dx = np.ascontiguousarray(p.data.xy[:, 0])
        self.dy = np.ascontiguousarray(p.data.xy[:, 1])
        step = p.d_cap / self.TABLE_SIZE
        self.inv_step = 1.0 / step
        self.table = p.position_cost(np.arange(self.TABLE_SIZE) * step) * (1 - 1e-12)

    def bounds(self, k: int, sel: np.ndarray, budget: float,
               order: np.ndarray | None = None) -> np.ndarray:
        """Bounds for the candidates ``sel`` (data pair indices) of model pair k."""
        p, L, c = self.p, self.lookup, self.cands
        out = np.empty(len(sel))
        if len(sel) == 0:
            return out
        i, j = c.ii[k], c.jj[k]
        base_vec = p.mz[j] - p.mz[i]
        r = (p.mz - p.mz[i]) / base_vec
        _bound_kernel(c.aa[sel], c.bb[sel], self.dx, self.dy,
                      np.ascontiguousarray(r.real), np.ascontiguousarray(r.imag),
                      float(abs(base_vec)), float(np.angle(base_vec)),
                      self.order if order is None else order, self.maxsav,
                      L.ptr, L.e_class, L.e_fixed, L.e_lo, L.e_hi, L.e_period, L.e_w,
                      L.e_ang, L.grid, L.x0, L.y0, L.x1, L.y1, L.h, L.nx, L.ny,
                      self.table, self.inv_step, p.s_a, p.pair_constant, p.no_match_bits,
                      float(budget), out)
        return out


# ----------------------------------------------------------------------------------------
# Searches
# ----------------------------------------------------------------------------------------
def _search_naive(p: _Problem, cands: _Candidates):
    """Every two-on-two transform, an assignment each (the paper's padded form)."""
    best = (math.inf, None)
    n = 0
    for k in range(len(cands.ii)):
        sel, z, t = cands.for_model_pair(k)
        for zz, tt in zip(z.tolist(), t.tolist()):
            total, _ = padded_assignment(p.cost_matrix(zz, tt), p.s_a)
            n += 1
            bits = p.length + total
            if bits < best[0]:
                best = (bits, (zz, tt))
    return best, n, n


def _exact_evaluate(p: _Problem, z: complex, t: complex, budget: float):
    """The exact size of one candidate, or None when a cheap exact bound shows it cannot
    beat ``budget``; also reports whether an assignment had to be solved."""
    costs = p.cost_matrix(z, t)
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


def _search_exact(p: _Problem, cands: _Candidates, class_bound: bool | None = None):
    bounder = _Bounder(p, cands, bool(class_bound))
    n_models = len(cands.ii)
    best_bits, best_zt = math.inf, None
    n_cand = n_assign = 0
    budget = p.no_match_bits
    # seed the budget: full bounds for the few longest model pairs, best candidates first
    seed_pairs = cands.pair_order[:min(4, n_models)]
    seeds = []
    for k in seed_pairs:
        sel, z, t = cands.for_model_pair(k)
        if len(z):
            lb = bounder.bounds(k, sel, math.inf)
            top = np.argsort(lb, kind="stable")[:8]
            seeds.extend((lb[q], int(k), int(sel[q]), z[q], t[q]) for q in top)
    seeds.sort(key=lambda x: x[0])
    done = set()
    for lb, k, q, zz, tt in seeds[:16]:
        if lb > budget + _EPS:
            break
        done.add((k, q))
        bits, solved = _exact_evaluate(p, complex(zz), complex(tt), budget)
        n_assign += solved
        if bits is not None and bits < best_bits:
            best_bits, best_zt = bits, (complex(zz), complex(tt))
            budget = bits
    if class_bound is None and p.has_attributes:
        demand = (p.no_match_bits - budget) / max(float(bounder.maxsav.sum()), 1e-12)
        if demand < CLASS_SPLIT_MAX_DEMAND:
            bounder = _Bounder(p, cands, True)
    # then every model pair, longest first; only candidates whose bound beats the budget
    skipped_lb = math.inf
    for k in cands.pair_order:
        sel, z, t = cands.for_model_pair(k)
        n_cand += len(z)
        if len(z) == 0:
            continue
        lb = bounder.bounds(k, sel, budget + _EPS)
        live = np.flatnonzero(lb <= budget + _EPS)
        if len(live) == 0:
            continue
        live = live[np.argsort(lb[live], kind="stable")]
        for q in live:
            if lb[q] > budget + _EPS:
                break
            if done and (int(k), int(sel[q])) in done:
                continue
            bits, solved = _exact_evaluate(p, complex(z[q]), complex(t[q]), budget)
            n_assign += solved
            if bits is not None and bits < best_bits:
                best_bits, best_zt = bits, (complex(z[q]), complex(t[q]))
                budget = bits
    return (best_bits, best_zt), n_cand, n_assign, skipped_lb


def _search_approximate(p: _Problem, cands: _Candidates, prescreen: int, features: int,
                        class_bound: bool | None = None):
    """Prescreening: rank candidates by a partial bound over ``features`` model features,
    evaluate only the best ``prescreen``; the rest's partial bound says how far off we
    may be."""
    bounder = _Bounder(p, cands, class_bound)
    order = bounder.order[:max(1, min(features, p.M))]
    all_lb, all_z, all_t = [], [], []
    for k in range(len(cands.ii)):
        sel, z, t = cands.for_model_pair(k)
        if len(z):
            all_lb.append(bounder.bounds(k, sel, math.inf, order=order))
            all_z.append(z)
            all_t.append(t)
    if not all_lb:
        return (math.inf, None), 0, 0, math.inf
    lb = np.concatenate(all_lb)
    # the unprocessed features could each save at most maxsav
    rest = np.setdiff1d(np.arange(p.M), order)
    lb = lb - bounder.maxsav[rest].sum()
    z = np.concatenate(all_z)
    t = np.concatenate(all_t)
    ordr = np.argsort(lb, kind="stable")
    chosen, rest_idx = ordr[:prescreen], ordr[prescreen:]
    best_bits, best_zt, n_assign = math.inf, None, 0
    for q in chosen:
        bits, solved = _exact_evaluate(p, complex(z[q]), complex(t[q]), best_bits)
        n_assign += solved
        if bits is not None and bits < best_bits:
            best_bits, best_zt = bits, (complex(z[q]), complex(t[q]))
    skipped = float(lb[rest_idx].min()) if len(rest_idx) else math.inf
    return (best_bits, best_zt), len(z), n_assign, skipped


def _refine(p: _Problem, T: Transform, bits: float) -> tuple[Transform, float]:
    """Local minimisation of s(p) over (tu, tv, theta, log s) from T (Nelder-Mead)."""
    from scipy.optimize import minimize

    def size(x):
        z = math.exp(x[3]) * complex(math.cos(x[2]), math.sin(x[2]))
        b, _, _ = p.assignment(p.cost_matrix(z, complex(x[0], x[1])))
        return b

    x0 = np.array([T.tu, T.tv, T.theta, math.log(T.s)])
    span = np.ptp(p.model.xy, axis=0).max()
    simplex = [x0] + [x0 + np.eye(4)[k] * (0.01 * span if k < 2 else 0.01) for k in range(4)]
    res = minimize(size, x0, method="Nelder-Mead",
                   options={"initial_simplex": np.array(simplex), "maxiter": 400,
                            "xatol": 1e-6, "fatol": 1e-9})
    if res.fun < bits - _EPS:
        x = res.x
        return Transform(float(x[0]), float(x[1]), float(math.remainder(x[2], 2 * math.pi)),
                         float(math.exp(x[3]))), float(res.fun)
    return T, bits


def match(model: FeatureSet, data: FeatureSet, *, s_a: float = 5.5, weights=None,
          method: str = "exact", scale=None, rotation=None, translation=None,
          length: float = 0.0, model_term: bool = False, refine: bool = False,
          prescreen: int = 200, prescreen_features: int = 6,
          criterion: str = "mrm", class_bound: bool | None = None) -> Match:
    """The minimum representation match of ``model`` to ``data``.

    Parameters
    ----------
    model, data : FeatureSet
        M and N features (at least two each, no two at the same position).
    s_a : float
        S_a, the size in bits of an unmodelled data feature (the paper uses 5.5).
    weights : mapping name -> float or sequence, optional
        Attribute weights w_j (default: each column's own weight); 0 ignores a column.
    method : {"exact", "naive", "approximate"}
        ``exact`` (default): the best two-on-two transform, found with exact pruning;
        ``naive``: every two-on-two transform with the paper's padded assignment each (the
        reference, slow); ``approximate``: the ``prescreen`` most promising candidates by a
        partial bound over ``prescreen_features`` model features (``gap_bits`` bounds the
        shortfall).
    scale, rotation : (low, high), optional
        Bounds on s and on theta (radians, taken modulo 2 pi from low).
    translation : ((tu_low, tu_high), (tv_low, tv_high)), optional
        Bounds on the translation.
    length : float
        The constant L.
    model_term : bool
        Include N_m log2 M (as log2 M per matched pair); the paper holds it constant.
    refine : bool
        Minimise s(p) locally over T from the best two-on-two transform.
    criterion : {"mrm", "mse"}
        ``mse`` replaces log2(d + 1) by S_a (d / d_cap)^2 with the same cap distance
        d_cap = 2^S_a - 1: the least-squares criterion the paper argues against, kept for
        comparison.
    class_bound : bool or None
        Split the data features into classes by a key attribute for the exact search's
        lower bound (tighter, more lookups per feature); None (default) decides by the
        budget found first (``CLASS_SPLIT_MAX_DEMAND``; for ``approximate``, by
        M N >= ``CLASS_SPLIT_MIN_PAIRS``).  The result is the same either way.

    Returns
    -------
    Match

    Examples
    --------
    >>> model = FeatureSet([[0, 0], [10, 0], [10, 5], [0, 5]])
    >>> T = Transform(3.0, -2.0, 0.5, 2.0)
    >>> scene = FeatureSet(np.vstack([T.inverse().apply(model.xy), [[40, 40], [-30, 7]]]))
    >>> m = match(model, scene)
    >>> sorted(m.pairs), round(m.transform.s, 6), round(m.bits, 6)
    ([(0, 0), (1, 1), (2, 2), (3, 3)], 2.0, 11.0)
    """
    import time

    t0 = time.perf_counter()
    p = _Problem(model, data, s_a=s_a, weights=weights, length=length,
                 model_term=model_term, criterion=criterion)
    cands = _Candidates(p, scale=scale, rotation=rotation, translation=translation)
    gap = 0.0
    if method == "naive":
        (bits, zt), n_cand, n_assign = _search_naive(p, cands)
    elif method == "exact":
        (bits, zt), n_cand, n_assign, _ = _search_exact(p, cands, class_bound)
    elif method == "approximate":
        if not (isinstance(prescreen, int) and prescreen >= 1):
            raise UserError(f"prescreen must be a whole number >= 1, got {prescreen!r}")
        (bits, zt), n_cand, n_assign, skipped = _search_approximate(
            p, cands, prescreen, prescreen_features, class_bound)
        gap = max(0.0, bits - skipped) if zt is not None else math.inf
    else:
        raise UserError(f"method must be 'exact', 'naive' or 'approximate', got {method!r}")
    if zt is None:
        if n_cand == 0 and (scale is not None or rotation is not None
                            or translation is not None):
            raise UserError("no two-on-two transform lies within the given bounds (or no "
                            "two model features share kinds with two data features)")
        # no candidate (no two model features share kinds with two data features) or every
        # candidate pruned against the no-match size: nothing is modelled, T is moot
        zt = (1.0 + 0j, 0j)
    T = Transform.from_complex(*zt)
    result = _match_at(p, T, method=method, candidates=n_cand, assignments=n_assign,
                       gap_bits=gap)
    result.two_on_two_bits = result.bits
    if refine and result.pairs:
        T2, b2 = _refine(p, T, result.bits)
        if b2 < result.bits:
            refined = _match_at(p, T2, method=method, candidates=n_cand,
                                assignments=n_assign, gap_bits=gap)
            refined.refined = True
            refined.two_on_two_bits = result.bits
            result = refined
    result.wall_s = time.perf_counter() - t0
    return result


def match_all(model: FeatureSet, data: FeatureSet, k: int, **options) -> list[Match]:
    """Up to ``k`` successive instances of ``model`` in ``data`` (the paper's airport scene).

    Each match removes its data features, and the model is matched again to what is left,
    giving the next instance at a higher representation size.  Data indices in the returned
    pairs refer to the original ``data``, and ``bits`` is the size of the whole data under
    that instance's hypothesis (the earlier instances' features left unmodelled, at S_a
    each), so sizes never decrease along the list.  Stops early when fewer than two data features
    remain or a match models fewer than two of them.

    Examples
    --------
    >>> model = FeatureSet([[0, 0], [10, 0], [10, 5], [0, 5]])
    >>> scene = FeatureSet(np.vstack([model.xy, model.xy + 100]))
    >>> [sorted(d for _, d in m.pairs) for m in match_all(model, scene, 3)]
    [[0, 1, 2, 3], [4, 5, 6, 7]]
    """
    if not (isinstance(k, int) and k >= 1):
        raise UserError(f"k must be a whole number >= 1, got {k!r}")
    left = np.arange(len(data))
    found = []
    while len(found) < k and len(left) >= 2:
        m = match(model, data.subset(left), **options)
        if m.n_matched < 2:
            break
        used = {d for _, d in m.pairs}
        m.pairs = [(i, int(left[d])) for i, d in m.pairs]
        # the size on the whole data: the earlier instances' features stay unmodelled
        removed = (len(data) - len(left)) * options.get("s_a", 5.5)
        m.bits += removed
        m.two_on_two_bits += removed
        m.no_match_bits += removed
        found.append(m)
        left = np.array([x for q, x in enumerate(left) if q not in used], dtype=int)
    return found


def recognize(models, data: FeatureSet, *, transform_bits: float = 24.0,
              **options) -> Recognition:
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
    **options
        Passed to :func:`match`.
    """
    if isinstance(models, Mapping):
        items = list(models.items())
    else:
        items = list(enumerate(models))
    if not items:
        raise UserError("recognize needs at least one model")
    s_a = options.get("s_a", 5.5)
    length = options.get("length", 0.0)
    no_model = float(length + len(data) * s_a)
    name_bits = math.log2(len(items)) if len(items) > 1 else 0.0
    hyps, matches = {}, {}
    for name, mdl in items:
        m = match(mdl, data, **options)
        matches[name] = m
        hyps[name] = m.bits + transform_bits + name_bits
    best = min(hyps, key=hyps.get)
    if hyps[best] < no_model:
        return Recognition(best, hyps[best], no_model, hyps, matches[best])
    return Recognition(None, no_model, no_model, hyps, None)
