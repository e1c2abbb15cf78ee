"""Triggering classifiers: Pebble_Pond's triggering conditions activate classifiers for the
messages they are about.

The 1989 report: the measures "might function as triggering conditions within a more
general classifier system ... anytime a large (above threshold) number of meeting events
occur at a given time step, then that indicates potential interesting events.  Anytime
that there is some regularity in the time course of large numbers of meeting events, then
there is evidence of textural information".  :func:`host.pebble_pond.triggers` reads those
conditions off an image's messages (a ``meetings`` spike at a step, a ``lattice`` period).

Here a trigger that fires on an image *activates* the messages it is about (those its
:meth:`~host.pebble_pond.Trigger.condition` matches: the messages of its step; at most
``about`` of them, in arrival order) and each activated message is presented to an XCS
(:mod:`host.classifiers.xcs`) as a triggered message of 35 bits:

    kind (1: lattice) | strong (1: count >= 2 * threshold) | t 7 | x 7 | y 7 | waves 4 | theta 8

(the message without its source ids).  XCS covering *creates* the classifiers for a
triggered message no classifier matches, so every classifier is born from a trigger and
is active only on images where a trigger of its kind fires.  An image is classified by the
sum of the prediction arrays of its triggered messages; an image on which no trigger
fires gets the majority class of the training images on which none fired.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from host.classifiers import checks
from host.classifiers.xcs import XCS, XCSConfig, pack_rows
from host.errors import UserError
from host.pebble_pond import Message, Trigger, decode, triggers

WIDTH = 35


def _bits(v: int, w: int) -> list[int]:
    v = max(0, min(int(v), (1 << w) - 1))
    return [(v >> (w - 1 - b)) & 1 for b in range(w)]


def triggered_word(trig: Trigger, m: Message) -> list[int]:
    """One triggered message's 35 input bits (module docstring).

    Parameters
    ----------
    trig : Trigger
    m : Message
        A message the trigger is about.

    Returns
    -------
    list of int

    Examples
    --------
    >>> from host.pebble_pond import Message, Trigger
    >>> w = triggered_word(Trigger("lattice", 5, period=3, steps=(3, 6, 9)),
    ...                    Message(3, 0, 1, 10, 4, 0, 90))
    >>> len(w), w[:2]
    (35, [1, 0])
    """
    strong = trig.count >= 2 * trig.threshold
    return [int(trig.kind == "lattice"), int(strong), *_bits(m.t, 7), *_bits(m.x, 7),
            *_bits(m.y, 7), *_bits(m.waves, 4), *_bits(m.theta, 8)]


def triggered_messages(messages: Sequence[str], *, about: int = 8) -> np.ndarray:
    """The triggered messages of one image: for every trigger that fires, up to ``about`` of
    the messages at its step (a lattice's: its period's step).

    Parameters
    ----------
    messages : sequence of str
        The image's encoded messages, in arrival order.
    about : int

    Returns
    -------
    (n, 35) int8 array, n = 0 when no trigger fires

    Examples
    --------
    >>> from host.pebble_pond import encode, reference_messages
    >>> grid = [(x, y) for x in range(2, 26, 6) for y in range(2, 26, 6)]
    >>> msgs = [encode(m, 1) for m in reference_messages(grid, (30, 30))]
    >>> triggered_messages(msgs, about=2).shape
    (8, 35)
    """
    decoded = [decode(m)[0] for m in messages]
    rows = []
    for trig in triggers(decoded):
        step = trig.t if trig.kind == "meetings" else trig.period
        rows += [triggered_word(trig, m) for m in decoded if m.t == step][:about]
    return np.array(rows, np.int8).reshape(len(rows), WIDTH)


class TriggeredSystem:
    """An XCS whose classifiers are created and activated by triggers (module docstring).

    Parameters
    ----------
    config : XCSConfig, optional
        Default: population 400, ``dont_care_rate`` 0.8.
    about : int
        The most messages a trigger activates.
    seed : int

    Examples
    --------
    >>> from host.classifiers.next_tasks import lattice_or_random
    >>> from host.classifiers.point_classes import messages_for_images
    >>> lr = lattice_or_random(3, seed=0)
    >>> imgs = messages_for_images(lr, source="reference")
    >>> ts = TriggeredSystem(seed=0).fit(imgs, instances=300)
    >>> ts.classify(imgs).shape
    (6,)
    """

    def __init__(self, config: XCSConfig | None = None, *, about: int = 8, seed: int = 0):
        self.about = checks.integer("about", about, 1, 10**6)
        self.xcs = XCS(config or XCSConfig(population=400, dont_care_rate=0.8), seed=seed)
        self.rng = np.random.default_rng(seed)
        self.silent_class: int | None = None

    def fit(self, image_messages: Sequence[Sequence[str]], *, instances: int,
            labels: Sequence[int] | None = None) -> TriggeredSystem:
        """Learn from ``instances`` triggered messages: an image drawn at random among those
        on which a trigger fires, then one of its triggered messages.

        Parameters
        ----------
        image_messages : sequence of sequences of str
        instances : int
        labels : sequence of int, optional
            Default: each image's class bit.

        Returns
        -------
        TriggeredSystem

        Raises
        ------
        UserError
            Bad images, labels or counts.

        Examples
        --------
        >>> TriggeredSystem().fit([["0" * 42]], instances=5).silent_class
        0
        """
        y = _labels(image_messages, labels)
        total = checks.integer("instances", instances, 0, checks.MAX_GENERATIONS)
        rows = [triggered_messages(m, about=self.about) for m in image_messages]
        fired = [n for n, r in enumerate(rows) if len(r)]
        silent = [int(y[n]) for n, r in enumerate(rows) if not len(r)] or y.tolist()
        self.silent_class = int(np.mean(silent) > 0.5)
        if not fired:
            return self
        words = {n: [int(w) for w in pack_rows(rows[n])] for n in fired}
        for _ in range(total):
            n = fired[int(self.rng.integers(len(fired)))]
            ws = words[n]
            self.xcs.step(ws[int(self.rng.integers(len(ws)))], int(y[n]))
        return self

    def classify(self, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
        """The class of every image (module docstring).

        Examples
        --------
        >>> TriggeredSystem().classify([["0" * 42]])
        Traceback (most recent call last):
        host.errors.UserError: the triggered system is not trained
        """
        if self.silent_class is None:
            raise UserError("the triggered system is not trained")
        out = np.full(len(image_messages), self.silent_class, np.int8)
        for n, m in enumerate(image_messages):
            r = triggered_messages(m, about=self.about)
            if len(r):
                p = np.nansum(self.xcs.predictions(r), axis=0)
                if p.any():
                    out[n] = int(p[1] > p[0])
        return out

    def accuracy(self, image_messages: Sequence[Sequence[str]],
                 labels: Sequence[int] | None = None) -> float:
        """Fraction of images classified right.

        Examples
        --------
        >>> TriggeredSystem().fit([["0" * 42]], instances=1).accuracy([["0" * 42]])
        1.0
        """
        y = _labels(image_messages, labels)
        return float((self.classify(image_messages) == y).mean())


def _labels(image_messages: Sequence[Sequence[str]], labels: Sequence[int] | None) -> np.ndarray:
    if labels is not None:
        y = np.asarray(labels, np.int8)
        if y.shape != (len(image_messages),):
            raise UserError(f"{y.size} labels for {len(image_messages)} images")
        return y
    if any(len(m) == 0 for m in image_messages):
        raise UserError("an image without messages: give the labels")
    return np.array([int(m[0][-1]) for m in image_messages], np.int8)


__all__ = ["WIDTH", "TriggeredSystem", "triggered_messages", "triggered_word"]
