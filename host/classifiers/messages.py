"""Pebble_Pond messages and classifiers as strings and bit matrices.

A *message* is a 42-character string of ``0`` and ``1``: the Pebble_Pond fields t 7, i 4,
j 4, x 7, y 7, waves 4, theta 8, most significant first, then the class bit.  A
*classifier* is a string of the same length over ``0 1 #``; its first 41 positions are its
condition, which matches a message when every non-``#`` position equals the message bit,
and its last position is the class it predicts (always ``0`` or ``1``: a ``#`` there
predicts nothing and is rejected).
"""

from __future__ import annotations

from collections.abc import Iterable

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


#: The 1989 report's six order-1 messages ("Order 1 messages sent to classifier system"), from the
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
SEED_ORDER1_MESSAGES: tuple[str, ...] = tuple(message_from_fields(*f)
                                              for _, f in SEED_ORDER1_FIELDS)


# --- parsing ------------------------------------------------------------------------------
def message_matrix(messages: Iterable[str] | np.ndarray) -> np.ndarray:
    """Messages as an (M, 42) uint8 matrix of bits.

    Parameters
    ----------
    messages : iterable of str or (M, 42) array
        42-character strings of ``0``/``1``; a 2-D array of 0/1 with 42 columns is
        accepted as it is.

    Returns
    -------
    (M, 42) uint8 array

    Raises
    ------
    UserError
        A message that is not a string, has the wrong length or other characters.

    Examples
    --------
    >>> message_matrix(SEED_ORDER1_MESSAGES).shape
    (6, 42)
    >>> message_matrix(["01"])
    Traceback (most recent call last):
    host.errors.UserError: message 0 has 2 bits, messages are 42 bits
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
            raise UserError(f"message {k} holds {''.join(sorted(bad))!r}: "
                            "messages are 0 and 1 only")
        rows.append(np.frombuffer(m.encode("ascii"), dtype=np.uint8) - ord("0"))
    if not rows:
        return np.zeros((0, MESSAGE_LENGTH), np.uint8)
    return np.stack(rows).astype(np.uint8)


def classifier_matrix(classifiers: Iterable[str] | str) -> np.ndarray:
    """Classifiers as a (P, 42) int8 matrix of codes 0, 1 and 2 (``#``).

    Parameters
    ----------
    classifiers : str or iterable of str
        42 characters over ``0 1 #`` each, the class (``0`` or ``1``) last.

    Returns
    -------
    (P, 42) int8 array

    Raises
    ------
    UserError
        Bad characters, a wrong length or a ``#`` in the class position.

    Examples
    --------
    >>> classifier_matrix("#" * 41 + "1")[0, -2:].tolist()
    [2, 1]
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
    """The string over ``0 1 #`` of one row of codes.

    Parameters
    ----------
    codes : (42,) array of 0, 1, 2

    Returns
    -------
    str

    Examples
    --------
    >>> classifier_string(classifier_matrix("1" + "#" * 40 + "0")[0])[:3]
    '1##'
    """
    return "".join(_SYMBOLS[int(v)] for v in codes)


def describe(classifier: str) -> str:
    """A classifier (or message) with ``|`` between its fields, as the 1989 report prints them.

    Examples
    --------
    >>> describe(SEED_ORDER1_MESSAGES[3])
    '0000000|0000|0001|0000101|0000100|0000|00101101|1'
    """
    return "|".join(classifier[s] for s in field_slices().values())

