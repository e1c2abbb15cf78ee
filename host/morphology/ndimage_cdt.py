"""``scipy.ndimage.distance_transform_cdt`` on the emulated array: every keyword, indices too.

SciPy's chamfer transform uses, of its 3x3 metric, only the four entries before the centre
in raster order (up-left, up, up-right, left), read as the raw bytes of the metric's data:
a float ``np.ones((3, 3))`` has the bytes of 1.0 (seven zero bytes, then 0xF0 0x3F), so its
first four are zero and nothing propagates.  This module reads any metric the same way
(native byte order, C order) and runs:

- the chessboard (1, 1, 1, 1) and taxicab (0, 1, 0, 1) elements without indices by
  counting erosions (:func:`host.morphology.distance`, the faster program for them, see
  docs/programs.md);
- everything else, and every call that asks for indices, by the two chamfer passes of
  :mod:`host.morphology.chamfer`, which reproduce SciPy's scan order and tie-breaking.

SciPy's errors are ``UserError`` one-liners with SciPy's wording.  A metric of another rank
than the image, which SciPy's C code does not check (it reads past the metric), is refused.

Examples
--------
>>> import numpy as np
>>> a = np.ones((2, 4), bool); a[0, 0] = False
>>> d, i = distance_transform_cdt(a, "taxicab", return_indices=True, pes=8)
>>> d.tolist(), i[1].tolist()
([[0, 1, 2, 3], [1, 2, 3, 4]], [[0, 0, 0, 0], [0, 0, 0, 0]])
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from host.errors import UserError
from host.morphology import stacks_ops
from host.morphology.chamfer import metric_elements, run_chamfer
from host.morphology.ndimage import _input2d
from host.morphology.operations import DEFAULT_PES, _pes
from host.morphology.operations import distance as _distance
from host.morphology.stacks import add_stats, items, like, nd_stack

_NAME = "distance_transform_cdt"
_CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool)
#: the erosion-counting programs of :func:`host.morphology.distance`, by elements
_COUNTED: dict[tuple[bool, ...], str] = {(True, True, True, True): "chessboard",
                                         (False, True, False, True): "taxicab"}


def _check_args(dt_inplace: bool, ft_inplace: bool, return_distances: bool,
                return_indices: bool) -> None:
    """SciPy's ``_distance_tranform_arg_check``, as one UserError."""
    msgs = []
    if not return_distances and not return_indices:
        msgs.append("at least one of return_distances/return_indices must be True")
    if dt_inplace and not return_distances:
        msgs.append("return_distances must be True if distances is supplied")
    if ft_inplace and not return_indices:
        msgs.append("return_indices must be True if indices is supplied")
    if msgs:
        raise UserError(f"{_NAME}: " + ", ".join(msgs))


def metric_structure(metric: Any, ndim: int = 2) -> np.ndarray:
    """The 3x3 boolean structure SciPy's C code reads from ``metric``.

    Parameters
    ----------
    metric : str or array_like
        'chessboard', 'taxicab' ('cityblock', 'manhattan') or a 3x3 array.
    ndim : int
        The image's rank (2).

    Returns
    -------
    (3, 3) bool array
        Its bytes as booleans (only the first four matter to the transform).

    Raises
    ------
    UserError
        'invalid metric provided', 'metric sizes must be equal to 3' (SciPy's), or a metric
        of another rank or of a non-numeric dtype.

    Examples
    --------
    >>> metric_structure(np.ones((3, 3))).astype(int).tolist()
    [[0, 0, 0], [0, 0, 0], [1, 1, 0]]
    >>> metric_structure("taxicab").astype(int).tolist()
    [[0, 1, 0], [1, 1, 1], [0, 1, 0]]
    """
    if isinstance(metric, str):
        if metric in ("taxicab", "cityblock", "manhattan"):
            return _CROSS.copy()
        if metric == "chessboard":
            return np.ones((3, 3), bool)
        raise UserError(f"metric: invalid metric provided ({metric!r})")
    try:
        m = np.asarray(metric)
    except Exception:
        raise UserError("metric: invalid metric provided") from None
    if any(s != 3 for s in m.shape):
        raise UserError(f"metric: metric sizes must be equal to 3 (shape {m.shape})")
    if m.ndim != ndim:
        raise UserError(f"metric: a {m.ndim}-D metric for a {ndim}-D image (SciPy reads "
                        "past it); give a 3x3 metric")
    if m.dtype != bool and m.dtype.kind not in "iufc":
        raise UserError(f"metric: dtype {m.dtype} is not a number type")
    # SciPy hands the C code the metric in native byte order and C order, and the C code
    # reads its first bytes as booleans
    native = np.ascontiguousarray(m.astype(m.dtype.newbyteorder("="), copy=False))
    return (native.reshape(-1).view(np.uint8)[:m.size] != 0).reshape(m.shape)


def _check_out(distances: Any, indices: Any, shape: tuple[int, ...]) -> None:
    """SciPy's checks of the ``distances`` and ``indices`` arrays."""
    if isinstance(distances, np.ndarray):
        if distances.dtype.type != np.int32:
            raise UserError(f"distances: distances must be of int32 type, not "
                            f"{distances.dtype}")
        if distances.shape != shape:
            raise UserError(f"distances: distances has wrong shape {distances.shape} "
                            f"(the input's is {shape})")
    if isinstance(indices, np.ndarray):
        if indices.dtype.type != np.int32:
            raise UserError(f"indices: indices array must be int32, not {indices.dtype}")
        want = (len(shape), *shape)
        if indices.shape != want:
            raise UserError(f"indices: indices array has wrong shape {indices.shape} "
                            f"(needs {want})")


def _one(img: np.ndarray, elements: tuple[bool, ...], indices: bool, pes: int
         ) -> tuple[np.ndarray, np.ndarray | None, dict]:
    """Distances and (2, H, W) indices (or None) of one boolean image, with stats."""
    name = _COUNTED.get(elements)
    if name is not None and not indices:
        out, stats = _distance(img, name, pes=pes, return_stats=True)
        stats["program"] = f"distance ({name}, erosions counted)"
        return out, None, stats
    dist, feats, stats = run_chamfer(img, elements, pes=pes, indices=indices)
    stats["program"] = "chamfer (two passes)"
    ind = np.stack(feats) if feats is not None else None
    return dist, ind, stats


def _stack(input, elements, indices, pes) -> tuple[Any, Any, dict]:
    """A stack: packed across the PEs for the erosion-counting programs, else one call per
    image; results in the stack's form."""
    name = _COUNTED.get(elements)
    if name is not None and not indices:
        out, stats = _distance(stacks_ops.nonzero(input), name, pes=pes, return_stats=True)
        return out, None, stats
    total: dict | None = None
    dists: list[np.ndarray] = []
    inds: list[np.ndarray] = []
    for img in items(stacks_ops.nonzero(input)):
        d, i, s = _one(np.asarray(img, bool), elements, indices, pes)
        total = add_stats(total, s)
        dists.append(d)
        if i is not None:
            inds.append(i)
    assert total is not None
    return like(input, dists), (like(input, inds) if indices else None), total


def distance_transform_cdt(input, metric="chessboard", return_distances=True,
                           return_indices=False, distances=None, indices=None, *,
                           pes: int = DEFAULT_PES, return_stats: bool = False):
    """``scipy.ndimage.distance_transform_cdt`` (2-D) on the array, indices included.

    Parameters
    ----------
    input : array_like
        2-D; 0 is background.  A stack runs image by image inside
        :func:`host.morphology.stacks.each`.
    metric : str or array_like
        As SciPy: 'chessboard', 'taxicab' ('cityblock', 'manhattan') or a 3x3 array, whose
        raw bytes SciPy reads as booleans.
    return_distances, return_indices : bool
        What to compute (at least one).
    distances : int32 ndarray, optional
        Written in place (then not returned); ``return_distances`` must be True.
    indices : int32 ndarray (2, H, W), optional
        Written in place (then not returned); ``return_indices`` must be True.
    pes : int
        PEs of the machine.
    return_stats : bool
        Also return the run's statistics (``cycles``, ``program``, ...) last.

    Returns
    -------
    distances, indices, both as a tuple, or None (as SciPy), then the stats if asked.

    Raises
    ------
    UserError
        For SciPy's errors (one line, SciPy's wording), images that are not 2-D, and
        metrics of another rank.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.ones((3, 5), bool); a[1, 0] = False
    >>> distance_transform_cdt(a, "taxicab", pes=8).tolist()
    [[1, 2, 3, 4, 5], [0, 1, 2, 3, 4], [1, 2, 3, 4, 5]]
    >>> distance_transform_cdt(a, np.ones((3, 3)), pes=8)[0].tolist()  # SciPy's reading
    [-1, -1, -1, -1, -1]
    """
    t0 = time.perf_counter()
    dt_inplace = isinstance(distances, np.ndarray)
    ft_inplace = isinstance(indices, np.ndarray)
    _check_args(dt_inplace, ft_inplace, return_distances, return_indices)
    pes = _pes(pes)
    stack = nd_stack(input, _NAME)
    if stack and ft_inplace:
        raise UserError(f"{_NAME}: indices= takes one image's array; a stack returns them")
    structure = metric_structure(metric, 2)
    elements = metric_elements(structure)
    want_ind = bool(return_indices)
    if stack:
        dist, ind, stats = _stack(input, elements, want_ind, pes)
        if dt_inplace:
            _check_out(distances, None, np.shape(dist))
    else:
        img = _input2d(input) != 0
        _check_out(distances, indices, img.shape)
        dist, ind, stats = _one(img, elements, want_ind, pes)
    result = []
    if return_distances:
        if dt_inplace:
            distances[...] = dist
        else:
            result.append(dist)
    if want_ind:
        if ft_inplace:
            indices[...] = ind
        else:
            result.append(ind)
    stats["wall_s"] = time.perf_counter() - t0
    out = tuple(result) if len(result) == 2 else (result[0] if result else None)
    return (out, stats) if return_stats else out
