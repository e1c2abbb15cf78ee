"""Beyond one machine: mosaics and batches on Dask, each block or item on an emulated array.

Needs the optional ``[distributed]`` extra (``pip install 'ais5000[distributed]'``: dask,
distributed and zarr).

* :func:`morphology` runs a morphology operation over an image of any size (a NumPy array,
  a ``dask.array`` or a Zarr array, larger than memory if need be) with
  ``dask.array.map_overlap``: every block is padded by the footprint's reach (its halo),
  run on an emulated array, and trimmed, so the result equals the operation on the whole
  image.  At the mosaic's own border no halo is added, so the operation's border
  semantics hold there exactly as for one call.
* :func:`map_items` runs one function over many items (scenes, images, point sets), one
  task each.
* :func:`evolve_islands` runs the genetic algorithm on several islands at once.
* :class:`Session` starts a LocalCluster (``workers=N``) or connects to a scheduler
  (``scheduler=ADDRESS``); :func:`compute` runs a collection on it with progress.

Operations whose reach is not bounded by a footprint (thinning, skeletons,
reconstruction, distance transforms) cannot be cut into independent blocks and are
refused with a message.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from host.errors import UserError

#: Operations that run blockwise, and how far their result reaches, in footprint radii.
BLOCKWISE = {"erode": 1, "dilate": 1, "opening": 2, "closing": 2, "hit_or_miss": 1,
             "grey_erode": 1, "grey_dilate": 1}
#: Operations whose reach depends on the image (refused).
NOT_BLOCKWISE = ("thin", "skeletonize", "reconstruct", "distance")
#: Default block side, in pixels, for arrays given without chunks.
DEFAULT_BLOCK = 1024


def _require_dask() -> Any:
    try:
        import dask.array as da
    except ImportError:  # pragma: no cover - depends on the installed extras
        raise UserError("the distributed features need dask: "
                        "pip install 'ais5000[distributed]'") from None
    return da


def reach(operation: str, footprint: Any = "square:3", miss: Any = None) -> tuple[int, int]:
    """How many rows and columns an operation's result depends on, each side of a pixel.

    Parameters
    ----------
    operation : str
        A name in :data:`BLOCKWISE`.
    footprint : footprint spec, array or Footprint
        As for :mod:`host.morphology`.
    miss : footprint, optional
        The miss footprint of ``hit_or_miss``.

    Returns
    -------
    (int, int)
        The halo depth in rows and columns.

    Raises
    ------
    host.errors.UserError
        For an operation that cannot run blockwise.

    Examples
    --------
    >>> reach("erode", "square:5")
    (2, 2)
    >>> reach("opening", "rectangle:3,7")
    (2, 6)
    """
    if operation in NOT_BLOCKWISE:
        raise UserError(f"{operation}: its result can depend on pixels any distance away, so "
                        "it cannot run block by block; run it on the whole image with "
                        "host.morphology")
    if operation not in BLOCKWISE:
        raise UserError(f"unknown operation {operation!r} (blockwise: {', '.join(BLOCKWISE)})")
    from host.morphology.footprints import as_footprint

    fps = [as_footprint(footprint)] + ([as_footprint(miss)] if miss is not None else [])
    ry = max(_extent(fp.array)[0] for fp in fps)
    rx = max(_extent(fp.array)[1] for fp in fps)
    return BLOCKWISE[operation] * ry, BLOCKWISE[operation] * rx


def _extent(array: np.ndarray) -> tuple[int, int]:
    """The largest offset of a set element from the footprint's centre, per axis."""
    ys, xs = np.nonzero(np.asarray(array))
    if len(ys) == 0:
        return 0, 0
    cy, cx = np.asarray(array).shape[0] // 2, np.asarray(array).shape[1] // 2
    return int(np.abs(ys - cy).max()), int(np.abs(xs - cx).max())


def _as_dask(array: Any, block: int) -> Any:
    da = _require_dask()
    if isinstance(array, da.Array):
        return array
    if isinstance(array, (str, os.PathLike)):
        return da.from_zarr(str(array))
    chunks = getattr(array, "chunks", None)
    if chunks is not None and not isinstance(array, np.ndarray):
        return da.from_array(array, chunks=chunks)
    return da.from_array(np.asarray(array), chunks=(block, block))


def _block_function(operation: str, footprint: Any, miss: Any, pes: int) -> Callable:
    from host import morphology

    fn = getattr(morphology, operation)

    def run(block: np.ndarray) -> np.ndarray:
        if block.size == 0:
            return block
        if operation == "hit_or_miss":
            return fn(block, footprint, miss, pes=pes)
        return fn(block, footprint, pes=pes)

    return run


def morphology(operation: str, array: Any, *, footprint: Any = "square:3", miss: Any = None,
               pes: int = 1024, block: int = DEFAULT_BLOCK) -> Any:
    """A morphology operation over an image of any size, block by block, lazily.

    Parameters
    ----------
    operation : str
        One of :data:`BLOCKWISE` (``erode``, ``dilate``, ``opening``, ``closing``,
        ``hit_or_miss``, ``grey_erode``, ``grey_dilate``).
    array : numpy.ndarray, dask.array.Array, zarr array or path of a Zarr store
        The image (bool for binary operations, uint8 for grey ones).
    footprint, miss
        As for :mod:`host.morphology`.
    pes : int
        PEs of each block's emulated machine.
    block : int
        Block side for arrays that come without chunks.

    Returns
    -------
    dask.array.Array
        The result, lazy: ``.compute()`` it, or store it with ``.to_zarr(path)``.

    Raises
    ------
    host.errors.UserError
        For an operation that cannot run blockwise, or a bad footprint.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy import ndimage
    >>> img = np.random.default_rng(0).random((40, 50)) < 0.7
    >>> out = morphology("erode", img, footprint="square:3", pes=32, block=16)
    >>> bool((out.compute(scheduler="synchronous")
    ...       == ndimage.binary_erosion(img, np.ones((3, 3)))).all())
    True
    """
    ry, rx = reach(operation, footprint, miss)
    arr = _as_dask(array, block)
    if arr.ndim != 2:
        raise UserError(f"the image must be 2-D, not {arr.ndim}-D")
    run = _block_function(operation, footprint, miss, pes)
    dtype = np.dtype(bool) if not operation.startswith("grey") else arr.dtype
    return arr.map_overlap(run, depth={0: ry, 1: rx}, boundary="none", dtype=dtype,
                           trim=True, allow_rechunk=True)


class Session:
    """A Dask client and, when this process started it, its LocalCluster; a context manager.

    Parameters
    ----------
    workers : int, optional
        Worker processes of a new LocalCluster on this machine (one thread each; default:
        the number of cores).
    scheduler : str, optional
        Address of a running scheduler (``tcp://host:8786``) to connect to instead.
    quiet : bool
        Do not print the dashboard link.

    Examples
    --------
    >>> with Session(workers=1, quiet=True) as s:          # doctest: +SKIP
    ...     s.client.submit(sum, [1, 2]).result()
    3
    """

    def __init__(self, *, workers: int | None = None, scheduler: str | None = None,
                 quiet: bool = False) -> None:
        _require_dask()
        import logging

        from distributed import Client, LocalCluster

        logging.getLogger("distributed").setLevel(logging.ERROR)
        self.cluster: Any = None
        if scheduler is not None:
            self.client = Client(scheduler)
        else:
            n = workers if workers is not None else (os.cpu_count() or 1)
            if n < 1:
                raise UserError(f"--workers must be at least 1, not {n}")
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                        dashboard_address=":0", silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        if not quiet:
            print(f"dask dashboard: {self.client.dashboard_link}", flush=True)

    def warm_up(self) -> None:
        """Make every worker import the package and load the compiled executor now, so the
        first blocks do not pay for it."""
        self.client.run(_warm_up)

    def close(self) -> None:
        """Close the client and the LocalCluster it started."""
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _warm_up() -> None:
    from host import morphology

    morphology.erode(np.ones((3, 8), bool), "square:3", pes=8)


def compute(result: Any, dask_client: Any, *, progress: bool = True) -> Any:
    """Persist a dask collection on the cluster with a progress bar over its blocks.

    Parameters
    ----------
    result : dask collection
        For example what :func:`morphology` returns.
    dask_client : distributed.Client
        Where to run.
    progress : bool
        Show a tqdm bar as blocks finish.

    Returns
    -------
    dask collection
        The same collection, computed and held by the workers (``.compute()`` or
        ``.to_zarr()`` it next).
    """
    from distributed import as_completed, futures_of

    persisted = dask_client.persist(result)
    futures = futures_of(persisted)
    bar = _bar(len(futures), progress, unit="block")
    for _ in as_completed(futures):
        bar.update(1)
    bar.close()
    return persisted


def map_items(function: Callable, items: Sequence[Any], *, dask_client: Any,
              progress: bool = True) -> list[Any]:
    """``[function(item) for item in items]``, one Dask task per item, in order.

    Parameters
    ----------
    function : callable
        A picklable function of one item (module-level).
    items : sequence
        The items.
    dask_client : distributed.Client
        Where to run.
    progress : bool
        Show a progress bar (tqdm) as items finish.

    Returns
    -------
    list
        The results, in the order of ``items``.
    """
    from distributed import as_completed

    futures = dask_client.map(function, list(items), pure=False)
    index = {f.key: k for k, f in enumerate(futures)}
    results: list[Any] = [None] * len(futures)
    bar = _bar(len(futures), progress)
    for fut in as_completed(futures):
        results[index[fut.key]] = fut.result()
        bar.update(1)
    bar.close()
    return results


def _bar(total: int, enabled: bool, unit: str = "item") -> Any:
    from tqdm import tqdm

    return tqdm(total=total, disable=not enabled, unit=unit, leave=False)


def _island(args: tuple[Sequence[str], int, dict]) -> Any:
    from host.classifiers import ga

    messages, seed, kwargs = args
    return ga.evolve(list(messages), seed=seed, **kwargs)


def evolve_islands(messages: Iterable[str], *, islands: int, dask_client: Any, seed: int = 0,
                   **kwargs: Any) -> list[Any]:
    """The genetic algorithm on ``islands`` independent populations at once.

    Each island is :func:`host.classifiers.ga.evolve` with seed ``seed * 1000 + k``; there
    is no migration between islands.  Pick the best with
    ``max(result, key=lambda e: e.best_fitness)``.

    Parameters
    ----------
    messages : iterable of str
        The training messages.
    islands : int
        How many populations.
    dask_client : distributed.Client
        Where to run.
    seed : int
        Base seed.
    **kwargs
        Passed to ``evolve`` (``population``, ``generations``, ...).

    Returns
    -------
    list of host.classifiers.ga.Evolution
        One per island, in island order.
    """
    msgs = list(messages)
    jobs = [(msgs, seed * 1000 + k, kwargs) for k in range(islands)]
    return map_items(_island, jobs, dask_client=dask_client, progress=False)
