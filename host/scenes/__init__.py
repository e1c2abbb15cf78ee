"""Synthetic aerial scenes for photointerpretation: a model library and a scene generator.

>>> from host.scenes import generate, load_library
>>> lib = load_library("default")
>>> image, truth = generate(7, size=(128, 128), objects=1, difficulty="easy")
>>> image.shape, truth.objects[0].model in lib
((128, 128), True)
"""

from host.scenes.models import (
    Model,
    Pose,
    load_library,
    load_model,
    model_from_image,
    model_from_polygon,
)
from host.scenes.render import fill_polygons, generate, model_coverage
from host.scenes.truth import DIFFICULTIES, Truth, TruthObject, load_truth

__all__ = ["DIFFICULTIES", "Model", "Pose", "Truth", "TruthObject", "fill_polygons",
           "generate", "load_library", "load_model", "load_truth", "model_coverage",
           "model_from_image", "model_from_polygon"]
