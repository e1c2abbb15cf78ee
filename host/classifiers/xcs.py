"""XCS (Wilson's accuracy-based classifier system) on single messages, for the field's benchmarks.

A message here is a string of up to 41 condition bits (a Pebble_Pond message's, or a
Boolean multiplexer's input padded with zeros) and a class; :class:`XCS` learns which class
each message has from a reward of ``reward`` for the right class and 0 for the wrong one:
prediction, prediction error and accuracy-based fitness per macro-classifier, the genetic
algorithm in the action set with niche mutation and subsumption, deletion by action-set
size and fitness (the population machinery is :mod:`host.classifiers.xcs_population`).

Explore steps (probability ``explore``) pick a random class and run the GA; exploit steps
pick the class of the best fitness-weighted prediction.  ``bench/multiplexer.py`` measures
it on the 6-, 11- and 20-bit multiplexers side by side with scikit-ExSTraCS and xcsf.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from host.classifiers import checks
from host.classifiers.messages import CLASS_POSITION, DONT_CARE
from host.classifiers.xcs_population import DECIDER, LIT0, Params, Population, word_bits
from host.errors import UserError


@dataclass
class XCSConfig:
    """Parameters of :class:`XCS` (Butz and Wilson's names and usual values).

    Examples
    --------
    >>> XCSConfig().population
    2000
    >>> XCS(XCSConfig(population=1.5))
    Traceback (most recent call last):
    host.errors.UserError: population 1.5 is not an integer
    """

    population: int = 2000
    reward: float = 1000.0
    beta: float = 0.2
    alpha: float = 0.1
    epsilon0: float = 10.0
    nu: float = 5.0
    ga_threshold: float = 25.0
    crossover_rate: float = 0.8
    mutation_rate: float = 0.04
    dont_care_rate: float = 0.33
    explore: float = 0.5
    delete_threshold: int = 20
    fitness_fraction: float = 0.1
    subsumption_threshold: int = 20
    subsumption: bool = True

    def check(self) -> None:
        """Raise a UserError naming the first bad field.

        Examples
        --------
        >>> XCSConfig(explore=2.0).check()
        Traceback (most recent call last):
        host.errors.UserError: explore 2 is outside 0..1
        """
        checks.integer("population", self.population, 4, checks.MAX_POPULATION)
        for name in ("delete_threshold", "subsumption_threshold"):
            checks.integer(name, getattr(self, name), 0)
        for name in ("reward", "epsilon0", "nu", "ga_threshold"):
            checks.real(name, getattr(self, name), 0.0, 1e12)
        for name in ("beta", "alpha", "crossover_rate", "mutation_rate", "dont_care_rate",
                     "explore", "fitness_fraction"):
            checks.real(name, getattr(self, name), 0.0, 1.0)
        if not isinstance(self.subsumption, bool):
            raise UserError(f"subsumption {self.subsumption!r} is not true or false")


def pack_rows(X: np.ndarray) -> np.ndarray:
    """Rows of up to 41 bits (0/1) as the packed words :class:`XCS` reads (position 0 the
    most significant of the 41).

    Parameters
    ----------
    X : (n, k) array of 0/1, k <= 41

    Returns
    -------
    (n,) uint64 array

    Raises
    ------
    UserError
        More than 41 columns, or values other than 0 and 1.

    Examples
    --------
    >>> int(pack_rows(np.array([[1] + [0] * 40]))[0]) == 1 << 40
    True
    """
    X = np.asarray(X)
    if X.ndim != 2 or X.shape[1] > CLASS_POSITION:
        raise UserError(f"inputs of shape {X.shape}: at most {CLASS_POSITION} bits a row")
    if X.size and not np.isin(X, (0, 1)).all():
        raise UserError("inputs hold values other than 0 and 1")
    full = np.zeros((X.shape[0], CLASS_POSITION), np.uint64)
    full[:, :X.shape[1]] = X
    shifts = np.arange(CLASS_POSITION - 1, -1, -1, dtype=np.uint64)
    return (full << shifts).sum(axis=1, dtype=np.uint64)


class XCS:
    """Wilson's XCS for two classes over packed 41-bit words.

    Parameters
    ----------
    config : XCSConfig, optional
    seed : int

    Examples
    --------
    >>> X = np.array([[a, b] for a in (0, 1) for b in (0, 1)] * 50)
    >>> y = X[:, 0] ^ X[:, 1]
    >>> xcs = XCS(XCSConfig(population=200), seed=0).fit(X, y, instances=6000)
    >>> xcs.score(X, y)
    1.0
    """

    def __init__(self, config: XCSConfig | None = None, *, seed: int = 0):
        self.config = config or XCSConfig()
        self.config.check()
        self.seed = checks.integer("seed", seed, 0)
        self.rng = np.random.default_rng(seed)
        c = self.config
        prm = Params(capacity=c.population, tag_bits=1, beta=c.beta, alpha=c.alpha,
                     epsilon0=c.epsilon0, nu=c.nu, crossover_rate=c.crossover_rate,
                     mutation_rate=c.mutation_rate, delete_threshold=c.delete_threshold,
                     fitness_fraction=c.fitness_fraction,
                     subsumption_threshold=c.subsumption_threshold,
                     subsumption=c.subsumption, pass_through=0.0, poster_fraction=0.0,
                     data_bits=0)
        self.pop = Population(prm, self.rng)
        self.instances = 0

    def _match(self, word: int, learn: bool) -> tuple[np.ndarray, np.ndarray]:
        pop, c = self.pop, self.config
        M = pop.match(word, [0], DECIDER)
        if learn:
            present = set(pop.act[M].tolist())
            for a in (0, 1):
                if a not in present:
                    env = np.where(self.rng.random(CLASS_POSITION) < c.dont_care_rate,
                                   DONT_CARE, word_bits(word)).astype(np.int8)
                    pop.insert(env, np.full(1, DONT_CARE, np.int8), DECIDER, a,
                               np.full(1, LIT0, np.int16), c.reward / 2, 0.0, 0.01,
                               float(self.instances), 1.0)
                    pop.trim(DECIDER)
            M = pop.match(word, [0], DECIDER)
        return M, pop.act[M]

    def _predict(self, M: np.ndarray, acts: np.ndarray) -> dict[int, float]:
        pop, out = self.pop, {}
        for a in (0, 1):
            sel = M[acts == a]
            if sel.size:
                f = pop.F[sel].sum()
                out[a] = float((pop.p[sel] * pop.F[sel]).sum() / f) if f > 0 else float(
                    pop.p[sel].mean())
        return out

    def step(self, word: int, label: int) -> int:
        """One learning instance: match, choose (explore or exploit), reward, update, GA.

        Parameters
        ----------
        word : int
            The packed input (:func:`pack_rows`).
        label : int
            Its class, 0 or 1.

        Returns
        -------
        int
            The class chosen.

        Examples
        --------
        >>> XCS(XCSConfig(population=20)).step(0, 1) in (0, 1)
        True
        """
        c, pop = self.config, self.pop
        self.instances += 1
        M, acts = self._match(int(word), True)
        pa = self._predict(M, acts)
        explore = bool(self.rng.random() < c.explore)
        keys = sorted(pa)
        choice = (keys[int(self.rng.integers(len(keys)))] if explore
                  else max(keys, key=lambda a: (pa[a], -a)))
        A = M[acts == choice]
        pop.update(A, c.reward if choice == label else 0.0)
        if explore:
            w = pop.num[A].astype(float)
            if self.instances - float((pop.ts[A] * w).sum() / w.sum()) > c.ga_threshold:
                pop.genetic_step(A, word_bits(int(word)), np.zeros(1, np.int8),
                                 float(self.instances))
        return int(choice)

    def fit(self, X: np.ndarray, y: np.ndarray, *, instances: int,
            progress: Callable[[int, int], None] | None = None) -> XCS:
        """Learn from ``instances`` rows drawn at random (with replacement) from ``X``, ``y``.

        Parameters
        ----------
        X : (n, k) array of 0/1, k <= 41
        y : (n,) array of 0/1
        instances : int
        progress : callable(done, total), optional

        Returns
        -------
        XCS
            ``self``.

        Raises
        ------
        UserError
            Bad inputs or labels, or a bad ``instances``.

        Examples
        --------
        >>> XCS(XCSConfig(population=20)).fit(np.zeros((2, 3), int), [0, 0], instances=5).instances
        5
        """
        words = pack_rows(X)
        labels = np.asarray(y)
        if labels.shape != (words.size,) or not np.isin(labels, (0, 1)).all():
            raise UserError(f"labels of shape {labels.shape}: one 0 or 1 per input row")
        total = checks.integer("instances", instances, 0, checks.MAX_GENERATIONS)
        if words.size == 0:
            raise UserError("no inputs to learn from")
        for e in range(total):
            n = int(self.rng.integers(words.size))
            self.step(int(words[n]), int(labels[n]))
            if progress is not None:
                progress(e + 1, total)
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        """The class of the best prediction for every row (class 0 where nothing matches).

        Examples
        --------
        >>> XCS(XCSConfig(population=20)).predict(np.zeros((2, 3), int)).tolist()
        [0, 0]
        """
        out = np.zeros(len(X), np.int8)
        for n, w in enumerate(pack_rows(X)):
            M, acts = self._match(int(w), False)
            pa = self._predict(M, acts)
            if pa:
                out[n] = max(sorted(pa), key=lambda a: (pa[a], -a))
        return out

    def predictions(self, X: np.ndarray) -> np.ndarray:
        """The fitness-weighted prediction of each class for every row (NaN where no
        classifier of that class matches).

        Parameters
        ----------
        X : (n, k) array of 0/1, k <= 41

        Returns
        -------
        (n, 2) float array

        Examples
        --------
        >>> XCS(XCSConfig(population=20)).predictions(np.zeros((1, 3), int)).tolist()
        [[nan, nan]]
        """
        out = np.full((len(X), 2), np.nan)
        for n, w in enumerate(pack_rows(X)):
            M, acts = self._match(int(w), False)
            for a, v in self._predict(M, acts).items():
                out[n, a] = v
        return out

    def score(self, X: np.ndarray, y: np.ndarray) -> float:
        """Fraction of rows whose class :meth:`predict` gets right.

        Examples
        --------
        >>> XCS(XCSConfig(population=20)).score(np.zeros((2, 3), int), [0, 1])
        0.5
        """
        return float((self.predict(X) == np.asarray(y)).mean())

    def size(self) -> int:
        """Micro-classifiers (summed numerosity) now.

        Examples
        --------
        >>> XCS().size()
        0
        """
        return self.pop.total()

    def macro_size(self) -> int:
        """Distinct (macro-) classifiers now.

        Examples
        --------
        >>> XCS().macro_size()
        0
        """
        return int(self.pop.alive.sum())

    def params(self) -> dict:
        """The configuration as a dict.

        Examples
        --------
        >>> XCS().params()["beta"]
        0.2
        """
        return asdict(self.config)


__all__ = ["XCS", "XCSConfig", "pack_rows"]
