"""SciPy's chamfer distance transform in plain Python: the reference of
:mod:`host.morphology.chamfer`.

``scipy.ndimage.distance_transform_cdt`` runs one raster pass of its C routine
(``NI_DistanceTransformOnePass``) over the image, then the same pass over the image
reversed on both axes.  At a pixel whose value is not 0 the pass starts the minimum at the
pixel's own value (-1: not reached yet) and tries, in raster order, the entries of the 3x3
metric before the centre (up-left, up, up-right, left); an entry inside the image whose
pixel is reached (``t >= 0``) replaces the minimum when the minimum is -1 or ``t + 1`` is
strictly smaller, and the pixel then takes that pixel's feature (flat index of the nearest
background pixel).  Outside the image counts as not reached.

Examples
--------
>>> import numpy as np
>>> d, i = reference_cdt(np.array([[1, 1, 0]]), (True, True, True, True))
>>> d.tolist(), i[1].tolist()
([[2, 1, 0]], [[2, 2, 2]])
"""

from __future__ import annotations

import numpy as np

#: The four elements of a 3x3 metric a pass uses, in SciPy's order: (dy, dx) of up-left,
#: up, up-right and left (pass 1; pass 2 uses them on the reversed image).
ELEMENTS = ((-1, -1), (-1, 0), (-1, 1), (0, -1))


def metric_elements(metric: np.ndarray) -> tuple[bool, bool, bool, bool]:
    """The elements of a boolean 3x3 metric that a pass uses (before the centre).

    Parameters
    ----------
    metric : (3, 3) bool array
        The structure as SciPy reads it.

    Returns
    -------
    tuple of 4 bool
        up-left, up, up-right, left (the first four entries in raster order).

    Examples
    --------
    >>> metric_elements(np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool))
    (False, True, False, True)
    """
    flat = np.asarray(metric, bool).ravel()
    return tuple(bool(v) for v in flat[:4])  # type: ignore[return-value]


def reference_pass(dt: np.ndarray, ft: np.ndarray, elements: tuple[bool, ...]) -> None:
    """One raster pass of ``NI_DistanceTransformOnePass``, in place (views allowed).

    Parameters
    ----------
    dt : (H, W) int array
        Distances, -1 not reached, 0 background.
    ft : (H, W) int array
        The features (flat indices of the nearest background pixel).
    elements : tuple of 4 bool
        :func:`metric_elements`.

    Returns
    -------
    None

    Examples
    --------
    >>> dt = np.array([[0, -1, -1]]); ft = np.arange(3).reshape(1, 3)
    >>> reference_pass(dt, ft, (True, True, True, True)); dt.tolist(), ft.tolist()
    ([[0, 1, 2]], [[0, 0, 0]])
    """
    h, w = dt.shape
    use = [e for e, on in zip(ELEMENTS, elements) if on]
    for r in range(h):
        for c in range(w):
            value = int(dt[r, c])
            if value == 0:
                continue
            best, src = value, None
            for dy, dx in use:
                rr, cc = r + dy, c + dx
                t = int(dt[rr, cc]) if 0 <= rr < h and 0 <= cc < w else -1
                if t >= 0 and (best < 0 or t + 1 < best):
                    best, src = t + 1, (rr, cc)
            dt[r, c] = best
            if src is not None:
                ft[r, c] = ft[src]


def reference_cdt(image: np.ndarray, elements: tuple[bool, ...]
                  ) -> tuple[np.ndarray, np.ndarray]:
    """SciPy's two passes in plain Python: distances and indices (2, H, W), both int32.

    Parameters
    ----------
    image : (H, W) array
        Foreground where non-zero.
    elements : tuple of 4 bool
        :func:`metric_elements`.

    Returns
    -------
    (ndarray, ndarray)
        The distances (-1 where no background is reached) and the indices.

    Examples
    --------
    >>> d, i = reference_cdt(np.array([[1, 0, 1]]), (True, True, True, True))
    >>> d.tolist(), i[1].tolist()
    ([[1, 0, 1]], [[1, 1, 1]])
    """
    img = np.asarray(image) != 0
    dt = np.where(img, -1, 0).astype(np.int32)
    ft = np.arange(dt.size, dtype=np.int64).reshape(dt.shape)
    reference_pass(dt, ft, elements)
    reference_pass(dt[::-1, ::-1], ft[::-1, ::-1], elements)
    rows, cols = np.divmod(ft, dt.shape[1])
    return dt, np.stack([rows, cols]).astype(np.int32)
