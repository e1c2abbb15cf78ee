"""Example inputs for the commands in the README and the tutorial: ``ais5000 examples DIR``.

Every file is made from data that ships with the installed packages (scikit-image's
bundled images) or is written out here, so the set is the same on every machine.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from host.errors import UserError
from host.files import atomic_write_text
from host.images import save_array

#: The first program of the tutorial: marks the pixels with a set pixel directly above.
FIRST_ASM = """\
; first.asm: mark the pixels that have a set pixel directly above them
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    ld   a, [SRC - 2 + r1]     ; row y - 1 (row -1 is the zero guard row)
        and  a, a, [SRC - 1 + r1]  ; AND row y
        st   [DST - 1 + r1], a
        loop r1, row
        halt
"""

#: The first example of the language reference (docs/asm.md): 3x3 square erosion.
ERODE3_ASM = """\
; erode3.asm: DST = SRC eroded by a 3x3 square (scipy's binary_erosion, border 0)
.param ROWS
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, 0
row:    ld   a, [SRC - 1 + r1]     ; vertical AND of rows y-1, y, y+1
        and  a, a, [SRC + r1]
        and  a, a, [SRC + 1 + r1]
        ld   b, a
        and  b, b, left            ; with the left and right neighbours
        and  a, b, right
        st   [DST + r1], a
        addi r1, r1, 1
        blt  r1, ROWS, row
        halt
"""

#: A program with a fixed size, so that it assembles without ``--param``.
PROG_ASM = """\
; prog.asm: shift an image one row down (row 0 becomes 0); sizes from the input image
.param ROWS, 64
.plane SRC, ROWS
.plane DST, ROWS
.input SRC
.output DST
        li   r1, ROWS
row:    ld   a, [SRC - 2 + r1]
        st   [DST - 1 + r1], a
        loop r1, row
        halt
"""


#: The tutorial's error example: two memory operands in one instruction.
BAD_ASM = """\
; bad.asm: the tutorial's mistake, two memory operands in one instruction
.plane P, 4
and a, [P], [P]
        halt
"""


def _bar() -> np.ndarray:
    img = np.zeros((6, 8), bool)
    img[1:4, 2] = True  # a vertical bar three pixels long
    return img


def _horse() -> np.ndarray:
    from skimage import data

    return ~data.horse()  # the silhouette is False in scikit-image's image


def _in_image() -> np.ndarray:
    from skimage import transform

    small = transform.resize(_horse().astype(float), (64, 100), order=0, anti_aliasing=False)
    return small > 0.5


def _camera() -> np.ndarray:
    from skimage import data, transform

    img = transform.resize(data.camera(), (256, 256), anti_aliasing=True, preserve_range=True)
    return np.clip(img, 0, 255).astype(np.uint8)


def points_json() -> list[list[int]]:
    """The 12 points (x, y) on a 16x24 image that ``points.json`` holds.

    Returns
    -------
    list of [int, int]
        Distinct (x, y) points, in line-scan order.

    Examples
    --------
    >>> pts = points_json()
    >>> len(pts), all(0 <= x < 24 and 0 <= y < 16 for x, y in pts)
    (12, True)
    """
    rng = np.random.default_rng(1989)
    cells = rng.choice(16 * 24, size=12, replace=False)
    return [[int(c % 24), int(c // 24)] for c in sorted(cells)]


def many_json() -> dict:
    """The 1000 random points on 1024x1024 that ``many.json`` holds (the label program's
    example in docs/pebble_pond.md).

    >>> doc = many_json()
    >>> len(doc["points"]), doc["shape"]
    (1000, [1024, 1024])
    """
    rng = np.random.default_rng(0)
    cells = rng.choice(1024 * 1024, size=1000, replace=False)
    return {"points": [[int(c % 1024), int(c // 1024)] for c in cells], "shape": [1024, 1024]}


def _model_and_scene() -> tuple[np.ndarray, np.ndarray]:
    from host.matching.demo import build

    model, scene, _, _ = build(seed=0)
    return model, scene


def _files() -> dict[str, tuple[str, Callable[[Path], None]]]:
    def image(make: Callable[[], np.ndarray]) -> Callable[[Path], None]:
        return lambda path: save_array(path, make())

    def text(body: str) -> Callable[[Path], None]:
        return lambda path: atomic_write_text(path, body)

    def model(path: Path) -> None:
        save_array(path, _model_and_scene()[0])

    def scene(path: Path) -> None:
        save_array(path, _model_and_scene()[1])

    return {
        "horse.png": ("scikit-image's horse silhouette, binary (328x400)", image(_horse)),
        "in.png": ("the horse at 64x100, binary: the input of prog.asm",
                   image(_in_image)),
        "bar.png": ("6x8 binary, a vertical bar: the tutorial's input for first.asm",
                    image(_bar)),
        "camera.png": ("scikit-image's camera at 256x256, grey", image(_camera)),
        "first.asm": ("the tutorial's first program (ROWS from the input, or --param ROWS=6)",
                      text(FIRST_ASM)),
        "bad.asm": ("a program with a mistake: ais5000 asm bad.asm exits 2",
                    text(BAD_ASM)),
        "prog.asm": ("shift down one row, ROWS = 64 by default", text(PROG_ASM)),
        "tri.json": ("three points of a triangle on 16x16, for docs/pebble_pond.md",
                     text("[[8, 4], [5, 5], [9, 5]]\n")),
        "erode3.asm": ("the language reference's first example, 3x3 square erosion",
                       text(ERODE3_ASM)),
        "points.json": ("12 points (x, y) on a 16x24 image, for ais5000 pond",
                        text(json.dumps(points_json()) + "\n")),
        "many.json": ("1000 points on 1024x1024, for ais5000 pond --algorithm labels",
                      text(json.dumps(many_json()) + "\n")),
        "model.png": ("the horse at half size, dark on light: a model for ais5000 match",
                      model),
        "scene.png": ("the horse rotated, scaled, occluded, among coins: a scene", scene),
    }


def names() -> list[str]:
    """The names of the example files.

    Examples
    --------
    >>> "horse.png" in names()
    True
    """
    return list(_files())


def write_examples(folder: str | os.PathLike, *, force: bool = False) -> list[Path]:
    """Write every example file into ``folder``.

    Parameters
    ----------
    folder : str or os.PathLike
        An existing folder.
    force : bool
        Replace example files that are already there (otherwise they are kept).

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    host.errors.UserError
        If ``folder`` is not an existing folder.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     sorted(p.name for p in write_examples(d))[:3]
    ['bad.asm', 'bar.png', 'camera.png']
    """
    out = Path(folder)
    if not out.is_dir():
        raise UserError(f"{out}: not an existing folder")
    written = []
    for name, (_, write) in _files().items():
        path = out / name
        if path.exists() and not force:
            continue
        write(path)
        written.append(path)
    return written


def describe() -> str:
    """One line per example file: its name and what it is.

    Examples
    --------
    >>> describe().splitlines()[0].startswith("horse.png")
    True
    """
    return "\n".join(f"{name:12s} {what}" for name, (what, _) in _files().items())
