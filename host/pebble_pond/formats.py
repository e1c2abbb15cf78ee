"""Message formats with configurable field widths (the 1989 report's 42-bit one by default).

A :class:`MessageFormat` lists its fields, most significant first, each with a width in
bits; the class bit is always last.  :meth:`MessageFormat.fit` gives the narrowest format
that holds every message of a point set: i and j wide enough for the point count, x and y
for the image, t for the horizon (or the last meeting), waves for the point count.
"""

from __future__ import annotations

from dataclasses import dataclass

from host.errors import UserError

#: The field names, most significant first (the report's order).
FIELD_NAMES = ("t", "i", "j", "x", "y", "waves", "theta", "class")
#: The report's widths: t 7, i 4, j 4, x 7, y 7, waves 4, theta 8, class 1 (42 bits).
REPORT_WIDTHS = (7, 4, 4, 7, 7, 4, 8, 1)


def _bits(v: int) -> int:
    return max(1, int(v).bit_length())


@dataclass(frozen=True)
class MessageFormat:
    """Field widths of an encoded message, most significant first.

    Parameters
    ----------
    t, i, j, x, y, waves, theta : int
        Widths in bits (at least 1 each; theta at least 8 for 0..179).  The class field is
        always 1 bit, last.

    Examples
    --------
    >>> f = MessageFormat()
    >>> f.width, f.slices()["theta"]
    (42, slice(33, 41, None))
    >>> MessageFormat.fit(1000, (1024, 1024)).widths()["i"]
    10
    """

    t: int = 7
    i: int = 4
    j: int = 4
    x: int = 7
    y: int = 7
    waves: int = 4
    theta: int = 8

    def __post_init__(self) -> None:
        for name, w in self.widths().items():
            if not isinstance(w, int) or isinstance(w, bool) or not 1 <= w <= 64:
                raise UserError(f"message field {name} must be 1..64 bits wide, not {w!r}")
        if self.theta < 8:
            raise UserError(f"the theta field needs 8 bits for 0..179, not {self.theta}")

    def widths(self) -> dict[str, int]:
        """Field name -> width, most significant first, the class bit last.

        >>> list(MessageFormat().widths().values())
        [7, 4, 4, 7, 7, 4, 8, 1]
        """
        return {"t": self.t, "i": self.i, "j": self.j, "x": self.x, "y": self.y,
                "waves": self.waves, "theta": self.theta, "class": 1}

    @property
    def width(self) -> int:
        """The total width of an encoded message in bits.

        >>> MessageFormat(i=10, j=10).width
        54
        """
        return sum(self.widths().values())

    @property
    def fields(self) -> tuple[tuple[str, int], ...]:
        """(name, width) pairs, most significant first.

        >>> MessageFormat().fields[0]
        ('t', 7)
        """
        return tuple(self.widths().items())

    def slices(self) -> dict[str, slice]:
        """Field name -> the slice of the encoded string that holds it.

        >>> MessageFormat().slices()["i"]
        slice(7, 11, None)
        """
        out, pos = {}, 0
        for name, w in self.widths().items():
            out[name] = slice(pos, pos + w)
            pos += w
        return out

    def field_range(self, name: str) -> tuple[int, int]:
        """The (min, max) value field ``name`` can hold.

        >>> MessageFormat().field_range("t")
        (0, 127)
        """
        w = self.widths().get(name)
        if w is None:
            raise KeyError(name)
        return 0, (1 << w) - 1

    def spec(self) -> str:
        """The format as ``t7,i4,...`` (what :meth:`parse` reads).

        >>> MessageFormat().spec()
        't7,i4,j4,x7,y7,waves4,theta8'
        """
        return ",".join(f"{k}{v}" for k, v in self.widths().items() if k != "class")

    @classmethod
    def parse(cls, text: str) -> MessageFormat:
        """Read ``"t9,i10,j10,..."`` (fields not named keep the report's widths).

        >>> MessageFormat.parse("i10,j10").width
        54
        """
        widths: dict[str, int] = {}
        for part in (p.strip() for p in text.split(",")):
            name = part.rstrip("0123456789")
            digits = part[len(name):]
            if name not in FIELD_NAMES[:-1] or not digits:
                raise UserError(f"message format {text!r}: {part!r} is not a field and a width "
                                f"(fields {', '.join(FIELD_NAMES[:-1])}; e.g. t9,i10,j10)")
            if name in widths:
                raise UserError(f"message format {text!r}: field {name} given twice")
            widths[name] = int(digits)
        return cls(**widths)

    @classmethod
    def fit(cls, n: int, shape, *, horizon: int | None = None,
            metric: str | None = None) -> MessageFormat:
        """The narrowest format for ``n`` sources on ``shape``, never narrower than the
        report's: i, j hold n - 1, x, y the image, t the horizon (default: the largest
        meeting step on the image, of ``metric`` when given, else of the report's four
        metrics, ceil((rows + cols - 2) / 2)), waves n - 2.

        >>> MessageFormat.fit(3, (16, 16)) == MessageFormat()
        True
        >>> MessageFormat.fit(3, (200, 200), metric="hexadecagonal-x4").t
        10
        """
        rows, cols = int(shape[0]), int(shape[1])
        top = horizon if horizon is not None else (rows + cols - 1) // 2  # city-block's worst
        if horizon is None and metric is not None:
            from host.pebble_pond.reference import last_meeting_step

            top = last_meeting_step((rows, cols), metric)
        return cls(t=max(7, _bits(top)), i=max(4, _bits(n - 1)), j=max(4, _bits(n - 1)),
                   x=max(7, _bits(cols - 1)), y=max(7, _bits(rows - 1)),
                   waves=max(4, _bits(max(n - 2, 0))), theta=8)


#: The report's 42-bit format.
REPORT_FORMAT = MessageFormat()
