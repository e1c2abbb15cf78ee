"""The genetic-algorithm classifier system over Pebble_Pond messages (the seed's second part).

A *message* is a 42-character string of ``0`` and ``1``: the Pebble_Pond fields t 7, i 4,
j 4, x 7, y 7, waves 4, theta 8, most significant first, then the class bit
(/work/shared/design/pebble_pond.md).  A *classifier* is a string of the same length over
``0 1 #``; its first 41 positions are its condition, which matches a message when every
non-``#`` position equals the message bit, and its last position is the class it predicts
(always ``0`` or ``1``: a ``#`` there predicts nothing and is rejected).

Fitness is the seed's two components (/work/shared/design/classifier.md)::

    F(c) = L * (#correct - #incorrect) + mean over messages of (#positions where c matches m)

with ``L = 42``; a message is classified by ``c`` when ``c``'s condition matches it, correctly
when the class bits agree.  ``#`` matches anything in the second term, which counts all 42
positions (the class position included).

The genetic algorithm is steady state, as CFS-C's: every generation picks parents by
roulette (fitness-proportional) selection, makes offspring by one-point crossover and
per-position mutation over ``{0, 1, #}``, and puts them in place of members drawn with
probability proportional to ``1 / fitness``; with crowding, each offspring replaces the
member most similar to it (most equal positions) among a pool drawn by ``1 / fitness``.

The seed's fitness is negative for a classifier that misclassifies more than it classifies,
and roulette needs positive weights.  The shift is explicit (``shift=`` of :func:`evolve`):

- ``"floor"`` (default): weight ``max(F, 1)``: the seed's roulette wherever fitness is
  positive, and every member at or below 1 (one matched bit's worth) weighs 1;
- ``"min"``: ``F`` while every member's is positive, else ``F + L - min(F)`` (the worst
  weighs ``L``).  One very negative member (an over-general classifier on many messages
  scores ``-L * thousands``) then flattens both selections towards uniform, which is why
  it is not the default;
- a number ``c``: ``F + c``, refused if any weight is not positive;
- ``None``: ``F``, non-positive fitness refused with a :class:`~host.errors.UserError`.

The same weights drive the ``1 / fitness`` replacement.

Everything is reproducible from ``seed`` (one ``numpy.random.Generator``), and fitness is
evaluated for a whole population against all messages at once: each message's 41
condition bits are one uint64 word, each classifier a (value, care) pair of words, and a
match is ``(message ^ value) & care == 0`` over a (population x messages) array; the
matched-bits term is exact from per-position bit frequencies.  (No BLAS: threaded BLAS
on a shared 2-core machine was 15 times slower than this.)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from host.errors import UserError

#: The message fields, most significant first, with their widths in bits.
FIELDS: tuple[tuple[str, int], ...] = (
    ("t", 7), ("i", 4), ("j", 4), ("x", 7), ("y", 7), ("waves", 4), ("theta", 8), ("class", 1))
#: Length L of a message and of a classifier.
MESSAGE_LENGTH = sum(w for _, w in FIELDS)
#: Index of the class bit (the last position).
CLASS_POSITION = MESSAGE_LENGTH - 1
#: Code of ``#`` in the classifier matrices (``0`` and ``1`` code themselves).
DONT_CARE = 2
_SYMBOLS = "01#"


def field_slices() -> dict[str, slice]:
    """The positions of every field in a message, as slices.

    Examples
    --------
    >>> field_slices()["theta"]
    slice(33, 41, None)
    """
    out, start = {}, 0
    for name, width in FIELDS:
        out[name] = slice(start, start + width)
        start += width
    return out


_FIELD_OF_POSITION = tuple(name for name, width in FIELDS for _ in range(width))


def field_of(position: int) -> str:
    """The name of the field that holds bit ``position`` (0 = most significant bit of t).

    Examples
    --------
    >>> field_of(0), field_of(40), field_of(41)
    ('t', 'theta', 'class')
    """
    if not 0 <= position < MESSAGE_LENGTH:
        raise UserError(f"bit position {position} is outside 0..{MESSAGE_LENGTH - 1}")
    return _FIELD_OF_POSITION[position]


def message_from_fields(t: int, i: int, j: int, x: int, y: int, waves: int, theta: int,
                        class_bit: int) -> str:
    """Encode field values as a 42-bit message string (no saturation: too-big values fail).

    Examples
    --------
    >>> describe(message_from_fields(0, 0, 1, 5, 4, 0, 45, 1))
    '0000000|0000|0001|0000101|0000100|0000|00101101|1'
    """
    values = (t, i, j, x, y, waves, theta, class_bit)
    bits = []
    for (name, width), value in zip(FIELDS, values):
        value = int(value)
        if not 0 <= value < (1 << width):
            raise UserError(f"message field {name}={value} does not fit in {width} bits")
        bits.append(format(value, f"0{width}b"))
    return "".join(bits)


def fields_of_message(message: str) -> dict[str, int]:
    """Decode a 42-bit message string into its field values.

    Examples
    --------
    >>> fields_of_message(message_from_fields(3, 0, 1, 14, 4, 0, 0, 1))["x"]
    14
    """
    message_matrix([message])
    return {name: int(message[s], 2) for name, s in field_slices().items()}


#: The seed's six order-1 messages ("Order 1 messages sent to classifier system"), from the
#: decimal columns (t, i, j, x, y, #-wave, theta, class): the printed binary columns have
#: typos (e.g. x = 5 written ``0000 101`` across two columns), so the decimal values and the
#: field widths are the source.
SEED_ORDER1_FIELDS: tuple[tuple[str, tuple[int, ...]], ...] = (
    ("class0_1", (0, 0, 2, 5, 5, 0, 135, 0)),
    ("class0_2", (0, 0, 2, 8, 8, 0, 135, 0)),
    ("class0_3", (0, 0, 2, 4, 6, 0, 135, 0)),
    ("class1_1", (0, 0, 1, 5, 4, 0, 45, 1)),
    ("class1_2", (0, 0, 1, 8, 7, 0, 45, 1)),
    ("class1_3", (0, 0, 1, 4, 5, 0, 45, 1)),
)
#: The same six messages as 42-bit strings.
SEED_ORDER1_MESSAGES: tuple[str, ...] = tuple(message_from_fields(*f) for _, f in SEED_ORDER1_FIELDS)


# --- parsing ------------------------------------------------------------------------------
def message_matrix(messages: Iterable[str] | np.ndarray) -> np.ndarray:
    """Messages as an (M, 42) uint8 matrix of bits; bad messages raise UserError.

    A 2-D integer/bool array of 0/1 with 42 columns is accepted as it is.
    """
    if isinstance(messages, np.ndarray) and messages.ndim == 2:
        if messages.shape[1] != MESSAGE_LENGTH:
            raise UserError(f"message matrix has {messages.shape[1]} columns, "
                            f"messages are {MESSAGE_LENGTH} bits")
        if messages.size and not np.isin(messages, (0, 1)).all():
            raise UserError("message matrix holds values other than 0 and 1")
        return messages.astype(np.uint8, copy=False)
    rows = []
    for k, m in enumerate(messages):
        if not isinstance(m, str):
            raise UserError(f"message {k} is a {type(m).__name__}, not a string of 0 and 1")
        if len(m) != MESSAGE_LENGTH:
            raise UserError(f"message {k} has {len(m)} bits, messages are {MESSAGE_LENGTH} bits")
        bad = set(m) - {"0", "1"}
        if bad:
            raise UserError(f"message {k} holds {''.join(sorted(bad))!r}: messages are 0 and 1 only")
        rows.append(np.frombuffer(m.encode("ascii"), dtype=np.uint8) - ord("0"))
    if not rows:
        return np.zeros((0, MESSAGE_LENGTH), np.uint8)
    return np.stack(rows).astype(np.uint8)


def classifier_matrix(classifiers: Iterable[str] | str) -> np.ndarray:
    """Classifiers as a (P, 42) int8 matrix of codes 0, 1 and 2 (``#``).

    Bad characters, a wrong length or a ``#`` in the class position raise UserError.
    """
    if isinstance(classifiers, str):
        classifiers = [classifiers]
    rows = []
    table = np.full(256, -1, np.int8)
    for code, sym in enumerate(_SYMBOLS):
        table[ord(sym)] = code
    for k, c in enumerate(classifiers):
        if not isinstance(c, str):
            raise UserError(f"classifier {k} is a {type(c).__name__}, not a string over 0 1 #")
        if len(c) != MESSAGE_LENGTH:
            raise UserError(f"classifier {k} has {len(c)} positions, classifiers have "
                            f"{MESSAGE_LENGTH}")
        try:
            raw = np.frombuffer(c.encode("ascii"), dtype=np.uint8)
        except UnicodeEncodeError:
            raw = None
        codes = table[raw] if raw is not None else np.array([-1])
        if (codes < 0).any():
            bad = "".join(sorted(set(c) - set(_SYMBOLS)))
            raise UserError(f"classifier {k} holds {bad!r}: classifiers are over 0 1 # only")
        if codes[CLASS_POSITION] == DONT_CARE:
            raise UserError(f"classifier {k} has # in the class position {MESSAGE_LENGTH}: "
                            "it must predict 0 or 1")
        rows.append(codes)
    if not rows:
        return np.zeros((0, MESSAGE_LENGTH), np.int8)
    return np.stack(rows)


def classifier_string(codes: np.ndarray) -> str:
    """The string over ``0 1 #`` of one row of codes."""
    return "".join(_SYMBOLS[int(v)] for v in codes)


def describe(classifier: str) -> str:
    """A classifier (or message) with ``|`` between its fields, as the seed prints them.

    Examples
    --------
    >>> describe(SEED_ORDER1_MESSAGES[3])
    '0000000|0000|0001|0000101|0000100|0000|00101101|1'
    """
    return "|".join(classifier[s] for s in field_slices().values())


# --- fitness ------------------------------------------------------------------------------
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
    """The seed's fitness of every classifier against the messages, as a float64 array.

    Parameters
    ----------
    classifiers : sequence of str or (P, 42) code matrix
    messages : sequence of str or (M, 42) bit matrix

    Examples
    --------
    >>> fitness_many(["#" * 41 + "1", "#" * 41 + "0"], SEED_ORDER1_MESSAGES).tolist()
    [41.5, 41.5]
    """
    codes = classifiers if isinstance(classifiers, np.ndarray) else classifier_matrix(classifiers)
    return _MessageSet(messages).score(codes)[0]


def fitness(classifier: str, messages) -> float:
    """The seed's fitness of one classifier: ``L * (correct - incorrect) + mean matched bits``.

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

    >>> fitness("#" * 14 + "1" + "#" * 26 + "1", SEED_ORDER1_MESSAGES)
    167.0
    """
    return float(fitness_many([classifier], messages)[0])


def discriminating_bits(classifier: str, messages) -> list[int]:
    """The condition positions at which the classifier excludes messages of the other class.

    A position is discriminating when the classifier specifies it (``0`` or ``1``) and at
    least one message of the other class has the other bit there: those are the bits that
    keep it from misclassifying (the seed's "significant bits").

    Examples
    --------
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
    """The fields (in message order) holding :func:`discriminating_bits`."""
    found = {field_of(p) for p in discriminating_bits(classifier, messages)}
    return [name for name, _ in FIELDS if name in found]


# --- the genetic algorithm ----------------------------------------------------------------
@dataclass
class History:
    """What every recorded generation looked like.

    Attributes
    ----------
    generation : (G,) int array of the recorded generations (0 = the initial population).
    best, mean : (G,) float arrays of the best and mean fitness.
    species : dict name -> (G,) int array of how many members belong to each species
        (see :func:`evolve`'s ``species``), with ``"other"`` for the rest; empty when no
        species were given.
    species_best : dict name -> (G,) float array of the best fitness in each species
        (NaN while it has no member).
    distinct : (G,) int array of distinct classifier strings in the population.
    """

    generation: np.ndarray
    best: np.ndarray
    mean: np.ndarray
    distinct: np.ndarray
    species: dict[str, np.ndarray] = field(default_factory=dict)
    species_best: dict[str, np.ndarray] = field(default_factory=dict)

    def to_dict(self) -> dict:
        nan_free = {k: [None if np.isnan(x) else float(x) for x in v]
                    for k, v in self.species_best.items()}
        return {"generation": self.generation.tolist(), "best": self.best.tolist(),
                "mean": self.mean.tolist(), "distinct": self.distinct.tolist(),
                "species": {k: v.tolist() for k, v in self.species.items()},
                "species_best": nan_free}

    @classmethod
    def from_dict(cls, d: dict) -> History:
        return cls(np.array(d["generation"]), np.array(d["best"], float),
                   np.array(d["mean"], float), np.array(d["distinct"]),
                   {k: np.array(v) for k, v in d.get("species", {}).items()},
                   {k: np.array([np.nan if x is None else x for x in v], float)
                    for k, v in d.get("species_best", {}).items()})


@dataclass
class Evolution:
    """The outcome of :func:`evolve`.

    Attributes
    ----------
    best : str
        The member of highest fitness at the end (the first such in population order).
    best_fitness : float
    population : list of (str, float)
        Every member and its fitness, in population order.
    history : History
    params : dict
        The parameters of the run (for the JSON record).
    default_class : int
        The majority class of the training messages, predicted where no member matches.
    species_members : dict name -> list of int
        The population indices in each species at the end (empty without ``species``).
    """

    best: str
    best_fitness: float
    population: list[tuple[str, float]]
    history: History
    params: dict
    default_class: int
    species_members: dict[str, list[int]] = field(default_factory=dict)
    incorrect: list[int] = field(default_factory=list)

    @property
    def codes(self) -> np.ndarray:
        return classifier_matrix([c for c, _ in self.population])

    @property
    def fitnesses(self) -> np.ndarray:
        return np.array([f for _, f in self.population])

    def votes(self, messages) -> np.ndarray:
        """(M, 2) votes for class 0 and 1: summed positive fitness of the matching members."""
        return population_votes(self.codes, self.fitnesses, messages)

    def classify(self, messages) -> np.ndarray:
        """Predicted class of every message (its class bit is ignored).

        The population's concept is its *accurate* members: those that misclassify no
        training message and classify at least one.  A message takes the class with the
        larger summed fitness of the accurate members that match it; a message no accurate
        member matches takes the class the accurate members predict less (they are
        detectors of the other one).  Without accurate members every member votes, and
        :attr:`default_class` decides where none matches or the votes tie.
        """
        codes, fit = self.codes, self.fitnesses
        inc = np.asarray(self.incorrect) if self.incorrect else None
        accurate = None
        if inc is not None:
            accurate = (inc == 0) & (fit > MESSAGE_LENGTH)
        if accurate is not None and accurate.any():
            v = population_votes(codes[accurate], fit[accurate], messages)
            pred_cls = codes[accurate, CLASS_POSITION]
            weight1 = fit[accurate][pred_cls == 1].sum()
            weight0 = fit[accurate][pred_cls == 0].sum()
            rest = 0 if weight1 >= weight0 else 1
            pred = np.where(v[:, 1] > v[:, 0], 1, np.where(v[:, 0] > v[:, 1], 0, rest))
            return pred.astype(np.int8)
        v = population_votes(codes, fit, messages)
        pred = np.where(v[:, 1] > v[:, 0], 1, 0)
        none = (v[:, 0] == 0) & (v[:, 1] == 0)
        tie = (v[:, 0] == v[:, 1]) & ~none
        pred[none | tie] = self.default_class
        return pred.astype(np.int8)

    def accuracy(self, messages) -> float:
        """Fraction of messages whose class bit :meth:`classify` reproduces."""
        bits = message_matrix(messages)
        return float((self.classify(bits) == bits[:, CLASS_POSITION]).mean())

    def to_dict(self) -> dict:
        return {"best": self.best, "best_fitness": self.best_fitness,
                "population": [[c, f] for c, f in self.population],
                "history": self.history.to_dict(), "params": self.params,
                "default_class": self.default_class,
                "species_members": self.species_members, "incorrect": self.incorrect}

    @classmethod
    def from_dict(cls, d: dict) -> Evolution:
        """Rebuild an Evolution from :meth:`to_dict` (e.g. a saved JSON record)."""
        try:
            pop = [(str(c), float(f)) for c, f in d["population"]]
            classifier_matrix([c for c, _ in pop])
            return cls(best=str(d["best"]), best_fitness=float(d["best_fitness"]),
                       population=pop, history=History.from_dict(d["history"]),
                       params=dict(d.get("params", {})),
                       default_class=int(d.get("default_class", 0)),
                       species_members=dict(d.get("species_members", {})),
                       incorrect=[int(v) for v in d.get("incorrect", [])])
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, UserError):
                raise
            raise UserError(f"not a classifier run record: {exc!r}") from None


def population_votes(codes: np.ndarray, fit: np.ndarray, messages) -> np.ndarray:
    """(M, 2) summed ``max(fitness, 0)`` of the members whose condition matches each message,
    split by the class they predict."""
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
                            "selection needs positive fitness (use shift='floor', 'min' or "
                            "a number)")
        return fit
    if shift == "floor":
        return np.maximum(fit, 1.0)
    if shift == "min":
        return fit if lo > 0 else fit + (MESSAGE_LENGTH - lo)
    if isinstance(shift, str):
        raise UserError(f"shift={shift!r}: use 'floor', 'min', a number or None")
    try:
        s = float(shift)
    except (TypeError, ValueError):
        raise UserError(f"shift={shift!r}: use 'floor', 'min', a number or None") from None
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


def _species_setup(species, ms: _MessageSet):
    if not species:
        return [], None, None
    names, masks, classes = [], [], []
    for name, sel in species.items():
        mask = np.zeros(ms.n, bool)
        sel = np.asarray(sel)
        if sel.dtype == bool:
            if sel.shape != (ms.n,):
                raise UserError(f"species {name!r}: mask has shape {sel.shape}, "
                                f"there are {ms.n} messages")
            mask = sel.copy()
        else:
            if sel.size and (sel.min() < 0 or sel.max() >= ms.n):
                raise UserError(f"species {name!r}: message indices outside 0..{ms.n - 1}")
            mask[sel.astype(int)] = True
        if not mask.any():
            raise UserError(f"species {name!r} covers no message")
        cls = np.unique(ms.cls[mask])
        if cls.size != 1:
            raise UserError(f"species {name!r} covers messages of both classes")
        names.append(str(name))
        masks.append(mask)
        classes.append(int(cls[0]))
    return names, np.stack(masks), np.array(classes, np.int8)


def _cover(matched: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """(P, S) how many of each species' messages each member matches."""
    return np.stack([np.count_nonzero(matched & m[None, :], axis=1) for m in masks], axis=1)


def _species_of(cover: np.ndarray, sizes: np.ndarray, incorrect: np.ndarray,
                pred: np.ndarray, classes: np.ndarray) -> np.ndarray:
    """Species index of each member (-1 = other): the species of its class whose messages it
    covers the largest fraction of, if at least half, and only if it misclassifies nothing."""
    frac = cover / sizes[None, :]
    frac = np.where(pred[:, None] == classes[None, :], frac, 0.0)
    best = frac.argmax(1)
    ok = (frac[np.arange(frac.shape[0]), best] >= 0.5) & (incorrect == 0)
    return np.where(ok, best, -1)


def evolve(messages, *, population: int = 200, generations: int = 300, crowding: bool = False,
           seed: int = 0, offspring: int | None = None, crowding_factor: int = 4,
           crossover_rate: float = 0.8, mutation_rate: float = 0.01,
           dont_care_rate: float = 1 / 3, shift="floor",
           species: Mapping[str, Sequence[int] | np.ndarray] | None = None,
           record_every: int = 1, target_class: int | None = None, covering: int = 0,
           stop_at: float | None = None,
           progress: Callable[[int, int], None] | None = None,
           initial: Sequence[str] | None = None) -> Evolution:
    """Evolve a population of classifiers for the messages with the seed's genetic algorithm.

    Parameters
    ----------
    messages : sequence of str
        42-bit training messages, class bit last; both classes must be present.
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
    species : mapping name -> message indices or boolean mask, optional
        The messages each species should cover (all of one class).  A member belongs to the
        species of its class whose messages it covers most, when it covers at least half
        of them and misclassifies no message; :attr:`History.species` counts them.
    record_every : int
        Record the history every this many generations (and at the last).
    target_class : {None, 0, 1}
        Learn the one class the seed's classifiers "attempt to predict": every member's
        class position is this class and is never mutated.  With it the trivial member
        (all ``#``) scores ``L * (N_target - N_other)``, which is negative when the target
        is the minority class, instead of winning by predicting the majority.  None (the
        default) lets the class position evolve with the rest.
    covering : int
        Beyond the seed (as XCS and ExSTraCS do): up to this many of each generation's
        offspring are instead made from a training message that no accurate member (one
        that misclassifies nothing and scores above ``L``) matches: the message's bits, each
        turned into ``#`` with probability ``dont_care_rate``, predicting its class.  Only
        messages of ``target_class`` (or of either class without one) are covered.
        0 (the default) is the seed's algorithm.
    stop_at : float, optional
        Stop after the first generation whose best fitness reaches this (the history then
        ends there; ``params["generations_run"]`` says how many ran).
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
    ms = _MessageSet(messages)
    classes_present = set(np.unique(ms.cls).tolist())
    if classes_present != {0, 1}:
        missing = ({0, 1} - classes_present).pop()
        raise UserError(f"class {missing} has no training message: both classes are needed")
    population = int(population)
    if population < 2:
        raise UserError(f"population {population} is too small: selection needs at least 2")
    if offspring is None:
        offspring = max(2, 2 * (population // 20))
    offspring = int(offspring)
    if offspring < 2 or offspring % 2:
        raise UserError(f"offspring {offspring}: must be an even number >= 2 (pairs of parents)")
    pool = int(crowding_factor) if crowding else 1
    if pool < 1:
        raise UserError(f"crowding_factor {crowding_factor} must be at least 1")
    if offspring * pool > population:
        what = f"offspring {offspring} x crowding pool {pool}" if crowding else f"offspring {offspring}"
        raise UserError(f"population {population} is too small for the selection: {what} "
                        f"replacement candidates are drawn distinct from it")
    for name, rate in (("crossover_rate", crossover_rate), ("mutation_rate", mutation_rate),
                       ("dont_care_rate", dont_care_rate)):
        if not 0.0 <= float(rate) <= 1.0:
            raise UserError(f"{name} {rate} is outside 0..1")
    if int(generations) < 0:
        raise UserError(f"generations {generations} is negative")
    if target_class not in (None, 0, 1):
        raise UserError(f"target_class {target_class!r} is not None, 0 or 1")
    if not 0 <= int(covering) <= offspring:
        raise UserError(f"covering {covering} must be between 0 and offspring {offspring}")
    covering = int(covering)
    if int(record_every) < 1:
        raise UserError(f"record_every {record_every} must be at least 1")
    generations = int(generations)
    rng = np.random.default_rng(seed)
    L = MESSAGE_LENGTH

    if initial is not None:
        codes = classifier_matrix(list(initial))
        if codes.shape[0] != population:
            raise UserError(f"initial population has {codes.shape[0]} classifiers, "
                            f"population is {population}")
    else:
        u = rng.random((population, L))
        codes = np.where(u < dont_care_rate, DONT_CARE,
                         (rng.random((population, L)) < 0.5)).astype(np.int8)
        codes[:, CLASS_POSITION] = rng.integers(0, 2, population)
    if target_class is not None:
        codes[:, CLASS_POSITION] = target_class
    fit, matched, _, incorrect = ms.score(codes)

    names, sp_masks, sp_classes = _species_setup(species, ms)
    if names:
        sp_sizes = sp_masks.sum(1).astype(np.float64)
        cover = _cover(matched, sp_masks)  # (P, S)

    rec_gen, rec_best, rec_mean, rec_distinct, rec_species = [], [], [], [], []
    rec_species_best = []

    def record(g):
        rec_gen.append(g)
        rec_best.append(float(fit.max()))
        rec_mean.append(float(fit.mean()))
        rec_distinct.append(_count_distinct(codes))
        if names:
            sp = _species_of(cover, sp_sizes, incorrect, codes[:, CLASS_POSITION], sp_classes)
            rec_species.append(np.bincount(sp + 1, minlength=len(names) + 1))
            rec_species_best.append([float(fit[sp == k].max()) if (sp == k).any() else np.nan
                                     for k in range(-1, len(names))])

    record(0)
    positions = np.arange(L)
    half = offspring // 2
    for g in range(1, generations + 1):
        w = _weights(fit, shift)
        cdf = np.cumsum(w)
        parents = np.searchsorted(cdf, rng.random(offspring) * cdf[-1], side="right")
        np.minimum(parents, population - 1, out=parents)
        a = codes[parents[:half]]
        b = codes[parents[half:]]
        cut = rng.integers(1, L, half)
        cross = rng.random(half) < crossover_rate
        cut = np.where(cross, cut, L)
        left = positions[None, :] < cut[:, None]
        children = np.concatenate([np.where(left, a, b), np.where(left, b, a)])
        mut = rng.random((offspring, L)) < mutation_rate
        if mut.any():
            step = rng.integers(1, 3, (offspring, L)).astype(np.int8)
            mutated = (children + step) % 3
            if target_class is None:
                mutated[:, CLASS_POSITION] = 1 - children[:, CLASS_POSITION]
            else:
                mutated[:, CLASS_POSITION] = children[:, CLASS_POSITION]
            children = np.where(mut, mutated, children).astype(np.int8)
        if covering:
            accurate = (incorrect == 0) & (fit > L)
            want = ms.is1 if target_class == 1 else (~ms.is1 if target_class == 0 else
                                                     np.ones(ms.n, bool))
            uncovered = np.flatnonzero(want & ~matched[accurate].any(0))
            if uncovered.size:
                picks = rng.choice(uncovered, min(covering, uncovered.size), replace=False)
                made = ms.bits[picks].astype(np.int8)
                made[:, :CLASS_POSITION][rng.random((picks.size, CLASS_POSITION))
                                         < dont_care_rate] = DONT_CARE
                children[:picks.size] = made
        c_fit, c_matched, _, c_incorrect = ms.score(children)

        inv = 1.0 / w
        cand = _draw_without_replacement(rng, inv, offspring * pool)
        if crowding:
            pools = cand.reshape(offspring, pool)
            same = (codes[pools] == children[:, None, :]).sum(2)  # (offspring, pool)
            victims = pools[np.arange(offspring), same.argmax(1)]
        else:
            victims = cand
        codes[victims] = children
        fit[victims] = c_fit
        matched[victims] = c_matched
        incorrect[victims] = c_incorrect
        if names:
            cover[victims] = _cover(c_matched, sp_masks)
        done = stop_at is not None and float(fit.max()) >= stop_at
        if g % record_every == 0 or g == generations or done:
            record(g)
        if progress is not None:
            progress(g, generations)
        if done:
            break

    hist = History(np.array(rec_gen), np.array(rec_best), np.array(rec_mean),
                   np.array(rec_distinct))
    members: dict[str, list[int]] = {}
    if names:
        counts = np.stack(rec_species)
        bests = np.array(rec_species_best, float)
        hist.species = {"other": counts[:, 0]}
        hist.species_best = {"other": bests[:, 0]}
        for k, n in enumerate(names):
            hist.species[n] = counts[:, k + 1]
            hist.species_best[n] = bests[:, k + 1]
        sp = _species_of(cover, sp_sizes, incorrect, codes[:, CLASS_POSITION], sp_classes)
        members = {n: np.flatnonzero(sp == k).tolist() for k, n in enumerate(names)}
    strings = [classifier_string(r) for r in codes]
    ib = int(np.argmax(fit))
    params = dict(population=population, generations=generations, crowding=bool(crowding),
                  seed=seed, offspring=offspring, crowding_factor=int(crowding_factor),
                  crossover_rate=crossover_rate, mutation_rate=mutation_rate,
                  dont_care_rate=dont_care_rate, shift=shift, messages=ms.n,
                  target_class=target_class, covering=covering, stop_at=stop_at,
                  generations_run=int(rec_gen[-1]))
    default = 1 if ms.frac1 > 0.5 else 0
    return Evolution(best=strings[ib], best_fitness=float(fit[ib]),
                     population=list(zip(strings, fit.tolist())), history=hist,
                     params=params, default_class=default, species_members=members,
                     incorrect=incorrect.astype(int).tolist())


def classifies_all(classifier: str, messages) -> bool:
    """Whether the classifier classifies every message of its class correctly and no
    message of the other class (the seed's "maximum fitness" condition)."""
    codes = classifier_matrix([classifier])
    ms = _MessageSet(messages)
    _, matched, _, incorrect = ms.score(codes)
    pred = codes[0, CLASS_POSITION]
    return bool(incorrect[0] == 0 and matched[0][ms.cls == pred].all())


# --- one population per message order (the seed's first system) --------------------------
@dataclass
class OrderedEvolution:
    """One :class:`Evolution` per message order, as the seed's first experiments.

    Attributes
    ----------
    orders : list of Evolution
        ``orders[k - 1]`` evolved on the k-th message of every training image.
    default_class : int
        The majority class of the training images.
    """

    orders: list[Evolution]
    default_class: int
    weights: list[float] = field(default_factory=list)

    def classify_images(self, image_messages: Sequence[Sequence[str]]) -> np.ndarray:
        """The class of every image: each order's population classifies that order's
        message (:meth:`Evolution.classify`) and votes ``+w`` for class 1, ``-w`` for class
        0, with ``w = max(0, 2 * a - 1)`` from its training accuracy ``a`` (an order that
        does no better than chance has no say); the sign of the sum decides, and a tie
        gives :attr:`default_class`."""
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
        """Fraction of images whose label :meth:`classify_images` reproduces."""
        labels = np.asarray(labels)
        return float((self.classify_images(image_messages) == labels).mean())

    def to_dict(self) -> dict:
        return {"orders": [e.to_dict() for e in self.orders],
                "default_class": self.default_class, "weights": list(self.weights)}

    @classmethod
    def from_dict(cls, d: dict) -> OrderedEvolution:
        """Rebuild from :meth:`to_dict`."""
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
    """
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
            cb = (lambda g, total, k=k: progress(k * gens + g, n_orders * gens))
        runs.append(evolve(msgs, seed=seed * 1000 + k, progress=cb, **kwargs))
    weights = []
    for k, evo in enumerate(runs):
        msgs = [m[k] for m in image_messages if len(m) > k]
        weights.append(max(0.0, 2.0 * evo.accuracy(msgs) - 1.0))
    default = 1 if np.mean(labels) > 0.5 else 0
    return OrderedEvolution(runs, default, weights)
