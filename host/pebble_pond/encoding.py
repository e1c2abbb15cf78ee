"""The 42-bit message encoding of the seed paper (for the classifier system).

Fields, most significant first: t 7, i 4, j 4, x 7, y 7, waves 4, theta 8, class 1.
"""

from __future__ import annotations

from host.errors import UserError
from host.pebble_pond.reference import Message

#: (field, width in bits), most significant first; the class bit is last.
FIELDS: tuple[tuple[str, int], ...] = (
    ("t", 7), ("i", 4), ("j", 4), ("x", 7), ("y", 7), ("waves", 4), ("theta", 8),
    ("class", 1))
#: Total width of an encoded message.
MESSAGE_BITS = sum(w for _, w in FIELDS)


def field_range(name: str) -> tuple[int, int]:
    """The (min, max) value field ``name`` can hold."""
    for f, w in FIELDS:
        if f == name:
            return 0, (1 << w) - 1
    raise KeyError(name)


def encode(message: Message, class_bit: int, *, saturate: bool = False) -> str:
    """Encode a message and its class bit as a 42-character string of '0' and '1'.

    Parameters
    ----------
    message : Message
    class_bit : int
        0 or 1: which of the two pattern classes the image belongs to.
    saturate : bool
        Clamp a value that does not fit its field to the field's range instead of raising.

    Raises
    ------
    UserError
        Naming the field, the value and the range, when a value does not fit.

    Examples
    --------
    >>> encode(Message(1, 0, 2, 8, 4, 0, 45), 1)
    '000000100000010000100000001000000001011011'
    """
    values = {"t": message.t, "i": message.i, "j": message.j, "x": message.x,
              "y": message.y, "waves": message.waves, "theta": message.theta,
              "class": class_bit}
    out = []
    for name, width in FIELDS:
        v = int(values[name])
        hi = (1 << width) - 1
        if not 0 <= v <= hi:
            if not saturate:
                raise UserError(f"message field {name} = {v} does not fit its {width}-bit "
                                f"field (0..{hi}); pass saturate=True to clamp it")
            v = min(max(v, 0), hi)
        out.append(format(v, f"0{width}b"))
    return "".join(out)


def decode(bits: str) -> tuple[Message, int]:
    """Decode a 42-character '0'/'1' string into (Message, class bit).

    >>> decode(encode(Message(3, 0, 1, 14, 4, 0, 0), 1))
    (Message(t=3, i=0, j=1, x=14, y=4, waves=0, theta=0), 1)
    """
    if not isinstance(bits, str) or len(bits) != MESSAGE_BITS or set(bits) - {"0", "1"}:
        shown = bits if isinstance(bits, str) and len(bits) <= 60 else type(bits).__name__
        raise UserError(f"an encoded message is {MESSAGE_BITS} characters of 0 and 1, "
                        f"not {shown!r}")
    values = {}
    pos = 0
    for name, width in FIELDS:
        values[name] = int(bits[pos:pos + width], 2)
        pos += width
    cls = values.pop("class")
    return Message(**values), cls
