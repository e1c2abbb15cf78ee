"""Checks of parameters shared by the classifier modules: one clear error per bad field.

Every check names the field (and, through ``where``, the file or record it came from) and
raises :class:`~host.errors.UserError`; numbers that are not finite, booleans given as
numbers, strings given as counts and fractions given as counts are all refused.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from host.errors import UserError


def _at(where: str) -> str:
    return f"{where}: " if where else ""


def integer(name: str, value: Any, lo: int, hi: int | None = None, *, where: str = "") -> int:
    """``value`` as an int in ``lo..hi``, or a UserError naming ``name``.

    Parameters
    ----------
    name : str
        The field, as the message should name it.
    value : object
        An int (or an integral NumPy integer); floats, strings and booleans are refused.
    lo, hi : int
        Inclusive bounds (``hi=None``: no upper bound).
    where : str
        Prefix of the message (a file name, a record).

    Returns
    -------
    int

    Raises
    ------
    UserError
        When ``value`` is not an integer or is out of bounds.

    Examples
    --------
    >>> integer("population", 200, 2)
    200
    >>> integer("population", 2.5, 2)
    Traceback (most recent call last):
    host.errors.UserError: population 2.5 is not an integer
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise UserError(f"{_at(where)}{name} {value!r} is not an integer")
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        if hi is None:
            raise UserError(f"{_at(where)}{name} {v} must be at least {lo}")
        raise UserError(f"{_at(where)}{name} {v} is outside {lo}..{hi}")
    return v


def real(name: str, value: Any, lo: float | None = None, hi: float | None = None, *,
         where: str = "") -> float:
    """``value`` as a finite float in ``lo..hi``, or a UserError naming ``name``.

    Parameters
    ----------
    name : str
    value : object
        An int or float (not a bool, not a string, not NaN or infinite).
    lo, hi : float, optional
        Inclusive bounds.
    where : str
        Prefix of the message.

    Returns
    -------
    float

    Raises
    ------
    UserError
        When ``value`` is not a finite number or is out of bounds.

    Examples
    --------
    >>> real("mutation_rate", 0.01, 0.0, 1.0)
    0.01
    >>> real("shift", float("nan"))
    Traceback (most recent call last):
    host.errors.UserError: shift nan is not a finite number
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise UserError(f"{_at(where)}{name} {value!r} is not a number")
    v = float(value)
    if not math.isfinite(v):
        raise UserError(f"{_at(where)}{name} {v} is not a finite number")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise UserError(f"{_at(where)}{name} {v:g} is outside {lo:g}..{hi:g}"
                        if lo is not None and hi is not None else
                        f"{_at(where)}{name} {v:g} is out of range")
    return v


def class_bit(name: str, value: Any, *, where: str = "", none_ok: bool = False) -> int | None:
    """A class, 0 or 1 (or None when ``none_ok``), or a UserError naming ``name``.

    Parameters
    ----------
    name : str
    value : object
    where : str
    none_ok : bool

    Returns
    -------
    int or None

    Raises
    ------
    UserError
        When ``value`` is not 0 or 1 (or None where allowed).

    Examples
    --------
    >>> class_bit("default_class", 1)
    1
    >>> class_bit("default_class", "q")
    Traceback (most recent call last):
    host.errors.UserError: default_class 'q' is not 0 or 1
    """
    if value is None and none_ok:
        return None
    if (isinstance(value, bool) or not isinstance(value, numbers.Integral)
            or int(value) not in (0, 1)):
        extra = ", None" if none_ok else ""
        raise UserError(f"{_at(where)}{name} {value!r} is not 0 or 1{extra}")
    return int(value)


#: Largest population the classifier modules accept (a population x messages match matrix
#: is held in memory).
MAX_POPULATION = 100_000
#: Largest number of generations or episodes accepted.
MAX_GENERATIONS = 10_000_000
#: Largest number of images per class the built-in generators are asked for.
MAX_IMAGES_PER_CLASS = 20_000
