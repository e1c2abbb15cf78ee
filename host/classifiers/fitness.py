"""The 1989 report's classifier fitness, vectorised over population x messages.

Fitness is the report's two components::

    F(c) = L * (#correct - #incorrect) + mean over messages of (#positions where c matches m)

with ``L = 42``; a message is classified by ``c`` when ``c``'s condition matches it,
correctly when the class bits agree.  ``#`` matches anything in the second term, which
counts all 42 positions (the class position included).

Each message's 41 condition bits are one uint64 word, each classifier a (value, care) pair
of words, and a match is ``(message ^ value) & care == 0`` over a (population x messages)
array; the matched-bits term is exact from per-position bit frequencies.  (No BLAS:
threaded BLAS on a shared 2-core machine was 15 times slower than this.)
"""

from __future__ import annotations

import numpy as np

from host.classifiers.messages import (
    CLASS_POSITION,
    DONT_CARE,
    FIELDS,
    MESSAGE_LENGTH,
    classifier_matrix,
    field_of,
    message_matrix,
)
from host.errors import UserError

_SHIFTS = np.arange(CLASS_POSITION - 1, -1, -1, dtype=np.uint64)


def _pack(bits: np.ndarray) -> np.ndarray:
    """Rows of 41 condition bits (0/1) as uint64 words, position 0 the most significant."""
    return (bits.astype(np.uint64) << _SHIFTS).sum(axis=-1, dtype=np.uint64)


def _pack_classifiers(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(value, care) words of each classifier's condition: care has a 1 where it says 0 or
    1, value a 1 where it says 1."""
    cond = codes[:, :CLASS_POSITION]
    return _pack(cond == 1), _pack(cond != DONT_CARE)


def _matches(codes: np.ndarray, packed_messages: np.ndarray) -> np.ndarray:
    """(P, M) bool: classifier p's condition matches message m."""
    value, care = _pack_classifiers(codes)
    x = packed_messages[None, :] ^ value[:, None]
    x &= care[:, None]
    return x == 0


class _MessageSet:
    """Messages prepared once for repeated scoring: the 41 condition bits of each message
    packed in one uint64 word, the class bits, and the per-position frequency of 1s."""

    def __init__(self, messages):
        bits = message_matrix(messages)
        if bits.shape[0] == 0:
            raise UserError("no messages: the classifier needs at least one training message")
        self.bits = bits
        self.packed = _pack(bits[:, :CLASS_POSITION])
        self.cls = bits[:, CLASS_POSITION].astype(np.int8)
        self.is1 = self.cls == 1
        self.n = bits.shape[0]
        self.frac1 = float(self.cls.mean())
        # fraction of messages with a 1 at each condition position
        self.ones_frac = bits[:, :CLASS_POSITION].mean(0)

    def score(self, codes: np.ndarray):
        """(fitness (P,), matched (P, M) bool, net (P,) correct-minus-incorrect, incorrect)."""
        matched = _matches(codes, self.packed)
        n_matched = matched.sum(1)
        matched1 = np.count_nonzero(matched & self.is1[None, :], axis=1)
        pred = codes[:, CLASS_POSITION]
        correct = np.where(pred == 1, matched1, n_matched - matched1)
        incorrect = n_matched - correct
        # mean over messages of the mismatching positions: each specified position
        # mismatches the fraction of messages with the other bit there
        cond = codes[:, :CLASS_POSITION]
        per_position = np.where(cond == 1, 1.0 - self.ones_frac,
                                np.where(cond == 0, self.ones_frac, 0.0))
        class_mismatch = np.where(pred == 1, 1.0 - self.frac1, self.frac1)
        mean_matched_bits = MESSAGE_LENGTH - per_position.sum(1) - class_mismatch
        fit = MESSAGE_LENGTH * (correct - incorrect).astype(np.float64) + mean_matched_bits
        return fit, matched, correct - incorrect, incorrect


def fitness_many(classifiers, messages) -> np.ndarray:
    """The 1989 report's fitness of every classifier against the messages, as a float64 array.

    Parameters
    ----------
    classifiers : sequence of str or (P, 42) code matrix
    messages : sequence of str or (M, 42) bit matrix

    Examples
    --------
    >>> from host.classifiers.messages import SEED_ORDER1_MESSAGES
    >>> fitness_many(["#" * 41 + "1", "#" * 41 + "0"], SEED_ORDER1_MESSAGES).tolist()
    [41.5, 41.5]
    """
    codes = classifiers if isinstance(classifiers, np.ndarray) else classifier_matrix(classifiers)
    return _MessageSet(messages).score(codes)[0]


def fitness(classifier: str, messages) -> float:
    """The 1989 report's fitness of one classifier.

    ``L * (correct - incorrect) + mean matched bits``.

    Parameters
    ----------
    classifier : str
        42 characters over ``0 1 #``, the class it predicts last.
    messages : sequence of str
        42-bit messages, their class bit last.

    Returns
    -------
    float

    Examples
    --------
    The classifier that asks only for j's last bit to be 1 classifies the three class-1
    messages (j = 1) and none of class 0 (j = 2), and matches all 42 positions of a class-1
    message and 40 of a class-0 one (j's last bit and the class bit differ):
    3 * 42 + (3 * 42 + 3 * 40) / 6 = 167.

    >>> from host.classifiers.messages import SEED_ORDER1_MESSAGES
    >>> fitness("#" * 14 + "1" + "#" * 26 + "1", SEED_ORDER1_MESSAGES)
    167.0
    """
    return float(fitness_many([classifier], messages)[0])


def discriminating_bits(classifier: str, messages) -> list[int]:
    """The condition positions at which the classifier excludes messages of the other class.

    A position is discriminating when the classifier specifies it (``0`` or ``1``) and at
    least one message of the other class has the other bit there: those are the bits that
    keep it from misclassifying (the 1989 report's "significant bits").

    Examples
    --------
    >>> from host.classifiers.messages import SEED_ORDER1_MESSAGES
    >>> c = "0" * 14 + "1" + "#" * 26 + "1"   # t, i and j's first bits are 0 in every message
    >>> discriminating_bits(c, SEED_ORDER1_MESSAGES), discriminating_fields(c, SEED_ORDER1_MESSAGES)
    ([13, 14], ['j'])
    """
    codes = classifier_matrix([classifier])[0]
    bits = message_matrix(messages)
    other = bits[bits[:, CLASS_POSITION] != codes[CLASS_POSITION], :CLASS_POSITION]
    cond = codes[:CLASS_POSITION]
    spec = cond != DONT_CARE
    differs = (other != cond[None, :]).any(0) & spec
    return np.flatnonzero(differs).tolist()


def discriminating_fields(classifier: str, messages) -> list[str]:
    """The fields (in message order) holding :func:`discriminating_bits`.

    Examples
    --------
    >>> from host.classifiers.messages import SEED_ORDER1_MESSAGES
    >>> discriminating_fields("#" * 14 + "1" + "#" * 26 + "1", SEED_ORDER1_MESSAGES)
    ['j']
    """
    found = {field_of(p) for p in discriminating_bits(classifier, messages)}
    return [name for name, _ in FIELDS if name in found]


def classifies_all(classifier: str, messages) -> bool:
    """Whether the classifier classifies every message of its class correctly and no
    message of the other class (the 1989 report's "maximum fitness" condition).

    Examples
    --------
    >>> from host.classifiers.messages import SEED_ORDER1_MESSAGES
    >>> classifies_all("#" * 14 + "1" + "#" * 26 + "1", SEED_ORDER1_MESSAGES)
    True
    """
    codes = classifier_matrix([classifier])
    ms = _MessageSet(messages)
    _, matched, _, incorrect = ms.score(codes)
    pred = codes[0, CLASS_POSITION]
    return bool(incorrect[0] == 0 and matched[0][ms.cls == pred].all())



def population_votes(codes: np.ndarray, fit: np.ndarray, messages) -> np.ndarray:
    """(M, 2) summed ``max(fitness, 0)`` of the members whose condition matches each message,
    split by the class they predict.

    Examples
    --------
    >>> from host.classifiers.messages import SEED_ORDER1_MESSAGES, classifier_matrix
    >>> codes = classifier_matrix(["#" * 14 + "1" + "#" * 26 + "1"])
    >>> population_votes(codes, np.array([10.0]), SEED_ORDER1_MESSAGES)[:, 1].tolist()
    [0.0, 0.0, 0.0, 10.0, 10.0, 10.0]
    """
    bits = message_matrix(messages)
    matched = _matches(codes, _pack(bits[:, :CLASS_POSITION]))  # (P, M)
    w = np.maximum(fit, 0.0)
    pred = codes[:, CLASS_POSITION]
    out = np.zeros((bits.shape[0], 2))
    for k in (0, 1):
        wk = w * (pred == k)
        out[:, k] = np.where(matched, wk[:, None], 0.0).sum(0)
    return out


_POW3 = (3 ** np.arange(21, dtype=np.int64))[::-1]


def _count_distinct(codes: np.ndarray) -> int:
    """Number of distinct rows of a code matrix (two exact base-3 keys, lexsorted)."""
    if codes.shape[0] == 0:
        return 0
    c = codes.astype(np.int64)
    k1 = c[:, :21] @ _POW3
    k2 = c[:, 21:] @ _POW3
    order = np.lexsort((k2, k1))
    k1, k2 = k1[order], k2[order]
    return int(1 + np.count_nonzero((k1[1:] != k1[:-1]) | (k2[1:] != k2[:-1])))


def _weights(fit: np.ndarray, shift) -> np.ndarray:
    """Positive roulette weights from fitness, by the documented shift (module docstring)."""
    lo = float(fit.min())
    if shift is None:
        if lo <= 0:
            raise UserError(f"fitness {lo:g} is not positive and shift=None: roulette "
                            "selection needs positive fitness (--shift floor|min|NUMBER, "
                            "shift='floor', 'min' or a number from Python)")
        return fit
    if shift == "floor":
        return np.maximum(fit, 1.0)
    if shift == "min":
        return fit if lo > 0 else fit + (MESSAGE_LENGTH - lo)
    if isinstance(shift, str):
        raise UserError(f"shift={shift!r}: use 'floor', 'min', a number or None "
                        "(--shift floor|min|NUMBER)")
    try:
        s = float(shift)
    except (TypeError, ValueError):
        raise UserError(f"shift={shift!r}: use 'floor', 'min', a number or None "
                        "(--shift floor|min|NUMBER)") from None
    w = fit + s
    if float(w.min()) <= 0:
        raise UserError(f"fitness {lo:g} + shift {s:g} is not positive: roulette selection "
                        "needs positive weights (use a larger shift, 'floor' or 'min')")
    return w


def _draw_without_replacement(rng, weights: np.ndarray, k: int) -> np.ndarray:
    """k distinct indices drawn successively with probability proportional to weights
    (exponential keys, Efraimidis and Spirakis): in draw order."""
    keys = rng.standard_exponential(weights.shape[0]) / weights
    if k >= weights.shape[0]:
        return np.argsort(keys, kind="stable")
    idx = np.argpartition(keys, k - 1)[:k]
    return idx[np.argsort(keys[idx], kind="stable")]

