"""The library's models rendered at the scales and angles the pipeline matches, with the
features of each rendering extracted as a scene region's are (:func:`prepare_library`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from host.errors import UserError
from host.photointerp.regionfeatures import DEFAULT_EDGES, check_edges, check_kind, model_features
from host.scenes.models import Model, load_library

#: Scales at which the models are rendered and their features extracted (ratio 1.2);
#: each rendering is matched within SCALE_WINDOW of its scale.
SCALES = (0.6, 0.72, 0.86, 1.03, 1.24, 1.49, 1.79)
SCALE_WINDOW = 1.12
#: Angles (radians) at which the models are rendered too.  The array's skeleton (Zhang
#: and Suen's thinning) is not rotation invariant: an axis-aligned rectangle thins to a
#: bare axis, one turned by 10-60 degrees (but 45) keeps a branch to each corner, so a
#: hangar's skeleton has 3 to 7 features at 0 degrees and 27 at 20.
ROTATIONS = (0.0, math.radians(20.0))


@dataclass
class _Library:
    models: dict
    #: features and offsets of each rendering, keyed by (model name, scale, rotation)
    features: dict = field(default_factory=dict)
    offsets: dict = field(default_factory=dict)
    #: each model's silhouette area at scale 1 (computed once: it rasterises)
    areas: dict = field(default_factory=dict)
    #: the feature kind and edge method the renderings' features were extracted with
    kind: tuple = ("skeleton",)


def library_kind(features: str, edges: str) -> tuple[str, ...]:
    """The features (and edge method) a library is prepared for (the edge method does not
    matter to skeleton features)."""
    return (features,) if features == "skeleton" else (features, edges)


def _rotated(model: Model, angle: float) -> Model:
    """The model turned by ``angle`` radians about its origin."""
    if angle == 0.0:
        return model
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    return Model(model.name, {k: np.asarray(v) @ rot.T for k, v in model.parts.items()},
                 category=model.category, description=model.description)


def _library(library, features: str, rotations=ROTATIONS, edges: str = DEFAULT_EDGES
             ) -> _Library:
    if isinstance(library, _Library):
        return library
    if isinstance(library, str) or hasattr(library, "__fspath__") or isinstance(library, dict):
        models = load_library(library)
    else:
        raise UserError("library must be a library name, a folder or a mapping of names "
                        "to models, polygons or silhouettes")
    lib = _Library(models, areas={name: m.area() for name, m in models.items()},
                   kind=library_kind(features, edges))
    for name, m in models.items():
        for r in rotations:
            turned = _rotated(m, r)
            for g in SCALES:
                try:
                    fs, off = model_features(turned, features, scale=g, edges=edges)
                except UserError:
                    continue
                lib.features[name, g, r], lib.offsets[name, g, r] = fs, off
    return lib


_LIB_CACHE: dict = {}


def prepare_library(library="default", features: str = "skeleton", *,
                    edges: str = DEFAULT_EDGES) -> _Library:
    """Load a library and extract its models' features once (reusable across scenes).

    Parameters
    ----------
    library : str, os.PathLike or mapping
        See :func:`host.scenes.load_library`.
    features : {"skeleton", "edges", "both"}
    edges : {"popeye", "hough"}
        The edge features' extractor (:data:`host.photointerp.regionfeatures.EDGE_METHODS`).

    Returns
    -------
    object
        Pass it to :func:`detect` as ``library``.

    Examples
    --------
    >>> lib = prepare_library("default", "skeleton")
    >>> len(lib.models) >= 8
    True
    """
    check_kind(features)
    check_edges(edges)
    if isinstance(library, str):
        key = (library, features, edges)
        if key not in _LIB_CACHE:
            _LIB_CACHE[key] = _library(library, features, edges=edges)
        return _LIB_CACHE[key]
    return _library(library, features, edges=edges)


def prepared(library, features: str, edges: str) -> _Library:
    """``library`` prepared for ``features`` and ``edges`` (:func:`prepare_library`, or
    ``library`` itself when it is prepared already).

    Raises
    ------
    UserError
        A bad edge method, or a library prepared for other features.

    Examples
    --------
    >>> prepared(prepare_library(), "skeleton", "popeye").kind
    ('skeleton',)
    """
    check_edges(edges)
    lib = library if isinstance(library, _Library) else prepare_library(library, features,
                                                                         edges=edges)
    if lib.kind != library_kind(features, edges):
        raise UserError(f"the library was prepared for {'/'.join(lib.kind)} features, not "
                        f"{'/'.join(library_kind(features, edges))}")
    return lib
