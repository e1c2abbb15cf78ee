"""The 1989 report's worked Pebble_Pond examples, as point sets under our conventions.

The 1989 report prints messages, not always the points.  What is reproduced (tested in
``tests/test_pebble_reference.py``):

- ``VERTICAL`` and ``HORIZONTAL``: every printed x, y, theta and #-wave, and the t of the
  pairs 0-1 and 0-2.  The printed t of pair 1-2 (5, resp. 4) cannot be reproduced by any
  three collinear points under any of the four schedules, since then t(0,2) <= t(0,1) +
  t(1,2) while the 1989 report prints 9 > 3 + 5 and 9 > 4 + 4.  Ours are 6 and 5.
- ``CLASS1`` and ``CLASS0`` (the triangle classes): theta and #-wave of the messages in
  arrival order, exactly as printed.  class1_1 is the printed {(5,5) (9,5) (8,4)}; the
  printed class1_2 {(8,8) (12,8) (9,7)} and class1_3 {(4,6) (8,6) (5,5)} are class-0 shapes
  (their theta sequence is 135, 72, 90), so their translates of class1_1 are used, which
  reproduce the printed midpoint of pair 1-2; class 0's points are not printed, and the
  mirror images x -> 14 - x of class 1 are used.  The 1989 report's t (0, 1, 2, counted from 0)
  and its i, j labels in the triangle tables are not line-scan ids and are not targets.
"""

from __future__ import annotations

from host.pebble_pond.encoding import encode
from host.pebble_pond.reference import reference_messages

#: The 1989 report's vertical three-point set (in-class = 1) and horizontal one (in-class = 0).
VERTICAL = ((14, 1), (14, 7), (14, 19))
HORIZONTAL = ((0, 9), (8, 9), (18, 9))
#: The shape the 1989 report's small examples fit in.
SHAPE = (32, 32)

#: The triangle classes: three images each, (x, y) points.
CLASS1 = (((5, 5), (9, 5), (8, 4)), ((8, 8), (12, 8), (11, 7)), ((4, 6), (8, 6), (7, 5)))
CLASS0 = tuple(tuple((14 - x, y) for x, y in image) for image in CLASS1)
#: The points exactly as the 1989 report prints class1_2 and class1_3 (class-0 shapes).
CLASS1_AS_PRINTED = (((5, 5), (9, 5), (8, 4)), ((8, 8), (12, 8), (9, 7)),
                     ((4, 6), (8, 6), (5, 5)))


def triangle_class_messages(order: int | None = None) -> list[tuple[str, str]]:
    """The encoded messages of the 1989 report's six triangle images: (image name, 42 bits).

    Parameters
    ----------
    order : int, optional
        Keep only the ``order``-th message (1-based, arrival order) of each image, as the
        1989 report's first experiment does with order 1.  Default: all messages.

    Examples
    --------
    >>> [name for name, _ in triangle_class_messages(order=1)]
    ['class0_1', 'class0_2', 'class0_3', 'class1_1', 'class1_2', 'class1_3']
    """
    out = []
    for cls, images in ((0, CLASS0), (1, CLASS1)):
        for k, points in enumerate(images, start=1):
            msgs = reference_messages(points, SHAPE)
            if order is not None:
                msgs = msgs[order - 1:order]
            out += [(f"class{cls}_{k}", encode(m, cls)) for m in msgs]
    return out
