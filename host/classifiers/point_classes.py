"""Classes of point images for the classifier system, and their Pebble_Pond messages.

Each generator returns an :class:`ImageClasses`: point sets (one (n, 2) array of (x, y)
per image), their class labels (1 = in the class), the image shape and, per image, which
criterion made it what it is (``"A"``, ``"B"``, ...), so that experiments can name the
species they expect.  Every generator is deterministic for its ``seed``.

- :func:`triangles`: the 1989 report's triangle classes: a horizontal base and an apex above it,
  nearer the base's right end (class 1, as the 1989 report's class1_1 {(5,5) (9,5) (8,4)}) or its
  mirror image (class 0), translated and resized at random.
- :func:`vertical_horizontal`: the 1989 report's vertically (class 1) against horizontally
  (class 0) oriented three-point sets.
- :func:`a_or_b`: two-point images where class 1 is "A or B": A = the pair is vertical,
  B = it is horizontal; class 0 are slanted pairs, mostly at angles that the one theta
  pattern matching both 0 and 90 also matches, so no single classifier covers A and B
  without covering class 0.
- :func:`conjunction_of_orders`: two pairs far apart, a short one (the first message) and a
  long one (the second), each vertical or horizontal; class 1 needs both messages at once
  (``kind="equal"``: both orientations the same, so that neither message alone tells
  anything about the class; ``kind="and"``: both vertical).

:func:`messages_for_images` runs Pebble_Pond on the images and encodes the messages
(``source="array"`` on the emulated AIS-5000 through ``host.pebble_pond.run``,
``"reference"`` through the brute-force ``host.pebble_pond.reference_messages``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from host.errors import UserError


@dataclass
class ImageClasses:
    """Point images with their classes.

    Attributes
    ----------
    points : list of (n, 2) int arrays of (x, y)
    labels : (N,) int8 array, 1 = in the class
    shape : (rows, cols)
    criteria : list of str, per image, which criterion holds (e.g. "A", "B", "none")
    name : str
    horizon : int or None
        Keep only the messages with t <= horizon (None: all).

    Examples
    --------
    >>> tri = triangles(2, seed=0)
    >>> len(tri.subset([0, 1])), tri.shape
    (2, (64, 64))
    """

    points: list[np.ndarray]
    labels: np.ndarray
    shape: tuple[int, int]
    criteria: list[str]
    name: str
    horizon: int | None = None
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.points)

    def subset(self, index) -> ImageClasses:
        index = np.asarray(index)
        return ImageClasses([self.points[k] for k in index], self.labels[index], self.shape,
                            [self.criteria[k] for k in index], self.name, self.horizon,
                            dict(self.meta))


def _check_count(n_per_class: int) -> int:
    n = int(n_per_class)
    if n < 1:
        raise UserError(f"{n_per_class} images per class: at least 1 is needed (empty class)")
    return n


def _shuffle(rng, pts, labels, crit, name, shape, horizon=None, meta=None) -> ImageClasses:
    order = rng.permutation(len(pts))
    return ImageClasses([np.asarray(pts[k], np.int64) for k in order],
                        np.asarray(labels, np.int8)[order], tuple(shape),
                        [crit[k] for k in order], name, horizon, meta or {})


def triangles(n_per_class: int, *, shape=(64, 64), seed: int = 0, base=(4, 10),
              height=(1, 3)) -> ImageClasses:
    """The 1989 report's triangle classes, translated and resized at random.

    A triangle has a horizontal base of length ``b`` (in ``base``, inclusive) from
    ``(x, y)`` to ``(x + b, y)`` and an apex ``h`` rows above it (``h`` in ``height``).  In
    class 1 the apex is above the right half of the base, ``(x + b - d, y - h)`` with
    ``1 <= d < b / 2``; in class 0 it is the mirror image, ``(x + d, y - h)``.  The 1989 report's
    class1_1 {(5,5) (9,5) (8,4)} is b = 4, h = 1, d = 1.  Only the (b, h, d) whose three
    edges meet at three distinct octagonal steps are drawn, so that "the k-th message" is
    the same edge in every image (short apex edge, long apex edge, base).

    Parameters
    ----------
    n_per_class : int
    shape : (rows, cols)
    seed : int
    base, height : (low, high) inclusive ranges

    Examples
    --------
    >>> tri = triangles(2, seed=0)
    >>> len(tri), sorted(tri.labels.tolist())
    (4, [0, 0, 1, 1])
    """
    n = _check_count(n_per_class)
    rows, cols = int(shape[0]), int(shape[1])
    b_lo, b_hi = int(base[0]), int(base[1])
    h_lo, h_hi = int(height[0]), int(height[1])
    if b_lo < 3 or b_hi < b_lo or h_lo < 1 or h_hi < h_lo:
        raise UserError(f"triangles: base {base} needs 3 <= low <= high and height {height} "
                        "1 <= low <= high")
    if cols <= b_hi + 1 or rows <= h_hi + 1:
        raise UserError(f"triangles: shape {rows}x{cols} is too small for base {b_hi}, "
                        f"height {h_hi}")
    from host.pebble_pond import meeting_step

    shapes = [(b, h, d) for b in range(b_lo, b_hi + 1) for h in range(h_lo, h_hi + 1)
              for d in range(1, (b + 1) // 2)
              if len({int(meeting_step(d, h)), int(meeting_step(b - d, h)),
                      int(meeting_step(b, 0))}) == 3]
    if not shapes:
        raise UserError(f"triangles: no base in {base} and height in {height} gives three "
                        "edges that meet at distinct steps")
    rng = np.random.default_rng(seed)
    pts, labels, crit = [], [], []
    for cls in (1, 0):
        for _ in range(n):
            b, h, d = shapes[int(rng.integers(len(shapes)))]
            x = int(rng.integers(0, cols - b))
            y = int(rng.integers(h, rows))
            apex = (x + b - d, y - h) if cls == 1 else (x + d, y - h)
            pts.append([(x, y), (x + b, y), apex])
            labels.append(cls)
            crit.append("apex-right" if cls == 1 else "apex-left")
    return _shuffle(rng, pts, labels, crit, "triangles", (rows, cols))


def vertical_horizontal(n_per_class: int, *, shape=(64, 64), seed: int = 0,
                        gap=(3, 12)) -> ImageClasses:
    """Three collinear points, vertical (class 1) or horizontal (class 0), as the 1989 report's.

    The gaps between consecutive points are drawn from ``gap`` (inclusive) and the set is
    translated at random.

    Examples
    --------
    >>> vh = vertical_horizontal(3, seed=1)
    >>> all(len(set(p[:, 0])) == 1 for p, c in zip(vh.points, vh.labels) if c == 1)
    True
    """
    n = _check_count(n_per_class)
    rows, cols = int(shape[0]), int(shape[1])
    g_lo, g_hi = int(gap[0]), int(gap[1])
    if g_lo < 1 or g_hi < g_lo or 2 * g_hi >= min(rows, cols):
        raise UserError(f"vertical_horizontal: gap {gap} does not fit shape {rows}x{cols}")
    rng = np.random.default_rng(seed)
    pts, labels, crit = [], [], []
    for cls in (1, 0):
        for _ in range(n):
            g1, g2 = (int(v) for v in rng.integers(g_lo, g_hi + 1, 2))
            span = g1 + g2
            if cls == 1:
                x = int(rng.integers(0, cols))
                y = int(rng.integers(0, rows - span))
                p = [(x, y), (x, y + g1), (x, y + span)]
            else:
                x = int(rng.integers(0, cols - span))
                y = int(rng.integers(0, rows))
                p = [(x, y), (x + g1, y), (x + span, y)]
            pts.append(p)
            labels.append(cls)
            crit.append("vertical" if cls == 1 else "horizontal")
    return _shuffle(rng, pts, labels, crit, "vertical_horizontal", (rows, cols))


def _confusable_offsets() -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """Slanted offsets (dx, dy), |dx|, dy in 1..15, split into those whose theta the one
    theta pattern that matches both 0 and 90 (``0#0##0#0``) also matches, and the rest."""
    from host.pebble_pond import theta_degrees

    both = "0#0##0#0"
    conf: list[tuple[int, int]] = []
    rest: list[tuple[int, int]] = []
    for dx in range(-15, 16):
        for dy in range(1, 16):
            if dx == 0:
                continue
            bits = format(theta_degrees(dx, dy), "08b")
            hit = all(p == "#" or p == b for p, b in zip(both, bits))
            (conf if hit else rest).append((dx, dy))
    return conf, rest


def a_or_b(n_per_class: int, *, shape=(64, 64), seed: int = 0, share_a: float = 0.5,
           confusable: float = 0.75) -> ImageClasses:
    """Two-point images whose class 1 is defined by two independent criteria, A or B.

    - A: the pair is vertical (theta 0); B: the pair is horizontal (theta 90); both 2 to 15
      apart, so t, x and y say nothing;
    - class 0: slanted pairs; a fraction ``confusable`` of them at the angles (8, 10, 16,
      18, 24, 66, 72, 74, 80, 82 degrees) that the one theta pattern matching both 0 and 90,
      ``0#0##0#0``, also matches.

    So one classifier that covers A and B covers most of class 0 too: the class needs two
    species, one per criterion.  A fraction ``share_a`` of the class-1 images are A.

    Examples
    --------
    >>> ab = a_or_b(10, seed=0)
    >>> sorted(set(ab.criteria))
    ['A', 'B', 'none']
    """
    n = _check_count(n_per_class)
    if not 0.0 < share_a < 1.0:
        raise UserError(f"a_or_b: share_a {share_a} must be strictly between 0 and 1")
    if not 0.0 <= confusable <= 1.0:
        raise UserError(f"a_or_b: confusable {confusable} is outside 0..1")
    rows, cols = int(shape[0]), int(shape[1])
    if min(rows, cols) < 24:
        raise UserError(f"a_or_b: shape {rows}x{cols} is too small (24x24 at least)")
    rng = np.random.default_rng(seed)
    n_a = min(n - 1, max(1, round(n * share_a))) if n > 1 else 1
    n_b = max(1, n - n_a)
    conf, rest = _confusable_offsets()
    pts, labels, crit = [], [], []

    def place(dx, dy):
        x0 = int(rng.integers(max(0, -dx), cols - max(0, dx)))
        y0 = int(rng.integers(0, rows - dy))
        return [(x0, y0), (x0 + dx, y0 + dy)]

    for _ in range(n_a):
        pts.append(place(0, int(rng.integers(2, 16))))
        labels.append(1)
        crit.append("A")
    for _ in range(n_b):
        pts.append(place(int(rng.integers(2, 16)), 0))
        labels.append(1)
        crit.append("B")
    for _ in range(n):
        pool = conf if rng.random() < confusable else rest
        dx, dy = pool[int(rng.integers(len(pool)))]
        pts.append(place(dx, dy))
        labels.append(0)
        crit.append("none")
    return _shuffle(rng, pts, labels, crit, "a_or_b", (rows, cols))


def conjunction_of_orders(n_per_class: int, *, kind: str = "equal", shape=None,
                          seed: int = 0, orders: int = 2) -> ImageClasses:
    """Pairs far apart: the class needs the first and the second message together.

    ``orders=2`` (the default) is described here; ``orders=3`` or ``4`` gives a chain of
    three or four messages (:func:`_conjunction_of_more_orders`): class 1 iff an even number
    of the pairs are horizontal, which for two pairs is ``kind="equal"``.  ``shape``
    defaults to 96x96 for two orders and 128x128 for more.

    The short pair (2 or 3 apart, t = 1 or 2) gives the first message, the long pair (8 to
    10 apart, t = 4 or 5) the second; each pair is vertical (theta 0) or horizontal
    (theta 90).  The pairs are placed so far apart that their cross messages come after
    ``horizon = 6`` and are dropped.

    - ``kind="equal"``: class 1 iff both pairs have the same orientation.  Each orientation
      is vertical in half the images of each class, so neither message alone carries any
      information about the class: only the conjunction of the two orders does.
    - ``kind="and"``: class 1 iff both pairs are vertical (class 0: the three other
      combinations equally often).

    Examples
    --------
    >>> cj = conjunction_of_orders(4, seed=0)
    >>> cj.horizon, len(cj)
    (6, 8)
    """
    n = _check_count(n_per_class)
    if kind not in ("equal", "and"):
        raise UserError(f"conjunction_of_orders: kind {kind!r} is not 'equal' or 'and'")
    if isinstance(orders, bool) or not isinstance(orders, int) or not 2 <= orders <= 4:
        raise UserError(f"conjunction_of_orders: orders {orders!r} must be 2, 3 or 4")
    if orders > 2:
        return _conjunction_of_more_orders(n, kind, shape or (128, 128), seed, orders)
    shape = shape or (96, 96)
    rows, cols = int(shape[0]), int(shape[1])
    if min(rows, cols) < 64:
        raise UserError(f"conjunction_of_orders: shape {rows}x{cols} is too small (64x64)")
    rng = np.random.default_rng(seed)
    pts, labels, crit = [], [], []

    def pair(length, vertical, x_range, y_range):
        x = int(rng.integers(*x_range))
        y = int(rng.integers(*y_range))
        return [(x, y), (x, y + length)] if vertical else [(x, y), (x + length, y)]

    combos = {"equal": {1: [(True, True), (False, False)], 0: [(True, False), (False, True)]},
              "and": {1: [(True, True)], 0: [(True, False), (False, True), (False, False)]}}[kind]
    half = cols // 2
    for cls in (1, 0):
        options = combos[cls]
        for k in range(n):
            v1, v2 = options[k % len(options)]
            short = pair(int(rng.integers(2, 4)), v1, (2, half - 20), (2, rows - 14))
            long_ = pair(int(rng.integers(8, 11)), v2, (half + 8, cols - 12), (2, rows - 12))
            # the long pair sits in the right half, the short one at least 20 columns away:
            # every cross pair meets after step 6
            pts.append(short + long_)
            labels.append(cls)
            crit.append(("V" if v1 else "H") + ("V" if v2 else "H"))
    return _shuffle(rng, pts, labels, crit, f"conjunction_of_orders[{kind}]", (rows, cols),
                    horizon=6)


#: Pair lengths of the k-th message (inclusive ranges): pair k meets at t = 2k - 1 or 2k.
_ORDER_LENGTHS = ((2, 3), (6, 7), (10, 11), (14, 15))


def _conjunction_of_more_orders(n: int, kind: str, shape, seed: int,
                                orders: int) -> ImageClasses:
    """Three or four pairs, one per quadrant of the image, pair k of length
    ``_ORDER_LENGTHS[k]`` (so its message arrives k-th, at t = 2k - 1 or 2k), each at least
    10 pixels inside its quadrant (cross messages meet after ``horizon = 2 * orders``).
    ``kind="equal"``: class 1 iff an even number of pairs are horizontal (parity: no
    fewer than all the messages tell anything about the class); ``kind="and"``: class 1
    iff all are vertical."""
    rows, cols = int(shape[0]), int(shape[1])
    if not 128 >= min(rows, cols) >= 96 or max(rows, cols) > 128:
        raise UserError(f"conjunction_of_orders: shape {rows}x{cols} for {orders} orders "
                        "must be 96..128 on each side (x and y are 7-bit fields)")
    rng = np.random.default_rng(seed)
    combos = [tuple(bool(c >> k & 1) for k in range(orders)) for c in range(1 << orders)]
    # True = vertical; horizontals = number of False
    if kind == "equal":
        by_class = {1: [c for c in combos if (orders - sum(c)) % 2 == 0],
                    0: [c for c in combos if (orders - sum(c)) % 2 == 1]}
    else:
        by_class = {1: [c for c in combos if all(c)], 0: [c for c in combos if not all(c)]}
    qr, qc = rows // 2, cols // 2
    pts, labels, crit = [], [], []
    for cls in (1, 0):
        options = by_class[cls]
        for k in range(n):
            orient = options[k % len(options)]
            quads = rng.permutation(4)[:orders]
            p: list[tuple[int, int]] = []
            for o in range(orders):
                lo, hi = _ORDER_LENGTHS[o]
                length = int(rng.integers(lo, hi + 1))
                r0, c0 = (int(quads[o]) // 2) * qr, (int(quads[o]) % 2) * qc
                x = int(rng.integers(c0 + 10, c0 + qc - 10 - (0 if orient[o] else length)))
                y = int(rng.integers(r0 + 10, r0 + qr - 10 - (length if orient[o] else 0)))
                p += [(x, y), (x, y + length)] if orient[o] else [(x, y), (x + length, y)]
            pts.append(p)
            labels.append(cls)
            crit.append("".join("V" if v else "H" for v in orient))
    return _shuffle(rng, pts, labels, crit, f"conjunction_of_orders[{kind},{orders}]",
                    (rows, cols), horizon=2 * orders)


# --- Pebble_Pond messages -----------------------------------------------------------------
SOURCES = ("auto", "array", "reference")


def resolve_source(source: str) -> str:
    """The message source that ``source`` means here: ``"array"`` when
    ``host.pebble_pond.run`` exists and ``source`` is ``"auto"`` or ``"array"``.

    Examples
    --------
    >>> resolve_source("reference")
    'reference'
    """
    if source not in SOURCES:
        raise UserError(f"message source {source!r}: use one of {', '.join(SOURCES)}")
    from host import pebble_pond

    has_array = hasattr(pebble_pond, "run")
    if source == "array" and not has_array:
        raise UserError("message source 'array': host.pebble_pond.run is not available")
    if source == "auto":
        return "array" if has_array else "reference"
    return source


def image_messages(points, shape, class_bit: int, *, source: str = "auto",
                   metric: str = "octagonal", horizon: int | None = None,
                   saturate: bool = False) -> list[str]:
    """The encoded Pebble_Pond messages of one image, in order of arrival.

    Parameters
    ----------
    points : (n, 2) array of (x, y)
    shape : (rows, cols)
    class_bit : int
        The image's class, put in every message's last bit.
    source : {"auto", "array", "reference"}
        ``"array"``: ``host.pebble_pond.run`` on the emulated AIS-5000; ``"reference"``:
        ``host.pebble_pond.reference_messages`` (the NumPy brute force, about 100 times
        faster); ``"auto"`` (default): the array if it exists.
    metric : str
    horizon : int, optional
        Keep only the messages with ``t <= horizon``.
    saturate : bool
        Clamp values that do not fit their fields instead of raising.

    Examples
    --------
    >>> from host.classifier import describe
    >>> describe(image_messages([(5, 5), (9, 5), (8, 4)], (16, 16), 1, source="reference")[0])
    '0000001|0000|0010|0001000|0000100|0000|00101101|1'
    """
    from host import pebble_pond

    if class_bit not in (0, 1):
        raise UserError(f"class bit {class_bit} is not 0 or 1")
    src = resolve_source(source)
    if src == "array":
        result = pebble_pond.run(points, shape, metric=metric, horizon=horizon)
        msgs = list(result.messages)
        if horizon is not None:
            msgs = [m for m in msgs if m.t <= horizon]
    else:
        msgs = pebble_pond.reference_messages(points, shape, metric=metric, horizon=horizon)
    return [pebble_pond.encode(m, class_bit, saturate=saturate) for m in msgs]


def messages_for_images(classes: ImageClasses, *, source: str = "auto",
                        metric: str = "octagonal", progress=None) -> list[list[str]]:
    """The encoded messages of every image (a list per image, in arrival order).

    Parameters
    ----------
    classes : ImageClasses
    source : {"reference", "array", "auto"}
        See :func:`image_messages`.  On the array every image is run by one call of
        :func:`host.pebble_pond.run_many`: the images packed side by side across the PEs,
        as many per machine run as fit (the messages are those of one run per image); a
        fine-lattice metric runs one image at a time.
    metric : str
    progress : callable(done, total), optional
        Called after every image (reference) or every packed machine run (array).

    Returns
    -------
    list of list of str

    Raises
    ------
    UserError
        For no images, or what :func:`image_messages` / ``run_many`` refuse.

    Examples
    --------
    >>> msgs = messages_for_images(vertical_horizontal(1, seed=0), source="reference")
    >>> [len(m[0]) for m in msgs]
    [42, 42]
    >>> messages_for_images(vertical_horizontal(1, seed=0), source="array") == msgs
    True
    """
    if len(classes) == 0:
        raise UserError("no images")
    if resolve_source(source) == "array":
        from host import pebble_pond
        from host.pebble_pond.schedules import FINE_METRICS

        if metric in FINE_METRICS:  # a finer lattice: not packed, one run an image
            results = []
            for k, p in enumerate(classes.points):
                results.append(pebble_pond.run(p, classes.shape, metric=metric,
                                               horizon=classes.horizon))
                if progress is not None:
                    progress(k + 1, len(classes))
        else:
            results = pebble_pond.run_many(classes.points, classes.shape, metric=metric,
                                           horizon=classes.horizon, progress=progress)
        h = classes.horizon
        return [[pebble_pond.encode(m, int(c)) for m in r.messages if h is None or m.t <= h]
                for r, c in zip(results, classes.labels)]
    out = []
    for k, (p, c) in enumerate(zip(classes.points, classes.labels)):
        out.append(image_messages(p, classes.shape, int(c), source=source, metric=metric,
                                  horizon=classes.horizon))
        if progress is not None:
            progress(k + 1, len(classes))
    return out


def messages_of_order(image_messages_list: list[list[str]],
                      order: int) -> tuple[list[str], list[int]]:
    """The ``order``-th message (1-based) of every image that has one, and those images'
    indices.

    Examples
    --------
    >>> messages_of_order([["a", "b"], ["c"]], 2)
    (['b'], [0])
    """
    if order < 1:
        raise UserError(f"message order {order} must be at least 1")
    msgs, idx = [], []
    for k, m in enumerate(image_messages_list):
        if len(m) >= order:
            msgs.append(m[order - 1])
            idx.append(k)
    return msgs, idx


def separating_fields(image_messages_list: list[list[str]], order: int) -> list[str]:
    """The fields whose values never coincide between the two classes at this order.

    A field truly separates the classes when the sets of its values in class-1 and class-0
    messages of that order are disjoint (measure it on a large sample).

    Examples
    --------
    >>> imgs = messages_for_images(vertical_horizontal(20, seed=0), source="reference")
    >>> "theta" in separating_fields(imgs, 1)
    True
    """
    from host.classifiers.ga import FIELDS, field_slices

    msgs, _ = messages_of_order(image_messages_list, order)
    if not msgs:
        raise UserError(f"no image has a message of order {order}")
    slices = field_slices()
    out = []
    for name, _ in FIELDS[:-1]:
        s = slices[name]
        v1 = {m[s] for m in msgs if m[-1] == "1"}
        v0 = {m[s] for m in msgs if m[-1] == "0"}
        if v1 and v0 and not (v1 & v0):
            out.append(name)
    return out
