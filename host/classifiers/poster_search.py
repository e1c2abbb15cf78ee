"""A joint screen of the chain system's posters: one pass-through position per message.

The chain system (:mod:`host.classifiers.chains`) posts one bit of every message but the
last into its tag; its deciders read the tag and the last message.  When the class is the
parity of one bit of each message (the conjunction of three or four orders), no single
poster tells anything by itself: only the right poster at *every* step does, so trying the
steps' posters one at a time finds a chain only by luck (2 of 3 runs at three orders, 0 of
3 at four).  This screen scores every combination of one varying position per message
(the posting steps' and the last message's) by how pure the class is among the training
images whose bits at those positions agree: the share of images in the majority class of
their cell, the best any decider reading only those bits could do.  A combination that
carries the class scores 1; one that misses a step's bit scores about what chance gives
a few cells.  The chain system then tries the posting steps' positions of the best
combinations in order, each with its usual patience.

The screen is exhaustive and exponential in the number of messages (the product of the
varying positions: about 26^4 = 0.5 M combinations for four orders, a second or two);
:func:`screen` refuses more than ``limit`` combinations and the chain system then falls
back to trying one step at a time.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from host.errors import UserError


def count_combinations(positions: Sequence[Sequence[int]]) -> int:
    """How many combinations the screen would score.

    Parameters
    ----------
    positions : sequence of sequences of int
        The candidate positions of every message.

    Returns
    -------
    int

    Examples
    --------
    >>> count_combinations([[1, 2, 3], [4, 5]])
    6
    """
    return int(np.prod([len(p) for p in positions], dtype=np.float64))


def screen(bits: Sequence[np.ndarray], labels: np.ndarray,
           positions: Sequence[Sequence[int]], *, keep: int = 64,
           limit: int = 2_000_000) -> list[tuple[tuple[int, ...], float]]:
    """The best combinations of one position per message, by class purity.

    Parameters
    ----------
    bits : sequence of (images, 41) int arrays
        Message k's condition bits of every image.
    labels : (images,) array of 0/1
    positions : sequence of sequences of int
        The candidate positions of every message (the same length as ``bits``).
    keep : int
        How many combinations to return (distinct in all but the last position).
    limit : int
        The most combinations the screen scores.

    Returns
    -------
    list of (positions, purity)
        Best first; purity in [0.5, 1] is the share of images in their cell's majority
        class.  Ties keep the order of ``positions`` (shuffle them for random ties).

    Raises
    ------
    UserError
        When there are more than ``limit`` combinations, or no message.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> b = [rng.integers(0, 2, (64, 41)) for _ in range(3)]
    >>> y = b[0][:, 5] ^ b[1][:, 7] ^ b[2][:, 9]
    >>> best = screen(b, y, [range(41)] * 3, keep=1)[0]
    >>> best[0], best[1]
    ((5, 7, 9), 1.0)
    """
    n = len(bits)
    if n == 0:
        raise UserError("the poster screen needs at least one message")
    total = count_combinations(positions)
    if total > limit:
        raise UserError(f"the poster screen would score {total} combinations "
                        f"(limit {limit})")
    y = np.asarray(labels, np.int64)
    N = y.size
    cols = [np.asarray(b, np.int64)[:, list(p)] for b, p in zip(bits, positions)]
    pos = [list(p) for p in positions]
    head, tail = (cols[:-2], cols[-2:]) if n >= 2 else ([], [np.zeros((N, 1), np.int64),
                                                             cols[0]])
    head_pos = pos[:-2] if n >= 2 else []
    Va, Vb = tail[0].shape[1], tail[1].shape[1]
    # cell of each image for every (a, b) of the last two messages: (N, Va, Vb)
    ab = tail[0][:, :, None] * 2 + tail[1][:, None, :]
    cells = 1 << n
    offset = (np.arange(Va * Vb).reshape(Va, Vb) * cells * 2)[None]
    found: list[tuple[float, tuple[int, ...]]] = []
    for combo in itertools.product(*[range(len(p)) for p in head_pos]):
        key = np.zeros(N, np.int64)
        for k, c in enumerate(combo):
            key = key * 2 + head[k][:, c]
        idx = ((key[:, None, None] * 4 + ab) * 2 + y[:, None, None]) + offset
        counts = np.bincount(idx.ravel(), minlength=Va * Vb * cells * 2)
        counts = counts.reshape(Va, Vb, cells, 2)
        purity = counts.max(axis=3).sum(axis=2) / N            # (Va, Vb)
        best_b = purity.argmax(axis=1)                          # one per a: dedupe the last
        for a in range(Va):
            head_sel = tuple(head_pos[k][c] for k, c in enumerate(combo))
            if n >= 2:
                full = (*head_sel, pos[-2][a], pos[-1][int(best_b[a])])
            else:
                full = (pos[-1][int(best_b[a])],)
            found.append((float(purity[a, best_b[a]]), full))
        if len(found) > 8 * keep:
            found.sort(key=lambda f: -f[0])
            del found[keep:]
    return _best_distinct(found, keep)


def _best_distinct(found: list[tuple[float, tuple[int, ...]]],
                   keep: int) -> list[tuple[tuple[int, ...], float]]:
    """The ``keep`` best (purity, positions), distinct in all but the last position, best
    first (a stable sort: ties keep their order)."""
    found.sort(key=lambda f: -f[0])
    seen: set[tuple[int, ...]] = set()
    out = []
    for p, full in found:
        if full[:-1] not in seen:
            seen.add(full[:-1])
            out.append((full, p))
        if len(out) == keep:
            break
    return out


__all__ = ["count_combinations", "screen"]
