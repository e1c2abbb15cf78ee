"""Similarity transforms (data frame -> model frame) and the two-on-two construction."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from host.errors import UserError

__all__ = ["Transform", "two_on_two"]


@dataclass(frozen=True)
class Transform:
    """A similarity T mapping data positions (u, v) into the model frame:
    (x', y') = s R(theta) (u, v) + (tu, tv).

    Parameters
    ----------
    tu, tv : float
        The translation.
    theta : float
        The rotation, radians.
    s : float
        The scale (> 0).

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
        """s e^{i theta}: the linear part as one complex number."""
        return self.s * complex(math.cos(self.theta), math.sin(self.theta))

    @classmethod
    def from_complex(cls, z: complex, t: complex) -> Transform:
        """The transform x' = z u + t.

        Parameters
        ----------
        z, t : complex

        Returns
        -------
        Transform

        Examples
        --------
        >>> Transform.from_complex(2j, 1 + 0j)
        Transform(tu=1.0, tv=0.0, theta=1.5707963267948966, s=2.0)
        """
        return cls(float(t.real), float(t.imag), float(math.atan2(z.imag, z.real)),
                   float(abs(z)))

    def apply(self, uv: Any) -> np.ndarray:
        """Map (K, 2) data positions into the model frame.

        Parameters
        ----------
        uv : array_like, shape (K, 2)

        Returns
        -------
        numpy.ndarray, shape (K, 2)

        Examples
        --------
        >>> Transform(1, 1, 0, 3).apply([[1, 2]]).tolist()
        [[4.0, 7.0]]
        """
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        q = self.z * (uv[:, 0] + 1j * uv[:, 1]) + complex(self.tu, self.tv)
        return np.column_stack([q.real, q.imag])

    def inverse(self) -> Transform:
        """The transform from the model frame back to the data frame.

        Returns
        -------
        Transform

        Examples
        --------
        >>> T = Transform(3, -1, 0.4, 2)
        >>> np.round(T.inverse().apply(T.apply([[5, 6]])), 9).tolist()
        [[5.0, 6.0]]
        """
        zi = 1 / self.z
        ti = -zi * complex(self.tu, self.tv)
        return Transform.from_complex(zi, ti)

    def as_dict(self) -> dict:
        """The four parameters by name.

        Returns
        -------
        dict

        Examples
        --------
        >>> Transform(1, 2, 0, 1).as_dict()
        {'tu': 1, 'tv': 2, 'theta': 0, 's': 1}
        """
        return {"tu": self.tu, "tv": self.tv, "theta": self.theta, "s": self.s}


def two_on_two(model_xy: Any, data_xy: Any) -> Transform:
    """The similarity mapping data points (u_a, u_b) exactly onto model points (x_i, x_j).

    Parameters
    ----------
    model_xy, data_xy : array_like, shape (2, 2)

    Returns
    -------
    Transform

    Raises
    ------
    UserError
        Two equal points on either side.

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
