"""Guo and Hall's thinning tables, as scikit-image's ``thin`` uses them, kept as data.

Two 256-entry tables indexed by the neighbour code of the 3 x 3 window (scikit-image's
weights: 1, 2, 4 along the top row, 128 and 8 beside the centre, 64, 32, 16 along the
bottom row): 1 where the first (``G123_LUT``) or second (``G123P_LUT``) sub-iteration
deletes the centre pixel. Copied once from scikit-image 0.26 so the package does not import
its private module; ``tests/test_morphology_skeleton.py`` checks that programs built from
them thin exactly as ``skimage.morphology.thin`` does.

Examples
--------
>>> int(G123_LUT.sum()), int(G123P_LUT.sum()), G123_LUT.dtype
(37, 37, dtype('bool'))
"""

from __future__ import annotations

import numpy as np


def _table(*rows: str) -> np.ndarray:
    bits = "".join(rows)
    assert len(bits) == 256
    return np.array([c == "1" for c in bits], dtype=bool)


#: first sub-iteration
G123_LUT = _table(
    "0000000000000010000010100000101000000000000000000000101010001010"
    "0000000000000000100010101000101000000000000000001000101010001010"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0100000000000000110010001100100011000000000000001100100011001000"
)

#: second sub-iteration
G123P_LUT = _table(
    "0000010100000111000000000000111100000000000000000000000000000000"
    "0101010100000101000000000000000001010101000000000000000000000000"
    "0001010100000101000000000000010100000000000000000000000000000000"
    "0101010100000101000000000000000011010101000000000000000000000000"
)
