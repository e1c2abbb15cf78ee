"""Scoring detections against a scene's ground truth."""

from __future__ import annotations

import numpy as np

from host.scenes.models import Model, Pose

#: A detection is right when its model is right and the outline is within this (pixels).
TOLERANCE_PX = 3.0
#: Objects with less of themselves visible than this are optional: finding them is not
#: required, and a right detection of one is not a false alarm.
MIN_VISIBLE = 0.5


def outline_error(model: Model, a: Pose, b: Pose) -> float:
    """Mean distance (pixels) between the model's outline placed by two poses.

    Parameters
    ----------
    model : Model
    a, b : Pose

    Returns
    -------
    float

    Examples
    --------
    >>> m = Model("sq", {"a": [[-5, -5], [5, -5], [5, 5], [-5, 5]]})
    >>> round(outline_error(m, Pose(0.0, 0.0, 0.0, 1.0), Pose(2.0, 0.0, 0.0, 1.0)), 6)
    2.0
    """
    pts = model.outline()
    return float(np.linalg.norm(a.apply(pts) - b.apply(pts), axis=1).mean())


def score(detections, truth, library: dict, *, tolerance: float = TOLERANCE_PX) -> dict:
    """True positives, misses and false alarms of ``detections`` on one scene.

    A required object (at least :data:`MIN_VISIBLE` of it visible) is found by the
    detection of its model with the least outline error below ``tolerance`` (each
    detection used once); other detections are false alarms, except right detections of
    optional objects (ignored).

    Parameters
    ----------
    detections : sequence of objects with ``model`` and ``pose``
    truth : host.scenes.Truth
    library : dict of str -> Model
    tolerance : float

    Returns
    -------
    dict
        ``tp``, ``fn``, ``fp``, ``ignored`` (counts), ``errors`` (outline errors of the
        true positives), ``missed`` (truth indices), ``false`` (detection indices).

    Examples
    --------
    >>> from host.scenes import Truth, TruthObject, load_library
    >>> lib = load_library()
    >>> t = Truth(0, (64, 64), "easy", [TruthObject("light", Pose(30.0, 30.0, 0.0, 1.0))])
    >>> score([TruthObject("light", Pose(31.0, 30.0, 0.0, 1.0))], t, lib)["tp"]
    1
    """
    used = set()
    errors, missed, ignored = [], [], 0
    order = sorted(range(len(truth.objects)), key=lambda k: -truth.objects[k].visible)
    for k in order:
        obj = truth.objects[k]
        best, best_e = None, tolerance
        for j, d in enumerate(detections):
            if j in used or d.model != obj.model:
                continue
            e = outline_error(library[obj.model], d.pose, obj.pose)
            if e < best_e:
                best, best_e = j, e
        required = obj.visible >= MIN_VISIBLE
        if best is not None:
            used.add(best)
            if required:
                errors.append(best_e)
            else:
                ignored += 1
        elif required:
            missed.append(k)
    false = [j for j in range(len(detections)) if j not in used]
    return {"tp": len(errors), "fn": len(missed), "fp": len(false), "ignored": ignored,
            "errors": errors, "missed": missed, "false": false}
