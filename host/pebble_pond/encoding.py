"""Message encoding for the classifier system: the 1989 report's 42-bit strings by default,
or any :class:`~host.pebble_pond.formats.MessageFormat`.

Fields of the report's format, most significant first: t 7, i 4, j 4, x 7, y 7, waves 4,
theta 8, class 1.
"""

from __future__ import annotations

from host.errors import UserError
from host.pebble_pond.formats import REPORT_FORMAT, MessageFormat
from host.pebble_pond.reference import Message

#: (field, width in bits) of the report's format, most significant first; class last.
FIELDS: tuple[tuple[str, int], ...] = REPORT_FORMAT.fields
#: Total width of a message in the report's format.
MESSAGE_BITS = REPORT_FORMAT.width


def field_range(name: str, fmt: MessageFormat = REPORT_FORMAT) -> tuple[int, int]:
    """The (min, max) value field ``name`` can hold in ``fmt`` (default the report's).

    >>> field_range("waves")
    (0, 15)
    """
    return fmt.field_range(name)


def encode(message: Message, class_bit: int, *, saturate: bool = False,
           fmt: MessageFormat = REPORT_FORMAT) -> str:
    """Encode a message and its class bit as a string of '0' and '1' (``fmt.width`` long).

    Parameters
    ----------
    message : Message
    class_bit : int
        0 or 1: which of the two pattern classes the image belongs to.
    saturate : bool
        Clamp a value that does not fit its field to the field's range instead of raising.
    fmt : MessageFormat
        The field widths (default: the report's 42 bits).

    Returns
    -------
    str

    Raises
    ------
    UserError
        Naming the field, the value and the range, when a value does not fit.

    Examples
    --------
    >>> encode(Message(1, 0, 2, 8, 4, 0, 45), 1)
    '000000100000010000100000001000000001011011'
    >>> len(encode(Message(1, 0, 999, 8, 4, 0, 45), 1, fmt=MessageFormat.parse("i10,j10")))
    54
    """
    values = {"t": message.t, "i": message.i, "j": message.j, "x": message.x,
              "y": message.y, "waves": message.waves, "theta": message.theta,
              "class": class_bit}
    out = []
    for name, width in fmt.fields:
        v = int(values[name])
        hi = (1 << width) - 1
        if not 0 <= v <= hi:
            if not saturate:
                raise UserError(f"message field {name} = {v} does not fit its {width}-bit "
                                f"field (0..{hi}); --saturate (saturate=True) clamps it, or "
                                f"use a wider format")
            v = min(max(v, 0), hi)
        out.append(format(v, f"0{width}b"))
    return "".join(out)


def decode(bits: str, fmt: MessageFormat = REPORT_FORMAT) -> tuple[Message, int]:
    """Decode a '0'/'1' string of ``fmt.width`` characters into (Message, class bit).

    Parameters
    ----------
    bits : str
    fmt : MessageFormat
        The field widths (default: the report's 42 bits).

    Returns
    -------
    (Message, int)

    Raises
    ------
    UserError
        When ``bits`` is not ``fmt.width`` characters of 0 and 1.

    Examples
    --------
    >>> decode(encode(Message(3, 0, 1, 14, 4, 0, 0), 1))
    (Message(t=3, i=0, j=1, x=14, y=4, waves=0, theta=0), 1)
    """
    width = fmt.width
    if not isinstance(bits, str) or len(bits) != width or set(bits) - {"0", "1"}:
        shown = bits if isinstance(bits, str) and len(bits) <= 60 else type(bits).__name__
        raise UserError(f"an encoded message is {width} characters of 0 and 1, "
                        f"not {shown!r}")
    values = {name: int(bits[sl], 2) for name, sl in fmt.slices().items()}
    cls = values.pop("class")
    return Message(**values), cls
