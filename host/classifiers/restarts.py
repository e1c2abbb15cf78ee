"""Restarts for the bucket-brigade classifier system: train several systems, keep the best.

Re-exported by :mod:`host.classifiers.lcs`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from host.classifiers.lcs import BucketBrigadeConfig, BucketBrigadeSystem
from host.errors import UserError


@dataclass
class Restarts:
    """What :func:`train_with_restarts` did.

    Attributes
    ----------
    system : BucketBrigadeSystem
        The system with the best training accuracy (the first to reach ``target``).
    seeds : list of int
        The seeds of the systems tried, in order.
    training_accuracy : list of float
        Each one's training accuracy when it stopped.
    episodes : int
        Episodes presented in all.

    Examples
    --------
    >>> imgs = [["0" * 42, "0" * 42], ["1" * 42, "1" * 42]]
    >>> cfg = BucketBrigadeConfig(population=40, ga_offspring=4)
    >>> r = train_with_restarts(imgs, episodes=20, restart_every=10, config=cfg)
    >>> r.episodes
    20
    """

    system: BucketBrigadeSystem
    seeds: list[int]
    training_accuracy: list[float]
    episodes: int


def train_with_restarts(image_messages: Sequence[Sequence[str]], *, episodes: int = 40000,
                        restart_every: int = 5000, target: float = 0.95,
                        promising: float = 0.75, config: BucketBrigadeConfig | None = None,
                        seed: int = 0,
                        progress: Callable[[int, int], None] | None = None) -> Restarts:
    """Train a system, checking its training accuracy every ``restart_every`` episodes:
    at ``target`` it gets the rest of the budget; below ``promising`` it is dropped for a
    fresh one; in between it goes on.

    Whether a chain of poster and decider forms in a run is a matter of luck (about a
    third of the 5000-episode runs measured in docs/classifier.md); restarts turn that
    into a dependable outcome within a fixed budget.  System ``r`` uses seed
    ``seed * 1000 + r``.  Returns the best system by training accuracy.

    Examples
    --------
    >>> imgs = [["0" * 42, "0" * 42], ["1" * 42, "1" * 42]]
    >>> cfg = BucketBrigadeConfig(population=40, ga_offspring=4)
    >>> len(train_with_restarts(imgs, episodes=20, restart_every=10, config=cfg).seeds) >= 1
    True
    """
    if restart_every < 1 or episodes < restart_every:
        raise UserError(f"restart_every {restart_every} must be 1..episodes ({episodes})")
    labels = [int(m[0][-1]) for m in image_messages]
    seeds: list[int] = []
    accs: list[float] = []
    systems: list[BucketBrigadeSystem] = []
    used = 0
    cs = None
    while used + restart_every <= episodes:
        if cs is None:
            cs = BucketBrigadeSystem(BucketBrigadeConfig(**asdict(config)) if config else None,
                                  seed=seed * 1000 + len(seeds))
            seeds.append(seed * 1000 + len(seeds))
            accs.append(0.0)
            systems.append(cs)
        cs.train(image_messages, episodes=restart_every)
        used += restart_every
        accs[-1] = cs.accuracy(image_messages, labels)
        if progress is not None:
            progress(used, episodes)
        if accs[-1] >= target:
            rest = episodes - used
            if rest:
                cs.train(image_messages, episodes=rest)
                used += rest
                accs[-1] = cs.accuracy(image_messages, labels)
            break
        if accs[-1] < promising:
            cs = None
    best = int(np.argmax(accs))
    return Restarts(systems[best], seeds, accs, used)
