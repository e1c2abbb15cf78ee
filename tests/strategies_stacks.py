"""Hypothesis strategies for stacks of images packed across the PEs (tests/test_stacks.py).

The stacks reach the borders: images with a single pixel on an edge or a corner, one-row
and one-column images, stacks of one image, and widths whose packed total is around the
machine's PEs; footprints include off-centre and one-sided ones.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

MAX_N = 4
MAX_ROWS = 6
MAX_COLS = 12

#: where a single-pixel image has its pixel: every edge and corner
EDGES = ("top", "bottom", "left", "right", "top-left", "top-right", "bottom-left",
         "bottom-right")


def _edge_pixel(shape: tuple[int, int], where: str, along: int) -> np.ndarray:
    h, w = shape
    img = np.zeros(shape, bool)
    y = {"top": 0, "bottom": h - 1}.get(where.split("-")[0], along % h)
    x = {"left": 0, "right": w - 1}.get(where.split("-")[-1], along % w)
    img[y, x] = True
    return img


@st.composite
def binary_image(draw, shape: tuple[int, int] | None = None, max_rows: int = MAX_ROWS,
                 max_cols: int = MAX_COLS) -> np.ndarray:
    """A bool image: random, single pixel at an edge (or its complement), full or empty."""
    if shape is None:
        rows = draw(st.one_of(st.just(1), st.integers(1, max_rows)))
        shape = (rows, draw(st.integers(1, max_cols)))
    kind = draw(st.sampled_from(["random", "edge", "edge-hole", "full", "empty"]))
    if kind in ("edge", "edge-hole"):
        img = _edge_pixel(shape, draw(st.sampled_from(EDGES)), draw(st.integers(0, 99)))
        return ~img if kind == "edge-hole" else img
    if kind in ("full", "empty"):
        return np.full(shape, kind == "full")
    density = draw(st.sampled_from([0.2, 0.5, 0.8]))
    return np.random.default_rng(draw(st.integers(0, 2**32 - 1))).random(shape) < density


@st.composite
def binary_stacks(draw, max_n: int = MAX_N, max_rows: int = MAX_ROWS,
                  max_cols: int = MAX_COLS, same_shape: bool = False):
    """A stack: a list of bool images of any shapes, or a 3-D array (``same_shape``)."""
    n = draw(st.integers(1, max_n))
    if same_shape or draw(st.booleans()):
        shape = (draw(st.integers(1, max_rows)), draw(st.integers(1, max_cols)))
        return np.stack([draw(binary_image(shape)) for _ in range(n)])
    return [draw(binary_image(max_rows=max_rows, max_cols=max_cols)) for _ in range(n)]


@st.composite
def grey_stacks(draw, max_n: int = MAX_N, same_shape: bool = False):
    """A stack of uint8 images (few or many distinct values)."""
    binary = draw(binary_stacks(max_n=max_n, same_shape=same_shape))
    seed = draw(st.integers(0, 2**32 - 1))
    top = draw(st.sampled_from([2, 16, 256]))
    rng = np.random.default_rng(seed)
    imgs = [rng.integers(0, top, a.shape).astype(np.uint8) for a in binary]
    return np.stack(imgs) if isinstance(binary, np.ndarray) else imgs


@st.composite
def odd_footprints(draw, max_side: int = 5) -> np.ndarray:
    """A centred odd footprint: random, one-sided (only left / right / top / bottom of the
    centre), or a lone off-centre pixel."""
    h, w = (draw(st.sampled_from([s for s in (1, 3, 5) if s <= max_side])) for _ in range(2))
    kind = draw(st.sampled_from(["random", "one-sided", "lone"]))
    fp = np.zeros((h, w), bool)
    if kind == "lone":
        fp[draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))] = True
        return fp
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    fp = rng.random((h, w)) < 0.6
    if kind == "one-sided":
        side = draw(st.sampled_from(["left", "right", "top", "bottom"]))
        keep = {"left": np.s_[:, :w // 2 + 1], "right": np.s_[:, w // 2:],
                "top": np.s_[:h // 2 + 1, :], "bottom": np.s_[h // 2:, :]}[side]
        part = np.zeros_like(fp)
        part[keep] = fp[keep]
        fp = part
    if not fp.any():
        fp[h // 2, w - 1] = True
    return fp


@st.composite
def structures(draw, max_side: int = 4) -> tuple[np.ndarray, tuple[int, int]]:
    """SciPy's structure (any sides, even ones too) and a valid origin (off-centre)."""
    h, w = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    s = rng.random((h, w)) < 0.6
    if not s.any():
        s[draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))] = True
    origin = (draw(st.integers(-(h // 2), (h - 1) // 2)),
              draw(st.integers(-(w // 2), (w - 1) // 2)))
    return s, origin


@st.composite
def widths_around(draw, pes: int, gap: int, max_n: int = 4) -> list[int]:
    """2 to max_n image widths whose packed total (widths plus guards) is pes - 1, pes or
    pes + 1."""
    fits = [k for k in range(2, max_n + 1) if pes - 1 - gap * (k - 1) >= k]
    n = draw(st.sampled_from(fits))
    total = pes + draw(st.sampled_from([-1, 0, 1])) - gap * (n - 1)
    cuts = sorted(draw(st.lists(st.integers(1, total - 1), min_size=n - 1, max_size=n - 1,
                                unique=True)))
    return [b - a for a, b in zip([0, *cuts], [*cuts, total])]
