"""Two more of SciPy's 2-D morphology functions, built as SciPy builds them from the ones
that run on the emulated array.

- :func:`binary_fill_holes`: SciPy's definition, a dilation of an empty image with border
  value 1, under the mask of the background, until it stops changing (the array's
  ``binary_dilation`` with ``iterations=-1``, ``mask`` and ``border_value=1``), then the
  complement.
- :func:`morphological_laplace`: the grey dilation plus the grey erosion (both on the
  array) minus twice the image, in SciPy's order and types.

Examples
--------
>>> import numpy as np
>>> ring = np.zeros((5, 5), bool); ring[1:4, 1:4] = True; ring[2, 2] = False
>>> binary_fill_holes(ring, pes=8).astype(int)[2].tolist()
[0, 1, 1, 1, 0]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from host.morphology.ndimage import binary_dilation
from host.morphology.ndimage_grey import grey_dilation, grey_erosion
from host.morphology.operations import DEFAULT_PES
from host.morphology.stacks import add_stats, nd_stack


def binary_fill_holes(input: Any, structure: Any = None, output: Any = None, origin: Any = 0,
                      *, pes: int = DEFAULT_PES, return_stats: bool = False) -> Any:
    """``scipy.ndimage.binary_fill_holes`` (2-D) on the array.

    Parameters
    ----------
    input : 2-D array, nonzero = object.
    structure : the connectivity (default SciPy's cross), as ``binary_dilation`` takes it.
    output : an array to write the result into, or None.
    origin : the structure's origin, as SciPy.
    pes : PEs of the machine.
    return_stats : also return the run statistics (cycles).

    Returns
    -------
    bool array (or ``output``), or ``(out, stats)``.

    Raises
    ------
    host.errors.UserError
        For what ``binary_dilation`` refuses (a volume, a bad structure or origin).

    Examples
    --------
    >>> import numpy as np
    >>> a = np.ones((3, 3), bool); a[1, 1] = False
    >>> bool(binary_fill_holes(a, pes=8).all())
    True
    """
    nd_stack(input, "binary_fill_holes")          # a volume is refused by this name
    img = np.asarray(input)
    mask = np.logical_not(img)
    reached, stats = binary_dilation(np.zeros(mask.shape, bool), structure, -1, mask, None, 1,
                                     origin, pes=pes, return_stats=True)
    if isinstance(output, np.ndarray):
        np.logical_not(reached, output)
        out = output
    else:
        out = np.logical_not(reached)
    return (out, stats) if return_stats else out


def morphological_laplace(input: Any, size: Any = None, footprint: Any = None,
                          structure: Any = None, output: Any = None, mode: str = "reflect",
                          cval: float = 0.0, origin: Any = 0, *, pes: int = DEFAULT_PES,
                          return_stats: bool = False) -> Any:
    """``scipy.ndimage.morphological_laplace`` (2-D): dilation + erosion - 2 * input.

    The dilation and the erosion run on the array; the sums are taken on the host as SciPy
    takes them (``np.add`` and ``np.subtract`` in the input's or ``output``'s dtype).

    Parameters
    ----------
    input : 2-D grey image.
    size, footprint, structure, mode, cval, origin : as :func:`grey_erosion`.
    output : an array to write the result into, or None.
    pes : PEs of the machine.
    return_stats : also return the run statistics (cycles of both passes).

    Returns
    -------
    array (or ``output``), or ``(out, stats)``.

    Raises
    ------
    host.errors.UserError
        For what the grey functions refuse.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[0, 4, 0, 0]], np.int16)
    >>> morphological_laplace(a, size=(1, 3), pes=8).tolist()
    [[4, -4, 4, 0]]
    """
    nd_stack(input, "morphological_laplace")          # a volume is refused by this name
    img = np.asarray(input)
    rest = dict(mode=mode, cval=cval, origin=origin, pes=pes, return_stats=True)
    hi, s1 = grey_dilation(img, size, footprint, structure, None, **rest)
    if isinstance(output, np.ndarray):
        _, s2 = grey_erosion(img, size, footprint, structure, output, **rest)
        np.add(hi, output, output)
        np.subtract(output, img, output)
        out = np.subtract(output, img, output)
    else:
        lo, s2 = grey_erosion(img, size, footprint, structure, None, **rest)
        np.add(hi, lo, lo)
        np.subtract(lo, img, lo)
        out = np.subtract(lo, img, lo)
    stats = add_stats(add_stats(None, s1), s2)
    return (out, stats) if return_stats else out
