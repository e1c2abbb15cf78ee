"""One population per message order, as the 1989 report's first experiments.

:func:`evolve_orders` evolves population k on the k-th message of every training image;
:class:`OrderedEvolution` classifies an image by the orders' votes, each weighted by how much
better than chance its order did on the training images.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from host.classifiers.evolution import Evolution
from host.classifiers.messages import CLASS_POSITION, message_matrix
from host.errors import UserError


@dataclass
class OrderedEvolution:
    """One :class:`Evolution` per message order, as the 1989 report's first experiments.

    Attributes
    ----------
    orders : list of Evolution
        ``orders[k - 1]`` evolved on the k-th message of every training image.
    default_class : int
        The majority class of the training images.

    Examples
    --------
    >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
    >>> imgs = [[m, m] for m in M]
    >>> oe = evolve_orders(imgs, population=40, generations=10)
    >>> len(oe.orders), oe.default_class
    (2, 0)
    """

    orders: list[Evolution]
    default_class: int
    weights: list[float] = field(default_factory=list)

    def classify_images(self, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
        """The class of every image: each order's population classifies that order's
        message (:meth:`Evolution.classify`) and votes ``+w`` for class 1, ``-w`` for class
        0, with ``w = max(0, 2 * a - 1)`` from its training accuracy ``a`` (an order that
        does no better than chance has no say); the sign of the sum decides, and a tie
        gives :attr:`default_class`.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
        >>> imgs = [[m, m] for m in M]
        >>> oe = evolve_orders(imgs, population=40, generations=10)
        >>> oe.classify_images(imgs).shape
        (6,)
        """
        total = np.zeros(len(image_messages))
        for k, evo in enumerate(self.orders):
            idx = [n for n, m in enumerate(image_messages) if len(m) > k]
            if not idx:
                continue
            w = self.weights[k] if self.weights else 1.0
            pred = evo.classify([image_messages[n][k] for n in idx])
            total[idx] += w * (2.0 * pred - 1.0)
        pred = np.where(total > 0, 1, np.where(total < 0, 0, self.default_class))
        return pred.astype(np.int8)

    def accuracy(self, image_messages: Sequence[Sequence[str]], labels) -> float:
        """Fraction of images whose label :meth:`classify_images` reproduces.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
        >>> imgs = [[m, m] for m in M]
        >>> oe = evolve_orders(imgs, population=40, generations=10)
        >>> 0.0 <= oe.accuracy(imgs, [int(m[-1]) for m in M]) <= 1.0
        True
        """
        labels = np.asarray(labels)
        return float((self.classify_images(image_messages) == labels).mean())

    def to_dict(self) -> dict:
        return {"orders": [e.to_dict() for e in self.orders],
                "default_class": self.default_class, "weights": list(self.weights)}

    @classmethod
    def from_dict(cls, d: dict) -> OrderedEvolution:
        """Rebuild from :meth:`to_dict`.

        Examples
        --------
        >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
        >>> imgs = [[m, m] for m in M]
        >>> oe = evolve_orders(imgs, population=40, generations=10)
        >>> len(OrderedEvolution.from_dict(oe.to_dict()).orders)
        2
        """
        try:
            return cls([Evolution.from_dict(e) for e in d["orders"]],
                       int(d["default_class"]), [float(w) for w in d.get("weights", [])])
        except (KeyError, TypeError) as exc:
            raise UserError(f"not a classifier run record: {exc!r}") from None


def evolve_orders(image_messages: Sequence[Sequence[str]], *, orders: int | None = None,
                  seed: int = 0, progress: Callable[[int, int], None] | None = None,
                  **kwargs) -> OrderedEvolution:
    """Evolve one population per message order: population k sees the k-th message (in
    arrival order) of every training image that has one.

    Parameters
    ----------
    image_messages : sequence of sequences of str
        The encoded messages of every training image, in arrival order.
    orders : int, optional
        How many orders to evolve (default: the most messages any image has).
    seed : int
        Population k uses seed ``seed * 1000 + k``.
    progress : callable(done, total), optional
        Called after every generation of every order (total = orders * generations).
    **kwargs
        Passed to :func:`evolve` (population, generations, crowding, ...).

    Returns
    -------
    OrderedEvolution

    Examples
    --------
    >>> from host.classifiers.ga import SEED_ORDER1_MESSAGES as M
    >>> imgs = [[m, m] for m in M]
    >>> oe = evolve_orders(imgs, population=40, generations=10)
    >>> [len(e.population) for e in oe.orders]
    [40, 40]
    """
    from host.classifiers.ga import evolve as _evolve

    if len(image_messages) == 0:
        raise UserError("no training images")
    n_orders = max(len(m) for m in image_messages) if orders is None else int(orders)
    if n_orders < 1:
        raise UserError("no messages in the training images")
    labels = []
    for k, msgs in enumerate(image_messages):
        if not msgs:
            raise UserError(f"training image {k} has no message")
        bits = message_matrix(list(msgs))
        if (bits[:, CLASS_POSITION] != bits[0, CLASS_POSITION]).any():
            raise UserError(f"training image {k}: its messages disagree on the class bit")
        labels.append(int(bits[0, CLASS_POSITION]))
    gens = int(kwargs.get("generations", 300))
    runs = []
    for k in range(n_orders):
        msgs = [m[k] for m in image_messages if len(m) > k]
        cb = None
        if progress is not None:
            def cb(g: int, total: int, k: int = k) -> None:
                assert progress is not None
                progress(k * gens + g, n_orders * gens)
        runs.append(_evolve(msgs, seed=seed * 1000 + k, progress=cb, **kwargs))
    weights = []
    for k, evo in enumerate(runs):
        msgs = [m[k] for m in image_messages if len(m) > k]
        weights.append(max(0.0, 2.0 * evo.accuracy(msgs) - 1.0))
    default = 1 if np.mean(labels) > 0.5 else 0
    return OrderedEvolution(runs, default, weights)
