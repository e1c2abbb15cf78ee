"""What a run of the genetic algorithm leaves: its history, its population, its species.

:class:`History` records every recorded generation, :class:`Evolution` is the outcome of
:func:`host.classifiers.ga.evolve` (it classifies messages by the votes of its accurate
members), and the ``_species_*`` helpers count the members of each species (the message
sets a member should cover).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from host.classifiers.fitness import _MessageSet, population_votes
from host.classifiers.messages import (
    CLASS_POSITION,
    MESSAGE_LENGTH,
    classifier_matrix,
    message_matrix,
)
from host.errors import UserError


@dataclass
class History:
    """What every recorded generation looked like.

    Attributes
    ----------
    generation : (G,) int array of the recorded generations (0 = the initial population).
    best, mean : (G,) float arrays of the best and mean fitness.
    species : dict name -> (G,) int array of how many members belong to each species
        (see :func:`evolve`'s ``species``), with ``"other"`` for the rest; empty when no
        species were given.
    species_best : dict name -> (G,) float array of the best fitness in each species
        (NaN while it has no member).
    distinct : (G,) int array of distinct classifier strings in the population.

    Examples
    --------
    >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M, evolve
    >>> run = evolve(M, population=40, generations=20, seed=0)
    >>> run.history.generation[:2].tolist()
    [0, 1]
    """

    generation: np.ndarray
    best: np.ndarray
    mean: np.ndarray
    distinct: np.ndarray
    species: dict[str, np.ndarray] = field(default_factory=dict)
    species_best: dict[str, np.ndarray] = field(default_factory=dict)

    def to_dict(self) -> dict:
        nan_free = {k: [None if np.isnan(x) else float(x) for x in v]
                    for k, v in self.species_best.items()}
        return {"generation": self.generation.tolist(), "best": self.best.tolist(),
                "mean": self.mean.tolist(), "distinct": self.distinct.tolist(),
                "species": {k: v.tolist() for k, v in self.species.items()},
                "species_best": nan_free}

    @classmethod
    def from_dict(cls, d: dict) -> History:
        return cls(np.array(d["generation"]), np.array(d["best"], float),
                   np.array(d["mean"], float), np.array(d["distinct"]),
                   {k: np.array(v) for k, v in d.get("species", {}).items()},
                   {k: np.array([np.nan if x is None else x for x in v], float)
                    for k, v in d.get("species_best", {}).items()})


@dataclass
class Evolution:
    """The outcome of :func:`evolve`.

    Attributes
    ----------
    best : str
        The member of highest fitness at the end (the first such in population order).
    best_fitness : float
    population : list of (str, float)
        Every member and its fitness, in population order.
    history : History
    params : dict
        The parameters of the run (for the JSON record).
    default_class : int
        The majority class of the training messages, predicted where no member matches.
    species_members : dict name -> list of int
        The population indices in each species at the end (empty without ``species``).

    Examples
    --------
    >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M, evolve
    >>> run = evolve(M, population=40, generations=20, seed=0)
    >>> len(run.population), run.accuracy(M) <= 1.0
    (40, True)
    """

    best: str
    best_fitness: float
    population: list[tuple[str, float]]
    history: History
    params: dict
    default_class: int
    species_members: dict[str, list[int]] = field(default_factory=dict)
    incorrect: list[int] = field(default_factory=list)

    @property
    def codes(self) -> np.ndarray:
        return classifier_matrix([c for c, _ in self.population])

    @property
    def fitnesses(self) -> np.ndarray:
        return np.array([f for _, f in self.population])

    def votes(self, messages) -> np.ndarray:
        """(M, 2) votes for class 0 and 1: summed positive fitness of the matching members.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M, evolve
        >>> run = evolve(M, population=40, generations=20, seed=0)
        >>> run.votes(M).shape
        (6, 2)
        """
        return population_votes(self.codes, self.fitnesses, messages)

    def classify(self, messages) -> np.ndarray:
        """Predicted class of every message (its class bit is ignored).

        The population's concept is its *accurate* members: those that misclassify no
        training message and classify at least one.  A message takes the class with the
        larger summed fitness of the accurate members that match it; a message no accurate
        member matches takes the class the accurate members predict less (they are
        detectors of the other one).  Without accurate members every member votes, and
        :attr:`default_class` decides where none matches or the votes tie.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M, evolve
        >>> run = evolve(M, population=40, generations=20, seed=0)
        >>> run.classify(M).shape
        (6,)
        """
        codes, fit = self.codes, self.fitnesses
        inc = np.asarray(self.incorrect) if self.incorrect else None
        accurate = None
        if inc is not None:
            accurate = (inc == 0) & (fit > MESSAGE_LENGTH)
        if accurate is not None and accurate.any():
            v = population_votes(codes[accurate], fit[accurate], messages)
            pred_cls = codes[accurate, CLASS_POSITION]
            weight1 = fit[accurate][pred_cls == 1].sum()
            weight0 = fit[accurate][pred_cls == 0].sum()
            rest = 0 if weight1 >= weight0 else 1
            pred = np.where(v[:, 1] > v[:, 0], 1, np.where(v[:, 0] > v[:, 1], 0, rest))
            return pred.astype(np.int8)
        v = population_votes(codes, fit, messages)
        pred = np.where(v[:, 1] > v[:, 0], 1, 0)
        none = (v[:, 0] == 0) & (v[:, 1] == 0)
        tie = (v[:, 0] == v[:, 1]) & ~none
        pred[none | tie] = self.default_class
        return pred.astype(np.int8)

    def accuracy(self, messages) -> float:
        """Fraction of messages whose class bit :meth:`classify` reproduces.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M, evolve
        >>> run = evolve(M, population=40, generations=20, seed=0)
        >>> 0.0 <= run.accuracy(M) <= 1.0
        True
        """
        bits = message_matrix(messages)
        return float((self.classify(bits) == bits[:, CLASS_POSITION]).mean())

    def to_dict(self) -> dict:
        return {"best": self.best, "best_fitness": self.best_fitness,
                "population": [[c, f] for c, f in self.population],
                "history": self.history.to_dict(), "params": self.params,
                "default_class": self.default_class,
                "species_members": self.species_members, "incorrect": self.incorrect}

    @classmethod
    def from_dict(cls, d: dict) -> Evolution:
        """Rebuild an Evolution from :meth:`to_dict` (e.g. a saved JSON record).

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M, evolve
        >>> run = evolve(M, population=40, generations=20, seed=0)
        >>> Evolution.from_dict(run.to_dict()).population == run.population
        True
        """
        try:
            pop = [(str(c), float(f)) for c, f in d["population"]]
            classifier_matrix([c for c, _ in pop])
            return cls(best=str(d["best"]), best_fitness=float(d["best_fitness"]),
                       population=pop, history=History.from_dict(d["history"]),
                       params=dict(d.get("params", {})),
                       default_class=int(d.get("default_class", 0)),
                       species_members=dict(d.get("species_members", {})),
                       incorrect=[int(v) for v in d.get("incorrect", [])])
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, UserError):
                raise
            raise UserError(f"not a classifier run record: {exc!r}") from None



def _species_setup(species, ms: _MessageSet):
    if not species:
        return [], None, None
    names, masks, classes = [], [], []
    for name, sel in species.items():
        mask = np.zeros(ms.n, bool)
        sel = np.asarray(sel)
        if sel.dtype == bool:
            if sel.shape != (ms.n,):
                raise UserError(f"species {name!r}: mask has shape {sel.shape}, "
                                f"there are {ms.n} messages")
            mask = sel.copy()
        else:
            if sel.size and (sel.min() < 0 or sel.max() >= ms.n):
                raise UserError(f"species {name!r}: message indices outside 0..{ms.n - 1}")
            mask[sel.astype(int)] = True
        if not mask.any():
            raise UserError(f"species {name!r} covers no message")
        cls = np.unique(ms.cls[mask])
        if cls.size != 1:
            raise UserError(f"species {name!r} covers messages of both classes")
        names.append(str(name))
        masks.append(mask)
        classes.append(int(cls[0]))
    return names, np.stack(masks), np.array(classes, np.int8)


def _cover(matched: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """(P, S) how many of each species' messages each member matches."""
    return np.stack([np.count_nonzero(matched & m[None, :], axis=1) for m in masks], axis=1)


def _species_of(cover: np.ndarray, sizes: np.ndarray, incorrect: np.ndarray,
                pred: np.ndarray, classes: np.ndarray) -> np.ndarray:
    """Species index of each member (-1 = other): the species of its class whose messages it
    covers the largest fraction of, if at least half, and only if it misclassifies nothing."""
    frac = cover / sizes[None, :]
    frac = np.where(pred[:, None] == classes[None, :], frac, 0.0)
    best = frac.argmax(1)
    ok = (frac[np.arange(frac.shape[0]), best] >= 0.5) & (incorrect == 0)
    return np.where(ok, best, -1)

