"""A monitor that combines message forms into higher-level forms.

The 1989 report proposes "adding on a system that monitors the behavior of the simpler
message forms, seeking to determine when message forms might be combined into
higher-level structures".  :class:`Monitor` watches an image's message stream and emits
*derived messages* in the same 42-bit layout, so the report's GA (one population per
order, :func:`host.classifiers.ordered.evolve_orders`) or any classifier system reads
them unchanged.  Two combinations:

- ``"consecutive"``: messages k and k + 1 in arrival order (k = 1, 2, ...) make derived
  message k;
- ``"shared"``: two messages that share a source (a Gabriel edge's end) and were
  generated at the same or consecutive steps (the report's "locality": structure of one
  scale) make a derived message, in arrival order of the later one.

A derived message's fields:

    t = the later message's t,  i, j = the two messages' arrival orders (at most 15),
    x = the difference of their t (at most 127),  y = 0,
    waves = 1 if they share a source else 0,
    theta = the angle from the first edge to the second, (theta2 - theta1) mod 180
    (0: parallel, 90: perpendicular; a mirror image gives 180 minus it),
    class = the image's class.

The angle between two edges does not depend on where the edges are, or on how the image
is turned: a form of the pair that no single message has.  Measured in
``docs/classifier.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from host.classifiers.messages import fields_of_message, message_from_fields
from host.errors import UserError

COMBINATIONS = ("consecutive", "shared")


def _angle(a: int, b: int) -> int:
    return (b - a) % 180


def derived_message(first: str, second: str, k1: int, k2: int) -> str:
    """The derived message of two messages (module docstring).

    Parameters
    ----------
    first, second : str
        42-character messages, ``first`` arrived first.
    k1, k2 : int
        Their arrival orders (1-based).

    Returns
    -------
    str

    Examples
    --------
    >>> a = message_from_fields(1, 0, 1, 4, 4, 0, 0, 1)
    >>> b = message_from_fields(4, 2, 3, 40, 9, 0, 90, 1)
    >>> fields_of_message(derived_message(a, b, 1, 2))["theta"]
    90
    """
    fa, fb = fields_of_message(first), fields_of_message(second)
    shared = bool({fa["i"], fa["j"]} & {fb["i"], fb["j"]})
    return message_from_fields(fb["t"], min(k1, 15), min(k2, 15),
                               min(max(fb["t"] - fa["t"], 0), 127), 0, int(shared),
                               _angle(fa["theta"], fb["theta"]), fb["class"])


@dataclass(frozen=True)
class Monitor:
    """Combines an image's messages into derived messages (module docstring).

    Attributes
    ----------
    combine : {"consecutive", "shared"}
    limit : int
        The most derived messages per image.

    Examples
    --------
    >>> a = message_from_fields(1, 0, 1, 4, 4, 0, 0, 0)
    >>> b = message_from_fields(2, 1, 2, 6, 4, 0, 90, 0)
    >>> c = message_from_fields(5, 3, 4, 40, 9, 0, 45, 0)
    >>> len(Monitor("consecutive").derive([a, b, c])), len(Monitor("shared").derive([a, b, c]))
    (2, 1)
    """

    combine: str = "consecutive"
    limit: int = 16

    def __post_init__(self) -> None:
        if self.combine not in COMBINATIONS:
            raise UserError(f"monitor combination {self.combine!r} is not one of "
                            f"{COMBINATIONS}")
        if isinstance(self.limit, bool) or not isinstance(self.limit, int) or self.limit < 1:
            raise UserError(f"monitor limit {self.limit!r} must be a positive integer")

    def derive(self, messages: Sequence[str]) -> list[str]:
        """One image's derived messages, in arrival order of their later message.

        Parameters
        ----------
        messages : sequence of str

        Returns
        -------
        list of str

        Examples
        --------
        >>> Monitor().derive([])
        []
        """
        out: list[str] = []
        if self.combine == "consecutive":
            for k in range(len(messages) - 1):
                out.append(derived_message(messages[k], messages[k + 1], k + 1, k + 2))
                if len(out) == self.limit:
                    break
            return out
        fields = [fields_of_message(m) for m in messages]
        for k2 in range(len(messages)):
            for k1 in range(k2):
                a, b = fields[k1], fields[k2]
                if {a["i"], a["j"]} & {b["i"], b["j"]} and b["t"] - a["t"] <= 1:
                    out.append(derived_message(messages[k1], messages[k2], k1 + 1, k2 + 1))
                    if len(out) == self.limit:
                        return out
        return out

    def derive_images(self, image_messages: Sequence[Sequence[str]]) -> list[list[str]]:
        """Every image's derived messages.

        Examples
        --------
        >>> Monitor().derive_images([[], []])
        [[], []]
        """
        return [self.derive(m) for m in image_messages]


__all__ = ["COMBINATIONS", "Monitor", "derived_message"]
