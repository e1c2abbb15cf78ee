"""Image classes for the 1989 report's next steps (:mod:`host.classifiers.temporal`,
:mod:`host.classifiers.triggering`): point sets whose class lies in the order of arrival,
or in a triggering condition, rather than in any one message.
"""

from __future__ import annotations

import numpy as np

from host.classifiers.point_classes import ImageClasses, _check_count, _shuffle
from host.pebble_pond import meeting_step


def _pair(rng: np.random.Generator, length: int, dx: int, dy: int,
          cell: tuple[int, int]) -> list[tuple[int, int]]:
    x = cell[0] + int(rng.integers(4, 60 - length))
    y = cell[1] + int(rng.integers(4, 60 - length))
    return [(x, y), (x + dx * length, y + dy * length)]


def order_before(n_per_class: int, *, seed: int = 0) -> ImageClasses:
    """A vertical (V) and a horizontal (H) pair and 0 to 2 diagonal pairs: class 1 iff V's
    message arrives before H's.

    The pairs sit in the four 64x64 quarters of a 128x128 image (horizon 6: only the pairs'
    own messages arrive).  V and H have lengths 2 to 10 with different meeting steps; the
    diagonal pairs (45 or 135 degrees, lengths 2 to 5) arrive anywhere among them, so "the
    k-th message" is V, H or a diagonal depending on the image: each order's message alone
    says little, the comparison of the orders of two forms says everything.

    Parameters
    ----------
    n_per_class : int
    seed : int

    Returns
    -------
    ImageClasses

    Examples
    --------
    >>> ob = order_before(3, seed=0)
    >>> len(ob), ob.shape, ob.horizon
    (6, (128, 128), 6)
    """
    n = _check_count(n_per_class)
    rng = np.random.default_rng(seed)
    pts, labels, crit = [], [], []
    cells = [(0, 0), (64, 0), (0, 64), (64, 64)]
    for cls in (1, 0):
        for _ in range(n):
            while True:
                lv, lh = (int(v) for v in rng.integers(2, 11, 2))
                tv, th = int(meeting_step(0, lv)), int(meeting_step(lh, 0))
                if tv != th and (tv < th) == bool(cls):
                    break
            where = rng.permutation(4)
            p = _pair(rng, lv, 0, 1, cells[where[0]]) + _pair(rng, lh, 1, 0, cells[where[1]])
            for k in range(int(rng.integers(0, 3))):
                ld = int(rng.integers(2, 6))
                cell = cells[where[2 + k]]
                if rng.random() < 0.5:
                    p += _pair(rng, ld, 1, 1, cell)
                else:
                    a, b = _pair(rng, ld, 1, 1, cell)
                    p += [(a[0], b[1]), (b[0], a[1])]
            pts.append(p)
            labels.append(cls)
            crit.append("V<H" if cls else "H<V")
    return _shuffle(rng, pts, labels, crit, "order_before", (128, 128), horizon=6)


def lattice_or_random(n_per_class: int, *, seed: int = 0) -> ImageClasses:
    """Class 1: a square lattice (3x3 or 4x4 points, spacing 5 to 8, random offset) in a
    64x64 image; class 0: as many points drawn uniformly (distinct).  (At most 16 points:
    the message fields i and j hold 16 ids.)

    Parameters
    ----------
    n_per_class : int
    seed : int

    Returns
    -------
    ImageClasses

    Examples
    --------
    >>> lr = lattice_or_random(2, seed=0)
    >>> sorted(lr.criteria)
    ['lattice', 'lattice', 'random', 'random']
    """
    n = _check_count(n_per_class)
    rng = np.random.default_rng(seed)
    pts, labels, crit = [], [], []
    for cls in (1, 0):
        for _ in range(n):
            m, d = int(rng.integers(3, 5)), int(rng.integers(5, 9))
            x0 = int(rng.integers(1, 64 - (m - 1) * d))
            y0 = int(rng.integers(1, 64 - (m - 1) * d))
            if cls:
                p = [(x0 + a * d, y0 + b * d) for a in range(m) for b in range(m)]
            else:
                flat = rng.choice(62 * 62, m * m, replace=False)
                p = [(1 + int(v) % 62, 1 + int(v) // 62) for v in flat]
            pts.append(p)
            labels.append(cls)
            crit.append("lattice" if cls else "random")
    return _shuffle(rng, pts, labels, crit, "lattice_or_random", (64, 64))


__all__ = ["lattice_or_random", "order_before"]
