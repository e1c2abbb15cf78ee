"""Hypothesis strategies for morphology that reach where the bugs live: the first and last
columns of the image and of the machine, widths around the machine's, one-row and
one-column images, sparse images, off-centre, one-sided, hollow and random footprints, and
every named footprint the parser accepts.

Usable without pytest (``host.verify`` draws from the same shapes with NumPy)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from host.morphology.footprints import MAX_SIZE

MACHINES = (8, 16, 24, 32, 64)


@st.composite
def widths_for(draw, pes: int) -> int:
    """A width near the machine's: 1, pes-1, pes, pes+1, 2 pes + 1, or anything up to it."""
    w = draw(st.sampled_from([1, 2, pes - 1, pes, pes + 1, 2 * pes + 1, None]))
    return draw(st.integers(1, 2 * pes + 1)) if w is None else max(1, w)


@st.composite
def edge_images(draw, rows: int, cols: int) -> np.ndarray:
    """Sparse images, single pixels on a border or a corner, dense images, all-ones."""
    kind = draw(st.sampled_from(["pixel", "border", "sparse", "dense", "ones", "zeros"]))
    img = np.zeros((rows, cols), bool)
    if kind == "pixel":
        y = draw(st.sampled_from([0, rows - 1, rows // 2]))
        x = draw(st.sampled_from([0, cols - 1, cols // 2, min(cols - 1, 1)]))
        img[y, x] = True
    elif kind == "border":
        side = draw(st.sampled_from(["top", "bottom", "left", "right"]))
        idx = {"top": (0, slice(None)), "bottom": (rows - 1, slice(None)),
               "left": (slice(None), 0), "right": (slice(None), cols - 1)}[side]
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        img[idx] = rng.random(img[idx].shape) < 0.5
    elif kind in ("sparse", "dense"):
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        img = rng.random((rows, cols)) < (0.08 if kind == "sparse" else 0.85)
    elif kind == "ones":
        img[:] = True
    return img


@st.composite
def machine_and_edge_image(draw, max_rows: int = 9, machines=MACHINES):
    """(pes, image): widths around the machine's (so some run in strips), 1-row and
    1-column images among them."""
    pes = draw(st.sampled_from(machines))
    rows = draw(st.sampled_from([1, 2, 3, max_rows]))
    cols = draw(widths_for(pes))
    return pes, draw(edge_images(rows, cols))


@st.composite
def hard_footprints(draw, max_size: int = 15, odd: bool = True) -> np.ndarray:
    """Off-centre, one-sided, hollow, sparse-in-a-row and random footprints."""
    def side():
        v = draw(st.integers(1, max_size))
        return v | 1 if odd else v

    h, w = side(), side()
    kind = draw(st.sampled_from(["one_sided_row", "off_centre_row", "hollow", "comb",
                                 "random", "pixel", "column"]))
    fp = np.zeros((h, w), bool)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "one_sided_row":
        half = draw(st.sampled_from(["left", "right"]))
        fp[h // 2, : w // 2 + 1] = half == "left"
        fp[h // 2, w // 2:] = half == "right"
    elif kind == "off_centre_row":
        a = draw(st.integers(0, w - 1))
        b = draw(st.integers(a, w - 1))
        fp[draw(st.integers(0, h - 1)), a:b + 1] = True
    elif kind == "hollow":
        fp[0, :] = fp[-1, :] = fp[:, 0] = fp[:, -1] = True
    elif kind == "comb":
        fp[h // 2, ::2] = True
    elif kind == "column":
        fp[:, draw(st.integers(0, w - 1))] = True
    elif kind == "pixel":
        fp[draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))] = True
    else:
        fp = rng.random((h, w)) < draw(st.sampled_from([0.2, 0.5, 0.9]))
    if not fp.any():
        fp[h // 2, 0] = True
    return fp


def named_specs(max_size: int = 15):
    """Every named footprint at every size the parser accepts up to ``max_size``, lines at
    every integer angle."""
    odd = st.integers(0, max_size // 2).map(lambda k: 2 * k + 1)
    radius = st.integers(0, max_size // 2)
    return st.one_of(
        odd.map(lambda k: f"square:{k}"),
        st.tuples(odd, odd).map(lambda t: f"rectangle:{t[0]},{t[1]}"),
        radius.map(lambda r: f"diamond:{r}"),
        odd.map(lambda k: f"cross:{k}"),
        st.tuples(st.integers(0, max_size // 4), st.integers(0, max_size // 4))
        .filter(lambda t: sum(t) > 0 and 2 * t[0] + 1 + 2 * t[1] <= max_size)
        .map(lambda t: f"octagon:{t[0]},{t[1]}"),
        radius.map(lambda r: f"disk:{r}"),
        st.tuples(odd, st.integers(-360, 360)).map(lambda t: f"line:{t[0]},{t[1]}"),
    )


def footprints_hard(max_size: int = 15):
    """A hard array footprint or a named spec."""
    return st.one_of(hard_footprints(max_size), named_specs(max_size))


def origins_for(shape) -> st.SearchStrategy:
    """A valid SciPy origin for a structure of ``shape``."""
    return st.tuples(*[st.integers(-(n // 2), (n - 1) // 2) for n in shape])


assert MAX_SIZE >= 15


@st.composite
def grey_images(draw, max_rows: int = 6, machines=(8, 16)):
    """(pes, image): uint8, int16 or float images with widths around the machine's, few or
    many distinct values, single bright or dark pixels on a border."""
    pes = draw(st.sampled_from(machines))
    rows = draw(st.sampled_from([1, 2, max_rows]))
    cols = draw(widths_for(pes))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["random", "few", "pixel"]))
    if kind == "pixel":
        img = np.full((rows, cols), 100, np.int64)
        img[draw(st.sampled_from([0, rows - 1])), draw(st.sampled_from([0, cols - 1]))] = \
            draw(st.sampled_from([0, 255]))
    elif kind == "few":
        img = rng.integers(0, 3, (rows, cols)) * 100
    else:
        img = rng.integers(0, 256, (rows, cols))
    dtype = draw(st.sampled_from([np.uint8, np.int16, np.float64]))
    return pes, img.astype(dtype)


def scipy_structures(max_size: int = 5) -> st.SearchStrategy:
    """Structures with any sides (even ones too), off-centre and one-sided."""
    return hard_footprints(max_size, odd=False)
