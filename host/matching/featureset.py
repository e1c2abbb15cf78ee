"""Attributed feature sets: positions, numeric attributes and kinds, with JSON load and save.

A :class:`FeatureSet` is what :func:`host.matching.mrm.match` matches; its columns are
described by :class:`Attribute` (name, role under the transform, default weight, group).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from host.errors import UserError

if TYPE_CHECKING:
    from host.matching.transform import Transform

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "ROLES", "Attribute", "FeatureSet"]

#: Attribute roles: how an attribute behaves under the transform T (data -> model frame).
#: ``plain`` is invariant (e.g. the number of segments entering a vertex), ``length``
#: scales by s, ``angle`` turns by theta (period 2 pi; angles sharing a ``group`` are one
#: set, e.g. the directions of the segments entering a vertex), ``slope`` turns by theta
#: (period pi).
ROLES = ("plain", "length", "angle", "slope")

FORMAT_NAME = "ais5000-features"
FORMAT_VERSION = 1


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

    Raises
    ------
    UserError
        An unknown role, a negative or non-finite weight, or a group on a non-angle column.

    Examples
    --------
    >>> Attribute("slope", "slope", 10.0)
    Attribute(name='slope', role='slope', weight=10.0, group=None)
    """

    name: str
    role: str = "plain"
    weight: float = 1.0
    group: str | None = None

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise UserError(f"attribute {self.name!r}: role {self.role!r} is not one of "
                            f"{', '.join(ROLES)}")
        if not (isinstance(self.weight, (int, float)) and math.isfinite(self.weight)
                and self.weight >= 0):
            raise UserError(f"attribute {self.name!r}: weight {self.weight!r} must be a "
                            "finite number >= 0")
        if self.group is not None and self.role != "angle":
            raise UserError(f"attribute {self.name!r}: only angle attributes form groups")


# ----------------------------------------------------------------------------------------
# Validation, one function per concern
# ----------------------------------------------------------------------------------------
def _positions(xy: Any) -> np.ndarray:
    """Finite (N, 2) float positions."""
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
    return xy


def _attribute_values(attributes: Any, n: int) -> np.ndarray:
    """(N, K) float attributes, NaN allowed, infinities rejected."""
    if attributes is None:
        return np.zeros((n, 0))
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
    return attributes


def _attribute_descriptions(attribute_info: Any, k: int) -> tuple[Attribute, ...]:
    """One :class:`Attribute` per column, names unique."""
    if attribute_info is None:
        info = tuple(Attribute(f"a{c}") for c in range(k))
    else:
        info = tuple(a if isinstance(a, Attribute) else Attribute(**a) for a in attribute_info)
    if len(info) != k:
        raise UserError(f"{k} attribute columns but {len(info)} attribute descriptions")
    names = [a.name for a in info]
    if len(set(names)) != len(names):
        raise UserError(f"attribute names repeat: {names}")
    return info


def _check_columns_have_values(attributes: np.ndarray, info: Sequence[Attribute]) -> None:
    """Every column (or, for an angle set, some column of the set) has a value."""
    if len(attributes) == 0:
        return
    empty = np.isnan(attributes).all(axis=0)
    for c, a in enumerate(info):
        if a.group is None and empty[c]:
            raise UserError(f"attribute column {a.name!r} has no values (all NaN); drop it")
        # one column of a set of angles may be empty (no vertex has that many)
        if a.group is not None and all(empty[q] for q, b in enumerate(info)
                                       if b.group == a.group):
            raise UserError(f"attribute group {a.group!r} has no values (all NaN); drop it")


def _kind_labels(kinds: Any, n: int) -> tuple[str, ...]:
    """One string label per feature (default ``"feature"``)."""
    if kinds is None:
        return ("feature",) * n
    labels = tuple(str(x) for x in kinds)
    if len(labels) != n:
        raise UserError(f"{n} features but {len(labels)} kinds")
    return labels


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

    Raises
    ------
    UserError
        Positions that are not finite numbers of shape (N, 2), attributes of the wrong
        shape or infinite, a column without any value, kinds or descriptions that do not
        match the counts.

    Examples
    --------
    >>> fs = FeatureSet([[0, 0], [10, 0], [0, 5]], attributes=[[4.0], [float("nan")], [2.0]],
    ...                 kinds=["vertex", "segment", "vertex"],
    ...                 attribute_info=[Attribute("length", "length", 0.5)])
    >>> len(fs), fs.attribute_names
    (3, ('length',))
    """

    def __init__(self, xy: Any, *, attributes: Any = None, kinds: Any = None,
                 attribute_info: Any = None, _check_columns: bool = True) -> None:
        positions = _positions(xy)
        n = len(positions)
        values = _attribute_values(attributes, n)
        info = _attribute_descriptions(attribute_info, values.shape[1])
        if _check_columns:
            _check_columns_have_values(values, info)
        self.kinds = _kind_labels(kinds, n)
        self.xy = positions
        self.xy.setflags(write=False)
        self.attributes = values
        self.attributes.setflags(write=False)
        self.attribute_info = info
        #: Optional (E, 2) array of feature index pairs joined in the source (the skeleton
        #: graph's node-branch incidences): pictures draw the model along them.
        self.links: np.ndarray | None = None

    # -- basic protocol --------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.xy)

    def __repr__(self) -> str:
        kinds = sorted(set(self.kinds))
        return (f"FeatureSet({len(self)} features, kinds {kinds}, attributes "
                f"{list(self.attribute_names)})")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FeatureSet):
            return NotImplemented
        return (np.array_equal(self.xy, other.xy)
                and np.array_equal(self.attributes, other.attributes, equal_nan=True)
                and self.kinds == other.kinds and self.attribute_info == other.attribute_info)

    @property
    def attribute_names(self) -> tuple[str, ...]:
        """The column names, in order."""
        return tuple(a.name for a in self.attribute_info)

    def with_links(self, links: Any) -> FeatureSet:
        """The same features, with ``links`` (pairs of feature indices) recorded.

        Parameters
        ----------
        links : array_like, shape (E, 2)
            Index pairs of features joined in the source (e.g. a node and a branch of a
            skeleton graph).

        Returns
        -------
        FeatureSet
            ``self``, for chaining.

        Raises
        ------
        UserError
            An index out of range.

        Examples
        --------
        >>> FeatureSet([[0, 0], [1, 0]]).with_links([[0, 1]]).links.tolist()
        [[0, 1]]
        """
        arr = np.asarray(links, dtype=np.int64).reshape(-1, 2)
        if len(arr) and (arr.min() < 0 or arr.max() >= len(self)):
            raise UserError(f"feature links must index the {len(self)} features")
        self.links = arr
        return self

    def subset(self, index: Any) -> FeatureSet:
        """The features at ``index`` (an index array or boolean mask), same attribute schema.

        Parameters
        ----------
        index : array_like of int or bool

        Returns
        -------
        FeatureSet

        Examples
        --------
        >>> FeatureSet([[0, 0], [1, 0], [2, 0]]).subset([True, False, True]).xy.tolist()
        [[0.0, 0.0], [2.0, 0.0]]
        """
        index = np.asarray(index)
        if index.dtype == bool:
            index = np.flatnonzero(index)
        out = FeatureSet(self.xy[index], attributes=self.attributes[index],
                         kinds=[self.kinds[i] for i in index],
                         attribute_info=self.attribute_info, _check_columns=False)
        if self.links is not None:
            new = np.full(len(self), -1, dtype=np.int64)
            new[index] = np.arange(len(index))
            kept = new[self.links]
            out.links = kept[(kept >= 0).all(axis=1)]
        return out

    def select_attributes(self, names: Iterable[str]) -> FeatureSet:
        """The same features with only the named attribute columns (in that order).

        Parameters
        ----------
        names : iterable of str

        Returns
        -------
        FeatureSet

        Raises
        ------
        UserError
            A name that is not a column.

        Examples
        --------
        >>> fs = FeatureSet([[0, 0], [1, 0]], attributes=[[1, 2], [3, 4]])
        >>> fs.select_attributes(["a1"]).attributes.tolist()
        [[2.0], [4.0]]
        """
        names = list(names)
        cols = []
        for n in names:
            if n not in self.attribute_names:
                raise UserError(f"no attribute named {n!r} (have {list(self.attribute_names)})")
            cols.append(self.attribute_names.index(n))
        out = FeatureSet(self.xy, attributes=self.attributes[:, cols], kinds=self.kinds,
                         attribute_info=[self.attribute_info[c] for c in cols],
                         _check_columns=False)
        out.links = self.links
        return out

    def without_attributes(self) -> FeatureSet:
        """Positions and kinds only.

        Returns
        -------
        FeatureSet

        Examples
        --------
        >>> FeatureSet([[0, 0], [1, 0]], attributes=[[1], [2]]).without_attributes()
        FeatureSet(2 features, kinds ['feature'], attributes [])
        """
        return self.select_attributes([])

    def of_kinds(self, kinds: Iterable[str]) -> FeatureSet:
        """Only the features whose kind is in ``kinds``.

        Parameters
        ----------
        kinds : iterable of str

        Returns
        -------
        FeatureSet

        Examples
        --------
        >>> len(FeatureSet([[0, 0], [1, 0]], kinds=["a", "b"]).of_kinds(["b"]))
        1
        """
        wanted = set(kinds)
        return self.subset(np.array([k in wanted for k in self.kinds], dtype=bool))

    def transformed(self, transform: Transform) -> FeatureSet:
        """The features mapped by ``transform`` (positions, lengths and angles alike).

        Parameters
        ----------
        transform : Transform

        Returns
        -------
        FeatureSet

        Examples
        --------
        >>> from host.matching.transform import Transform
        >>> FeatureSet([[1, 0], [0, 1]]).transformed(Transform(1, 0, 0, 2)).xy.tolist()
        [[3.0, 0.0], [1.0, 2.0]]
        """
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
        out = FeatureSet(np.column_stack([q.real, q.imag]), attributes=attrs,
                         kinds=self.kinds, attribute_info=self.attribute_info,
                         _check_columns=False)
        out.links = self.links
        return out

    # -- JSON ------------------------------------------------------------------------------
    def to_json(self) -> dict:
        """A JSON-ready dict (NaN attributes become ``null``).

        Returns
        -------
        dict

        Examples
        --------
        >>> FeatureSet([[0, 0], [1, 0]]).to_json()["xy"]
        [[0.0, 0.0], [1.0, 0.0]]
        """
        values = [[None if math.isnan(v) else float(v) for v in row]
                  for row in self.attributes]
        out = {
            "format": FORMAT_NAME, "version": FORMAT_VERSION,
            "xy": self.xy.tolist(), "kinds": list(self.kinds),
            "attributes": {
                "columns": [{"name": a.name, "role": a.role, "weight": a.weight,
                             "group": a.group} for a in self.attribute_info],
                "values": values,
            },
        }
        if self.links is not None:
            out["links"] = self.links.tolist()
        return out

    @classmethod
    def from_json(cls, obj: Any, *, where: str = "feature JSON") -> FeatureSet:
        """Build a feature set from :meth:`to_json` output.

        Parameters
        ----------
        obj : dict
        where : str
            Named in error messages.

        Returns
        -------
        FeatureSet

        Raises
        ------
        UserError
            Not a feature file, another version, or malformed content.

        Examples
        --------
        >>> fs = FeatureSet([[0, 0], [3, 4]], kinds=["v", "s"])
        >>> FeatureSet.from_json(fs.to_json()) == fs
        True
        """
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
        arr = None
        if values is not None and len(info) > 0:
            arr = [[math.nan if v is None else v for v in row] for row in values]
        try:
            fs = cls(xy, attributes=arr, kinds=kinds,
                     attribute_info=info if arr is not None else None)
            if obj.get("links") is not None:
                fs.with_links(obj["links"])
        except (TypeError, ValueError) as exc:
            raise UserError(f"{where}: malformed feature links ({exc})") from None
        except UserError as exc:
            raise UserError(f"{where}: {exc}") from None
        return fs

    def save(self, path: str | os.PathLike) -> None:
        """Write the feature set as JSON, atomically.

        Parameters
        ----------
        path : str or os.PathLike

        Examples
        --------
        >>> import tempfile, pathlib
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "f.json"
        >>> FeatureSet([[0, 0], [1, 1]]).save(p); len(FeatureSet.load(p))
        2
        """
        from host.files import atomic_write_json

        atomic_write_json(path, self.to_json())

    @classmethod
    def load(cls, path: str | os.PathLike) -> FeatureSet:
        """Read a feature set written by :meth:`save`.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        FeatureSet

        Raises
        ------
        UserError
            No such file, not JSON, or not a feature file.

        Examples
        --------
        >>> FeatureSet.load("no/such/file.json")
        Traceback (most recent call last):
        host.errors.UserError: no/such/file.json: no such file
        """
        try:
            with open(path, encoding="utf-8") as f:
                obj = json.load(f)
        except FileNotFoundError:
            raise UserError(f"{path}: no such file") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise UserError(f"{path}: cannot read it as JSON ({exc})") from None
        return cls.from_json(obj, where=str(path))
