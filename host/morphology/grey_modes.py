"""SciPy's boundary modes done by the array program, not by padding on the host.

The host writes the image (ranks, or the non-flat path's keys) into the interior of a zero
plane ``reach`` rows and columns larger on each side (layout only); the program's first
lines then fill that guard region from memory, per SciPy's rule for ``mode``:

- **guard columns** first, in the image's rows: each guard column takes the image column
  SciPy's rule names (:func:`source_index`).  Per bit plane and row, one chain of neighbour
  shifts each side (``ld a, right`` brings data from the right for the left guards,
  ``ld a, left`` from the left for the right guards) with a masked store (``ld e, [mask]``,
  ``st``) at each distance a guard column needs; for ``reflect`` the left chain has
  ``2 * rx - 1`` shifts (guard column ``rx - 1 - j`` takes image column ``j``, ``2j + 1``
  away).  Distances of 8 or more go 8 columns a cycle through the links between groups of
  8 PEs (``bleft`` / ``bright``, model v2): ``wrap`` moves columns the image's width.  The
  masks are built in the array once, from the edge value shifted in (``edge 1``, then
  ``ld a, left``: a prefix of ones grows by one column a cycle, by 8 with ``bleft``; a
  single column is one prefix and not the one before).  ``constant``: cval's bits stored
  under the mask of all guard columns.
- **guard rows** then, full width (so the corners are SciPy's: it pads axis by axis): a
  copy of the image row the rule names, 2 cycles a bit plane; ``constant``: cval's bits.

Cycle counts are exact (:attr:`Extension.cycles`); the tests check them on the emulator.
Images wider than the machine run in column strips with halos (:func:`run_extended`):
strip interiors keep real halos, the first and last strips fill their own guard columns.
Where a guard column's source is not in its strip (``wrap``: the far edge) the image runs
as one machine session of subsections instead, which sees the whole width.

Examples
--------
>>> [source_index(i, 3, "reflect") for i in range(-3, 6)]
[2, 1, 0, 0, 1, 2, 2, 1, 0]
>>> [source_index(i, 3, "mirror") for i in range(-3, 6)]
[1, 2, 1, 0, 1, 2, 1, 0, 1]
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asm.source_text import count_tokens
from host.errors import UserError
from host.morphology.ndimage import PAD_MODES
from host.morphology.source import Source
from host.morphology.strips import merge, run_once, run_session, session_subsections, strip_bounds

#: the plane of column masks the extension declares
MASK_PLANE = "GMASK"


def source_index(i: int, n: int, mode: str) -> int:
    """The index SciPy's ``mode`` reads at index ``i`` of an axis of length ``n``.

    Parameters
    ----------
    i : int
        Any index (negative or ``>= n`` outside the axis).
    n : int
        The axis length, at least 1.
    mode : str
        A key of :data:`host.morphology.ndimage.PAD_MODES` other than the constant ones.

    Returns
    -------
    int
        An index 0 .. n - 1.

    Raises
    ------
    ValueError
        For a constant mode (it reads no index).

    Examples
    --------
    >>> [source_index(i, 2, "wrap") for i in (-3, -1, 2)], source_index(-5, 4, "nearest")
    ([1, 1, 0], 0)
    """
    kind = PAD_MODES[mode]
    if kind == "symmetric":                    # d c b a | a b c d | d c b a, period 2n
        m = i % (2 * n)
        return m if m < n else 2 * n - 1 - m
    if kind == "reflect":                      # d c b | a b c d | c b a, period 2n - 2
        if n == 1:
            return 0
        m = i % (2 * n - 2)
        return m if m < n else 2 * n - 2 - m
    if kind == "edge":
        return min(max(i, 0), n - 1)
    if kind == "wrap":
        return i % n
    raise ValueError(f"mode {mode!r} reads no index")


@dataclass
class _Count:
    """Cycles by kind: array instructions, array ones reading a neighbour, controller."""

    array: int = 0
    nb: int = 0
    ctl: int = 0

    def add(self, other: _Count, times: int = 1) -> None:
        self.array += other.array * times
        self.nb += other.nb * times
        self.ctl += other.ctl * times

    def on(self, subsections: int) -> int:
        extra = subsections * self.nb if subsections > 1 else 0  # the co-memories' moves
        return subsections * (self.array + self.nb) + extra + self.ctl


def _count(lines: list[str]) -> _Count:
    """The cycles of straight-line code (``.rept`` blocks counted)."""
    c = _Count()
    reps = [1]
    for ln in lines:
        word = ln.split()[0].lower() if ln.split() else ""
        if word == ".rept":
            reps.append(reps[-1] * int(ln.split()[1]))
        elif word == ".endr":
            reps.pop()
        elif word.endswith(":") or not word:
            continue
        elif word in ("li", "addi", "loop", "b", "mov", "bne", "beq"):
            c.ctl += reps[-1]
        elif {"left", "right", "bleft", "bright"} & set(ln.replace(",", " ").split()[1:]):
            c.nb += reps[-1]
        else:
            c.array += reps[-1]
    return c


def _rept(k: int, line: str) -> list[str]:
    if k <= 0:
        return []
    return [line] * k if k <= 2 else [f".rept {k}", line, ".endr"]


def _shifts(k: int, link: str) -> list[str]:
    """A moved ``k`` columns through ``link`` ("left": A(c) <- A(c - 1), "right"): the
    byte links between groups of 8 PEs (``bleft`` / ``bright``, model v2) 8 columns a
    cycle, then the PE links one a cycle."""
    return _rept(k // 8, f"ld   a, b{link}") + _rept(k % 8, f"ld   a, {link}")


@dataclass
class Extension:
    """The guard region of one run and the code that fills it.

    Parameters
    ----------
    h : rows of the image; the plane has ``h + 2 * ry`` rows, the image from row ``ry``.
    ry : guard rows each side.
    rows : per guard row, the plane row it copies (None: ``fill``).
    cols : (guard column, source column) pairs in this run's columns; source None: ``fill``.
    fill : the constant (rank or key) of ``constant`` modes.
    bits : bit planes of the plane.
    """

    h: int
    ry: int
    rows: dict[int, int | None]
    cols: list[tuple[int, int | None]]
    fill: int | None
    bits: int
    lines: list[str] = field(default_factory=list)
    cost: _Count = field(default_factory=_Count)

    def cycles(self, subsections: int = 1) -> int:
        """The cycles of the extension on a machine of ``subsections`` subsections.

        Parameters
        ----------
        subsections : int
            1 (no subsections) or the session's number.

        Returns
        -------
        int
            Exact, after :meth:`generate` (or :meth:`apply`); the halt not included.

        Examples
        --------
        >>> e = plan(2, 3, 0, 1, "reflect", None, 8); e.generate("SRC", "SRC_S")
        >>> e.cycles() > 0
        True
        """
        return self.cost.on(subsections)

    # --- code ----------------------------------------------------------------------------
    def _masks(self) -> tuple[list[list[int]], list[tuple[str, list[tuple[int, int]]]]]:
        """The masks (lists of columns) and the chains (link, [(distance, mask)])."""
        masks: list[list[int]] = []
        chains = []
        if any(s is None for _, s in self.cols):
            masks.append(sorted(c for c, s in self.cols if s is None))
            chains.append(("fill", [(0, 0)]))
        for link, sign in (("right", 1), ("left", -1)):
            by_d: dict[int, list[int]] = {}
            for c, s in self.cols:
                if s is not None and (s - c) * sign > 0:
                    by_d.setdefault((s - c) * sign, []).append(c)
            steps = []
            for d in sorted(by_d):
                steps.append((d, len(masks)))
                masks.append(sorted(by_d[d]))
            if steps:
                chains.append((link, steps))
        return masks, chains

    def _mask_code(self, masks: list[list[int]]) -> list[str]:
        """Build every mask row: a prefix of ones grows from the left edge; column c is
        prefix(c + 1) and not prefix(c)."""
        lines = ["edge 1", "ld   a, 0"]
        started = [False] * len(masks)
        n = 0
        for c in sorted({c for m in masks for c in m}):
            lines += _shifts(c - n, "left")
            lines += ["ld   d, a", "ld   a, left", "andn b, a, d"]
            n = c + 1
            for k, m in enumerate(masks):
                if c in m:
                    if started[k]:
                        lines += [f"or   d, b, [{MASK_PLANE} + {k}]",
                                  f"st   [{MASK_PLANE} + {k}], d"]
                    else:
                        lines.append(f"st   [{MASK_PLANE} + {k}], b")
                    started[k] = True
        return [*lines, "edge 0"]

    def _column_code(self, plane: str, stride: str, chains: list) -> None:
        """The guard columns of every image row and bit plane: a loop over planes and rows
        with r1 the row's offset from ``plane``."""
        body: list[str] = []
        fills: list[str] = []
        for link, steps in chains:
            if link == "fill":
                continue
            body.append(f"ld   a, [{plane} + r1]")
            at = 0
            for d, k in steps:
                body += _shifts(d - at, link)
                body += [f"ld   e, [{MASK_PLANE} + {k}]", f"st   [{plane} + r1], a"]
                at = d
        if chains and chains[0][0] == "fill":
            assert self.fill is not None
            fills = [f"ld   e, [{MASK_PLANE} + 0]", f"li   r1, {self.h}"]
            lab = "gx_fill"
            fills.append(f"{lab}:")
            fills += [f"st   [{plane} + {j}*{stride} + {self.ry - 1} + r1], "
                      f"{(self.fill >> j) & 1}" for j in range(self.bits)]
            fills.append(f"loop r1, {lab}")
            self.cost.add(_count(fills[:2]))
            self.cost.add(_count(fills[3:]), self.h)
            self.lines += [*fills, "ld   e, 1"]
            self.cost.add(_Count(array=1))
        if not body:
            return
        lp, lr = "gx_plane", "gx_row"
        head = [f"li   r1, ({self.bits - 1})*{stride} + {self.ry + self.h - 1}",
                f"li   r2, {self.bits}"]
        inner = [*body, "addi r1, r1, -1", f"loop r3, {lr}"]
        tail = [f"addi r1, r1, -({stride} - {self.h})", f"loop r2, {lp}", "ld   e, 1"]
        self.lines += [*head, f"{lp}:", f"li   r3, {self.h}", f"{lr}:", *inner, *tail]
        self.cost.add(_count(head))
        self.cost.add(_Count(ctl=1), self.bits)
        self.cost.add(_count(inner), self.bits * self.h)
        self.cost.add(_count(tail[:2]), self.bits)
        self.cost.add(_count(tail[2:]))

    def _row_code(self, plane: str, stride: str) -> None:
        """The guard rows, full width: copies (a loop over bit planes) or cval's bits."""
        copies = [(r, s) for r, s in sorted(self.rows.items()) if s is not None]
        consts = [r for r, s in sorted(self.rows.items()) if s is None]
        if copies:
            lp = "gx_copy"
            head = [f"li   r1, ({self.bits - 1})*{stride}", f"li   r2, {self.bits}"]
            body = []
            for r, s in copies:
                body += [f"ld   a, [{plane} + {s} + r1]", f"st   [{plane} + {r} + r1], a"]
            body += [f"addi r1, r1, -{stride}", f"loop r2, {lp}"]
            self.lines += [*head, f"{lp}:", *body]
            self.cost.add(_count(head))
            self.cost.add(_count(body), self.bits)
        assert not consts or self.fill is not None
        for r in consts:
            assert self.fill is not None
            lines = [f"st   [{plane} + {j}*{stride} + {r}], {(self.fill >> j) & 1}"
                     for j in range(self.bits)]
            self.lines += lines
            self.cost.add(_count(lines))

    def generate(self, plane: str, stride: str) -> None:
        """Write the code (into :attr:`lines`) and its cost (:attr:`cost`).

        Parameters
        ----------
        plane : str
            The plane to extend.
        stride : str
            The expression of the distance between its bit planes.

        Examples
        --------
        >>> e = plan(1, 2, 1, 0, "nearest", None, 2); e.generate("SRC", "SRC_S")
        >>> e.cycles()                         # 2 guard rows x 2 planes x 2, loop 2 + 2 x 2
        14
        """
        self.lines, self.cost = [], _Count()
        masks, chains = self._masks()
        if masks:
            mlines = self._mask_code(masks)
            self.lines += mlines
            self.cost.add(_count(mlines))
        self._column_code(plane, stride, chains)
        self._row_code(plane, stride)
        self.masks = len(masks)

    def apply(self, src: Source, plane: str = "SRC") -> Source:
        """A copy of ``src`` with the extension of ``plane`` at its start.

        Parameters
        ----------
        src : Source
            A program whose ``plane`` holds the laid-out image (:func:`lay_out`).
        plane : str
            The plane to extend.

        Returns
        -------
        Source
            The copy (``src`` itself is not changed), declaring the mask plane.

        Examples
        --------
        >>> s = Source("t"); _ = s.input("SRC", bits=2)
        >>> "edge 1" in plan(2, 2, 0, 1, "wrap", None, 2).apply(s).text()
        True
        """
        self.generate(plane, f"{plane}_S" if self.bits > 1 else "(ROWS + 2)")
        out = copy.deepcopy(src)
        if self.masks:
            out.decls.append(f".plane {MASK_PLANE}, {self.masks}")
        out.code = [ln if ln.endswith(":") else f"        {ln}" for ln in self.lines] + \
            out.code
        return out


def plan(h: int, w: int, ry: int, rx: int, mode: str, fill: int | None, bits: int,
         first: int = 0, stop: int | None = None) -> Extension:
    """The extension of an ``h`` x ``w`` image by ``ry`` rows and ``rx`` columns each side,
    for the run holding plane columns ``first`` .. ``stop - 1`` (default: all of them).

    Parameters
    ----------
    h, w : the image's shape.
    ry, rx : the reach (guard rows and columns each side).
    mode : SciPy's mode (a key of ``PAD_MODES``).
    fill : the constant modes' value (a rank or key), else None.
    bits : bit planes.
    first, stop : the run's columns of the laid-out plane (strips).

    Returns
    -------
    Extension

    Raises
    ------
    host.errors.UserError
        When a guard column of the run needs a column outside it (``wrap`` in strips).

    Examples
    --------
    >>> e = plan(4, 3, 1, 2, "reflect", None, 8)
    >>> e.rows, e.cols
    ({0: 1, 5: 4}, [(0, 3), (1, 2), (5, 4), (6, 3)])
    """
    constant = PAD_MODES[mode] == "constant"
    if constant and fill is None:
        raise ValueError("a constant mode needs fill")
    width = w + 2 * rx
    stop = width if stop is None else stop
    rows: dict[int, int | None] = {}
    for r in list(range(ry)) + list(range(ry + h, h + 2 * ry)):
        rows[r] = None if constant else ry + source_index(r - ry, h, mode)
    cols: list[tuple[int, int | None]] = []
    for c in list(range(rx)) + list(range(rx + w, width)):
        if not first <= c < stop:
            continue
        s = None if constant else rx + source_index(c - rx, w, mode)
        if s is not None and not first <= s < stop:
            raise UserError(f"mode: {mode!r} on an image {w} columns wide needs column {s} "
                            f"in the run of columns {first} .. {stop - 1}; use more PEs")
        cols.append((c - first, None if s is None else s - first))
    return Extension(h, ry, rows, cols, fill, bits)


def lay_out(image: np.ndarray, ry: int, rx: int, dtype: Any = None) -> np.ndarray:
    """The image in the interior of a zero plane ``ry`` rows and ``rx`` columns larger
    on each side (what the host writes; the program fills the rest).

    Parameters
    ----------
    image : (h, w) array; ry, rx : the guard rows and columns each side;
    dtype : the plane's type (default the image's).

    Returns
    -------
    numpy.ndarray
        (h + 2 ry, w + 2 rx), zero outside the image.

    Examples
    --------
    >>> lay_out(np.array([[7]], np.uint8), 1, 1).tolist()
    [[0, 0, 0], [0, 7, 0], [0, 0, 0]]
    """
    h, w = image.shape
    out = np.zeros((h + 2 * ry, w + 2 * rx), dtype or image.dtype)
    out[ry:ry + h, rx:rx + w] = image
    return out


def _parts(width: int, pes: int, rx: int,
           moves: list[tuple[int, int | None]]) -> list[tuple[int, int, int, int, int]]:
    """The runs of a plane ``width`` wide: (first, stop, core first, core stop,
    subsections). One run where it fits; else column strips with halos ``rx``, the first
    and last strips widened to hold the sources of their guard columns (``moves``: guard
    column, source), where that fits the PEs; else (``wrap``: the far edge) one session of
    subsections."""
    if width <= pes:
        return [(0, width, 0, width, 1)]
    try:
        strips = []
        for i0, i1, c0, c1 in strip_bounds(width, pes, rx):
            srcs = [s for c, s in moves if i0 <= c < i1 and s is not None]
            lo, hi = min([i0, *srcs]), max([i1, *(s + 1 for s in srcs)])
            if hi - lo > pes:
                raise UserError("the guard columns' sources are not in the strip")
            strips.append((lo, hi, c0, c1, 1))
        return strips
    except UserError:
        pass
    k = session_subsections(width, pes)
    if k is None:
        raise UserError(f"an image {width} columns wide (with its guard columns) does not "
                        f"fit one machine session of {pes} PEs, and in strips its guard "
                        "columns would need columns from outside their strip (mode 'wrap', "
                        "or a reach too wide for the PEs); use more PEs")
    return [(0, width, 0, width, k)]


def extension_tokens(h: int, w: int, ry: int, rx: int, mode: str, fill: int | None,
                     bits: int, pes: int) -> int:
    """The most assembler tokens the extension adds to the first program of any run of
    :func:`run_extended` (a generator splitting a long program keeps that much room).

    Examples
    --------
    >>> extension_tokens(2, 2, 0, 1, "wrap", None, 2, 8) > 0
    True
    """
    width = w + 2 * rx
    bare = Source("extension")
    base = count_tokens(bare.text())
    most = 0
    for i0, i1, _c0, _c1, _k in _parts(width, pes, rx, plan(h, w, ry, rx, mode, fill,
                                                           bits).cols):
        ext = plan(h, w, ry, rx, mode, fill, bits, i0, i1)
        most = max(most, count_tokens(ext.apply(bare).text()) - base)
    return most


def run_extended(sources: list[Source], image: np.ndarray, ry: int, rx: int, mode: str,
                 fill: int | None, bits: int, pes: int,
                 dtypes: tuple = (np.uint8, np.uint8)) -> tuple[np.ndarray, dict]:
    """Run ``sources`` in turn on the image laid out in a zero plane (:func:`lay_out`):
    the first with the extension of ``SRC`` at its start; the others (a program split in
    runs) get the extended ``SRC`` and the accumulator ``DST`` back.  Returns the image's
    part of ``DST`` and the summed stats (``extension_cycles`` the extension's part).

    Parameters
    ----------
    sources : programs reading ``SRC`` (``bits`` bits) and writing ``DST``.
    image : the (h, w) ranks or keys.
    ry, rx : the reach; mode, fill : SciPy's mode and the constant's rank or key.
    bits : bit planes of ``SRC``; pes : PEs of the machine.
    dtypes : the types of ``SRC`` and ``DST`` handed between runs.

    Returns
    -------
    (numpy.ndarray, dict)

    Raises
    ------
    host.errors.UserError
        For ``wrap`` on an image wider than one machine session (see :func:`plan`).

    Examples
    --------
    >>> from host.morphology.grey_programs import grey_program
    >>> from host.morphology.footprints import as_footprint
    >>> img = np.array([[5, 1, 7], [9, 4, 3]], np.uint8)
    >>> out, st = run_extended([grey_program(as_footprint("square:3"), "min")], img, 1, 1,
    ...                        "reflect", None, 8, 8)
    >>> out.tolist(), st["extension_cycles"] > 0
    ([[1, 1, 1], [1, 1, 1]], True)
    """
    h, w = image.shape
    plane = lay_out(image, ry, rx, dtypes[0])
    width = plane.shape[1]
    result: np.ndarray | None = None
    total: dict | None = None
    ext_cycles = 0
    parts = _parts(width, pes, rx, plan(h, w, ry, rx, mode, fill, bits).cols)
    for i0, i1, c0, c1, k in parts:
        ext = plan(h, w, ry, rx, mode, fill, bits, i0, i1)
        inputs = {"SRC": np.ascontiguousarray(plane[:, i0:i1])}
        for n, src in enumerate(sources):
            prog = ext.apply(src) if n == 0 else src
            outputs = ["DST"]
            if n == 0 and len(sources) > 1:
                prog.decls.append(".output SRC")
                outputs.append("SRC")
            text = prog.text()
            if k > 1:
                outs, stats = run_session(text, inputs, outputs, pes)
            else:
                outs, stats = run_once(text, inputs, outputs, pes)
            total = merge(total, stats)
            inputs["DST"] = outs[0].astype(dtypes[1])
            if len(outs) > 1:
                inputs["SRC"] = outs[1].astype(dtypes[0])
        ext_cycles += ext.cycles(k)
        if result is None:
            result = np.zeros((plane.shape[0], width), inputs["DST"].dtype)
        result[:, c0:c1] = inputs["DST"][:, c0 - i0:c1 - i0]
    assert result is not None and total is not None
    total["strips"] = parts[0][4] if len(parts) == 1 else len(parts)
    if parts[0][4] > 1:
        total["subsections"] = parts[0][4]
    total["extension_cycles"] = ext_cycles
    return np.ascontiguousarray(result[ry:ry + h, rx:rx + w]), total
