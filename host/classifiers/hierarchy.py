"""Integration across message orders by a second-level population.

The 1989 report's first experiments evolve one population per message order
(:func:`host.classifiers.ordered.evolve_orders`), and ours combine the orders by a vote
weighted by each order's training accuracy.  The report's "eventual goal is to build up a
hierarchy of classifiers making predictions and higher-level hypotheses": here the
first level's outputs become the second level's input messages.  For every order k an
image's second-level message has two bits, "the image has a k-th message" and "the
order-k population classifies it as class 1"; an XCS (:mod:`host.classifiers.xcs`, the
machinery of the chain system's deciders) learns the image's class from them.  Unlike
the vote it can learn any function of the orders' outputs (an AND, an exception), not
only a weighted majority.  Measured against the weighted vote in ``docs/classifier.md``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from host.classifiers.ordered import OrderedEvolution, evolve_orders
from host.classifiers.xcs import XCS, XCSConfig
from host.errors import UserError


def order_outputs(first: OrderedEvolution, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
    """The second level's input bits: per order, (has a message, classified as 1).

    Parameters
    ----------
    first : OrderedEvolution
    image_messages : sequence of sequences of str

    Returns
    -------
    (images, 2 * orders) int8 array

    Raises
    ------
    UserError
        More than 20 orders (41 input bits).

    Examples
    --------
    >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
    >>> oe = evolve_orders([[m] for m in M], population=40, generations=5)
    >>> order_outputs(oe, [[M[0]], []]).shape
    (2, 2)
    """
    K = len(first.orders)
    if 2 * K > 41:
        raise UserError(f"{K} orders: the second level reads at most 20")
    out = np.zeros((len(image_messages), 2 * K), np.int8)
    for k, evo in enumerate(first.orders):
        idx = [n for n, m in enumerate(image_messages) if len(m) > k]
        if idx:
            out[idx, 2 * k] = 1
            out[idx, 2 * k + 1] = evo.classify([image_messages[n][k] for n in idx])
    return out


class SecondLevel:
    """A first level of one GA population per order and a second-level XCS over its
    outputs (module docstring).

    Parameters
    ----------
    config : XCSConfig, optional
        The second level's XCS (default: population 200, ``dont_care_rate`` 0.5).
    seed : int

    Examples
    --------
    >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
    >>> imgs = [[m, m] for m in M]
    >>> sl = SecondLevel(seed=0).fit(imgs, population=40, generations=20, instances=500)
    >>> sl.accuracy(imgs) >= 0.5
    True
    """

    def __init__(self, config: XCSConfig | None = None, *, seed: int = 0):
        self.seed = seed
        self.xcs = XCS(config or XCSConfig(population=200, dont_care_rate=0.5), seed=seed)
        self.first: OrderedEvolution | None = None

    def fit(self, image_messages: Sequence[Sequence[str]], *, instances: int = 5000,
            first: OrderedEvolution | None = None, labels: Sequence[int] | None = None,
            **ga) -> SecondLevel:
        """Evolve the first level (unless ``first`` is given), then train the second.

        Parameters
        ----------
        image_messages : sequence of sequences of str
        instances : int
            The second level's training instances.
        first : OrderedEvolution, optional
            A first level evolved already (``ga`` is then ignored).
        labels : sequence of int, optional
            Default: each image's class bit.
        **ga
            Passed to :func:`~host.classifiers.ordered.evolve_orders`.

        Returns
        -------
        SecondLevel

        Raises
        ------
        UserError
            Bad images, labels or counts.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
        >>> SecondLevel().fit([[m] for m in M], population=40, generations=2,
        ...                   instances=10).xcs.instances
        10
        """
        y = _labels(image_messages, labels)
        self.first = first or evolve_orders(image_messages, seed=self.seed, **ga)
        self.xcs.fit(order_outputs(self.first, image_messages), y, instances=instances)
        return self

    def classify(self, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
        """The second level's class of every image.

        Examples
        --------
        >>> SecondLevel().classify([["0" * 42]])
        Traceback (most recent call last):
        host.errors.UserError: the second level is not trained
        """
        if self.first is None:
            raise UserError("the second level is not trained")
        return self.xcs.predict(order_outputs(self.first, image_messages))

    def accuracy(self, image_messages: Sequence[Sequence[str]],
                 labels: Sequence[int] | None = None) -> float:
        """Fraction of images classified right by the second level.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
        >>> sl = SecondLevel().fit([[m] for m in M], population=40, generations=2,
        ...                        instances=10)
        >>> 0.0 <= sl.accuracy([[m] for m in M]) <= 1.0
        True
        """
        y = _labels(image_messages, labels)
        return float((self.classify(image_messages) == y).mean())

    def vote_accuracy(self, image_messages: Sequence[Sequence[str]],
                      labels: Sequence[int] | None = None) -> float:
        """The first level's weighted vote on the same images, for comparison.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
        >>> sl = SecondLevel().fit([[m] for m in M], population=40, generations=2,
        ...                        instances=10)
        >>> 0.0 <= sl.vote_accuracy([[m] for m in M]) <= 1.0
        True
        """
        if self.first is None:
            raise UserError("the second level is not trained")
        return self.first.accuracy(image_messages, _labels(image_messages, labels))


def _labels(image_messages: Sequence[Sequence[str]], labels: Sequence[int] | None) -> np.ndarray:
    if labels is not None:
        y = np.asarray(labels, np.int8)
        if y.shape != (len(image_messages),):
            raise UserError(f"{y.size} labels for {len(image_messages)} images")
        return y
    if any(len(m) == 0 for m in image_messages):
        raise UserError("an image without messages: give the labels")
    return np.array([int(m[0][-1]) for m in image_messages], np.int8)


__all__ = ["SecondLevel", "order_outputs"]
