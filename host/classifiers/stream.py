"""Images of Pebble_Pond messages as the classifier systems read them: packed words."""

from __future__ import annotations

from collections.abc import Sequence

from host.classifiers.fitness import _pack
from host.classifiers.messages import CLASS_POSITION, message_matrix
from host.errors import UserError


def prepare_images(image_messages: Sequence[Sequence[str]],
                   need_labels: bool = True) -> tuple[list[list[int]], list[int]]:
    """Every image's messages as packed 41-bit condition words, and each image's class.

    Parameters
    ----------
    image_messages : sequence of sequences of str
    need_labels : bool
        Refuse an image whose messages disagree on the class bit.

    Returns
    -------
    (list of list of int, list of int)

    Raises
    ------
    UserError
        No images, an image without messages, bad messages, disagreeing class bits.

    Examples
    --------
    >>> prepare_images([["1" + "0" * 41]])
    ([[1099511627776]], [0])
    """
    if len(image_messages) == 0:
        raise UserError("no images")
    words, labels = [], []
    for k, msgs in enumerate(image_messages):
        if not msgs:
            raise UserError(f"image {k} has no message")
        bits = message_matrix(list(msgs))
        words.append([int(w) for w in _pack(bits[:, :CLASS_POSITION])])
        cls = bits[:, CLASS_POSITION]
        if need_labels and (cls != cls[0]).any():
            raise UserError(f"image {k}: its messages disagree on the class bit")
        labels.append(int(cls[0]))
    return words, labels
