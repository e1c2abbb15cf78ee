"""Object models seen from above (polygons with named parts), poses, and model libraries.

A :class:`Model` is a set of named polygon parts in model coordinates (x to the right,
y down, as image columns and rows; the unit is one pixel at scale 1, the origin near the
object's centre, the nose of an aircraft along +x).  A :class:`Pose` maps model
coordinates to image pixels by a similarity.  A library is a folder of model JSON files;
the bundled one is ``load_library("default")``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from host.errors import UserError

FORMAT_NAME = "ais5000-model"
FORMAT_VERSION = 1
LIBRARY_DIR = Path(__file__).parent / "library"


@dataclass(frozen=True)
class Pose:
    """A similarity from model coordinates to image pixels (x = column, y = row).

    ``image = scale * R(theta) @ model + (x, y)``.

    Examples
    --------
    >>> p = Pose(10.0, 20.0, math.pi / 2, 2.0)
    >>> p.apply([[1.0, 0.0]]).round(9).tolist()
    [[10.0, 22.0]]
    """

    x: float
    y: float
    theta: float
    scale: float

    def apply(self, xy) -> np.ndarray:
        """Map (K, 2) model points to image pixels.

        Parameters
        ----------
        xy : array_like, shape (K, 2)
            Model coordinates.

        Returns
        -------
        numpy.ndarray, shape (K, 2)
            Image (column, row) coordinates.

        Examples
        --------
        >>> Pose(1.0, 2.0, 0.0, 1.0).apply([[0, 0]]).tolist()
        [[1.0, 2.0]]
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        c, s = math.cos(self.theta), math.sin(self.theta)
        r = np.array([[c, -s], [s, c]]) * self.scale
        return xy @ r.T + np.array([self.x, self.y])

    def matrix(self) -> np.ndarray:
        """The 3x3 homogeneous matrix of the pose.

        Returns
        -------
        numpy.ndarray, shape (3, 3)

        Examples
        --------
        >>> Pose(1.0, 2.0, 0.0, 1.0).matrix()[:2, 2].tolist()
        [1.0, 2.0]
        """
        c, s = math.cos(self.theta) * self.scale, math.sin(self.theta) * self.scale
        return np.array([[c, -s, self.x], [s, c, self.y], [0.0, 0.0, 1.0]])

    @classmethod
    def from_matrix(cls, m) -> Pose:
        """The pose of a 2x3 or 3x3 similarity matrix (a shear part is ignored).

        Parameters
        ----------
        m : array_like, shape (2, 3) or (3, 3)

        Returns
        -------
        Pose

        Examples
        --------
        >>> Pose.from_matrix(Pose(3.0, 4.0, 0.5, 1.5).matrix()).scale
        1.5
        """
        m = np.asarray(m, dtype=float)
        a, b = (m[0, 0] + m[1, 1]) / 2, (m[1, 0] - m[0, 1]) / 2
        return cls(float(m[0, 2]), float(m[1, 2]), float(math.atan2(b, a)),
                   float(round(math.hypot(a, b), 12)))

    def as_dict(self) -> dict:
        """The pose as a JSON-ready dict (theta in radians).

        Returns
        -------
        dict

        Examples
        --------
        >>> Pose(1.0, 2.0, 0.0, 1.0).as_dict()
        {'x': 1.0, 'y': 2.0, 'theta': 0.0, 'scale': 1.0}
        """
        return {"x": self.x, "y": self.y, "theta": self.theta, "scale": self.scale}

    @classmethod
    def from_dict(cls, d, *, where: str = "pose") -> Pose:
        """A pose from :meth:`as_dict`'s form.

        Parameters
        ----------
        d : mapping with x, y, theta, scale
        where : str
            Named in the error message.

        Returns
        -------
        Pose

        Raises
        ------
        UserError
            A key is missing or not a finite number, or the scale is not positive.

        Examples
        --------
        >>> Pose.from_dict({"x": 1, "y": 2, "theta": 0, "scale": 1}).x
        1.0
        """
        try:
            vals = [float(d[k]) for k in ("x", "y", "theta", "scale")]
        except (KeyError, TypeError, ValueError):
            raise UserError(f"{where}: needs numbers x, y, theta, scale") from None
        if not all(math.isfinite(v) for v in vals) or vals[3] <= 0:
            raise UserError(f"{where}: x, y, theta must be finite and scale > 0")
        return cls(*vals)


@dataclass
class Model:
    """An object seen from above: named polygon parts in model coordinates.

    Parameters
    ----------
    name : str
    parts : dict of str -> (K, 2) array
        Each part a simple polygon (at least three vertices), model coordinates.
    category : str
        ``aircraft``, ``vehicle``, ``building``, ``storage`` or anything a user chooses.
    description : str

    Examples
    --------
    >>> m = Model("box", {"body": [[-5, -3], [5, -3], [5, 3], [-5, 3]]})
    >>> abs(m.area() - 60) < 5, m.radius() > 5      # rasterised: about 6 % high
    (True, True)
    """

    name: str
    parts: dict
    category: str = "object"
    description: str = ""
    _outline: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise UserError("a model needs a non-empty name")
        if not self.parts:
            raise UserError(f"model {self.name!r}: no parts")
        parts = {}
        for pname, poly in self.parts.items():
            try:
                arr = np.asarray(poly, dtype=float)
            except (TypeError, ValueError):
                raise UserError(f"model {self.name!r}, part {pname!r}: vertices are not "
                                "numbers") from None
            if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 3:
                raise UserError(f"model {self.name!r}, part {pname!r}: a polygon needs at "
                                f"least three (x, y) vertices, got shape {arr.shape}")
            if not np.isfinite(arr).all():
                raise UserError(f"model {self.name!r}, part {pname!r}: vertices must be "
                                "finite")
            parts[str(pname)] = arr
        self.parts = parts

    def mask(self, scale: float = 1.0, margin: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """The silhouette at ``scale`` as a bool image, and the model -> image offset.

        A pixel is in the silhouette when its centre is inside a part (a centre on a left
        or lower edge counts as inside, on a right or upper edge as outside), so the pixel
        count is the area up to the pixels the boundary passes through.

        Parameters
        ----------
        scale : float
            Pixels per model unit.
        margin : int
            Empty pixels around the silhouette.

        Returns
        -------
        mask : (H, W) bool array
        offset : (2,) array
            Image position of the model origin: ``pixel = scale * xy + offset``.

        Examples
        --------
        >>> m = Model("box", {"body": [[-5, -3], [5, -3], [5, 3], [-5, 3]]})
        >>> mask, off = m.mask()
        >>> int(mask.sum()), off.tolist()          # 10 x 6
        (60, [9.0, 7.0])
        """
        from host.scenes.render import fill_polygons

        pts = np.vstack(list(self.parts.values())) * scale
        lo = np.floor(pts.min(axis=0)) - margin
        hi = np.ceil(pts.max(axis=0)) + margin
        shape = (int(hi[1] - lo[1]) + 1, int(hi[0] - lo[0]) + 1)
        offset = -lo
        polys = [p * scale + offset for p in self.parts.values()]
        return fill_polygons(shape, polys, supersample=1) > 0, offset

    def area(self) -> float:
        """Area of the silhouette at scale 1 (pixels; rasterised at 4 pixels a unit).

        Returns
        -------
        float

        Examples
        --------
        >>> Model("sq", {"a": [[0, 0], [10, 0], [10, 10], [0, 10]]}).area() > 90
        True
        """
        mask, _ = self.mask(scale=4.0, margin=2)
        return float(mask.sum()) / 16.0

    def radius(self) -> float:
        """Largest distance of a vertex from the origin.

        Returns
        -------
        float

        Examples
        --------
        >>> Model("sq", {"a": [[0, 0], [3, 0], [3, 4]]}).radius()
        5.0
        """
        return float(np.hypot(*np.vstack(list(self.parts.values())).T).max())

    def outline(self, step: float = 1.0) -> np.ndarray:
        """Points every ``step`` units along the silhouette's outer boundary (model units).

        Parameters
        ----------
        step : float

        Returns
        -------
        numpy.ndarray, shape (K, 2)

        Examples
        --------
        >>> m = Model("box", {"body": [[-5, -3], [5, -3], [5, 3], [-5, 3]]})
        >>> len(m.outline()) > 20
        True
        """
        if self._outline is not None and step == 1.0:
            return self._outline
        from skimage.measure import find_contours

        k = 4.0
        mask, off = self.mask(scale=k, margin=3)
        cs = find_contours(mask.astype(float), 0.5)
        c = max(cs, key=len)[:, ::-1]                    # (x, y) pixels at scale k
        seg = np.linalg.norm(np.diff(c, axis=0), axis=1)
        cum = np.concatenate([[0], np.cumsum(seg)]) / k
        t = np.arange(0, cum[-1], step)
        pts = np.column_stack([np.interp(t, cum, c[:, 0]), np.interp(t, cum, c[:, 1])])
        out = (pts - off) / k
        if step == 1.0:
            self._outline = out
        return out

    def to_json(self) -> dict:
        """The model as a JSON-ready dict (the library file format).

        Returns
        -------
        dict

        Examples
        --------
        >>> Model("t", {"a": [[0, 0], [1, 0], [0, 1]]}).to_json()["format"]
        'ais5000-model'
        """
        return {"format": FORMAT_NAME, "version": FORMAT_VERSION, "name": self.name,
                "category": self.category, "description": self.description,
                "parts": {k: np.round(v, 3).tolist() for k, v in self.parts.items()}}

    @classmethod
    def from_json(cls, obj, *, where: str = "model JSON") -> Model:
        """A model from :meth:`to_json`'s form.

        Parameters
        ----------
        obj : dict
        where : str
            Named in error messages.

        Returns
        -------
        Model

        Raises
        ------
        UserError
            Not a model file, or a part is not a polygon.

        Examples
        --------
        >>> Model.from_json(Model("t", {"a": [[0, 0], [1, 0], [0, 1]]}).to_json()).name
        't'
        """
        if not isinstance(obj, dict) or obj.get("format") != FORMAT_NAME:
            raise UserError(f"{where}: not an {FORMAT_NAME} file (no \"format\": "
                            f"\"{FORMAT_NAME}\")")
        if obj.get("version") != FORMAT_VERSION:
            raise UserError(f"{where}: version {obj.get('version')!r} is not "
                            f"{FORMAT_VERSION}")
        if not isinstance(obj.get("parts"), dict):
            raise UserError(f"{where}: \"parts\" must map part names to polygons")
        try:
            return cls(str(obj.get("name", "")), obj["parts"],
                       str(obj.get("category", "object")), str(obj.get("description", "")))
        except UserError as exc:
            raise UserError(f"{where}: {exc}") from None

    def save(self, path: str | os.PathLike) -> None:
        """Write the model as JSON, atomically.

        Parameters
        ----------
        path : str or os.PathLike

        Examples
        --------
        >>> import tempfile, pathlib
        >>> d = pathlib.Path(tempfile.mkdtemp())
        >>> Model("t", {"a": [[0, 0], [1, 0], [0, 1]]}).save(d / "t.json")
        >>> load_model(d / "t.json").name
        't'
        """
        from host.files import atomic_write_json

        atomic_write_json(path, self.to_json())


def load_model(path: str | os.PathLike) -> Model:
    """A model from a JSON model file, a polygon text file or a binary image.

    Parameters
    ----------
    path : str or os.PathLike
        ``.json``: a model file; ``.txt``/``.csv``: one ``x y`` (or ``x,y``) vertex per
        line, a single polygon; anything else: an image read by :func:`host.images.load_array`
        whose non-zero (or above-mid-grey) pixels are the object.

    Returns
    -------
    Model
        Named after the file stem unless the JSON names it.

    Raises
    ------
    UserError
        Missing or unreadable file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "tri.txt"
    >>> _ = f.write_text("0 0\\n20 0\\n0 10\\n")
    >>> load_model(f).name
    'tri'
    """
    p = Path(path)
    if not p.is_file():
        raise UserError(f"model {p}: no such file")
    suffix = p.suffix.lower()
    if suffix == ".json":
        try:
            obj = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise UserError(f"model {p}: not readable JSON ({exc})") from None
        return Model.from_json(obj, where=f"model {p}")
    if suffix in (".txt", ".csv"):
        rows = []
        for n, line in enumerate(p.read_text().splitlines(), 1):
            line = line.split("#")[0].replace(",", " ").strip()
            if not line:
                continue
            try:
                x, y = (float(v) for v in line.split())
            except ValueError:
                raise UserError(f"model {p}:{n}: expected two numbers 'x y'") from None
            rows.append((x, y))
        return model_from_polygon(p.stem, rows)
    from host.images import load_array

    img = load_array(p)
    return model_from_image(p.stem, img)


def model_from_polygon(name: str, polygon, *, category: str = "object",
                       centre: bool = True) -> Model:
    """A one-part model from a polygon, centred on its vertices' centroid.

    Parameters
    ----------
    name : str
    polygon : (K, 2) array_like
    category : str
    centre : bool
        Move the origin to the mean vertex.

    Returns
    -------
    Model

    Examples
    --------
    >>> model_from_polygon("t", [[0, 0], [30, 0], [0, 30]]).parts["body"][0].tolist()
    [-10.0, -10.0]
    """
    arr = np.asarray(polygon, dtype=float)
    if arr.ndim == 2 and arr.shape[1] == 2 and centre:
        arr = arr - arr.mean(axis=0)
    return Model(name, {"body": arr}, category=category)


def model_from_image(name: str, image, *, category: str = "object",
                     tolerance: float = 0.7) -> Model:
    """A model from a binary silhouette: each connected piece's outer boundary a part.

    Parameters
    ----------
    name : str
    image : (H, W) array_like
        Bool, or grey (pixels above half the maximum are the object).
    category : str
    tolerance : float
        Douglas-Peucker tolerance (pixels) of the boundary polygons.

    Returns
    -------
    Model
        Origin at the silhouette's centroid; one pixel is one model unit.

    Raises
    ------
    UserError
        No object pixels, or not a 2-D image.

    Examples
    --------
    >>> img = np.zeros((20, 30), bool); img[5:15, 5:25] = True
    >>> m = model_from_image("slab", img)
    >>> 150 < m.area() < 260
    True
    """
    import cv2

    img = np.asarray(image)
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2)
    if img.ndim != 2:
        raise UserError(f"model {name!r}: the image must be 2-D, got shape {img.shape}")
    mask = img.astype(bool) if img.dtype == bool else img > (float(img.max()) / 2)
    if not mask.any() or (img.dtype != bool and float(img.max()) <= 0):
        raise UserError(f"model {name!r}: the image has no object pixels")
    ys, xs = np.nonzero(mask)
    cx, cy = xs.mean(), ys.mean()
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_NONE)
    parts = {}
    for k, c in enumerate(sorted(contours, key=lambda c: -cv2.contourArea(c))):
        approx = cv2.approxPolyDP(c, tolerance, True).reshape(-1, 2).astype(float)
        if len(approx) < 3:
            continue
        # pixel centres -> pixel edges: grow the outline by half a pixel around the centre
        centre = approx.mean(axis=0)
        d = approx - centre
        norm = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
        approx = approx + 0.5 * d / norm[:, None]
        parts[f"part{k}"] = approx - [cx, cy]
    if not parts:
        raise UserError(f"model {name!r}: no polygon of three or more vertices found")
    return Model(name, parts, category=category)


def load_library(source="default") -> dict[str, Model]:
    """A model library: name -> :class:`Model`.

    Parameters
    ----------
    source : str, os.PathLike or mapping
        ``"default"`` (the bundled library), a folder of model files (``*.json``,
        ``*.txt``, ``*.csv``, ``*.png``: see :func:`load_model`), or a mapping of names to
        :class:`Model`, polygons or binary silhouettes.

    Returns
    -------
    dict of str -> Model
        Sorted by name.

    Raises
    ------
    UserError
        No such folder, an empty library, or a bad model file.

    Examples
    --------
    >>> lib = load_library("default")
    >>> len(lib) >= 8, "airliner" in lib
    (True, True)
    """
    if isinstance(source, dict):
        out = {}
        for name, item in source.items():
            if isinstance(item, Model):
                out[str(name)] = item
                continue
            arr = np.asarray(item)
            if arr.ndim == 2 and arr.shape[1] == 2 and arr.dtype != bool and len(arr) <= 2000 \
                    and arr.shape[0] != arr.shape[1]:
                out[str(name)] = model_from_polygon(str(name), arr)
            else:
                out[str(name)] = model_from_image(str(name), arr)
        if not out:
            raise UserError("the model library is empty")
        return dict(sorted(out.items()))
    folder = LIBRARY_DIR if str(source) == "default" else Path(source)
    if not folder.is_dir():
        raise UserError(f"model library {source}: no such folder (or use 'default')")
    files = sorted(f for f in folder.iterdir()
                   if f.suffix.lower() in (".json", ".txt", ".csv", ".png", ".pgm", ".npy"))
    models = {}
    for f in files:
        m = load_model(f)
        if m.name in models:
            raise UserError(f"model library {folder}: two models named {m.name!r}")
        models[m.name] = m
    if not models:
        raise UserError(f"model library {folder}: no model files (*.json, *.txt, *.png)")
    return dict(sorted(models.items()))
