"""Mathematical morphology on the emulated AIS-5000, binary and grey level.

Every function here takes a NumPy image (and a footprint where it has one), runs an array
program on the emulated machine and returns a NumPy array; ``return_stats=True`` returns
``(array, stats)`` with the exact cycle count.  The footprints live in
:mod:`host.morphology.footprints`, the program generator in
:mod:`host.morphology.generator`.

>>> import numpy as np
>>> from host import morphology
>>> morphology.erode(np.ones((3, 4), bool)).astype(int).tolist()
[[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 0]]
"""

from host.morphology.ndimage import (
                                        binary_closing,
                                        binary_dilation,
                                        binary_erosion,
                                        binary_hit_or_miss,
                                        binary_opening,
                                        binary_propagation,
)
from host.morphology.ndimage_grey import (
                                        black_tophat,
                                        distance_transform_cdt,
                                        grey_closing,
                                        grey_dilation,
                                        grey_erosion,
                                        grey_opening,
                                        morphological_gradient,
                                        white_tophat,
)
from host.morphology.ndimage_more import binary_fill_holes, morphological_laplace
from host.morphology.operations import (
                                        DEFAULT_PES,
                                        binary_image,
                                        closing,
                                        dilate,
                                        distance,
                                        erode,
                                        grey_dilate,
                                        grey_erode,
                                        grey_image,
                                        hit_or_miss,
                                        opening,
                                        reconstruct,
                                        strip_bounds,
)
from host.morphology.thin_ops import skeletonize, thin

#: SciPy's names (scipy.ndimage), run on the emulated array
NDIMAGE = ["binary_closing", "binary_dilation", "binary_erosion", "binary_fill_holes",
           "binary_hit_or_miss",
           "binary_opening", "binary_propagation", "black_tophat", "distance_transform_cdt",
           "grey_closing", "grey_dilation", "grey_erosion", "grey_opening",
           "morphological_gradient", "morphological_laplace", "white_tophat"]

__all__ = ["DEFAULT_PES", "binary_closing", "binary_dilation", "binary_erosion",
           "binary_fill_holes", "binary_hit_or_miss", "binary_image", "binary_opening",
           "binary_propagation",
           "black_tophat", "closing", "dilate", "distance", "distance_transform_cdt", "erode",
           "grey_closing", "grey_dilate", "grey_dilation", "grey_erode", "grey_erosion",
           "grey_image", "grey_opening", "hit_or_miss", "morphological_gradient",
           "morphological_laplace", "opening",
           "reconstruct", "skeletonize", "strip_bounds", "thin", "white_tophat"]
assert set(NDIMAGE) <= set(__all__)
