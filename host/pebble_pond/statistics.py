"""Products of the 1989 report read off the messages: the co-variance histogram in (r,
theta), collinear sets, and the triggers (meeting spikes and lattice regularity)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from host.errors import UserError
from host.pebble_pond.formats import REPORT_FORMAT, MessageFormat
from host.pebble_pond.products import gabriel_graph, meeting_histogram


def covariance_histogram(messages, *, theta_bins: int = 12,
                         horizon: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The pairwise co-variance histogram in (r, theta), and its 1-D marginal in r.

    Every message (a pair of sources) adds one to bin ``[t, theta * theta_bins // 180]``:
    the meeting step t is half the pair's distance in the wave metric (r), theta its
    direction from the vertical axis.  Summed over theta it is
    :func:`host.pebble_pond.meeting_histogram`.

    Parameters
    ----------
    messages : iterable of Message
    theta_bins : int
        Bins over 0..180 degrees (default 12, 15 degrees each); 1..180.
    horizon : int, optional
        The last step (default: the last message's).

    Returns
    -------
    h2 : (T + 1, theta_bins) int64 array, row t the pairs meeting at step t
    h1 : (T + 1,) int64 array, ``h2.sum(axis=1)``

    Raises
    ------
    UserError
        For theta_bins outside 1..180.

    Examples
    --------
    >>> from host.pebble_pond import reference_messages
    >>> h2, h1 = covariance_histogram(reference_messages([(0, 0), (4, 0), (0, 4)], (5, 5)),
    ...                               theta_bins=4)
    >>> h2[2].tolist(), h1.tolist()
    ([1, 0, 1, 0], [0, 0, 2, 1])
    """
    if not 1 <= theta_bins <= 180:
        raise UserError(f"theta_bins must be 1..180, not {theta_bins}")
    h1 = meeting_histogram(messages, horizon)
    h2 = np.zeros((len(h1), theta_bins), dtype=np.int64)
    for m in messages:
        if m.t < len(h1):
            h2[m.t, m.theta * theta_bins // 180] += 1
    return h2, h1


def _angle_gap(a: int, b: int) -> int:
    d = abs(a - b) % 180
    return min(d, 180 - d)


def collinear_sets(messages, *, k: int = 1, t_slack: int = 1,
                   angle: int = 10) -> list[tuple[int, ...]]:
    """Near collinear sets of sources, read off the messages' t and theta fields.

    A triple (a, b, c) with middle b is *collinear* when
    (1) (a, b) and (b, c) are edges of GG(k) (consecutive sources along a line see each
    other), (2) the waves of a and c meet no more than ``t_slack`` steps before the sum of
    the two halves: ``t(a, b) + t(b, c) - t(a, c) <= t_slack`` (in a wave metric the
    detour through b costs nothing only when b lies between a and c), and (3) the two
    halves point the same way: their theta fields differ by at most ``angle`` degrees
    (modulo 180).  Triples sharing two sources are merged: a set is a connected group of
    collinear triples, listed as its sorted sources.

    Parameters
    ----------
    messages : iterable of Message
        Every pair's message is needed for condition (2) (no horizon shorter than the
        pairs' meetings).
    k, t_slack, angle : int
        See above (defaults 1, 1, 10).

    Returns
    -------
    list of tuple of int, sorted, each of 3 or more sources.

    Examples
    --------
    >>> from host.pebble_pond import reference_messages
    >>> collinear_sets(reference_messages([(0, 0), (5, 1), (10, 2), (3, 9)], (12, 12)))
    [(0, 1, 2)]
    """
    msgs = list(messages)
    t = {(m.i, m.j): m.t for m in msgs}
    th = {(m.i, m.j): m.theta for m in msgs}
    edges = gabriel_graph(msgs, k)
    nbrs: dict[int, set[int]] = {}
    for a, b in edges:
        nbrs.setdefault(a, set()).add(b)
        nbrs.setdefault(b, set()).add(a)
    triples = []
    for b, ns in nbrs.items():
        ordered = sorted(ns)
        for p, a in enumerate(ordered):
            for c in ordered[p + 1:]:
                ab, bc, ac = _key(a, b), _key(b, c), _key(a, c)
                if ac not in t:
                    continue
                if t[ab] + t[bc] - t[ac] <= t_slack and _angle_gap(th[ab], th[bc]) <= angle:
                    triples.append((a, b, c))
    return _merge_triples(triples)


def _key(a: int, b: int) -> tuple[int, int]:
    return (a, b) if a < b else (b, a)


def _merge_triples(triples) -> list[tuple[int, ...]]:
    parent = list(range(len(triples)))

    def find(q: int) -> int:
        while parent[q] != q:
            parent[q] = parent[parent[q]]
            q = parent[q]
        return q

    by_pair: dict[tuple[int, int], int] = {}
    for q, (a, b, c) in enumerate(triples):
        for pair in (_key(a, b), _key(b, c), _key(a, c)):
            if pair in by_pair:
                parent[find(q)] = find(by_pair[pair])
            else:
                by_pair[pair] = q
    groups: dict[int, set[int]] = {}
    for q, tr in enumerate(triples):
        groups.setdefault(find(q), set()).update(tr)
    return sorted(tuple(sorted(g)) for g in groups.values())


@dataclass(frozen=True)
class Trigger:
    """An a priori triggering condition read off the meeting histogram.

    The string form (:meth:`__str__`) is one line a classifier system reads:
    ``trigger meetings t=T count=C threshold=H`` or
    ``trigger lattice period=P steps=S1,S2,... threshold=H``.

    Attributes
    ----------
    kind : str
        ``"meetings"``: ``count`` pairs meet at step ``t``, at or above ``threshold``;
        ``"lattice"``: the spikes repeat at the multiples ``steps`` of ``period``.
    t, count, threshold, period : int
        The step, the number of pairs, the threshold and the lattice period.
    steps : tuple of int
        The multiples of ``period`` at which the spikes repeat (``lattice``).
    """

    kind: str
    threshold: int
    t: int = 0
    count: int = 0
    period: int = 0
    steps: tuple[int, ...] = ()

    def __str__(self) -> str:
        if self.kind == "meetings":
            return f"trigger meetings t={self.t} count={self.count} threshold={self.threshold}"
        return (f"trigger lattice period={self.period} "
                f"steps={','.join(map(str, self.steps))} threshold={self.threshold}")

    def condition(self, fmt: MessageFormat = REPORT_FORMAT) -> str:
        """The classifier condition (0, 1, ``#`` per bit of ``fmt``) that matches the
        messages this trigger is about: t = the spike's step (for a lattice, the period's
        step), every other field ``#``.

        >>> Trigger("meetings", 5, t=3, count=9).condition()[:8]
        '0000011#'
        """
        sl = fmt.slices()["t"]
        width = sl.stop - sl.start
        value = self.t if self.kind == "meetings" else self.period
        value = min(value, (1 << width) - 1)
        return "#" * sl.start + format(value, f"0{width}b") + "#" * (fmt.width - sl.stop)


def default_threshold(h: np.ndarray) -> int:
    """The default spike threshold: the mean meeting count of steps 1..T, rounded up, and
    at least 2.

    >>> default_threshold(np.array([0, 1, 1, 1, 9]))
    3
    """
    v = np.asarray(h[1:], dtype=float)
    if len(v) == 0:
        return 2
    return max(2, int(np.ceil(v.mean())))


def spikes(h: np.ndarray, threshold: int) -> list[int]:
    """The spike steps of a meeting histogram: t >= 1 with ``h[t] >= threshold``,
    ``h[t] >= h[t - 1]`` and ``h[t] > h[t + 1]`` (a local maximum; h is 0 past its end).

    >>> spikes(np.array([0, 5, 1, 4, 4, 0]), 3)
    [1, 4]
    """
    h = np.asarray(h, dtype=np.int64)
    ext = np.concatenate([h, [0]])
    return [t for t in range(1, len(h))
            if h[t] >= threshold and h[t] >= h[t - 1] and h[t] > ext[t + 1]]


def triggers(messages, *, threshold: int | None = None, tolerance: int = 1,
             repeats: int = 3) -> list[Trigger]:
    """Triggers from the meeting histogram: spikes, and a lattice period if they repeat.

    A *spike* (:func:`spikes`) is a step whose meeting count is a local maximum at least
    ``threshold`` (default :func:`default_threshold`, the mean count): a ``meetings``
    trigger each.  A *lattice* trigger takes the first spike p as the period and holds
    when each of 2p, ..., ``repeats`` p has a spike within ``tolerance`` steps, each
    after the previous (a rounded half distance: m ceil(d / 2) and ceil(m d / 2) differ
    by at most one for m <= 3): a regular lattice of
    spacing d makes spikes at the multiples of the meeting step of d (the 1989 report's
    texture evidence: "large numbers of meeting waves occurring over multiple time
    intervals based on the interval between neighboring lattice points").

    Parameters
    ----------
    messages : iterable of Message
    threshold, tolerance, repeats : int
        See above (defaults: the mean count, 1, 3).

    Returns
    -------
    list of Trigger: the spikes by t, then at most one lattice trigger.

    Raises
    ------
    UserError
        For tolerance < 0 or repeats < 2.

    Examples
    --------
    >>> from host.pebble_pond import reference_messages
    >>> grid = [(x, y) for x in range(2, 40, 6) for y in range(2, 40, 6)]
    >>> [str(g) for g in triggers(reference_messages(grid, (40, 40)))][-1]
    'trigger lattice period=3 steps=3,6,9 threshold=49'
    """
    if tolerance < 0 or repeats < 2:
        raise UserError(f"triggers need tolerance >= 0 and repeats >= 2, not {tolerance}, "
                        f"{repeats}")
    h = meeting_histogram(list(messages))
    th = default_threshold(h) if threshold is None else int(threshold)
    found = spikes(h, th)
    out = [Trigger("meetings", th, t=t, count=int(h[t])) for t in found]
    if found:
        p = found[0]
        hits = [p]
        for m in range(2, repeats + 1):
            near = [s for s in found if abs(s - m * p) <= tolerance and s > hits[-1]]
            if not near:
                break
            hits.append(min(near, key=lambda s: (abs(s - m * p), s)))
        if len(hits) == repeats:
            out.append(Trigger("lattice", th, period=p, steps=tuple(hits)))
    return out
