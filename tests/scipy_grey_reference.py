"""SciPy's grey erosion / dilation as a test reference, around one SciPy defect.

SciPy 1.17's N-D minimum / maximum filter (``NI_InitFilterOffsets``) reads outside its
input for ``mode="reflect"`` (and ``"grid-mirror"``, the same rule) at offsets that are
negative multiples of twice the axis length, from four times it on: a 2-row image eroded
by a 17-row footprint reads index -8 as whatever memory lies there (a denormal like
1.6e-322, or 0), not the row the reflect rule names.  Only footprints whose reach is at
least four times the image's side along an axis get there.  For those axes this
reference first pads the image by the reach (``np.pad(mode="symmetric")``, the reflect
rule, repeated), so that SciPy reads only inside the padded image, and crops the result;
every other case is SciPy's call as it is.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

#: the modes whose offsets SciPy maps wrongly far outside a short axis
BAD_MODES = ("reflect", "grid-mirror")


def reach(shape: tuple[int, ...], origin) -> list[int]:
    """The largest offset (either way) a footprint of ``shape`` with ``origin`` reads."""
    origins = np.broadcast_to(np.asarray(origin, int), (len(shape),))
    out = []
    for s, o in zip(shape, origins):
        c = s // 2 + int(o)
        out.append(max(c, s - 1 - c))
    return out


def scipy_grey(name: str, image: np.ndarray, **kw) -> np.ndarray:
    """``getattr(scipy.ndimage, name)(image, **kw)``, padded first where SciPy would read
    outside the image (see the module's description)."""
    fn = getattr(ndi, name)
    mode = kw.get("mode", "reflect")
    shape = next((np.shape(kw[k]) for k in ("footprint", "structure") if
                  kw.get(k) is not None), None)
    if shape is None and kw.get("size") is not None:
        shape = tuple(np.broadcast_to(kw["size"], (image.ndim,)))
    if mode not in BAD_MODES or shape is None:
        return fn(image, **kw)
    r = reach(tuple(shape), kw.get("origin", 0))
    pad = [(ri, ri) if ri >= 4 * n else (0, 0) for ri, n in zip(r, image.shape)]
    if not any(p for p, _ in pad):
        return fn(image, **kw)
    out = fn(np.pad(image, pad, mode="symmetric"), **kw)
    return out[tuple(slice(p, p + n) for (p, _), n in zip(pad, image.shape))]
