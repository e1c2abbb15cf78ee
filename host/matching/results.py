"""What the matchers return: :class:`Match` and :class:`Recognition`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from host.matching.transform import Transform

__all__ = ["Match", "Recognition"]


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
        ``naive``; a guaranteed bound for ``approximate``; ``inf`` when the search was
        cut short by its time limit (``complete`` False).
    refined : bool
        Whether local minimisation lowered the size below the best two-on-two transform.
    two_on_two_bits : float
        The best two-on-two size before refinement.
    wall_s : float
        Wall time of the search, seconds.
    complete : bool
        False when the time limit stopped the search: the result is then the best found so
        far (its ``bits`` an upper bound on the optimum), not necessarily the optimum.

    Examples
    --------
    >>> m = Match(Transform(0, 0, 0, 1), [(0, 0)], 2.0)
    >>> m.n_matched, m.complete
    (1, True)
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
    complete: bool = True

    @property
    def n_matched(self) -> int:
        """The number of matched pairs, N_m."""
        return len(self.pairs)

    def as_dict(self) -> dict:
        """A JSON-ready dict of every field (and ``n_matched``); an infinite ``gap_bits``
        (time limit) becomes None.

        Returns
        -------
        dict

        Examples
        --------
        >>> Match(Transform(0, 0, 0, 1), [(0, 1)], 2.0).as_dict()["pairs"]
        [[0, 1]]
        """
        return {"transform": self.transform.as_dict(), "pairs": [list(p) for p in self.pairs],
                "bits": self.bits, "pair_bits": self.pair_bits,
                "no_match_bits": self.no_match_bits, "n_matched": self.n_matched,
                "method": self.method, "candidates": self.candidates,
                "assignments": self.assignments,
                "gap_bits": self.gap_bits if math.isfinite(self.gap_bits) else None,
                "refined": self.refined, "two_on_two_bits": self.two_on_two_bits,
                "wall_s": self.wall_s, "complete": self.complete}


@dataclass
class Recognition:
    """Which model of a library is present (``name`` None: no model), by minimum size.

    Attributes
    ----------
    name : object
        The winning model's name (or index), None for "no model".
    bits : float
        The winning hypothesis's size.
    no_model_bits : float
        The size with every data feature unmodelled.
    hypotheses : dict
        Every model's hypothesis size.
    match : Match or None
        The winner's match.
    complete : bool
        False when the time limit cut some model's match short.

    Examples
    --------
    >>> Recognition(None, 11.0, 11.0, {"a": 30.0}, None).name is None
    True
    """

    name: object
    bits: float
    no_model_bits: float
    hypotheses: dict
    match: Match | None

    complete: bool = True
