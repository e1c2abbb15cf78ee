"""Ground truth of a generated scene: the objects' models and poses, and the difficulty."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from host.errors import UserError
from host.scenes.models import Pose

TRUTH_FORMAT = "ais5000-scene-truth"
#: Scene difficulty tags, in the order ``generate`` draws them.
DIFFICULTIES = ("easy", "occlusion", "look-alikes", "clutter", "noise", "empty")


@dataclass
class TruthObject:
    """One object of a scene: its model's name, pose and how much of it is visible.

    Unpacks as ``(model, pose)``.

    Examples
    --------
    >>> model, pose = TruthObject("airliner", Pose(1.0, 2.0, 0.0, 1.0))
    >>> model
    'airliner'
    """

    model: str
    pose: Pose
    visible: float = 1.0
    occluded: bool = False
    border: bool = False

    def __iter__(self):
        return iter((self.model, self.pose))

    def as_dict(self) -> dict:
        """JSON-ready form.

        Returns
        -------
        dict

        Examples
        --------
        >>> TruthObject("a", Pose(0.0, 0.0, 0.0, 1.0)).as_dict()["model"]
        'a'
        """
        return {"model": self.model, "pose": self.pose.as_dict(), "visible": self.visible,
                "occluded": self.occluded, "border": self.border}


@dataclass
class Truth:
    """What a generated scene contains.

    Attributes
    ----------
    seed : int
    size : (rows, columns)
    difficulty : str
        One of :data:`DIFFICULTIES`.
    objects : list of TruthObject
        Library objects (the ones to find).
    distractors : list of TruthObject
        Look-alike shapes that are not library models (``model`` names the model they
        were deformed from, prefixed ``distractor:``): finding a model there is a false
        alarm.
    library : str
        The library the scene was drawn from.

    Examples
    --------
    >>> t = Truth(1, (64, 64), "empty")
    >>> Truth.from_json(t.to_json()).difficulty
    'empty'
    """

    seed: int
    size: tuple
    difficulty: str
    objects: list = field(default_factory=list)
    distractors: list = field(default_factory=list)
    library: str = "default"

    @property
    def records(self) -> list[tuple[str, Pose]]:
        """The objects as ``(model, pose)`` pairs.

        Returns
        -------
        list of (str, Pose)

        Examples
        --------
        >>> Truth(1, (8, 8), "empty").records
        []
        """
        return [(o.model, o.pose) for o in self.objects]

    def to_json(self) -> dict:
        """JSON-ready form (the ``--truth`` file).

        Returns
        -------
        dict

        Examples
        --------
        >>> Truth(1, (8, 8), "empty").to_json()["format"]
        'ais5000-scene-truth'
        """
        return {"format": TRUTH_FORMAT, "version": 1, "seed": self.seed,
                "size": list(self.size), "difficulty": self.difficulty,
                "library": self.library,
                "objects": [o.as_dict() for o in self.objects],
                "distractors": [o.as_dict() for o in self.distractors]}

    @classmethod
    def from_json(cls, obj, *, where: str = "truth JSON") -> Truth:
        """Read :meth:`to_json`'s form.

        Parameters
        ----------
        obj : dict
        where : str
            Named in error messages.

        Returns
        -------
        Truth

        Raises
        ------
        UserError
            Not a truth file, or a record without a model or pose.

        Examples
        --------
        >>> Truth.from_json({"format": "ais5000-scene-truth", "seed": 3, "size": [8, 8],
        ...                  "difficulty": "easy", "objects": []}).seed
        3
        """
        if not isinstance(obj, dict) or obj.get("format") != TRUTH_FORMAT:
            raise UserError(f"{where}: not an {TRUTH_FORMAT} file")

        def records(key):
            out = []
            items = obj.get(key, [])
            if not isinstance(items, list):
                raise UserError(f"{where}: {key!r} must be a list")
            for k, r in enumerate(items):
                if not isinstance(r, dict) or "model" not in r or "pose" not in r:
                    raise UserError(f"{where}: {key}[{k}] needs a model and a pose")
                out.append(TruthObject(str(r["model"]),
                                       Pose.from_dict(r["pose"], where=f"{where}: {key}[{k}]"),
                                       float(r.get("visible", 1.0)),
                                       bool(r.get("occluded", False)),
                                       bool(r.get("border", False))))
            return out

        size = obj.get("size", [0, 0])
        return cls(int(obj.get("seed", 0)), (int(size[0]), int(size[1])),
                   str(obj.get("difficulty", "easy")), records("objects"),
                   records("distractors"), str(obj.get("library", "default")))

    def save(self, path: str | os.PathLike) -> None:
        """Write the truth as JSON, atomically.

        Parameters
        ----------
        path : str or os.PathLike

        Examples
        --------
        >>> import tempfile, pathlib
        >>> f = pathlib.Path(tempfile.mkdtemp()) / "t.json"
        >>> Truth(1, (8, 8), "empty").save(f)
        >>> load_truth(f).size
        (8, 8)
        """
        from host.files import atomic_write_json

        atomic_write_json(path, self.to_json())


def load_truth(path: str | os.PathLike) -> Truth:
    """Read a truth file written by :meth:`Truth.save` (or ``ais5000 scene --truth``).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Truth

    Raises
    ------
    UserError
        Missing file or not a truth file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "t.json"
    >>> Truth(2, (8, 8), "easy").save(f)
    >>> load_truth(f).seed
    2
    """
    p = Path(path)
    if not p.is_file():
        raise UserError(f"truth {p}: no such file")
    try:
        obj = json.loads(p.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise UserError(f"truth {p}: not readable JSON ({exc})") from None
    return Truth.from_json(obj, where=f"truth {p}")
