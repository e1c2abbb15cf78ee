"""The 1989 report's genetic-algorithm classifier system over Pebble_Pond messages.

Messages and classifiers are in :mod:`host.classifiers.messages`, the report's fitness in
:mod:`host.classifiers.fitness`, the outcome of a run in :mod:`host.classifiers.evolution`
and one population per message order in :mod:`host.classifiers.ordered`; every name is
re-exported here, so ``host.classifiers.ga`` (and its old name ``host.classifier``) is the
one import of the report's classifier system.

The genetic algorithm (:func:`evolve`, the documented default for the report's
experiments) is steady state, as CFS-C's: every generation picks parents by roulette
(fitness-proportional) selection, makes offspring by one-point crossover and per-position
mutation over ``{0, 1, #}``, and puts them in place of members drawn with probability
proportional to ``1 / fitness``; with crowding, each offspring replaces the member most
similar to it (most equal positions) among a pool drawn by ``1 / fitness``.

The report's fitness is negative for a classifier that misclassifies more than it
classifies, and roulette needs positive weights.  The shift is explicit (``shift=``):

- ``"floor"`` (default): weight ``max(F, 1)``: the report's roulette wherever fitness is
  positive, and every member at or below 1 (one matched bit's worth) weighs 1;
- ``"min"``: ``F`` while every member's is positive, else ``F + L - min(F)`` (the worst
  weighs ``L``).  One very negative member (an over-general classifier on many messages
  scores ``-L * thousands``) then flattens both selections towards uniform, which is why
  it is not the default;
- a number ``c``: ``F + c``, refused if any weight is not positive;
- ``None``: ``F``, non-positive fitness refused with a :class:`~host.errors.UserError`.

The same weights drive the ``1 / fitness`` replacement.  Everything is reproducible from
``seed`` (one ``numpy.random.Generator``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from host.classifiers import checks
from host.classifiers.evolution import (
    Evolution,
    History,
    _cover,
    _species_of,
    _species_setup,
)
from host.classifiers.fitness import (
    _SHIFTS,
    _count_distinct,
    _draw_without_replacement,
    _matches,
    _MessageSet,
    _pack,
    _pack_classifiers,
    _weights,
    classifies_all,
    discriminating_bits,
    discriminating_fields,
    fitness,
    fitness_many,
    population_votes,
)
from host.classifiers.messages import (
    _FIELD_OF_POSITION,
    _SYMBOLS,
    CLASS_POSITION,
    DONT_CARE,
    FIELDS,
    MESSAGE_LENGTH,
    SEED_ORDER1_FIELDS,
    SEED_ORDER1_MESSAGES,
    classifier_matrix,
    classifier_string,
    describe,
    field_of,
    field_slices,
    fields_of_message,
    message_from_fields,
    message_matrix,
)
from host.classifiers.ordered import OrderedEvolution, evolve_orders
from host.errors import UserError

#: Where a crowding offspring looks for the member it replaces: ``"all"`` (the report's
#: pool, drawn from the whole population) or ``"accurate"`` (an accurate offspring crowds
#: only among the accurate members; the others replace by ``1 / fitness`` alone).
CROWDING_POOLS = ("all", "accurate")


@dataclass(frozen=True)
class EvolveConfig:
    """The parameters of :func:`evolve`, checked by :meth:`checked`.

    Attributes
    ----------
    population : int
        Number of classifiers (kept constant).
    generations : int
        Number of steady-state generations; each makes ``offspring`` new classifiers.
    crowding : bool
        Replace, for each offspring, the most similar member of a pool of
        ``crowding_factor`` members drawn by ``1 / fitness``; else replace members drawn by
        ``1 / fitness`` directly.
    seed : int
        Seed of the one random generator: equal seeds give equal runs.
    offspring : int, optional
        New classifiers per generation (even); default about a tenth of the population, rounded
        down to even (at least 2).
    crowding_factor : int
        Size of a crowding pool; ``offspring * crowding_factor`` must not exceed
        ``population`` (the pools are drawn disjoint).
    crossover_rate : float
        Probability that a pair of parents is crossed (one point) rather than copied.
    mutation_rate : float
        Per position probability of mutation (a condition position becomes one of the two
        other symbols of ``0 1 #``; the class position flips).
    dont_care_rate : float
        Probability of ``#`` at each condition position of the random initial population
        (the rest is ``0`` or ``1`` equally); 1/3 is the uniform ternary string.
    shift : "floor", "min", float or None
        How fitness becomes a positive roulette weight (module docstring).
    record_every : int
        Record the history every this many generations (and at the last).
    target_class : {None, 0, 1}
        Learn the one class the 1989 report's classifiers "attempt to predict": every member's
        class position is this class and is never mutated.  With it the trivial member
        (all ``#``) scores ``L * (N_target - N_other)``, which is negative when the target
        is the minority class, instead of winning by predicting the majority.  None (the
        default) lets the class position evolve with the rest.
    covering : int
        Beyond the 1989 report (as XCS and ExSTraCS do): up to this many of each generation's
        offspring are instead made from a training message that no accurate member (one
        that misclassifies nothing and scores above ``L``) matches: the message's bits, each
        turned into ``#`` with probability ``dont_care_rate``, predicting its class.  Only
        messages of ``target_class`` (or of either class without one) are covered.
        0 (the default) is the 1989 report's algorithm.
    stop_at : float, optional
        Stop after the first generation whose best fitness reaches this (the history then
        ends there; ``params["generations_run"]`` says how many ran).
    crowding_pool : {"all", "accurate"}
        With crowding, where an offspring looks for the member it replaces: ``"all"`` (the
        1989 report's pool, the default) or ``"accurate"`` (an accurate offspring crowds
        among accurate members only; see docs/classifier.md for when each helps).

    Examples
    --------
    >>> EvolveConfig(population=100).checked().offspring
    10
    >>> EvolveConfig(population=2.5).checked()
    Traceback (most recent call last):
    host.errors.UserError: population 2.5 is not an integer
    """

    population: int = 200
    generations: int = 300
    crowding: bool = False
    seed: int = 0
    offspring: int | None = None
    crowding_factor: int = 4
    crossover_rate: float = 0.8
    mutation_rate: float = 0.01
    dont_care_rate: float = 1 / 3
    shift: Any = "floor"
    record_every: int = 1
    target_class: int | None = None
    covering: int = 0
    stop_at: float | None = None
    crowding_pool: str = "all"

    def checked(self) -> EvolveConfig:
        """A copy with every field checked and the default ``offspring`` filled in.

        Returns
        -------
        EvolveConfig

        Raises
        ------
        UserError
            One message naming the first bad field.

        Examples
        --------
        >>> EvolveConfig(shift=float("nan")).checked()
        Traceback (most recent call last):
        host.errors.UserError: shift nan is not a finite number
        """
        pop = checks.integer("population", self.population, 0, checks.MAX_POPULATION)
        if pop < 2:
            raise UserError(f"population {pop} is too small: selection needs at least 2")
        gens = checks.integer("generations", self.generations, 0, checks.MAX_GENERATIONS)
        checks.integer("seed", self.seed, 0)
        off = max(2, 2 * (pop // 20)) if self.offspring is None else self.offspring
        off = checks.integer("offspring", off, 2)
        if off % 2:
            raise UserError(f"offspring {off}: must be an even number >= 2 (pairs of parents)")
        factor = checks.integer("crowding_factor", self.crowding_factor, 1, pop)
        if not isinstance(self.crowding, bool):
            raise UserError(f"crowding {self.crowding!r} is not true or false")
        pool = factor if self.crowding else 1
        if off * pool > pop:
            what = (f"offspring {off} x crowding pool {pool}" if self.crowding
                    else f"offspring {off}")
            raise UserError(f"population {pop} is too small for the selection: {what} "
                            f"replacement candidates are drawn distinct from it")
        for name in ("crossover_rate", "mutation_rate", "dont_care_rate"):
            checks.real(name, getattr(self, name), 0.0, 1.0)
        _check_shift(self.shift)
        checks.integer("record_every", self.record_every, 1)
        checks.class_bit("target_class", self.target_class, none_ok=True)
        checks.integer("covering", self.covering, 0, off)
        if self.stop_at is not None:
            checks.real("stop_at", self.stop_at)
        if self.crowding_pool not in CROWDING_POOLS:
            raise UserError(f"crowding_pool {self.crowding_pool!r}: use one of "
                            f"{', '.join(CROWDING_POOLS)}")
        return replace(self, population=pop, generations=gens, offspring=off)


def _check_shift(shift: Any) -> None:
    if shift is None or shift in ("floor", "min"):
        return
    if isinstance(shift, str):
        raise UserError(f"shift={shift!r}: use 'floor', 'min', a number or None")
    checks.real("shift", shift)


@dataclass
class _State:
    """The population and everything scored about it."""

    codes: np.ndarray
    fit: np.ndarray
    matched: np.ndarray
    incorrect: np.ndarray
    cover: np.ndarray | None = None


def _initial_codes(cfg: EvolveConfig, rng: np.random.Generator,
                   initial: Sequence[str] | None) -> np.ndarray:
    L = MESSAGE_LENGTH
    if initial is not None:
        codes = classifier_matrix(list(initial))
        if codes.shape[0] != cfg.population:
            raise UserError(f"initial population has {codes.shape[0]} classifiers, "
                            f"population is {cfg.population}")
    else:
        u = rng.random((cfg.population, L))
        codes = np.where(u < cfg.dont_care_rate, DONT_CARE,
                         (rng.random((cfg.population, L)) < 0.5)).astype(np.int8)
        codes[:, CLASS_POSITION] = rng.integers(0, 2, cfg.population)
    if cfg.target_class is not None:
        codes[:, CLASS_POSITION] = cfg.target_class
    return codes


def _offspring(cfg: EvolveConfig, st: _State, ms: _MessageSet,
               rng: np.random.Generator, w: np.ndarray) -> np.ndarray:
    """Roulette parents, one-point crossover, mutation, then covering."""
    L, off = MESSAGE_LENGTH, int(cfg.offspring or 2)
    cdf = np.cumsum(w)
    parents = np.searchsorted(cdf, rng.random(off) * cdf[-1], side="right")
    np.minimum(parents, cfg.population - 1, out=parents)
    half = off // 2
    a, b = st.codes[parents[:half]], st.codes[parents[half:]]
    cut = rng.integers(1, L, half)
    cut = np.where(rng.random(half) < cfg.crossover_rate, cut, L)
    left = np.arange(L)[None, :] < cut[:, None]
    children = np.concatenate([np.where(left, a, b), np.where(left, b, a)])
    mut = rng.random((off, L)) < cfg.mutation_rate
    if mut.any():
        step = rng.integers(1, 3, (off, L)).astype(np.int8)
        mutated = (children + step) % 3
        if cfg.target_class is None:
            mutated[:, CLASS_POSITION] = 1 - children[:, CLASS_POSITION]
        else:
            mutated[:, CLASS_POSITION] = children[:, CLASS_POSITION]
        children = np.where(mut, mutated, children).astype(np.int8)
    if cfg.covering:
        _cover_messages(cfg, st, ms, rng, children)
    return children


def _cover_messages(cfg: EvolveConfig, st: _State, ms: _MessageSet,
                    rng: np.random.Generator, children: np.ndarray) -> None:
    """Replace the first children by covers of messages no accurate member matches."""
    accurate = (st.incorrect == 0) & (st.fit > MESSAGE_LENGTH)
    tc = cfg.target_class
    want = ms.is1 if tc == 1 else (~ms.is1 if tc == 0 else np.ones(ms.n, bool))
    uncovered = np.flatnonzero(want & ~st.matched[accurate].any(0))
    if uncovered.size:
        picks = rng.choice(uncovered, min(cfg.covering, uncovered.size), replace=False)
        made = ms.bits[picks].astype(np.int8)
        made[:, :CLASS_POSITION][rng.random((picks.size, CLASS_POSITION))
                                 < cfg.dont_care_rate] = DONT_CARE
        children[:picks.size] = made


def _victims(cfg: EvolveConfig, st: _State, rng: np.random.Generator, w: np.ndarray,
             children: np.ndarray, c_accurate: np.ndarray) -> np.ndarray:
    """The members the children replace (distinct), by ``1 / fitness`` and crowding."""
    off = children.shape[0]
    pool = cfg.crowding_factor if cfg.crowding else 1
    inv = 1.0 / w
    if not cfg.crowding:
        return _draw_without_replacement(rng, inv, off)
    if cfg.crowding_pool == "accurate":
        return _victims_accurate(cfg, st, rng, inv, children, c_accurate)
    pools = _draw_without_replacement(rng, inv, off * pool).reshape(off, pool)
    same = (st.codes[pools] == children[:, None, :]).sum(2)
    return pools[np.arange(off), same.argmax(1)]


def _victims_accurate(cfg: EvolveConfig, st: _State, rng: np.random.Generator,
                      inv: np.ndarray, children: np.ndarray,
                      c_accurate: np.ndarray) -> np.ndarray:
    """Crowding only among accurate members: an accurate child replaces the most similar
    of a pool of accurate members drawn by ``1 / fitness``; every other child (and an
    accurate one when fewer than ``crowding_factor`` accurate members are free) replaces
    a member drawn by ``1 / fitness`` over the whole population."""
    off, pool = children.shape[0], cfg.crowding_factor
    order = _draw_without_replacement(rng, inv, cfg.population)
    accurate = (st.incorrect == 0) & (st.fit > MESSAGE_LENGTH)
    taken = np.zeros(cfg.population, bool)
    victims = np.empty(off, np.int64)
    for j in range(off):
        free = order[~taken[order]]
        if c_accurate[j]:
            acc = free[accurate[free]][:pool]
            if acc.size == pool:
                same = (st.codes[acc] == children[j][None, :]).sum(1)
                victims[j] = acc[int(same.argmax())]
                taken[victims[j]] = True
                continue
        victims[j] = free[0]
        taken[victims[j]] = True
    return victims


def _generation(cfg: EvolveConfig, st: _State, ms: _MessageSet, rng: np.random.Generator,
                sp_masks: np.ndarray | None) -> None:
    """One steady-state generation: offspring, scoring, replacement (in place)."""
    w = _weights(st.fit, cfg.shift)
    children = _offspring(cfg, st, ms, rng, w)
    c_fit, c_matched, _, c_incorrect = ms.score(children)
    c_accurate = (c_incorrect == 0) & (c_fit > MESSAGE_LENGTH)
    victims = _victims(cfg, st, rng, w, children, c_accurate)
    st.codes[victims] = children
    st.fit[victims] = c_fit
    st.matched[victims] = c_matched
    st.incorrect[victims] = c_incorrect
    if st.cover is not None and sp_masks is not None:
        st.cover[victims] = _cover(c_matched, sp_masks)


class _Recorder:
    """The history of a run, one row per recorded generation."""

    def __init__(self, names: list[str], sp_masks: np.ndarray | None,
                 sp_classes: np.ndarray | None):
        self.names, self.sp_classes = names, sp_classes
        self.sp_sizes = sp_masks.sum(1).astype(np.float64) if sp_masks is not None else None
        self.gen: list[int] = []
        self.best: list[float] = []
        self.mean: list[float] = []
        self.distinct: list[int] = []
        self.species: list[np.ndarray] = []
        self.species_best: list[list[float]] = []

    def species_now(self, st: _State) -> np.ndarray:
        assert st.cover is not None and self.sp_sizes is not None
        assert self.sp_classes is not None
        return _species_of(st.cover, self.sp_sizes, st.incorrect,
                           st.codes[:, CLASS_POSITION], self.sp_classes)

    def __call__(self, g: int, st: _State) -> None:
        self.gen.append(g)
        self.best.append(float(st.fit.max()))
        self.mean.append(float(st.fit.mean()))
        self.distinct.append(_count_distinct(st.codes))
        if self.names:
            sp = self.species_now(st)
            self.species.append(np.bincount(sp + 1, minlength=len(self.names) + 1))
            self.species_best.append([float(st.fit[sp == k].max()) if (sp == k).any()
                                      else np.nan for k in range(-1, len(self.names))])

    def history(self) -> History:
        hist = History(np.array(self.gen), np.array(self.best), np.array(self.mean),
                       np.array(self.distinct))
        if self.names:
            counts = np.stack(self.species)
            bests = np.array(self.species_best, float)
            hist.species = {"other": counts[:, 0]}
            hist.species_best = {"other": bests[:, 0]}
            for k, n in enumerate(self.names):
                hist.species[n] = counts[:, k + 1]
                hist.species_best[n] = bests[:, k + 1]
        return hist


def _result(cfg: EvolveConfig, st: _State, ms: _MessageSet, rec: _Recorder) -> Evolution:
    """The :class:`Evolution` of a finished run."""
    members: dict[str, list[int]] = {}
    if rec.names:
        sp = rec.species_now(st)
        members = {n: np.flatnonzero(sp == k).tolist() for k, n in enumerate(rec.names)}
    strings = [classifier_string(r) for r in st.codes]
    ib = int(np.argmax(st.fit))
    params = {k: v for k, v in asdict(cfg).items()}
    params.update(messages=ms.n, generations_run=int(rec.gen[-1]))
    return Evolution(best=strings[ib], best_fitness=float(st.fit[ib]),
                     population=list(zip(strings, st.fit.tolist())),
                     history=rec.history(), params=params,
                     default_class=1 if ms.frac1 > 0.5 else 0, species_members=members,
                     incorrect=st.incorrect.astype(int).tolist())


def evolve_with(messages: Any, cfg: EvolveConfig, *,
                species: Mapping[str, Sequence[int] | np.ndarray] | None = None,
                progress: Callable[[int, int], None] | None = None,
                initial: Sequence[str] | None = None) -> Evolution:
    """:func:`evolve` with its parameters in an :class:`EvolveConfig`.

    Parameters
    ----------
    messages : sequence of str
    cfg : EvolveConfig
    species, progress, initial
        As for :func:`evolve`.

    Returns
    -------
    Evolution

    Raises
    ------
    UserError
        As for :func:`evolve`.

    Examples
    --------
    >>> run = evolve_with(SEED_ORDER1_MESSAGES, EvolveConfig(population=40, generations=5))
    >>> run.params["generations_run"]
    5
    """
    cfg = cfg.checked()
    ms = _MessageSet(messages)
    present = set(np.unique(ms.cls).tolist())
    if present != {0, 1}:
        missing = ({0, 1} - present).pop()
        raise UserError(f"class {missing} has no training message: both classes are needed")
    rng = np.random.default_rng(cfg.seed)
    codes = _initial_codes(cfg, rng, initial)
    fit, matched, _, incorrect = ms.score(codes)
    names, sp_masks, sp_classes = _species_setup(species, ms)
    st = _State(codes, fit, matched, incorrect,
                _cover(matched, sp_masks) if names else None)
    rec = _Recorder(names, sp_masks, sp_classes)
    rec(0, st)
    for g in range(1, cfg.generations + 1):
        _generation(cfg, st, ms, rng, sp_masks)
        done = cfg.stop_at is not None and float(st.fit.max()) >= cfg.stop_at
        if g % cfg.record_every == 0 or g == cfg.generations or done:
            rec(g, st)
        if progress is not None:
            progress(g, cfg.generations)
        if done:
            break
    return _result(cfg, st, ms, rec)


def evolve(messages: Any, *, population: int = 200, generations: int = 300, crowding: bool = False,
           seed: int = 0, offspring: int | None = None, crowding_factor: int = 4,
           crossover_rate: float = 0.8, mutation_rate: float = 0.01,
           dont_care_rate: float = 1 / 3, shift: Any = "floor",
           species: Mapping[str, Sequence[int] | np.ndarray] | None = None,
           record_every: int = 1, target_class: int | None = None, covering: int = 0,
           stop_at: float | None = None,
           progress: Callable[[int, int], None] | None = None,
           initial: Sequence[str] | None = None, crowding_pool: str = "all") -> Evolution:
    """Evolve a population of classifiers for the messages with the 1989 report's genetic algorithm.

    Parameters
    ----------
    messages : sequence of str
        42-bit training messages, class bit last; both classes must be present.
    population, generations, crowding, seed, offspring, crowding_factor
        See :class:`EvolveConfig` (as are all the other keyword parameters but
        ``species``, ``progress`` and ``initial``).
    crossover_rate, mutation_rate, dont_care_rate, shift, record_every
        See :class:`EvolveConfig`.
    target_class, covering, stop_at, crowding_pool
        See :class:`EvolveConfig`.
    species : mapping name -> message indices or boolean mask, optional
        The messages each species should cover (all of one class).  A member belongs to the
        species of its class whose messages it covers most, when it covers at least half
        of them and misclassifies no message; :attr:`History.species` counts them.
    progress : callable(generation, generations), optional
        Called after every generation (the CLI draws a progress bar with it).
    initial : sequence of str, optional
        Start from these classifiers instead of a random population.

    Returns
    -------
    Evolution

    Raises
    ------
    UserError
        Bad messages, a class missing, a population too small for the selection, bad rates,
        or non-positive fitness with ``shift=None``.

    Examples
    --------
    >>> run = evolve(SEED_ORDER1_MESSAGES, population=100, generations=300, seed=1)
    >>> fitness(run.best, SEED_ORDER1_MESSAGES) == run.best_fitness
    True
    """
    cfg = EvolveConfig(population=population, generations=generations, crowding=crowding,
                       seed=seed, offspring=offspring, crowding_factor=crowding_factor,
                       crossover_rate=crossover_rate, mutation_rate=mutation_rate,
                       dont_care_rate=dont_care_rate, shift=shift, record_every=record_every,
                       target_class=target_class, covering=covering, stop_at=stop_at,
                       crowding_pool=crowding_pool)
    return evolve_with(messages, cfg, species=species, progress=progress, initial=initial)


__all__ = [
    "CLASS_POSITION", "CROWDING_POOLS", "DONT_CARE", "FIELDS", "MESSAGE_LENGTH",
    "SEED_ORDER1_FIELDS", "SEED_ORDER1_MESSAGES", "Evolution", "EvolveConfig", "History",
    "OrderedEvolution", "classifier_matrix", "classifier_string", "classifies_all",
    "describe", "discriminating_bits", "discriminating_fields", "evolve", "evolve_orders",
    "evolve_with", "field_of", "field_slices", "fields_of_message", "fitness",
    "fitness_many", "message_from_fields", "message_matrix", "population_votes",
]
#: Private helpers that tests and benchmarks reach through this module's old name.
_REEXPORTED_PRIVATE = (_FIELD_OF_POSITION, _SYMBOLS, _SHIFTS, _count_distinct,
                       _draw_without_replacement, _matches, _MessageSet, _pack,
                       _pack_classifiers, _weights)
