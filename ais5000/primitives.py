"""The PE-array primitives the reference semantics is written over.

Each works on bit-packed PE rows (one uint64 word per 64 PEs, PE ``c`` in bit ``c % 64`` of
word ``c // 64``): the neighbour links, the byte view of a group of 8 PEs, the 8x8
transpose and the bitwise functions of the array's ALU.  :mod:`ais5000.semantics` builds
every instruction from them and re-exports them.
"""

from __future__ import annotations

import numpy as np

from . import isa

ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
U1, U63 = np.uint64(1), np.uint64(63)


def neighbour_left(a: np.ndarray, edge: int) -> np.ndarray:
    """What every PE reads as ``left``: A of PE c-1; PE 0 reads the edge value.

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The value PE 0 reads.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> int(neighbour_left(np.array([0b101], np.uint64), 1)[0])
    11
    """
    out = a << U1
    out[1:] |= a[:-1] >> U63
    out[0] = (out[0] & ~U1) | np.uint64(edge)
    return out


def neighbour_right(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every PE reads as ``right``: A of PE c+1; PE pes-1 reads the edge value.

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The value PE ``pes - 1`` reads.
    pes : int
        The number of PEs.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> int(neighbour_right(np.array([0b101], np.uint64), 1, 8)[0])
    130
    """
    out = a >> U1
    out[:-1] |= a[1:] << U63
    last, bit = divmod(pes - 1, 64)
    b = np.uint64(1 << bit)
    out[last] = (out[last] & ~b) | (b if edge else np.uint64(0))
    return out


def group_left(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every group reads as ``bleft``: the byte of A in group g-1; group 0 reads the
    edge value in every bit (0 or 255).

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The edge bit.
    pes : int
        The number of PEs.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> hex(int(group_left(np.array([0x1234], np.uint64), 1, 64)[0]))
    '0x1234ff'
    """
    out = np.zeros_like(a)
    b, o = a.view(np.uint8), out.view(np.uint8)
    groups = pes // isa.GROUP
    o[1:groups] = b[: groups - 1]
    o[0] = 255 if edge else 0
    return out


def group_right(a: np.ndarray, edge: int, pes: int) -> np.ndarray:
    """What every group reads as ``bright``: the byte of A in group g+1; the last group
    reads the edge value in every bit.

    Parameters
    ----------
    a : np.ndarray
        Register A, bit-packed (uint64 words).
    edge : int
        The edge bit.
    pes : int
        The number of PEs.

    Returns
    -------
    np.ndarray

    Examples
    --------
    >>> hex(int(group_right(np.array([0x1234], np.uint64), 0, 16)[0]))
    '0x12'
    """
    out = np.zeros_like(a)
    b, o = a.view(np.uint8), out.view(np.uint8)
    groups = pes // isa.GROUP
    o[: groups - 1] = b[1:groups]
    o[groups - 1] = 255 if edge else 0
    return out


def group_bytes(row: np.ndarray, pes: int) -> np.ndarray:
    """The byte of every group of a bit-packed row (a copy), group 0 first.

    Examples
    --------
    >>> group_bytes(np.array([0x0201], np.uint64), 16).tolist()
    [1, 2]
    """
    return row.view(np.uint8)[: pes // isa.GROUP].copy()


def byte_row(values: np.ndarray, words: int) -> np.ndarray:
    """A bit-packed row holding ``values`` as the bytes of groups 0, 1, ... (rest 0).

    Examples
    --------
    >>> hex(int(byte_row(np.array([1, 2], np.uint8), 1)[0]))
    '0x201'
    """
    out = np.zeros(words, dtype=np.uint64)
    out.view(np.uint8)[: len(values)] = values
    return out


def transpose8(block: np.ndarray) -> np.ndarray:
    """The 8x8 bit transpose of every group: ``block`` is (8, groups) uint8, row k's bit j
    becomes row j's bit k.

    Examples
    --------
    >>> transpose8(np.array([[1]] + [[0]] * 7, np.uint8)).ravel().tolist()
    [1, 0, 0, 0, 0, 0, 0, 0]
    >>> transpose8(np.array([[2]] + [[0]] * 7, np.uint8)).ravel().tolist()
    [0, 1, 0, 0, 0, 0, 0, 0]
    """
    bits = np.unpackbits(block[:, :, None], axis=2, bitorder="little")  # [k, g, j]
    return np.packbits(bits.transpose(2, 1, 0), axis=2, bitorder="little")[:, :, 0]


def majority(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Bitwise majority of three rows (the carry of a full adder).

    Examples
    --------
    >>> r = lambda v: np.array([v], np.uint64)
    >>> int(majority(r(0b110), r(0b011), r(0b101))[0])
    7
    """
    return (x & y) | (x & z) | (y & z)


def truth_table(tt: int, s1: np.ndarray, s2: np.ndarray, s3: np.ndarray) -> np.ndarray:
    """Bit (s1*4 + s2*2 + s3) of the 8-bit truth table, in every PE.

    Examples
    --------
    >>> r = lambda v: np.array([v], np.uint64)
    >>> int(truth_table(0x80, r(0b11), r(0b01), r(0b11))[0])
    1
    """
    out = np.zeros_like(s1)
    for k in range(8):
        if (tt >> k) & 1:
            t1 = s1 if k & 4 else ~s1
            t2 = s2 if k & 2 else ~s2
            t3 = s3 if k & 1 else ~s3
            out |= t1 & t2 & t3
    return out


def boolean2(name: str, s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
    """The two-input Boolean function ``name`` of :data:`ais5000.isa.BOOLEAN2`, bitwise.

    Examples
    --------
    >>> r = lambda v: np.array([v], np.uint64)
    >>> int(boolean2("andn", r(0b1100), r(0b1010))[0])
    4
    """
    t = isa.BOOLEAN2[name]  # outputs for (s1, s2) = 00 01 10 11
    out = np.zeros_like(s1)
    for k, (a, b) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
        if t[k]:
            out |= (s1 if a else ~s1) & (s2 if b else ~s2)
    return out


__all__ = [
    "ONES",
    "U1",
    "U63",
    "boolean2",
    "byte_row",
    "group_bytes",
    "group_left",
    "group_right",
    "majority",
    "neighbour_left",
    "neighbour_right",
    "transpose8",
    "truth_table",
]
