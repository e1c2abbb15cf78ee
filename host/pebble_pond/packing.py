"""Pebble_Pond on many small images in one array run: images packed side by side.

A 64x64 image on 1024 PEs leaves 94 % of the PEs idle.  :func:`run_many` lays k images
of the same shape side by side across the PEs (image s of a pack from PE
``s * slot_stride(shape)`` on, at least one zero *gap* column after each image) and runs
``programs/pebble_pond.asm`` with ``PACKED=1`` once per pack:

- wave plane k holds source k (line-scan order) of *every* image of the pack, so one
  dilation grows the k-th wave of all the images at once (its band of rows spans the
  plane's lowest and highest source, tables ``SRCY`` and ``SRCY2``);
- during the dilations the enable register E holds the images' columns (``MASKALL``), so no
  store reaches a gap column: a wave never leaves its image, and it is clipped at the image
  border exactly as the unpacked run clips it at PE 0 (the clipped iterated dilation is the
  ball cut to the image, docs/pebble_pond.md), so every t is the unpacked run's;
- images at most :data:`SIMD_MAX_ROWS` rows tall (``SIMD=1``) start on 8-PE group
  boundaries, and one pair test serves a pair of planes in every image: ``ldx`` reads in
  each group the row my of its own image's pair (table ``PMYX``: one byte per group), the
  two one-row lookahead dilations are ANDed with the ``ACTIVE`` row of the pair (1 in the
  columns of the images whose pair is still to meet, 0 in the gaps) and a ``gor`` asks
  whether any image's pair met; only then does the program look at the images one by one
  (row s of ``MASKS``: image s's columns);
- taller images (``SIMD=0``) keep one pair test per image: the pair tables have one row per
  pair of planes and one column per image, and the lookahead test ANDs the two dilated rows
  with the image's column mask before the global OR;
- the waves count at a meeting probes pixel (mx, my) of every plane: mx lies in the
  pair's image, whose columns hold only that image's waves.

So every message equals the one of ``run(points_j, shape, ...)`` (and
``reference_messages``).  Packs are filled greedily, images sorted by their number of
sources (largest first), as long as the images fit the PEs and the pack's memory
(:func:`pack_memory_needed`) fits ``mem_bits``; an image that shares a pack with no other
runs alone with :func:`host.pebble_pond.run`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ais5000 import CLOCK_HZ, Machine, Program
from host.errors import UserError
from host.pebble_pond.array import (
    MAX_HORIZON,
    METRIC_CODES,
    PondResult,
    _assemble,
    _bits,
    _message,
    _Pass,
    _pattern_rows,
    _write_packed,
    max_sources,
    run,
)
from host.pebble_pond.reference import arrival_order, as_points

#: The tallest image whose pair tests run in every image at once (SIMD: ``ldx`` adds a
#: byte, the row my, to the plane's address).
SIMD_MAX_ROWS = 256


def is_simd(shape) -> bool:
    """True when images of ``shape`` pack with the pair tests of all images at once.

    >>> is_simd((64, 64)), is_simd((300, 8))
    (True, False)
    """
    return int(shape[0]) <= SIMD_MAX_ROWS


def slot_stride(shape) -> int:
    """PEs from one packed image's first column to the next's: the width and at least one
    zero gap column, rounded up to whole 8-PE groups when :func:`is_simd`.

    >>> slot_stride((64, 64)), slot_stride((64, 63)), slot_stride((300, 64))
    (72, 64, 65)
    """
    cols = int(shape[1])
    return -(-(cols + 1) // 8) * 8 if is_simd(shape) else cols + 1


def pack_width(k: int, shape) -> int:
    """PEs spanned by ``k`` images of ``shape`` side by side (the gaps included).

    >>> pack_width(14, (64, 64)), pack_width(16, (64, 63))
    (1000, 1023)
    """
    return (k - 1) * slot_stride(shape) + int(shape[1])


def pack_memory_needed(nsrc: int, shape, k: int, *, metric: str = "octagonal") -> int:
    """Bits of PE memory of the packed program: ``k`` images of ``shape``, ``nsrc`` planes
    (the most sources of one image); equal to the assembled program's ``mem_required``.

    Parameters
    ----------
    nsrc : int
        Wave planes: the largest number of sources of an image of the pack.
    shape : (rows, cols)
        The shape of every image.
    k : int
        Images in the pack.
    metric : str

    Returns
    -------
    int

    Examples
    --------
    >>> pack_memory_needed(5, (16, 16), 5)
    372
    """
    rows = shape[0]
    w = pack_width(k, shape)
    n = max(int(nsrc), 1)
    p = max(1, n * (n - 1) // 2)
    s = -(-n // w)
    my, mx = _bits(rows - 1), _bits(w - 1)
    planes = [n * (rows + 1) - 1, w, p, p * my, p * mx, s * my, 1, s,
              _pattern_rows(metric, w), s * my, k, 1] + ([p, 1] if is_simd(shape) else [])
    return sum(planes) + 2 * len(planes)


def packed_program(nsrc: int, shape, k: int, *, metric: str = "octagonal",
                   horizon: int | None = None) -> Program:
    """The assembled ``PACKED=1`` program for ``k`` images of ``shape`` with ``nsrc``
    planes (cached by its parameters).

    Parameters
    ----------
    nsrc : int
    shape : (rows, cols)
    k : int
    metric : str
    horizon : int, optional

    Returns
    -------
    Program

    Examples
    --------
    >>> prog = packed_program(5, (16, 16), 5)
    >>> prog.params["PACKED"], prog.params["SIMD"], prog.params["COLS"], prog.mem_required
    (1, 1, 112, 372)
    """
    rows = shape[0]
    w = pack_width(k, shape)
    n = max(int(nsrc), 1)
    npairs = n * (n - 1) // 2
    p = {"ROWS": rows, "COLS": w, "NSRC": n, "NPAIRS": npairs, "MYBITS": _bits(rows - 1),
         "MXBITS": _bits(w - 1), "PROWS": max(1, npairs), "SROWS": -(-n // w),
         "CROSS": 0, "NOCOUNT": 0, "METRIC": METRIC_CODES[metric],
         "HORIZON": -1 if horizon is None else int(horizon), "STEPSYNC": 0, "RUNOUT": 0,
         "PACKED": 1, "IMAGES": int(k), "SIMD": int(is_simd(shape))}
    if p["METRIC"] == 4:
        from host.pebble_pond.schedules import PATTERNS

        p["PLEN"] = len(PATTERNS[metric])
        p["PATROWS"] = -(-p["PLEN"] // w)
    return _assemble(tuple(sorted(p.items())))


def plan_packs(counts: Sequence[int], shape, *, pes: int = 1024, mem_bits: int = 32768,
               metric: str = "octagonal") -> list[list[int]]:
    """Group images into packs: indices sorted by number of sources (largest first, ties
    by index), each pack as large as the PEs and the memory allow.

    Parameters
    ----------
    counts : sequence of int
        The number of sources of every image.
    shape : (rows, cols)
    pes, mem_bits : int
    metric : str

    Returns
    -------
    list of list of int
        The image indices of every pack, in the order of their columns.

    Examples
    --------
    >>> plan_packs([2, 5, 0, 3], (16, 16), pes=64)
    [[1, 3, 0], [2]]
    """
    order = sorted(range(len(counts)), key=lambda j: (-int(counts[j]), j))
    packs: list[list[int]] = []
    for j in order:
        if packs:
            cur = packs[-1]
            k = len(cur) + 1
            if pack_width(k, shape) <= pes and pack_memory_needed(
                    counts[cur[0]], shape, k, metric=metric) <= mem_bits:
                cur.append(j)
                continue
        packs.append([j])
    return packs


def run_many(point_sets: Sequence, shape=None, *, metric: str = "octagonal",
             horizon: int | None = None, pes: int = 1024, mem_bits: int = 32768,
             max_cycles: int | None = None,
             progress: Callable[[int, int], None] | None = None) -> list[PondResult]:
    """Pebble_Pond on many images of one shape, packed side by side across the PEs.

    Parameters
    ----------
    point_sets : sequence
        One entry per image: (n, 2) integer (x, y) sources or a binary image.
    shape : (rows, cols), optional
        The shape of every image (taken from the first image when they are images).
    metric : str
        One of the schedules the array runs (``METRICS``).
    horizon : int, optional
        The last step to run; default: until every pair of every image has met.
    pes, mem_bits : int
        The machine: PEs and bits of memory per PE.
    max_cycles : int, optional
        Cycle budget of each run between two host handshakes.
    progress : callable(done, total), optional
        Called after every pack with the number of images done and the total.

    Returns
    -------
    list of PondResult
        One per image, in the input order; ``.messages`` equal those of
        ``run(point_sets[j], shape, ...)`` field by field and in order.  ``.stats`` is the
        cost of the image's pack (``cycles``, ``hw_s``, ``io_cycles``, ``wall_s``, ...) with
        ``pack`` (its index), ``packs``, ``images_in_pack``, ``slot``, ``column`` (the
        image's first PE), ``pes_used`` (image columns), ``pes_gap`` (gap columns within the
        pack's span), ``pes_idle`` (every PE not in an image, the gaps included), ``simd``,
        ``sources`` (this image's), ``pack_sources`` and ``packed`` (False for an image that
        ran alone, through :func:`host.pebble_pond.run`).

    Raises
    ------
    UserError
        For no images, bad points (see :func:`host.pebble_pond.as_points`), images of
        different shapes, an image wider than the array, an image with more sources than
        PE memory holds in one pass, a metric the array does not run, a bad horizon.

    Examples
    --------
    >>> rs = run_many([[(5, 5), (9, 5), (8, 4)], [(1, 1), (6, 2)], []], (16, 16), pes=64)
    >>> [[(m.t, m.i, m.j, m.waves, m.theta) for m in r.messages] for r in rs]
    [[(1, 0, 2, 0, 45), (2, 0, 1, 0, 108), (2, 1, 2, 1, 90)], [(3, 0, 1, 0, 79)], []]
    >>> rs[0].stats["images_in_pack"], rs[0].stats["pes_used"], rs[0].stats["pes_idle"]
    (3, 48, 16)
    """
    xys, shape = _validate(point_sets, shape, metric, horizon, pes, mem_bits)
    counts = [len(xy) for xy in xys]
    packs = plan_packs(counts, shape, pes=pes, mem_bits=mem_bits, metric=metric)
    out: list[PondResult | None] = [None] * len(xys)
    done = 0
    for number, pack in enumerate(packs):
        if len(pack) == 1:
            r = run(xys[pack[0]], shape, metric=metric, horizon=horizon, pes=pes,
                    mem_bits=mem_bits, max_cycles=max_cycles)
            r.stats.update(_pack_stats(1, shape, pes, number, len(packs), 0, counts[pack[0]]),
                           packed=False, pack_sources=counts[pack[0]])
            out[pack[0]] = r
        else:
            for j, r in zip(pack, _run_pack([xys[j] for j in pack], shape, metric, horizon,
                                            pes, mem_bits, max_cycles)):
                r.stats.update(pack=number, packs=len(packs))
                out[j] = r
        done += len(pack)
        if progress is not None:
            progress(done, len(xys))
    return [r for r in out if r is not None]


def _validate(point_sets, shape, metric, horizon, pes, mem_bits):
    if metric not in METRIC_CODES:
        from host.pebble_pond.schedules import FINE_METRICS

        if metric in FINE_METRICS:
            raise UserError(f"run_many packs the metrics of the image's own lattice "
                            f"({', '.join(METRIC_CODES)}); {metric} spreads on a finer "
                            f"lattice: run() each image")
        raise UserError(f"unknown metric {metric!r} for the array; choose one of "
                        f"{', '.join(METRIC_CODES)}")
    sets = list(point_sets)
    if not sets:
        raise UserError("run_many: no images")
    if shape is None:
        first = np.asarray(sets[0])
        if first.dtype != bool or first.ndim != 2:
            raise UserError("run_many: a shape (rows, cols) is needed with lists of points")
        shape = first.shape
    shape = (int(shape[0]), int(shape[1]))
    if horizon is not None and not 1 <= int(horizon) <= MAX_HORIZON:
        raise UserError(f"the horizon must be 1..{MAX_HORIZON} steps, not {horizon}")
    if shape[1] > pes:
        raise UserError(f"the images are {shape[1]} columns wide but the array has {pes} PEs "
                        f"(one PE per column)")
    fit = max_sources(shape, mem_bits, metric=metric)
    xys = []
    for j, pts in enumerate(sets):
        arr = np.asarray(pts)
        if arr.dtype == bool and arr.ndim == 2 and arr.shape != shape:
            raise UserError(f"image {j} is {arr.shape[0]}x{arr.shape[1]}, not "
                            f"{shape[0]}x{shape[1]} like the others (run_many packs images "
                            f"of one shape)")
        try:
            xy, _ = as_points(pts, shape)
        except UserError as exc:
            raise UserError(f"image {j}: {exc}") from None
        if len(xy) > fit:
            raise UserError(f"image {j} has {len(xy)} sources but at most {fit} fit in PE "
                            f"memory ({mem_bits} bits) on a {shape[0]}x{shape[1]} image; run "
                            f"it alone with run(..., multipass=True)")
        xys.append(xy)
    return xys, shape


def _pack_stats(k: int, shape, pes: int, number: int, packs: int, slot: int,
                sources: int) -> dict:
    cols = shape[1]
    return {"pack": number, "packs": packs, "images_in_pack": k, "slot": slot,
            "column": slot * slot_stride(shape), "pes_used": k * cols,
            "pes_gap": pack_width(k, shape) - k * cols, "pes_idle": pes - k * cols,
            "sources": sources, "simd": is_simd(shape) and k > 1}


def _run_pack(xys: list[np.ndarray], shape, metric: str, horizon, pes: int, mem_bits: int,
              max_cycles, executor: str = "fast") -> list[PondResult]:
    """One machine run of the packed program on the images ``xys`` (slot order)."""
    k = len(xys)
    nsrc = max(len(xy) for xy in xys)
    prog = packed_program(nsrc, shape, k, metric=metric, horizon=horizon)
    ps = _PackedPass(xys, shape, metric, pes, mem_bits, max_cycles, executor)
    events = ps.meetings(prog)
    stats = ps.stats(passes=1, mem_bits_used=prog.mem_required, pes=pes, packed=True,
                     pack_sources=int(sum(len(xy) for xy in xys)))
    out = []
    for s, xy in enumerate(xys):
        messages = [_message(xy, t, i, j, w) for t, i, j, w in events[s]]
        st = dict(stats)
        st.update(_pack_stats(k, shape, pes, 0, 1, s, len(xy)),
                  pairs=len(xy) * (len(xy) - 1) // 2)
        out.append(PondResult(arrival_order(messages), xy, shape, metric, st))
    return out


class _PackedPass(_Pass):
    """The packed program's load and run (plane k: source k of every image)."""

    def __init__(self, xys, shape, metric, pes, mem_bits, max_cycles, executor="fast"):
        super().__init__(np.zeros((0, 2), np.int64), shape, metric, pes, mem_bits,
                         max_cycles)
        self.xys = xys
        self.executor = executor

    def _run(self):
        st = self.machine.run(self.max_cycles, executor=self.executor)
        self.wall += st.wall_s
        return st.stop

    def meetings(self, prog: Program) -> list[list[tuple]]:  # type: ignore[override]
        """Load and run; (t, i, j, waves) of every meeting, one list per image."""
        rows, cols = self.shape
        k, w = len(self.xys), prog.params["COLS"]
        nsrc = prog.params["NSRC"]
        self.prog, self.stride = prog, rows + 1
        self.waves0 = waves0 = prog.planes["WAVES"].address
        try:
            m = Machine(pes=self.pes, mem_bits=self.mem_bits)
            m.load(prog)
        except ValueError as exc:
            raise UserError(str(exc)) from None
        self.machine = m
        offs = [s * slot_stride(self.shape) for s in range(k)]
        ii, jj = np.triu_indices(nsrc, k=1)
        act, pmy, pmx, pmyx = (np.zeros((max(1, len(ii)), w), np.int64) for _ in range(4))
        lo = np.full(nsrc, rows, np.int64)
        hi = np.zeros(nsrc, np.int64)
        masks = np.zeros((k, w), bool)
        pixels: dict[tuple[int, int], np.ndarray] = {}   # (plane, row) -> the row
        for s, (xy, off) in enumerate(zip(self.xys, offs)):
            n = len(xy)
            masks[s, off:off + cols] = True
            for src, (x, y) in enumerate(xy):
                pixels.setdefault((src, int(y)), np.zeros((1, w), bool))[0, off + x] = True
                lo[src], hi[src] = min(lo[src], y), max(hi[src], y)
            mine = jj < n
            act[:len(ii)][mine, s] = 1
            pmyx[:len(ii)][mine, s] = (xy[ii[mine], 1] + xy[jj[mine], 1]) // 2
            pmy[:len(ii)][mine, s] = (xy[ii[mine], 1] + xy[jj[mine], 1]) // 2
            pmx[:len(ii)][mine, s] = off + (xy[ii[mine], 0] + xy[jj[mine], 0]) // 2
        for (src, y), row in sorted(pixels.items()):  # one I/O cycle per row written
            m.write_plane(waves0 + src * self.stride + y, row)
        self._tables(m, prog, act, pmy, pmx, lo, hi, masks)
        if prog.params["SIMD"]:
            self._simd_tables(m, prog, act, pmyx, masks)
        m.set_register(13, int(act.sum()))
        events: list[list[tuple]] = [[] for _ in range(k)]
        onehot = prog.planes["ONEHOT"].address
        while self._run() != "halt":
            self.syncs += 1
            i = (m.get_register(5) - waves0) // self.stride
            j = (m.get_register(6) - waves0) // self.stride
            pair, s = m.get_register(10), m.get_register(11) - onehot
            if (ii[pair], jj[pair]) != (i, j) or not act[pair, s]:
                raise RuntimeError(f"packed run: entry ({pair}, {s}) is not pair {i}-{j}")
            events[s].append((m.get_register(12), i, j, m.get_register(9)))
        self._finish()
        return events

    def _simd_tables(self, m, prog, act, pmyx, masks) -> None:
        """ACTIVE row p: the columns of the images with pair p; PMYX row p: in every
        8-PE group of image s the byte my of its pair p (bit b in the group's PE b)."""
        k, w = masks.shape
        w = -(-w // 8) * 8              # whole groups (the machine's PEs are)
        pr = prog.params["PROWS"]
        rows_act = np.zeros((pr, w), bool)
        rows_my = np.zeros((pr, w), bool)
        for s in range(k):
            cols = np.nonzero(masks[s])[0]
            group = np.arange(cols[0], -(-(cols[-1] + 1) // 8) * 8)
            rows_act[:, cols] = act[:pr, s:s + 1] > 0      # not the gaps
            bit = group % 8
            rows_my[:, group] = ((pmyx[:pr, s:s + 1] >> bit[None, :]) & 1) > 0
        m.write_plane(prog.planes["ACTIVE"].address, rows_act)
        m.write_plane(prog.planes["PMYX"].address, rows_my)

    def _tables(self, m, prog, act, pmy, pmx, lo, hi, masks) -> None:
        w = prog.params["COLS"]
        pr, my, mx = prog.params["PROWS"], prog.params["MYBITS"], prog.params["MXBITS"]
        tables = [("PMY", pmy, my), ("PMX", pmx, mx)]
        if not prog.params["SIMD"]:
            tables.append(("ACTIVE", act, 1))
        for name, grid, bits in tables:
            for b in range(bits):
                m.write_plane(prog.planes[name].address + b * pr, ((grid >> b) & 1) > 0)
        if prog.params["METRIC"] == 4:
            from host.pebble_pond.schedules import PATTERNS

            _write_packed(m, prog.planes["PAT"].address,
                          [int(e == "square") for e in PATTERNS[self.metric]], 1,
                          prog.params["PATROWS"], w)
        srows = prog.params["SROWS"]
        lo = np.where(lo > hi, 0, lo)  # planes are never empty; keep the table in range
        _write_packed(m, prog.planes["SRCY"].address, lo, my, srows, w)
        _write_packed(m, prog.planes["SRCY2"].address, hi, my, srows, w)
        m.write_plane(prog.planes["MASKS"].address, masks)
        m.write_plane(prog.planes["MASKALL"].address, masks.any(axis=0)[None, :])


def stats_total(results: Sequence[PondResult]) -> dict:
    """The cost of all the packs behind ``results`` (each pack counted once).

    Parameters
    ----------
    results : sequence of PondResult
        What :func:`run_many` returned.

    Returns
    -------
    dict
        ``cycles``, ``io_cycles``, ``instructions``, ``wall_s``, ``hw_s``, ``packs``,
        ``images``.

    Examples
    --------
    >>> rs = run_many([[(1, 1), (4, 4)], [(2, 2), (3, 7)]], (8, 8), pes=32)
    >>> t = stats_total(rs)
    >>> t["packs"], t["images"], t["cycles"] == rs[0].stats["cycles"]
    (1, 2, True)
    """
    seen: dict[int, dict] = {}
    for r in results:
        seen.setdefault(int(r.stats["pack"]), r.stats)
    tot = {key: sum(s[key] for s in seen.values())
           for key in ("cycles", "io_cycles", "instructions", "wall_s")}
    tot["hw_s"] = tot["cycles"] / CLOCK_HZ
    tot.update(packs=len(seen), images=len(results))
    return tot


def run_stack(stack, options: dict) -> list[PondResult]:
    """:func:`host.pebble_pond.run` on a stack of binary images: packed with
    :func:`run_many` where the options allow it, else one image at a time.

    Packing needs what :func:`run_many` runs: an array metric, no ``frames`` or
    ``arrival`` (wave planes are read from single-image runs), the planes algorithm, and
    binary images of one shape (bool), every image in one pass (no wider than the array,
    its sources within PE memory).
    Otherwise :func:`host.morphology.stacks.pond` runs the images one by one (and
    ``run``'s own checks name what is wrong).

    Parameters
    ----------
    stack : (n, h, w) binary images or a list of them
    options : dict
        ``run``'s keyword arguments (``shape``, ``metric``, ``horizon``, ``pes``, ...).

    Returns
    -------
    list of PondResult
        One per image, in order, with exactly ``run``'s messages for that image;
        ``.stats`` are those of :func:`run_many` (a packed image's cycles are its pack's:
        the stack's cost counts each pack once, at ``slot`` 0) or of ``run``, with
        ``images``, ``packed_runs`` (packs of two or more images in the whole stack) and
        ``max_order`` when it was given.

    Examples
    --------
    >>> imgs = np.zeros((3, 8, 8), bool); imgs[:, 2, 2] = imgs[:, 5, 6] = True
    >>> rs = run_stack(imgs, dict(pes=32))
    >>> [len(r.messages) for r in rs], rs[0].stats["packed_runs"]
    ([1, 1, 1], 1)
    """
    from host.morphology import stacks

    images = [np.asarray(a) for a in stack]
    if not _packable(images, options):
        return stacks.pond(run, stack, **options)
    prog = options.get("progress")
    results = run_many(images, None, metric=options.get("metric", "octagonal"),
                       horizon=options.get("horizon"), pes=options.get("pes", 1024),
                       mem_bits=options.get("mem_bits", 32768),
                       max_cycles=options.get("max_cycles"),
                       progress=None if prog is None else
                       (lambda done, total: prog(f"images {done}/{total} done")))
    packs = len({r.stats["pack"] for r in results if r.stats.get("packed")})
    order = options.get("max_order")
    for r in results:
        r.stats.update(images=len(images), packed_runs=packs, algorithm="planes")
        if order is not None:
            r.messages = [m for m in r.messages if m.waves <= order]
            r.stats["max_order"] = int(order)
    return results


def _packable(images: list[np.ndarray], options: dict) -> bool:
    """Whether :func:`run_many` computes ``run(images, **options)`` (see run_stack)."""
    if options.get("frames") or options.get("arrival"):
        return False
    if options.get("algorithm", "auto") not in ("auto", "planes"):
        return False
    metric = options.get("metric", "octagonal")
    order = options.get("max_order")
    if metric not in METRIC_CODES or (order is not None and order < 0):
        return False
    if len(images) < 2 or any(a.dtype != bool or a.ndim != 2 or a.shape != images[0].shape
                              for a in images):
        return False
    shape = options.get("shape") or images[0].shape
    if tuple(shape) != images[0].shape or shape[1] > options.get("pes", 1024):
        return False
    fit = max_sources(shape, options.get("mem_bits", 32768), metric=metric)
    return all(int(np.count_nonzero(a)) <= fit for a in images)
