"""What the photointerpretation pipeline returns: :class:`Detection` and :class:`Detections`."""

from __future__ import annotations

import math
from dataclasses import dataclass

from host.scenes.models import Pose


@dataclass
class Detection:
    """A detected object.

    Attributes
    ----------
    model : str
        The library model's name.
    pose : Pose
        Model coordinates -> image pixels (x = column, y = row); ``pose.apply(xy)``.
    bits : float
        Representation size of the region's features with this model (transform and name
        bits included); NaN for a model found by its silhouette alone (see
        :data:`~host.photointerp.pipeline.FEW_FEATURES`).
    pairs : list of (int, int)
        (model feature, scene feature) correspondences; scene indices refer to
        ``Detections.scene_features`` (empty for a model found by its silhouette alone).
    no_model_bits : float
        The size of the same features with no model.
    region : int
        The region (1-based label) it was found in.
    fit : float
        IoU of the model's silhouette at ``pose`` with the region's pixels near it (the
        silhouette check of :func:`~host.photointerp.pipeline.detect`; NaN when it was
        not made).
    misfit : float
        Fraction of the outline at ``pose`` off the region's edge (the outline check of
        :func:`~host.photointerp.pipeline.detect`,
        :func:`~host.photointerp.fit.outline_misfit`; NaN when it was not made).
    misfit_outside : float
        The part of ``misfit`` outside the region (the rest is inside it).

    Examples
    --------
    >>> d = Detection("airliner", Pose(1.0, 2.0, 0.0, 1.0), 40.0, [(0, 3)], 60.0, 1)
    >>> d.as_dict()["model"], round(d.saving, 1)
    ('airliner', 20.0)
    """

    model: str
    pose: Pose
    bits: float
    pairs: list
    no_model_bits: float = math.nan
    region: int = 0
    fit: float = math.nan
    misfit: float = math.nan
    misfit_outside: float = math.nan

    @property
    def saving(self) -> float:
        """Bits saved against the no-model hypothesis."""
        return self.no_model_bits - self.bits

    def as_dict(self) -> dict:
        """JSON-ready form.

        Returns
        -------
        dict

        Examples
        --------
        >>> Detection("a", Pose(0.0, 0.0, 0.0, 1.0), 1.0, []).as_dict()["pose"]["scale"]
        1.0
        """
        return {"model": self.model, "pose": self.pose.as_dict(), "bits": self.bits,
                "no_model_bits": self.no_model_bits, "pairs": [list(p) for p in self.pairs],
                "region": self.region, "fit": None if math.isnan(self.fit) else self.fit,
                "misfit": None if math.isnan(self.misfit) else self.misfit}


class Detections(list):
    """A list of :class:`Detection` with ``stats`` (timings, array cycles, feature counts)
    and ``scene_features`` (the concatenated region features the pairs index into)."""

    def __init__(self, items=(), stats=None, scene_features=None):
        super().__init__(items)
        self.stats = stats or {}
        self.scene_features = scene_features
