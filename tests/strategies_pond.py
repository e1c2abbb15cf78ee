"""Hypothesis strategies for the Pebble_Pond products and message formats."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from host.pebble_pond import Message
from host.pebble_pond.formats import MessageFormat


@st.composite
def message_formats(draw):
    """A MessageFormat with random widths (theta at least 8)."""
    w = {name: draw(st.integers(1, 20)) for name in ("t", "i", "j", "x", "y", "waves")}
    return MessageFormat(theta=draw(st.integers(8, 12)), **w)


@st.composite
def messages_for(draw, fmt: MessageFormat):
    """A Message whose fields fit ``fmt``."""
    values = {name: draw(st.integers(0, min(fmt.field_range(name)[1], 179)
                                     if name == "theta" else fmt.field_range(name)[1]))
              for name in ("t", "i", "j", "x", "y", "waves", "theta")}
    return Message(**values)


@st.composite
def lattices(draw, max_size: int = 48):
    """(points, shape, spacing): a square lattice of spacing d >= 4 with a random offset,
    at least 4 x 4 points, in a shape that holds it."""
    d = draw(st.integers(4, 9))
    nx, ny = draw(st.integers(4, 6)), draw(st.integers(4, 6))
    ox, oy = draw(st.integers(0, d - 1)), draw(st.integers(0, d - 1))
    xs = ox + d * np.arange(nx)
    ys = oy + d * np.arange(ny)
    pts = np.array([(x, y) for x in xs for y in ys], dtype=np.int64)
    shape = (int(ys[-1]) + 1 + draw(st.integers(0, 3)), int(xs[-1]) + 1 + draw(st.integers(0, 3)))
    return pts, shape, d
