"""Photointerpretation end to end: find library objects in aerial scenes by minimum
representation matching of skeleton-graph and edge features computed on the emulated array.

>>> from host.photointerp import detect
>>> from host.scenes import generate
>>> img, truth = generate(5, size=(160, 160), objects=1, clutter=0, difficulty="easy")
>>> [d.model for d in detect(img)] == [o.model for o in truth.objects]
True
"""

from host.photointerp.evaluate import outline_error, score
from host.photointerp.pipeline import (
    Detection,
    Detections,
    detect,
    pose_of,
    prepare_library,
    similarity_lsq,
)

__all__ = ["Detection", "Detections", "detect", "outline_error", "pose_of",
           "prepare_library", "score", "similarity_lsq"]
