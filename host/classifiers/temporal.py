"""Rules that compare the order in which messages arrived with the step that generated them.

The 1989 report: "in future systems, which will integrate information across different
orders, rules focusing on a comparison of order and time of message generation could
generate useful information."  A :class:`TemporalCondition` is such a rule's condition
over an image's whole message stream:

- ``window``: a message of form A arrived at an order (1-based arrival position) in
  ``orders`` and was generated at a Pebble_Pond step ``t`` in ``steps``;
- ``before``: a message of form A (within ``orders`` and ``steps``) arrived before a
  message of form B.

A form is a classifier condition over a message (41 or 42 characters of ``0 1 #``; a
42nd character is ignored).  :func:`condition_bank` makes the conditions from a few
named forms (every ordered pair of forms for ``before``, every form at every order for
``window``), and :class:`TemporalClassifier` is an XCS (:mod:`host.classifiers.xcs`)
whose input bits are the bank's conditions on an image: its classifiers are conjunctions
of temporal conditions.  Measured in ``docs/classifier.md``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from host.classifiers import checks
from host.classifiers.messages import CLASS_POSITION, field_slices
from host.classifiers.xcs import XCS, XCSConfig
from host.errors import UserError

KINDS = ("window", "before")


def _check_form(form: str, what: str) -> str:
    if len(form) not in (CLASS_POSITION, CLASS_POSITION + 1) or set(form) - set("01#"):
        raise UserError(f"{what} {form!r}: a form is 41 or 42 characters of 0, 1, #")
    return form[:CLASS_POSITION]


def _matches(form: str, message: str) -> bool:
    return all(f == "#" or f == m for f, m in zip(form, message))


def field_form(**fields: int) -> str:
    """A form that specifies the given fields (message layout) and nothing else.

    Parameters
    ----------
    **fields : int
        Field name to value, e.g. ``theta=90``.

    Returns
    -------
    str
        41 characters.

    Raises
    ------
    UserError
        An unknown field or a value that does not fit.

    Examples
    --------
    >>> field_form(theta=90)[-8:]
    '01011010'
    """
    sl = field_slices()
    out = ["#"] * CLASS_POSITION
    for name, value in fields.items():
        if name not in sl or name == "class":
            raise UserError(f"form field {name!r} is not a message field")
        w = sl[name].stop - sl[name].start
        v = checks.integer(name, value, 0, (1 << w) - 1)
        out[sl[name]] = list(format(v, f"0{w}b"))
    return "".join(out)


@dataclass(frozen=True)
class TemporalCondition:
    """A condition over an image's message stream (module docstring).

    Attributes
    ----------
    kind : {"window", "before"}
    form : str
        Form A.
    other : str
        Form B (``before`` only).
    orders : (int, int)
        Inclusive range of form A's arrival position (1-based).
    steps : (int, int)
        Inclusive range of form A's generation step t.
    name : str
        A label for printing.

    Examples
    --------
    >>> v, h = field_form(theta=0), field_form(theta=90)
    >>> c = TemporalCondition("before", v, h, name="V before H")
    >>> msgs = ["0000001" + "0" * 26 + "00000000" + "0",
    ...         "0000011" + "0" * 26 + "01011010" + "0"]
    >>> c.holds(msgs), c.holds(msgs[::-1])
    (True, False)
    >>> TemporalCondition("window", v, orders=(1, 1), steps=(1, 2)).holds(msgs)
    True
    """

    kind: str
    form: str
    other: str = ""
    orders: tuple[int, int] = (1, 1 << 20)
    steps: tuple[int, int] = (0, 127)
    name: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise UserError(f"temporal condition kind {self.kind!r} is not one of {KINDS}")
        object.__setattr__(self, "form", _check_form(self.form, "form"))
        if self.kind == "before":
            object.__setattr__(self, "other", _check_form(self.other, "other form"))
        for what, (lo, hi) in (("orders", self.orders), ("steps", self.steps)):
            if not 0 <= int(lo) <= int(hi):
                raise UserError(f"temporal condition {what} {lo}..{hi} is not a range")

    def holds(self, messages: Sequence[str]) -> bool:
        """Whether the condition holds on one image's messages (in arrival order).

        Parameters
        ----------
        messages : sequence of str
            42-character messages.

        Returns
        -------
        bool

        Examples
        --------
        >>> TemporalCondition("window", "#" * 41).holds([])
        False
        """
        t_sl = field_slices()["t"]
        if any(len(m) != CLASS_POSITION + 1 for m in messages):
            raise UserError("temporal conditions read 42-character messages")
        first_a = None
        for k, m in enumerate(messages, start=1):
            t = int(m[t_sl], 2)
            if (first_a is None and self.orders[0] <= k <= self.orders[1]
                    and self.steps[0] <= t <= self.steps[1] and _matches(self.form, m)):
                if self.kind == "window":
                    return True
                first_a = k
            elif first_a is not None and _matches(self.other, m):
                return True
        return False


def condition_bank(forms: Mapping[str, str], *, orders: int = 4,
                   steps: Sequence[tuple[int, int]] = ()) -> list[TemporalCondition]:
    """Every ``before`` pair of two different forms, every form at each of the first
    ``orders`` arrival positions, and every form within each step range of ``steps``.

    Parameters
    ----------
    forms : mapping of name to form
    orders : int
        Arrival positions 1..orders for the ``window`` conditions.
    steps : sequence of (t0, t1)
        Step ranges for ``window`` conditions at any order.

    Returns
    -------
    list of TemporalCondition
        At most 41 (the XCS input width).

    Raises
    ------
    UserError
        More than 41 conditions.

    Examples
    --------
    >>> bank = condition_bank({"V": field_form(theta=0), "H": field_form(theta=90)},
    ...                       orders=2)
    >>> [c.name for c in bank]
    ['V before H', 'H before V', 'V at order 1', 'V at order 2', 'H at order 1', 'H at order 2']
    """
    out = [TemporalCondition("before", fa, fb, name=f"{a} before {b}")
           for a, fa in forms.items() for b, fb in forms.items() if a != b]
    for a, fa in forms.items():
        out += [TemporalCondition("window", fa, orders=(k, k), name=f"{a} at order {k}")
                for k in range(1, orders + 1)]
        out += [TemporalCondition("window", fa, steps=(int(t0), int(t1)),
                                  name=f"{a} generated at t in {t0}..{t1}") for t0, t1 in steps]
    if len(out) > CLASS_POSITION:
        raise UserError(f"{len(out)} temporal conditions: at most {CLASS_POSITION}")
    return out


def condition_bits(image_messages: Sequence[Sequence[str]],
                   conditions: Sequence[TemporalCondition]) -> np.ndarray:
    """The (images, conditions) 0/1 matrix of which condition holds on which image.

    Examples
    --------
    >>> condition_bits([[], ["0" * 42]], [TemporalCondition("window", "#" * 41)]).tolist()
    [[0], [1]]
    """
    return np.array([[int(c.holds(m)) for c in conditions] for m in image_messages],
                    np.int8).reshape(len(image_messages), len(conditions))


class TemporalClassifier:
    """An XCS whose inputs are temporal conditions (module docstring).

    Parameters
    ----------
    conditions : sequence of TemporalCondition
    config : XCSConfig, optional
        Default: population 400, ``dont_care_rate`` 0.8.
    seed : int

    Examples
    --------
    >>> v, h = field_form(theta=0), field_form(theta=90)
    >>> m_v, m_h = "0000001" + "0" * 35, "0000011" + "0" * 26 + "01011010" + "0"
    >>> imgs = [[m_v, m_h], [m_h[:-1] + "1", m_v[:-1] + "1"]] * 10
    >>> tc = TemporalClassifier(condition_bank({"V": v, "H": h}, orders=1), seed=0)
    >>> tc.fit(imgs, instances=2000).accuracy(imgs)
    1.0
    """

    def __init__(self, conditions: Sequence[TemporalCondition],
                 config: XCSConfig | None = None, *, seed: int = 0):
        if not conditions or len(conditions) > CLASS_POSITION:
            raise UserError(f"{len(conditions)} temporal conditions: 1..{CLASS_POSITION}")
        self.conditions = list(conditions)
        self.xcs = XCS(config or XCSConfig(population=400, dont_care_rate=0.8), seed=seed)

    def fit(self, image_messages: Sequence[Sequence[str]], *, instances: int,
            labels: Sequence[int] | None = None) -> TemporalClassifier:
        """Learn from ``instances`` images drawn at random.

        Parameters
        ----------
        image_messages : sequence of sequences of str
        instances : int
        labels : sequence of int, optional
            Default: each image's first message's class bit.

        Returns
        -------
        TemporalClassifier

        Raises
        ------
        UserError
            An image without a message when no labels are given, bad counts.

        Examples
        --------
        >>> TemporalClassifier([TemporalCondition("window", "#" * 41)]).fit(
        ...     [["0" * 42]], instances=3).xcs.instances
        3
        """
        y = _labels(image_messages, labels)
        self.xcs.fit(condition_bits(image_messages, self.conditions), y, instances=instances)
        return self

    def classify(self, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
        """The class of every image.

        Examples
        --------
        >>> TemporalClassifier([TemporalCondition("window", "#" * 41)]).classify([[]]).tolist()
        [0]
        """
        return self.xcs.predict(condition_bits(image_messages, self.conditions))

    def accuracy(self, image_messages: Sequence[Sequence[str]],
                 labels: Sequence[int] | None = None) -> float:
        """Fraction of images classified right.

        Examples
        --------
        >>> TemporalClassifier([TemporalCondition("window", "#" * 41)]).accuracy(
        ...     [["0" * 42]])
        1.0
        """
        y = _labels(image_messages, labels)
        return float((self.classify(image_messages) == y).mean())


def _labels(image_messages: Sequence[Sequence[str]], labels: Sequence[int] | None) -> np.ndarray:
    if labels is not None:
        y = np.asarray(labels, np.int8)
        if y.shape != (len(image_messages),):
            raise UserError(f"{y.size} labels for {len(image_messages)} images")
        return y
    if any(len(m) == 0 for m in image_messages):
        raise UserError("an image without messages: give the labels")
    return np.array([int(m[0][CLASS_POSITION]) for m in image_messages], np.int8)


__all__ = ["KINDS", "TemporalClassifier", "TemporalCondition", "condition_bank",
           "condition_bits", "field_form"]
