"""The population of the accuracy-based classifier system (:mod:`host.classifiers.xcs`).

Macro-classifiers in fixed-capacity arrays: a condition on the environment message (41
positions over ``0 1 #``) and on the incoming tag (``tag_bits`` positions), a kind (poster
or decider), an action (a decider's class; a poster's tag genes: literal ``0``/``1`` or the
pass-through of one message bit), and XCS's bookkeeping: prediction ``p``, prediction
error ``eps``, fitness ``F``, experience, numerosity, action-set size estimate and the time
of the last genetic algorithm in its action set.  Updates, the genetic algorithm in the
action set (niche mutation, two-point crossover, GA subsumption) and deletion follow
Butz and Wilson's algorithmic description of XCS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from host.classifiers.messages import CLASS_POSITION, DONT_CARE

POSTER, DECIDER = 0, 1
LIT0, LIT1 = -1, -2
_ENV_SHIFTS = np.arange(CLASS_POSITION - 1, -1, -1, dtype=np.uint64)


def _pack_env(bits: np.ndarray) -> np.ndarray:
    return (bits.astype(np.uint64) << _ENV_SHIFTS).sum(axis=-1, dtype=np.uint64)


def word_bits(word: int) -> np.ndarray:
    """The 41 condition bits of a packed message word, most significant first.

    Examples
    --------
    >>> word_bits(1 << 40)[:2].tolist()
    [1, 0]
    """
    return ((int(word) >> np.arange(CLASS_POSITION - 1, -1, -1)) & 1).astype(np.int8)


@dataclass
class Params:
    """The numbers the population needs (filled from :class:`~host.classifiers.xcs.XCSConfig`).

    Examples
    --------
    >>> from host.classifiers.xcs import XCS, XCSConfig
    >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
    ...                                          instances=20).pop
    >>> pop.prm.capacity
    20
    """

    capacity: int
    tag_bits: int
    beta: float
    alpha: float
    epsilon0: float
    nu: float
    crossover_rate: float
    mutation_rate: float
    delete_threshold: int
    fitness_fraction: float
    subsumption_threshold: int
    subsumption: bool
    pass_through: float
    poster_fraction: float
    data_bits: int


class Population:
    """Macro-classifiers in arrays of ``capacity`` slots (``alive`` marks the used ones).

    Examples
    --------
    >>> from host.classifiers.xcs import XCS, XCSConfig
    >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
    ...                                          instances=20).pop
    >>> 0 < pop.total() <= 20
    True
    """

    def __init__(self, prm: Params, rng: np.random.Generator):
        self.prm, self.rng = prm, rng
        n, T = prm.capacity, prm.tag_bits
        self.env = np.full((n, CLASS_POSITION), DONT_CARE, np.int8)
        self.tag = np.full((n, T), DONT_CARE, np.int8)
        self.kind = np.zeros(n, np.int8)
        self.act = np.zeros(n, np.int64)
        self.genes = np.full((n, T), LIT0, np.int16)
        self.p = np.zeros(n)
        self.eps = np.zeros(n)
        self.F = np.zeros(n)
        self.exp = np.zeros(n)
        self.num = np.zeros(n, np.int64)
        self.as_size = np.ones(n)
        self.ts = np.zeros(n)
        self.alive = np.zeros(n, bool)
        self.value = np.zeros(n, np.uint64)
        self.care = np.zeros(n, np.uint64)
        self.tvalue = np.zeros(n, np.int64)
        self.tcare = np.zeros(n, np.int64)
        self._tshift = np.arange(T - 1, -1, -1)
        #: Positions that have shown both values in the messages seen so far.
        self.varying = np.zeros(CLASS_POSITION, bool)

    # --- matching and actions -------------------------------------------------------------
    def repack(self, k: np.ndarray | int) -> None:
        """Refresh the packed words of slots ``k`` after their conditions changed.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> pop.repack(0)
        """
        ks = np.atleast_1d(k)
        self.value[ks] = _pack_env(self.env[ks] == 1)
        self.care[ks] = _pack_env(self.env[ks] != DONT_CARE)
        self.tvalue[ks] = ((self.tag[ks] == 1).astype(np.int64) << self._tshift).sum(1)
        self.tcare[ks] = ((self.tag[ks] != DONT_CARE).astype(np.int64) << self._tshift).sum(1)

    def match(self, word: int, tags: list[int], kind: int) -> np.ndarray:
        """Indices of the living members of ``kind`` matching the message and one of the
        tags on the message list.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> pop.match(0, [0], 1).size > 0
        True
        """
        ok = self.alive & (self.kind == kind)
        ok &= ((np.uint64(word) ^ self.value) & self.care) == 0
        hit = np.zeros_like(ok)
        for t in tags:
            hit |= ((t ^ self.tvalue) & self.tcare) == 0
        return np.flatnonzero(ok & hit)

    def outputs(self, idx: np.ndarray, bits: np.ndarray) -> np.ndarray:
        """The action of each member of ``idx`` on a message: a decider's class, a poster's
        tag (its genes applied to the message bits).

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> M = pop.match(0, [0], 1)
        >>> set(pop.outputs(M, word_bits(0)).tolist()) <= {0, 1}
        True
        """
        out = self.act[idx].copy()
        post = self.kind[idx] == POSTER
        if post.any():
            g = self.genes[idx[post]]
            b = np.where(g == LIT0, 0, np.where(g == LIT1, 1, bits[np.clip(g, 0, None)]))
            out[post] = (b.astype(np.int64) << self._tshift).sum(1)
        return out

    # --- credit ---------------------------------------------------------------------------
    def update(self, A: np.ndarray, target: float) -> None:
        """Widrow-Hoff (with the moyenne adaptative modifiee) updates of the action set
        ``A`` towards ``target``, then its fitness by relative accuracy.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> M = pop.match(0, [0], 1)
        >>> pop.update(M, 1000.0)
        >>> bool((pop.exp[M] > 0).all())
        True
        """
        prm = self.prm
        self.exp[A] += 1
        rate = np.maximum(prm.beta, 1.0 / self.exp[A])
        err = np.abs(target - self.p[A])
        self.eps[A] += rate * (err - self.eps[A])
        self.p[A] += rate * (target - self.p[A])
        size = float(self.num[A].sum())
        self.as_size[A] += rate * (size - self.as_size[A])
        kappa = np.where(self.eps[A] < prm.epsilon0, 1.0,
                         prm.alpha * (np.maximum(self.eps[A], 1e-9) / prm.epsilon0) ** -prm.nu)
        share = kappa * self.num[A]
        self.F[A] += prm.beta * (share / share.sum() - self.F[A])

    # --- insertion, deletion --------------------------------------------------------------
    def insert(self, env: np.ndarray, tag: np.ndarray, kind: int, act: int,
               genes: np.ndarray, p: float, eps: float, F: float, t: float,
               as_size: float) -> int:
        """Insert a classifier (or add one to the numerosity of an identical one).

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> k = pop.insert(np.full(41, 2, np.int8), np.full(1, 2, np.int8), 1, 0,
        ...                np.full(1, -1, np.int16), 500.0, 0.0, 0.01, 0.0, 1.0)
        >>> bool(pop.alive[k])
        True
        """
        same = np.flatnonzero(self.alive & (self.kind == kind) & (self.act == act)
                              & (self.env == env).all(1) & (self.tag == tag).all(1)
                              & (self.genes == genes).all(1))
        if same.size:
            self.num[same[0]] += 1
            return int(same[0])
        free = np.flatnonzero(~self.alive)
        k = int(free[0]) if free.size else self._delete_one(force_slot=True)
        self.env[k], self.tag[k], self.kind[k], self.act[k] = env, tag, kind, act
        self.genes[k] = genes
        self.p[k], self.eps[k], self.F[k], self.exp[k] = p, eps, F, 0.0
        self.num[k], self.as_size[k], self.ts[k], self.alive[k] = 1, as_size, t, True
        self.repack(k)
        return k

    def total(self, kind: int | None = None) -> int:
        """The population size (summed numerosity), of one kind or of both.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> pop.total() == pop.total(1)
        True
        """
        sel = self.alive if kind is None else self.alive & (self.kind == kind)
        return int(self.num[sel].sum())

    def share(self, kind: int) -> int:
        """How many of the ``capacity`` micro-classifiers ``kind`` may hold.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> pop.share(0), pop.share(1)
        (0, 20)
        """
        posters = round(self.prm.capacity * self.prm.poster_fraction)
        return posters if kind == POSTER else self.prm.capacity - posters

    def trim(self, kind: int | None = None) -> None:
        """Delete members of ``kind`` (both kinds when None) until it holds at most its
        share of the capacity, so that posters and deciders keep their shares.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> pop.trim()
        >>> pop.total() <= 20
        True
        """
        for k in ((POSTER, DECIDER) if kind is None else (kind,)):
            while self.total(k) > self.share(k):
                self._delete_one(kind=k)

    def _delete_one(self, force_slot: bool = False, kind: int | None = None) -> int:
        """Remove one micro-classifier (of ``kind``) chosen by XCS's deletion vote; with
        ``force_slot`` free a whole slot (for an insertion when every slot is taken)."""
        prm = self.prm
        live = np.flatnonzero(self.alive if kind is None else self.alive & (self.kind == kind))
        num = self.num[live].astype(float)
        mean_f = self.F[live].sum() / num.sum()
        vote = self.as_size[live] * num
        weak = (self.exp[live] > prm.delete_threshold) & (
            self.F[live] / num < prm.fitness_fraction * mean_f)
        vote = np.where(weak, vote * mean_f / np.maximum(self.F[live] / num, 1e-12), vote)
        if kind == POSTER:
            # a poster's niche is its own tag, so relative accuracy says little: the
            # posters whose tags are worth least to their readers go first
            r = max(float(self.p[live].max()), 1e-9)
            vote = num * (1.05 * r - self.p[live])
        cdf = np.cumsum(vote)
        j = int(live[min(int(np.searchsorted(cdf, self.rng.random() * cdf[-1], "right")),
                         live.size - 1)])
        self.num[j] = 0 if force_slot else self.num[j] - 1
        if self.num[j] <= 0:
            self.alive[j] = False
            self.num[j] = 0
        return j

    # --- the genetic algorithm ------------------------------------------------------------
    def random_genes(self, free_positions: np.ndarray) -> np.ndarray:
        """A poster's tag genes: ``tag_bits - data_bits`` literal address genes, then
        ``data_bits`` data genes, each (with probability ``pass_through``) the pass-through
        of one of ``free_positions`` that has varied in the messages seen, else a literal.

        A bit the condition fixes, or one that never varies, is a literal when passed
        through, so only open, varying positions are worth passing.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> pop.random_genes(np.arange(3)).shape
        (1,)
        """
        rng, prm = self.rng, self.prm
        T = prm.tag_bits
        genes = np.where(rng.random(T) < 0.5, LIT0, LIT1).astype(np.int16)
        cand = free_positions[self.varying[free_positions]] if free_positions.size else \
            free_positions
        for j in range(T - prm.data_bits, T):
            if cand.size and rng.random() < prm.pass_through:
                genes[j] = int(cand[int(rng.integers(cand.size))])
        return genes

    def genetic_step(self, A: np.ndarray, bits: np.ndarray, tag_bits: np.ndarray,
                     t: float) -> None:
        """Two offspring from the action set ``A`` (roulette on fitness), two-point
        crossover of the conditions, niche mutation (a position becomes ``#`` or the bit of
        the current message or tag), action mutation; each offspring is subsumed by an
        experienced accurate more general parent or inserted.

        Examples
        --------
        >>> from host.classifiers.xcs import XCS, XCSConfig
        >>> pop = XCS(XCSConfig(population=20)).fit(np.zeros((4, 2), int), [0, 1, 0, 1],
        ...                                          instances=20).pop
        >>> M = pop.match(0, [0], 1)
        >>> pop.genetic_step(M, word_bits(0), np.zeros(1, np.int8), 100.0)
        >>> pop.total() <= 20
        True
        """
        prm, rng = self.prm, self.rng
        self.ts[A] = t
        w = self.F[A]
        cdf = np.cumsum(w)
        if cdf[-1] <= 0:
            return
        par = A[np.minimum(np.searchsorted(cdf, rng.random(2) * cdf[-1], "right"), A.size - 1)]
        conds = [np.concatenate([self.env[k], self.tag[k]]) for k in par]
        acts = [int(self.act[k]) for k in par]
        genes = [self.genes[k].copy() for k in par]
        p = [float(self.p[k]) for k in par]
        eps = [float(self.eps[k]) for k in par]
        F = [float(self.F[k] / self.num[k]) for k in par]
        if rng.random() < prm.crossover_rate:
            a, b = sorted(rng.integers(0, conds[0].size + 1, 2))
            conds[0][a:b], conds[1][a:b] = conds[1][a:b].copy(), conds[0][a:b].copy()
            p = [sum(p) / 2] * 2
            eps = [sum(eps) / 2] * 2
            F = [sum(F) / 2] * 2
        here = np.concatenate([bits, tag_bits])
        for j in range(2):
            self._mutate(conds[j], here, genes[j], j, acts, int(self.kind[par[j]]))
            self._place(par, conds[j], acts[j], genes[j], p[j], eps[j], 0.1 * F[j], t)
        self.trim(int(self.kind[par[0]]))

    def _mutate(self, cond: np.ndarray, here: np.ndarray, genes: np.ndarray, j: int,
                acts: list[int], kind: int) -> None:
        rng, mu = self.rng, self.prm.mutation_rate
        m = rng.random(cond.size) < mu
        cond[m] = np.where(cond[m] == DONT_CARE, here[m], DONT_CARE)
        if kind == DECIDER:
            if rng.random() < mu:
                acts[j] = 1 - acts[j]
        else:
            # the address and the pass-through sources are the poster's identity (what
            # its readers rely on): only literal data genes mutate (flip)
            data = np.arange(genes.size) >= genes.size - self.prm.data_bits
            flip = data & (genes < 0) & (rng.random(genes.size) < mu)
            genes[flip] = np.where(genes[flip] == LIT0, LIT1, LIT0)

    def _place(self, parents: np.ndarray, cond: np.ndarray, act: int, genes: np.ndarray,
               p: float, eps: float, F: float, t: float) -> None:
        prm = self.prm
        env, tag = cond[:CLASS_POSITION], cond[CLASS_POSITION:]
        kind = int(self.kind[parents[0]])
        if prm.subsumption:
            for k in parents:
                if self._subsumes(int(k), env, tag, act, genes):
                    self.num[k] += 1
                    return
        self.insert(env, tag, kind, act, genes, p, eps, F, t,
                    float(self.as_size[parents[0]]))

    def _subsumes(self, k: int, env: np.ndarray, tag: np.ndarray, act: int,
                  genes: np.ndarray) -> bool:
        """Whether member ``k`` is experienced, accurate, has the same action and a
        condition at least as general as (env, tag) and strictly more general."""
        prm = self.prm
        if not (self.exp[k] > prm.subsumption_threshold and self.eps[k] < prm.epsilon0):
            return False
        if self.act[k] != act or not (self.genes[k] == genes).all():
            return False
        mine = np.concatenate([self.env[k], self.tag[k]])
        theirs = np.concatenate([env, tag])
        general = (mine == DONT_CARE) | (mine == theirs)
        return bool(general.all() and (mine == DONT_CARE).sum() > (theirs == DONT_CARE).sum())
