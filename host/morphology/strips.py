"""Running morphology programs on images wider than the machine.

Two ways, both exact:

- **Column strips** (:func:`strip_bounds`, :func:`run_strips`): a local program runs once
  per strip, each strip with halos as wide as the operation's reach; the host keeps each
  strip's core.  The strips are independent, so they can run on :data:`WORKERS` threads
  (the emulator's kernel releases the GIL; 1 by default) for images of at least
  :data:`PARALLEL_MIN_PIXELS` pixels; results are put together in strip order, so they do
  not depend on the number of threads.
- **One machine session** (:func:`session_subsections`, :func:`run_session`): the image
  runs in one :func:`host.runner.run_program` call on a machine of ``k`` subsections of
  ``pes`` PEs (model v2, docs/machine.md): the program sees the whole width, the machine
  exchanges the subsections' edge columns through its co-memories, and an array
  instruction costs ``k`` times its cycles plus ``k`` when it reads a neighbour.  Iterative
  operations (thin, skeletonize, distance) use it: in strips they needed one run per strip
  per iteration, or reruns with wider halos.

``operations.py`` re-exports everything here under its old names (``_run_strips`` ...).

Examples
--------
>>> strip_bounds(20, 8, 2)
[(0, 6, 0, 4), (2, 10, 4, 8), (6, 14, 8, 12), (10, 18, 12, 16), (14, 20, 16, 20)]
>>> session_subsections(2048, 1024)
2
"""

from __future__ import annotations

import functools
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

import asm
from ais5000 import isa
from ais5000.state import MAX_PES
from host.errors import UserError
from host.runner import run_program

#: Statistics summed over strips and runs.
SUM_STATS = ("cycles", "instructions", "io_cycles", "wall_s", "hw_s", "io_hw_s")

#: Threads that run independent strips: 1 unless the environment variable
#: ``AIS5000_STRIP_WORKERS`` or :func:`set_workers` says more (at most the cores).  Not 2
#: by default: on the project's shared 2-core machine, 2 threads measured 0.44 to 1.55
#: times the speed of 1 (docs/benchmarks.md, "Both cores"), slower in most runs.
WORKERS = max(1, min(os.cpu_count() or 1, int(os.environ.get("AIS5000_STRIP_WORKERS") or 1)))
#: Images smaller than this (pixels) run their strips in the calling thread: handing a
#: strip to a thread costs more than it saves there (bench/morphology.py --strips).
PARALLEL_MIN_PIXELS = 1 << 16
_pool_lock = threading.Lock()
_pool: ThreadPoolExecutor | None = None
_pool_size = 0


def set_workers(n: int) -> int:
    """Set the number of threads that run independent strips; returns the previous number.

    Parameters
    ----------
    n : int
        1 or more (1: the strips run one after the other in the calling thread).

    Returns
    -------
    int
        The number before.

    Raises
    ------
    host.errors.UserError
        If ``n`` is not a positive int.

    Examples
    --------
    >>> old = set_workers(1); set_workers(old)
    1
    """
    global WORKERS
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise UserError(f"strip workers must be a positive int, not {n!r}")
    old, WORKERS = WORKERS, int(n)
    return old


def _executor(n: int) -> ThreadPoolExecutor:
    global _pool, _pool_size
    with _pool_lock:
        if _pool is None or _pool_size != n:
            if _pool is not None:
                _pool.shutdown(wait=False)
            _pool = ThreadPoolExecutor(max_workers=n, thread_name_prefix="ais5000-strip")
            _pool_size = n
        return _pool


@functools.lru_cache(maxsize=256)
def assembled(source: str, rows: int) -> Any:
    """The program ``source`` assembled with ``ROWS = rows`` (kept for reuse).

    Parameters
    ----------
    source : str
        An assembly source declaring ``.param ROWS``.
    rows : int
        The image's rows.

    Returns
    -------
    ais5000.Program
        The assembled program (the same object for the same arguments).

    Raises
    ------
    asm.AsmError
        For an error in the source.

    Examples
    --------
    >>> len(assembled(".param ROWS\\nhalt", 4))
    1
    """
    return asm.assemble(source, params={"ROWS": rows}, path="<morphology>")


def merge(total: dict | None, stats: dict) -> dict:
    """Add one run's statistics to ``total`` (None: start one); counts the run.

    Parameters
    ----------
    total : dict or None
        The sums so far.
    stats : dict
        One run's ``Result.stats``.

    Returns
    -------
    dict
        ``total`` (a new dict when None), with :data:`SUM_STATS` added and ``runs`` + 1.

    Examples
    --------
    >>> t = merge(None, {"cycles": 5, "pes": 8}); merge(t, {"cycles": 2})["cycles"], t["runs"]
    (7, 2)
    """
    if total is None:
        total = {k: stats[k] for k in SUM_STATS if k in stats}
        total.update(pes=stats.get("pes"), strips=0, runs=0)
    else:
        for k in SUM_STATS:
            total[k] = total.get(k, 0) + stats.get(k, 0)
    total["runs"] += 1
    return total


def run_once(source: str, inputs: dict, outputs: list[str], pes: int,
             subsections: int = 1) -> tuple[list[np.ndarray], dict]:
    """Run ``source`` (``ROWS`` from the inputs) on one machine; (outputs, stats).

    A program with a ``VALID`` input that is not given gets an all-true one.

    Parameters
    ----------
    source : str
        The program.
    inputs : dict
        Plane name -> array (every plane as many rows).
    outputs : list of str
        The planes to read back.
    pes : int
        PEs of the machine (per subsection).
    subsections : int
        Subsections of the machine (1: none).

    Returns
    -------
    (list of ndarray, dict)
        The outputs and the run's statistics.

    Raises
    ------
    host.errors.UserError
        For inputs the runner refuses.

    Examples
    --------
    >>> outs, stats = run_once(".param ROWS\\n.plane SRC, ROWS\\n.plane DST, ROWS\\n.input SRC"
    ...                        "\\n.output DST\\nhalt", {"SRC": np.ones((2, 8), bool)},
    ...                        ["DST"], 8)
    >>> outs[0].shape, stats["cycles"]
    ((2, 8), 1)
    """
    first = next(a for n, a in inputs.items() if n != "VALID")
    rows = first.shape[0]
    program = assembled(source, rows)
    if "VALID" in program.inputs and "VALID" not in inputs:
        inputs = dict(inputs, VALID=np.ones((1, first.shape[1]), bool))
    result = run_program(program, inputs, pes=pes, subsections=subsections)
    return [result.outputs[n] for n in outputs], result.stats


def strip_bounds(width: int, pes: int, halo: int) -> list[tuple[int, int, int, int]]:
    """Column strips for an image ``width`` wide on ``pes`` PEs with ``halo`` columns of
    overlap each side: (input start, input stop, output start, output stop) per strip.

    Parameters
    ----------
    width, pes, halo : int
        Image width, PEs of the machine, columns of overlap each side.

    Returns
    -------
    list of (int, int, int, int)
        One tuple per strip, left to right.

    Raises
    ------
    host.errors.UserError
        If the halos leave no core on ``pes`` PEs.

    Examples
    --------
    >>> strip_bounds(10, 8, 1)
    [(0, 7, 0, 6), (5, 10, 6, 10)]
    """
    if width <= pes:
        return [(0, width, 0, width)]
    core = pes - 2 * halo
    if core < 1:
        raise UserError(f"the operation reaches {halo} columns each side, too far for strips "
                        f"on {pes} PEs; use more PEs")
    out = []
    c0 = 0
    while c0 < width:
        c1 = min(width, c0 + core)
        i0, i1 = max(0, c0 - halo), min(width, c1 + halo)
        out.append((i0, i1, c0, c1))
        c0 = c1
    return out


def _strip_inputs(inputs: dict[str, np.ndarray], bounds: tuple[int, int, int, int], pes: int,
                  pad_value: dict | None, valid: bool) -> dict[str, np.ndarray]:
    i0, i1, _, _ = bounds
    part = {}
    if pad_value and valid:
        part["VALID"] = np.zeros((1, pes), bool)
        part["VALID"][0, :i1 - i0] = True
    for n, a in inputs.items():
        piece = a[:, i0:i1]
        if pad_value and n in pad_value and piece.shape[1] < pes:
            padded = np.full((a.shape[0], pes), pad_value[n], dtype=a.dtype)
            padded[:, :piece.shape[1]] = piece
            piece = padded
        part[n] = np.ascontiguousarray(piece)
    return part


def run_strips(source: str, inputs: dict[str, np.ndarray], outputs: list[str], pes: int,
               halo: int, *, pad_value: dict | None = None,
               valid: bool = True) -> tuple[list[np.ndarray], dict]:
    """Run a local program over column strips; returns (outputs, stats).

    Parameters
    ----------
    source : str
        The program (``ROWS`` is set from the inputs).
    inputs : dict
        Plane name -> (rows, width) array.
    outputs : list of str
        The planes to read back.
    pes : int
        PEs of the machine.
    halo : int
        Columns the program reaches each side.
    pad_value : dict, optional
        Plane name -> value of the columns beyond the image (then a ``VALID`` row marks
        the image's columns, unless ``valid`` is False).
    valid : bool
        Whether to give ``VALID`` with ``pad_value``.

    Returns
    -------
    (list of ndarray, dict)
        The outputs, as wide as the inputs, and the summed statistics (``strips``,
        ``runs``).

    Examples
    --------
    >>> src = (".param ROWS\\n.plane SRC, ROWS\\n.plane DST, ROWS\\n.input SRC\\n.output DST\\n"
    ...        "li r1, ROWS\\nrow: not a, [SRC - 1 + r1]\\nst [DST - 1 + r1], a\\n"
    ...        "loop r1, row\\nhalt")
    >>> (out,), stats = run_strips(src, {"SRC": np.zeros((2, 20), bool)}, ["DST"], 8, 1)
    >>> bool(out.all()), stats["strips"]
    (True, 4)
    """
    width = next(a for n, a in inputs.items() if n != "VALID").shape[1]
    bounds = strip_bounds(width, pes, halo)
    rows = next(a for n, a in inputs.items() if n != "VALID").shape[0]
    assembled(source, rows)  # once, here: the threads then share the assembled program

    def one(b: tuple[int, int, int, int]) -> tuple[list[np.ndarray], dict]:
        return run_once(source, _strip_inputs(inputs, b, pes, pad_value, valid), outputs, pes)

    workers = min(WORKERS, len(bounds)) if rows * width >= PARALLEL_MIN_PIXELS else 1
    done = list(_executor(workers).map(one, bounds)) if workers > 1 else [one(b)
                                                                          for b in bounds]
    total = None
    results: dict[str, np.ndarray | None] = {n: None for n in outputs}
    for (i0, _, c0, c1), (outs, stats) in zip(bounds, done):
        total = merge(total, stats)
        total["strips"] += 1
        for n, o in zip(outputs, outs):
            if results[n] is None:
                results[n] = np.zeros((o.shape[0], width), dtype=o.dtype)
            results[n][:, c0:c1] = o[:, c0 - i0:c1 - i0]  # type: ignore[index]
    assert total is not None
    return [r for r in (results[n] for n in outputs) if r is not None], total


def session_subsections(width: int, pes: int) -> int | None:
    """Subsections of ``pes`` PEs that hold an image ``width`` wide in one machine session,
    or None when no machine can (more than 64 subsections, or more than 8192 columns).

    Parameters
    ----------
    width, pes : int
        Image width and physical PEs.

    Returns
    -------
    int or None
        ``ceil(width / pes)``, or None.

    Examples
    --------
    >>> session_subsections(100, 64), session_subsections(9000, 1024)
    (2, None)
    """
    k = max(1, -(-width // pes))
    if k > isa.MAX_SUBSECTIONS or k * pes > MAX_PES:
        return None
    return k


def run_session(source: str, inputs: dict[str, np.ndarray], outputs: list[str], pes: int, *,
                pad_value: dict | None = None) -> tuple[list[np.ndarray], dict]:
    """Run a program over the whole image in one machine session of subsections.

    Parameters
    ----------
    source : str
        The program (``ROWS`` is set from the inputs).
    inputs : dict
        Plane name -> (rows, width) array.
    outputs : list of str
        The planes to read back.
    pes : int
        Physical PEs of the machine.
    pad_value : dict, optional
        Plane name -> value of the columns beyond the image, which a ``VALID`` row then
        marks.

    Returns
    -------
    (list of ndarray, dict)
        The outputs and the run's statistics, with ``strips`` and ``subsections`` the
        number of subsections.

    Raises
    ------
    host.errors.UserError
        If the image is too wide for one session (see :func:`session_subsections`).

    Examples
    --------
    >>> src = (".param ROWS\\n.plane SRC, ROWS\\n.plane DST, ROWS\\n.input SRC\\n.output DST\\n"
    ...        "li r1, ROWS\\nrow: not a, [SRC - 1 + r1]\\nst [DST - 1 + r1], a\\n"
    ...        "loop r1, row\\nhalt")
    >>> (out,), stats = run_session(src, {"SRC": np.zeros((2, 20), bool)}, ["DST"], 8)
    >>> bool(out.all()), stats["subsections"], stats["cycles"]  # li; 2 x (3 + 3 + 1); halt
    (True, 3, 16)
    """
    width = next(a for n, a in inputs.items() if n != "VALID").shape[1]
    k = session_subsections(width, pes)
    if k is None:
        raise UserError(f"an image {width} columns wide does not fit one machine session of "
                        f"{pes} PEs (at most {isa.MAX_SUBSECTIONS} subsections, "
                        f"{MAX_PES} columns)")
    part = _strip_inputs(inputs, (0, width, 0, width), k * pes, pad_value, True)
    outs, stats = run_once(source, part, outputs, pes, subsections=k)
    total = merge(None, stats)
    total["strips"] = k
    total["subsections"] = k
    return [o[:, :width] for o in outs], total
