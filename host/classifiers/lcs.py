"""The full classifier system over the Pebble_Pond message stream (beyond the 1989 report).

:class:`ClassifierSystem` (the default, :class:`host.classifiers.chains.ChainSystem`) forms
the chain across message order in every seed measured (docs/classifier.md);
:class:`BucketBrigadeSystem`, described below, is Holland's strength-and-bucket-brigade
system as first built, kept for comparison and for :func:`train_with_restarts` (it forms
the chain in a minority of seeds).

The 1989 report's first system keeps one population per message order and so cannot learn a class
that needs two orders at once.  Its proposed next step is Holland's classifier system: a
message list, classifiers that post messages, bids, and bucket-brigade credit assignment
across message order.  This module is that system, kept small:

- **Messages.**  An image is presented one environment message per step, in arrival order
  (the 41 condition bits of its 42-bit messages; the class bit is the answer, hidden).
  The *message list* at step k holds the environment message k and the internal messages
  (``tag_bits``-bit tags) posted at step k - 1.
- **Classifiers.**  Each has an environment condition (41 positions over ``0 1 #``), a tag
  condition (``tag_bits`` positions over ``0 1 #``; all ``#`` matches even an empty list),
  and an action: a *poster* posts a tag, each tag bit a literal ``0``/``1`` or a
  pass-through of one bit of the message it matched (Holland's ``#`` in an action); a
  *decider* names a class.  Posters act at every
  step but the last, deciders only at the last.
- **Bids.**  Every matching classifier bids ``bid * strength * (1 + specificity) / 2``
  plus Gaussian noise (learning only).  At a posting step the ``list_size`` highest bidders
  post; at the last step the highest-bidding decider decides.
- **Bucket brigade.**  Every winner pays its bid to its *suppliers* (the classifiers whose
  posted tags its tag condition matched, shared equally; with no supplier the bid goes to
  the environment); the decider receives ``reward`` when the class is right and pays
  ``penalty`` when it is wrong.  Every step
  all strengths pay a small tax.  So a poster is paid by the deciders that use its tag, and
  credit flows back across message order.
- **Covering** (``covering=True``, as UCS and ExSTraCS do, beyond Holland's): while
  learning, when no matching decider names the right class a decider is made from the
  last message, one posted tag and the label; when no poster matches a message a poster is
  made from it with a random tag.  Each replaces the weakest member of its kind.
- **Genetic algorithm.**  Every ``ga_period`` episodes, ``ga_offspring`` offspring are
  made by strength-proportional (roulette) parents, one-point crossover over the
  conditions, and mutation over ``{0, 1, #}`` (actions mutate too); each replaces the
  most similar member of a pool of ``crowding_factor`` members drawn by ``1 / strength``
  (crowding, as in :mod:`host.classifiers.ga`), drawn among the members of the offspring's
  kind, so that posters and deciders keep their shares of the population (without that,
  posters, paid only when a decider uses their tag, die out before any chain forms).  An
  offspring starts with ``offspring_strength`` times its parents' mean strength, so that
  a mutant (say, a poster made general) must earn its place before it outbids its
  parents.

Deterministic for a seed.  See docs/classifier.md for the task it solves that the
one-population-per-order GA cannot.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np

from host.classifiers import checks
from host.classifiers.chains import ChainConfig, ChainSystem
from host.classifiers.ga import CLASS_POSITION, DONT_CARE, _pack
from host.classifiers.stream import prepare_images as _prepare
from host.errors import UserError

POSTER, DECIDER = 0, 1


@dataclass
class BucketBrigadeConfig:
    """Parameters of :class:`BucketBrigadeSystem` (see the module docstring).

    Examples
    --------
    >>> BucketBrigadeConfig().population
    400
    """

    population: int = 400
    tag_bits: int = 4
    bid: float = 0.1
    bid_noise: float = 0.02
    tax: float = 0.002
    reward: float = 10.0
    penalty: float = 10.0
    initial_strength: float = 10.0
    list_size: int = 8
    ga_period: int = 50
    ga_offspring: int = 8
    crowding_factor: int = 4
    crossover_rate: float = 0.8
    mutation_rate: float = 0.02
    dont_care_rate: float = 0.9
    poster_fraction: float = 0.5
    offspring_strength: float = 0.25
    covering: bool = True
    pass_through: float = 0.25
    varying_sources: bool = True

    def check(self) -> None:
        """Raise a UserError naming the first bad field.

        Raises
        ------
        UserError

        Examples
        --------
        >>> BucketBrigadeConfig(population=2.5).check()
        Traceback (most recent call last):
        host.errors.UserError: population 2.5 is not an integer
        """
        pop = checks.integer("population", self.population, 0, checks.MAX_POPULATION)
        if pop < 4:
            raise UserError(f"population {self.population} is too small (at least 4)")
        checks.integer("tag_bits", self.tag_bits, 0)
        if not 1 <= self.tag_bits <= 16:
            raise UserError(f"tag_bits {self.tag_bits} must be 1..16")
        for name in ("list_size", "ga_period", "ga_offspring", "crowding_factor"):
            checks.integer(name, getattr(self, name), 1)
        if self.ga_offspring * self.crowding_factor > self.population:
            raise UserError(f"population {self.population} is too small for the selection: "
                            f"{self.ga_offspring} offspring x crowding pool "
                            f"{self.crowding_factor}")
        for name in ("crossover_rate", "mutation_rate", "dont_care_rate", "poster_fraction",
                     "bid", "tax", "bid_noise", "offspring_strength", "pass_through"):
            checks.real(name, getattr(self, name), 0.0, 1.0)
        for name in ("reward", "penalty", "initial_strength"):
            checks.real(name, getattr(self, name), 0.0, 1e9)
        for name in ("covering", "varying_sources"):
            if not isinstance(getattr(self, name), bool):
                raise UserError(f"{name} {getattr(self, name)!r} is not true or false")


@dataclass
class Episode:
    """What one presentation of an image did.

    Examples
    --------
    >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
    >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
    >>> len(cs.episode([0, 1], learn=False).posted)
    2
    """

    decision: int | None
    winner: int | None
    posted: list[dict[int, list[int]]] = field(default_factory=list)


class BucketBrigadeSystem:
    """Holland's classifier system with a message list and the bucket brigade.

    Parameters
    ----------
    config : BucketBrigadeConfig, optional
    seed : int

    Examples
    --------
    >>> from host.classifiers.point_classes import conjunction_of_orders, messages_for_images
    >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
    >>> imgs = messages_for_images(conjunction_of_orders(2, seed=0))
    >>> cs.classify(imgs).shape
    (4,)
    """

    def __init__(self, config: BucketBrigadeConfig | None = None, *, seed: int = 0):
        self.config = config or BucketBrigadeConfig()
        self.config.check()
        self.rng = np.random.default_rng(seed)
        c, rng = self.config, self.rng
        P, T = c.population, c.tag_bits
        self.env = np.where(rng.random((P, CLASS_POSITION)) < c.dont_care_rate, DONT_CARE,
                            rng.integers(0, 2, (P, CLASS_POSITION))).astype(np.int8)
        self.tag = np.where(rng.random((P, T)) < 0.5, DONT_CARE,
                            rng.integers(0, 2, (P, T))).astype(np.int8)
        self.kind = np.where(rng.random(P) < c.poster_fraction, POSTER, DECIDER).astype(np.int8)
        self.action = rng.integers(0, 2, P).astype(np.int64)   # a decider's class
        # pass-through sources: every position until the training messages show which vary
        self._sources = np.arange(CLASS_POSITION)
        self.out = self._random_genes((P, T))                   # a poster's tag genes
        self.strength = np.full(P, float(c.initial_strength))
        self.episodes = 0
        self._refresh()

    def _random_genes(self, shape) -> np.ndarray:
        '''Tag genes: -1 writes 0, -2 writes 1, p >= 0 passes bit p of the matched
        message through (Holland's pass-through), with probability ``pass_through``.'''
        rng = self.rng
        lit = np.where(rng.random(shape) < 0.5, -1, -2)
        sources = self._sources
        src = sources[rng.integers(0, sources.size, shape)]
        return np.where(rng.random(shape) < self.config.pass_through, src, lit).astype(np.int16)

    def _tag_of(self, k: int, word: int) -> int:
        '''The tag poster k posts on the message ``word``.'''
        t = 0
        for g in self.out[k]:
            if g == -1:
                bit = 0
            elif g == -2:
                bit = 1
            else:
                bit = (int(word) >> (CLASS_POSITION - 1 - int(g))) & 1
            t = (t << 1) | bit
        return t

    # --- matching ------------------------------------------------------------------------
    def _refresh(self) -> None:
        cond = self.env
        self._value = _pack(cond == 1)
        self._care = _pack(cond != DONT_CARE)
        self._tag_any = (self.tag == DONT_CARE).all(1)
        self._spec = ((self.env != DONT_CARE).sum(1) + (self.tag != DONT_CARE).sum(1)) / (
            CLASS_POSITION + self.config.tag_bits)
        T = self.config.tag_bits
        tags = ((np.arange(1 << T)[:, None] >> np.arange(T - 1, -1, -1)) & 1)  # (2^T, T)
        # (P, 2^T): tag condition of p matches tag t
        self._tag_ok = ((self.tag[:, None, :] == DONT_CARE) |
                        (self.tag[:, None, :] == tags[None, :, :])).all(2)

    def _env_match(self, word: np.uint64) -> np.ndarray:
        return ((word ^ self._value) & self._care) == 0

    def _candidates(self, word, posted: dict[int, list[int]], kind: int) -> np.ndarray:
        ok = self._env_match(word) & (self.kind == kind)
        if posted:
            tag_hit = self._tag_ok[:, list(posted)].any(1)
        else:
            tag_hit = np.zeros_like(ok)
        return np.flatnonzero(ok & (self._tag_any | tag_hit))

    def _bids(self, idx: np.ndarray, learn: bool) -> np.ndarray:
        b = self.config.bid * self.strength[idx] * (1.0 + self._spec[idx]) / 2.0
        if learn and self.config.bid_noise > 0:
            b = b + self.rng.normal(0.0, self.config.bid_noise, idx.size) * self.strength[idx]
        return b

    # --- one image -----------------------------------------------------------------------
    def episode(self, words: Sequence[int], label: int | None = None, *,
                learn: bool = True) -> Episode:
        """Present one image's messages (packed condition words) in order.

        With ``learn`` (and a ``label``) bids are paid along the bucket brigade, the
        decider is rewarded when right and every strength pays the tax.

        Examples
        --------
        >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
        >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
        >>> cs.episode([0, 1], label=1).decision in (None, 0, 1)
        True
        """
        c = self.config
        posted: dict[int, list[int]] = {}
        record = Episode(None, None)
        n = len(words)
        for k, word in enumerate(words):
            last = k == n - 1
            idx = self._candidates(np.uint64(word), posted, DECIDER if last else POSTER)
            if learn and label is not None and c.covering:
                if last and not (self.action[idx] == label).any():
                    idx = np.append(idx, self._cover(word, posted, DECIDER, label, idx))
                elif not last and idx.size == 0:
                    idx = np.append(idx, self._cover(word, posted, POSTER, None, idx))
            new_posted: dict[int, list[int]] = {}
            if idx.size:
                base = self._bids(idx, False)
                bids = self._bids(idx, learn)
                if last:
                    order = [int(np.argmax(bids))]
                else:
                    order = np.argsort(-bids, kind="stable")[:c.list_size].tolist()
                for o in order:
                    w = int(idx[o])
                    if learn and label is not None:
                        pay = float(base[o])   # the noise decides the auction only
                        self.strength[w] -= pay
                        if not self._tag_any[w] and posted:
                            suppliers = [s for t, ss in posted.items() if self._tag_ok[w, t]
                                         for s in ss]
                            if suppliers:
                                self.strength[suppliers] += pay / len(suppliers)
                    if last:
                        record.decision = int(self.action[w])
                        record.winner = w
                    else:
                        new_posted.setdefault(self._tag_of(w, word), []).append(w)
            record.posted.append(new_posted)
            posted = new_posted
            if learn and label is not None:
                self.strength *= 1.0 - c.tax
        if learn and label is not None and record.winner is not None:
            if record.decision == label:
                self.strength[record.winner] += c.reward
            else:
                self.strength[record.winner] -= c.penalty
        np.maximum(self.strength, 1e-6, out=self.strength)
        return record

    def _cover(self, word, posted: dict[int, list[int]], kind: int, label,
               busy=()) -> int:
        """Covering (as UCS and ExSTraCS do): a new classifier of ``kind`` whose
        environment condition is the message with ``#`` at rate ``dont_care_rate``; a
        decider's tag condition is one of the posted tags exactly and its class the label,
        a poster's tag is drawn at random.  It replaces the weakest member of its kind."""
        c, rng = self.config, self.rng
        T = c.tag_bits
        bits = ((int(word) >> np.arange(CLASS_POSITION - 1, -1, -1)) & 1).astype(np.int8)
        env = np.where(rng.random(CLASS_POSITION) < c.dont_care_rate, DONT_CARE, bits)
        if kind == DECIDER and posted:
            t = list(posted)[int(rng.integers(len(posted)))]
            tag = ((t >> np.arange(T - 1, -1, -1)) & 1).astype(np.int8)
        else:
            tag = np.full(T, DONT_CARE, np.int8)
        action = int(label) if kind == DECIDER else 0
        mine = np.setdiff1d(np.flatnonzero(self.kind == kind), np.asarray(busy, int))
        k = int(mine[np.argmin(self.strength[mine])])
        self.env[k], self.tag[k], self.kind[k], self.action[k] = env, tag, kind, action
        if kind == POSTER:
            self.out[k] = self._random_genes((T,))
        self.strength[k] = float(np.median(self.strength[mine]))
        self._refresh()
        return k

    # --- the genetic algorithm -----------------------------------------------------------
    def genetic_step(self) -> None:
        """Make ``ga_offspring`` offspring and put them in by crowding.

        Examples
        --------
        >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
        >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
        >>> cs.genetic_step()
        >>> int(cs.strength.size)
        40
        """
        c, rng = self.config, self.rng
        P, k = c.population, c.ga_offspring
        w = self.strength
        cdf = np.cumsum(w)
        parents = np.minimum(np.searchsorted(cdf, rng.random(2 * k) * cdf[-1], side="right"),
                             P - 1)
        a, b = parents[:k], parents[k:]
        cond = np.concatenate([self.env, self.tag], axis=1)  # (P, 41 + T)
        L = cond.shape[1]
        cut = np.where(rng.random(k) < c.crossover_rate, rng.integers(1, L, k), L)
        left = np.arange(L)[None, :] < cut[:, None]
        child = np.where(left, cond[a], cond[b])
        mut = rng.random(child.shape) < c.mutation_rate
        child = np.where(mut, (child + rng.integers(1, 3, child.shape)) % 3, child).astype(np.int8)
        kind = self.kind[a].copy()
        action = self.action[a].copy()
        out = self.out[a].copy()
        flip = (rng.random(k) < c.mutation_rate) & (kind == DECIDER)
        action[flip] ^= 1
        gmut = (rng.random(out.shape) < c.mutation_rate) & (kind == POSTER)[:, None]
        out = np.where(gmut, self._random_genes(out.shape), out).astype(np.int16)
        strength = c.offspring_strength * (self.strength[a] + self.strength[b]) / 2.0
        # pools by 1 / strength among members of the offspring's kind, so that posters and
        # deciders keep their shares of the population (a decider never replaces a poster)
        keys = rng.standard_exponential(P) * self.strength
        victims = np.empty(k, np.int64)
        taken = np.zeros(P, bool)
        for j in range(k):
            pool_keys = np.where((self.kind == kind[j]) & ~taken, keys, np.inf)
            pool = np.argsort(pool_keys, kind="stable")[:c.crowding_factor]
            pool = pool[np.isfinite(pool_keys[pool])]
            same = ((cond[pool] == child[j][None, :]).sum(1) + (self.action[pool] == action[j])
                    + (self.out[pool] == out[j][None, :]).sum(1))
            victims[j] = pool[int(np.argmax(same))]
            taken[victims[j]] = True
        self.env[victims] = child[:, :CLASS_POSITION]
        self.tag[victims] = child[:, CLASS_POSITION:]
        self.kind[victims] = kind
        self.action[victims] = action
        self.out[victims] = out
        self.strength[victims] = strength
        self._refresh()

    # --- training and use ----------------------------------------------------------------
    def train(self, image_messages: Sequence[Sequence[str]], *, episodes: int,
              progress: Callable[[int, int], None] | None = None) -> BucketBrigadeSystem:
        """Present ``episodes`` images drawn at random (with their labels), running the
        genetic algorithm every ``ga_period`` episodes.

        Examples
        --------
        >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
        >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
        >>> cs.train(imgs, episodes=10).episodes
        10
        """
        total = checks.integer("episodes", episodes, 0, checks.MAX_GENERATIONS)
        words, labels = _prepare(image_messages)
        if self.config.varying_sources:
            self._note_varying(words)
        for e in range(total):
            n = int(self.rng.integers(len(words)))
            self.episode(words[n], labels[n], learn=True)
            self.episodes += 1
            if self.episodes % self.config.ga_period == 0:
                self.genetic_step()
            if progress is not None:
                progress(e + 1, total)
        return self

    def _note_varying(self, words: list[list[int]]) -> None:
        """Pass through only positions that vary in the training messages (a constant bit
        passed through is a literal); the posters' genes are redrawn from them once, the
        first time."""
        flat = [w for ws in words for w in ws]
        ones = zeros = 0
        for w in flat:
            ones |= w
            zeros |= ~w
        both = ones & zeros
        vary = np.array([(both >> (CLASS_POSITION - 1 - p)) & 1 for p in range(CLASS_POSITION)],
                        bool)
        if vary.any() and (self._sources.size != int(vary.sum())
                           or not vary[self._sources].all()):
            first = self._sources.size == CLASS_POSITION
            self._sources = np.flatnonzero(vary)
            if first and self.episodes == 0:
                self.out = self._random_genes(self.out.shape)

    def classify(self, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
        """The class every image gets (no learning, no noise; class 0 when no decider
        matches).

        Examples
        --------
        >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
        >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
        >>> cs.classify(imgs).shape
        (2,)
        """
        words, _ = _prepare(image_messages, need_labels=False)
        out = np.zeros(len(words), np.int8)
        for n, ws in enumerate(words):
            d = self.episode(ws, None, learn=False).decision
            out[n] = 0 if d is None else d
        return out

    def accuracy(self, image_messages: Sequence[Sequence[str]], labels=None) -> float:
        """Fraction of images classified as their class bit (or ``labels``) says.

        Examples
        --------
        >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
        >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
        >>> 0.0 <= cs.accuracy(imgs) <= 1.0
        True
        """
        if labels is None:
            labels = [int(m[0][-1]) for m in image_messages]
        return float((self.classify(image_messages) == np.asarray(labels)).mean())

    def chains(self, image_messages: Sequence[Sequence[str]], top: int = 5) -> list[dict]:
        """The most frequent (poster, decider) pairs linked through a tag on these images.

        Examples
        --------
        >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
        >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
        >>> isinstance(cs.chains(imgs), list)
        True
        """
        words, _ = _prepare(image_messages, need_labels=False)
        counts: dict[tuple[int, int], int] = {}
        for ws in words:
            ep = self.episode(ws, None, learn=False)
            if ep.winner is None or len(ep.posted) < 2:
                continue
            for t, ss in ep.posted[-2].items():
                if self._tag_ok[ep.winner, t] and not self._tag_any[ep.winner]:
                    for s in ss:
                        counts[(s, ep.winner)] = counts.get((s, ep.winner), 0) + 1
        merged: dict[tuple[str, str], int] = {}
        for (p, d), n in counts.items():
            key = (self.describe(p), self.describe(d))
            merged[key] = max(merged.get(key, 0), n)
        best = sorted(merged.items(), key=lambda kv: -kv[1])[:top]
        return [{"poster": p, "decider": d, "images": n} for (p, d), n in best]

    def describe(self, k: int) -> str:
        """One classifier as ``env-condition / tag-condition -> action``.

        Examples
        --------
        >>> cs = BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4), seed=0)
        >>> imgs = [["0" * 42, "0" * 42], ["1" * 41 + "1", "1" * 42]]
        >>> " -> " in cs.describe(0)
        True
        """
        sym = "01#"
        env = "".join(sym[v] for v in self.env[k])
        tag = "".join(sym[v] for v in self.tag[k])
        genes = ",".join("0" if g == -1 else "1" if g == -2 else f"bit{int(g)}"
                         for g in self.out[k])
        if self.kind[k] == POSTER:
            act = f"post [{genes}]"
        else:
            act = f"class {int(self.action[k])}"
        return f"{env} / {tag} -> {act}"

    def params(self) -> dict:
        """The configuration as a dict (for JSON records).

        Examples
        --------
        >>> BucketBrigadeSystem(BucketBrigadeConfig(population=40, ga_offspring=4)).params()[
        ...     "tag_bits"]
        4
        """
        return asdict(self.config)


#: The default classifier system and its configuration.
ClassifierSystem = ChainSystem
LCSConfig = ChainConfig

from host.classifiers.restarts import Restarts, train_with_restarts  # noqa: E402

__all__ = ["BucketBrigadeConfig", "BucketBrigadeSystem", "ClassifierSystem", "Episode",
           "LCSConfig", "Restarts", "train_with_restarts"]
