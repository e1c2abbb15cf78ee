"""A two-level classifier system that forms chains across message order by trying posters.

The learning is split where the bucket brigade (:mod:`host.classifiers.lcs`) mixes it up:

- **Posters** (one set per posting step): each has a fixed address and passes one bit of
  its step's message through into the tag it posts (Holland's pass-through), the bits
  spread over the positions that vary in the training messages (every one before any
  gets two).  One poster per step posts; the
  tag on the message list is the posters' (address, bit) pairs.
- **Deciders** are an XCS (:mod:`host.classifiers.xcs_population`) over the last message
  and the tag: accuracy-based, so a decider that reads an informative tag and the right
  bit of the last message becomes accurate, and one that reads nothing stays at half
  the reward with a large error.
- **Which posters to try first** (``search="joint"``, the default): before any episode,
  :mod:`host.classifiers.poster_search` scores every combination of one varying position
  per message (the posting steps' and the last message's) by the class purity of the
  training images grouped by those bits, and the posters passing the best
  ``candidates`` (64) combinations' positions are tried in that order, all steps at
  once; covering then specifies only the combination's position of the last message.
  A chain of three or four steps is the parity of one bit a message, which no single
  step's poster reveals: trying the steps one at a time (``search="step"``, the earlier
  default, and the fallback when there are more than ``joint_limit`` combinations)
  found it in 2 of 3 and 0 of 3 runs.
- **Which posters post** is learned by trial with patience: the current posters post for
  ``patience`` episodes; when the system classifies a validation share (``validation``)
  of the training images, set aside and never learned from while posters are being
  tried, right less often than ``keep``, the next untried poster of a step replaces the
  current one (steps in turn), else the posters are kept for good and every training
  image is used from then on.  A poster at ``promising`` or better gets up to
  ``extensions`` more periods first (its deciders may still be learning).  (Judged on
  the images it learns from, a poster that carries nothing was sometimes kept: the
  deciders had memorised the images.)  Under the joint search the period is
  ``patience * 2 ** (steps - 1)`` (:meth:`ChainSystem.period`).  A poster passing an
  uninformative bit cannot be made good by the deciders, so no credit is wasted on it.

Deterministic for a seed.  ``docs/classifier.md`` measures it against the bucket brigade.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from host.classifiers import checks
from host.classifiers.messages import CLASS_POSITION, DONT_CARE
from host.classifiers.poster_search import count_combinations, screen
from host.classifiers.stream import prepare_images as _prepare
from host.classifiers.xcs_population import DECIDER, LIT0, Params, Population, word_bits
from host.errors import UserError


@dataclass
class ChainConfig:
    """Parameters of :class:`ChainSystem` (module docstring; XCS's names for the deciders).

    Examples
    --------
    >>> ChainConfig().patience
    400
    """

    population: int = 800
    posters: int = 32
    patience: int = 400
    keep: float = 0.9
    promising: float = 0.65
    extensions: int = 4
    validation: float = 0.2
    reward: float = 1000.0
    beta: float = 0.2
    alpha: float = 0.1
    epsilon0: float = 10.0
    nu: float = 5.0
    ga_threshold: float = 25.0
    crossover_rate: float = 0.8
    mutation_rate: float = 0.04
    dont_care_rate: float = 0.9
    explore: float = 0.5
    search: str = "joint"
    joint_limit: int = 2_000_000
    candidates: int = 64

    def check(self) -> None:
        """Raise a UserError naming the first bad field.

        Examples
        --------
        >>> ChainConfig(posters=0).check()
        Traceback (most recent call last):
        host.errors.UserError: posters 0 is outside 1..64
        """
        checks.integer("population", self.population, 4, checks.MAX_POPULATION)
        checks.integer("posters", self.posters, 1, 64)
        checks.integer("patience", self.patience, 2, checks.MAX_GENERATIONS)
        for name in ("reward", "epsilon0", "nu", "ga_threshold"):
            checks.real(name, getattr(self, name), 0.0, 1e12)
        checks.integer("extensions", self.extensions, 0, 1000)
        checks.integer("joint_limit", self.joint_limit, 1, 10**9)
        checks.integer("candidates", self.candidates, 1, 10**6)
        if self.search not in ("joint", "step"):
            raise UserError(f"search {self.search!r} is not 'joint' or 'step'")
        for name in ("keep", "promising", "validation", "beta", "alpha", "crossover_rate",
                     "mutation_rate", "dont_care_rate", "explore"):
            checks.real(name, getattr(self, name), 0.0, 1.0)


class ChainSystem:
    """Posters tried with patience, deciders learned by XCS (module docstring).

    Parameters
    ----------
    config : ChainConfig, optional
    seed : int

    Examples
    --------
    >>> from host.classifiers.point_classes import conjunction_of_orders, messages_for_images
    >>> imgs = messages_for_images(conjunction_of_orders(2, seed=0), source="reference")
    >>> ChainSystem(seed=0).train(imgs, episodes=20).classify(imgs).shape
    (4,)
    """

    ADDRESS_BITS = 6

    def __init__(self, config: ChainConfig | None = None, *, seed: int = 0):
        self.config = config or ChainConfig()
        self.config.check()
        self.seed = checks.integer("seed", seed, 0)
        self.rng = np.random.default_rng(seed)
        self.steps: int | None = None
        self.sources: np.ndarray | None = None   # (steps, posters) pass-through positions
        self.current: list[int] = []             # the poster posting at each step
        self.tried: list[set[int]] = []
        self.locked = False
        self.episodes = 0
        self.pop: Population | None = None
        self._held: list[int] = []
        self._extended = 0
        self._candidates: list[tuple[int, ...]] = []   # joint search: addresses per step
        self._next = 0
        self._last: list[int] = []      # joint search: the last message's position per candidate
        self.hint: int | None = None     # the last message's position covering specifies

    # --- set-up ----------------------------------------------------------------------------
    def _setup(self, words: list[list[int]]) -> None:
        c, rng = self.config, self.rng
        n = len(words[0])
        if any(len(ws) != n for ws in words):
            raise UserError("the images have different numbers of messages: the chain "
                            "system needs the same number in every image")
        self.steps = n - 1
        T = max(1, self.steps * (self.ADDRESS_BITS + 1))
        if T > 62:
            raise UserError(f"{n} messages an image: at most 9 for the chain system")
        self.pop = Population(Params(
            capacity=c.population, tag_bits=T, beta=c.beta, alpha=c.alpha,
            epsilon0=c.epsilon0, nu=c.nu, crossover_rate=c.crossover_rate,
            mutation_rate=c.mutation_rate, delete_threshold=20, fitness_fraction=0.1,
            subsumption_threshold=20, subsumption=True, pass_through=0.0,
            poster_fraction=0.0, data_bits=0), rng)
        self.sources = np.zeros((self.steps, c.posters), np.int64)
        for k in range(self.steps):
            col = np.array([ws[k] for ws in words], dtype=np.uint64)
            both = int(np.bitwise_or.reduce(col)) & int(np.bitwise_or.reduce(~col))
            vary = np.flatnonzero(word_bits(both))
            pool = vary if vary.size else np.arange(CLASS_POSITION)
            # every varying position gets a poster before any gets two
            self.sources[k] = rng.permutation(np.resize(rng.permutation(pool), c.posters))
        self.current = [0] * self.steps
        self.tried = [{0} for _ in range(self.steps)]

    def _screen(self, words: list[list[int]], labels: list[int], learn_from: list[int]) -> None:
        """Rank the posting steps' posters jointly (:mod:`host.classifiers.poster_search`)
        on the images learned from; the best combination posts first."""
        assert self.sources is not None and self.steps is not None
        if self.config.search != "joint" or self.steps == 0:
            return
        rng = self.rng
        bits = [np.array([word_bits(words[n][k]) for n in learn_from])
                for k in range(self.steps + 1)]
        positions = [rng.permutation(np.unique(self.sources[k])).tolist()
                     for k in range(self.steps)]
        last = np.array([words[n][-1] for n in learn_from], dtype=np.uint64)
        both = int(np.bitwise_or.reduce(last)) & int(np.bitwise_or.reduce(~last))
        vary = np.flatnonzero(word_bits(both))
        positions.append(rng.permutation(vary if vary.size else np.arange(CLASS_POSITION))
                         .tolist())
        if count_combinations(positions) > self.config.joint_limit:
            return                     # too many: try one step at a time
        ranked = screen(bits, np.array([labels[n] for n in learn_from]), positions,
                        keep=self.config.candidates, limit=self.config.joint_limit)
        # each position -> its first poster
        first: dict[int, dict[int, int]] = {k: {} for k in range(self.steps)}
        for k in range(self.steps):
            for a, src in enumerate(self.sources[k].tolist()):
                first[k].setdefault(src, a)
        self._candidates = [tuple(first[k][p] for k, p in enumerate(combo[:-1]))
                            for combo, _ in ranked]
        self._last = [int(combo[-1]) for combo, _ in ranked]
        self._next = 1
        self.hint = self._last[0]
        self.current = list(self._candidates[0])
        self.tried = [{a} for a in self.current]

    def _tag(self, words: Sequence[int]) -> int:
        assert self.sources is not None
        tag = 0
        for k, a in enumerate(self.current):
            bit = int(word_bits(int(words[k]))[self.sources[k, a]])
            tag = (tag << (self.ADDRESS_BITS + 1)) | (a << 1) | bit
        return tag

    # --- one image -------------------------------------------------------------------------
    def _decide(self, words: Sequence[int], label: int | None, learn: bool) -> int | None:
        c, pop = self.config, self.pop
        assert pop is not None
        tag, word = self._tag(words), int(words[-1])
        M = pop.match(word, [tag], DECIDER)
        if learn:
            present = set(pop.act[M].tolist())
            for a in (0, 1):
                if a not in present:
                    env = np.where(self.rng.random(CLASS_POSITION) < c.dont_care_rate,
                                   DONT_CARE, word_bits(word)).astype(np.int8)
                    if self.hint is not None:   # only the screen's position of the last message
                        env[:] = DONT_CARE
                        env[self.hint] = word_bits(word)[self.hint]
                    T = pop.prm.tag_bits
                    tbits = ((tag >> np.arange(T - 1, -1, -1)) & 1).astype(np.int8)
                    pop.insert(env, tbits, DECIDER, a, np.full(T, LIT0, np.int16),
                               c.reward / 2, 0.0, 0.01, float(self.episodes), 1.0)
                    pop.trim(DECIDER)
            M = pop.match(word, [tag], DECIDER)
        if M.size == 0:
            return None
        acts = pop.act[M]
        pa = {}
        for a in np.unique(acts).tolist():
            sel = M[acts == a]
            f = pop.F[sel].sum()
            pa[int(a)] = float((pop.p[sel] * pop.F[sel]).sum() / f) if f > 0 else 0.0
        explore = learn and bool(self.rng.random() < c.explore)
        keys = sorted(pa)
        choice = (keys[int(self.rng.integers(len(keys)))] if explore
                  else max(keys, key=lambda a: (pa[a], -a)))
        if learn:
            A = M[acts == choice]
            pop.update(A, c.reward if choice == label else 0.0)
            w = pop.num[A].astype(float)
            if explore and self.episodes - float((pop.ts[A] * w).sum() / w.sum()) > \
                    c.ga_threshold:
                T = pop.prm.tag_bits
                tbits = ((tag >> np.arange(T - 1, -1, -1)) & 1).astype(np.int8)
                pop.genetic_step(A, word_bits(word), tbits, float(self.episodes))
        return int(choice)

    def period(self) -> int:
        """Episodes between two judgements of the posters: ``patience``, and under the joint
        search ``patience * 2 ** (steps - 1)`` (the deciders have ``2 ** steps`` cells of tag
        and last bit to learn; the screen's candidates are all good on the training images,
        so switching early throws the deciders' learning away).

        Examples
        --------
        >>> ChainSystem().period()
        400
        """
        c = self.config
        if c.search != "joint" or not self.steps:
            return c.patience
        return c.patience * 2 ** (self.steps - 1)

    def _maybe_switch(self, words: list[list[int]], labels: list[int]) -> None:
        """After ``patience`` episodes with the current posters: keep them for good if the
        validation images are classified right at ``keep``, else try a new poster (of the
        step whose poster has been tried least)."""
        c = self.config
        if self.locked or self.episodes % self.period():
            return
        held = self._held or list(range(len(words)))
        right = float(np.mean([self._decide(words[n], None, False) == labels[n]
                               for n in held]))
        if right >= c.keep:
            self.locked = True
            return
        if right >= c.promising and self._extended < c.extensions:
            self._extended += 1      # the deciders are still learning: more time
            return
        self._extended = 0
        if self._next < len(self._candidates):
            self.current = list(self._candidates[self._next])
            self.hint = self._last[self._next]
            self._next += 1
            for k, a in enumerate(self.current):
                self.tried[k].add(a)
            return
        self.hint = None
        k = int(np.argmin([len(t) for t in self.tried]))
        untried = [a for a in range(c.posters) if a not in self.tried[k]]
        if not untried:
            self.tried[k] = set()
            untried = list(range(c.posters))
        a = untried[int(self.rng.integers(len(untried)))]
        self.tried[k].add(a)
        self.current[k] = a

    # --- training and use ------------------------------------------------------------------
    def train(self, image_messages: Sequence[Sequence[str]], *, episodes: int,
              progress: Callable[[int, int], None] | None = None) -> ChainSystem:
        """Present ``episodes`` images drawn at random, with their labels.

        Parameters
        ----------
        image_messages : sequence of sequences of str
            Every image's messages in arrival order (the same number in every image).
        episodes : int
        progress : callable(done, total), optional

        Returns
        -------
        ChainSystem

        Raises
        ------
        UserError
            No images, images of different lengths, disagreeing class bits, bad counts.

        Examples
        --------
        >>> ChainSystem().train([["0" * 42, "1" * 41 + "0"]], episodes=2).episodes
        2
        """
        total = checks.integer("episodes", episodes, 0, checks.MAX_GENERATIONS)
        words, labels = _prepare(image_messages)
        if self.pop is None:
            self._setup(words)
            n_held = round(self.config.validation * len(words))
            if 0 < n_held < len(words):
                self._held = sorted(self.rng.choice(len(words), n_held, replace=False).tolist())
        elif any(len(ws) != (self.steps or 0) + 1 for ws in words):
            raise UserError("these images have another number of messages than the "
                            "training images")
        held = set(self._held)
        learn_from = [n for n in range(len(words)) if n not in held] or list(range(len(words)))
        if self.episodes == 0 and not self._candidates:
            self._screen(words, labels, learn_from)
        for e in range(total):
            pool = learn_from if not self.locked else None
            n = (pool[int(self.rng.integers(len(pool)))] if pool is not None
                 else int(self.rng.integers(len(words))))
            self.episodes += 1
            self._decide(words[n], labels[n], True)
            self._maybe_switch(words, labels)
            if progress is not None:
                progress(e + 1, total)
        return self

    def classify(self, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
        """The class every image gets (class 0 where no decider matches).

        Examples
        --------
        >>> ChainSystem().train([["0" * 42, "1" * 41 + "0"]], episodes=2).classify(
        ...     [["0" * 42, "1" * 41 + "0"]]).tolist()
        [0]
        """
        if self.pop is None:
            raise UserError("the chain system is not trained")
        words, _ = _prepare(image_messages, need_labels=False)
        if any(len(ws) != (self.steps or 0) + 1 for ws in words):
            raise UserError("these images have another number of messages than the "
                            "training images")
        return np.array([self._decide(ws, None, False) or 0 for ws in words], np.int8)

    def accuracy(self, image_messages: Sequence[Sequence[str]], labels: Any = None) -> float:
        """Fraction of images classified as their class bit (or ``labels``) says.

        Examples
        --------
        >>> ChainSystem().train([["0" * 42, "0" * 42]], episodes=2).accuracy(
        ...     [["0" * 42, "0" * 42]])
        1.0
        """
        if labels is None:
            labels = [int(m[0][-1]) for m in image_messages]
        return float((self.classify(image_messages) == np.asarray(labels)).mean())

    def chain(self) -> list[str]:
        """The posters in use, as ``step k: post bit p at address a``.

        Examples
        --------
        >>> ChainSystem().train([["0" * 42, "0" * 42]], episodes=1).chain()[0][:15]
        'step 1: address'
        """
        assert self.sources is not None
        return [f"step {k + 1}: address {a} passes bit {int(self.sources[k, a])}"
                for k, a in enumerate(self.current)]

    def params(self) -> dict:
        """The configuration as a dict.

        Examples
        --------
        >>> ChainSystem().params()["posters"]
        32
        """
        return asdict(self.config)


__all__ = ["ChainConfig", "ChainSystem"]
