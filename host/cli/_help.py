"""Values the subcommands' ``--help`` shows, kept here so building the parser stays light.

Building the ``ais5000`` parser must not import NumPy, numba, lark, SciPy, OpenCV or
matplotlib (``ais5000 --help`` would take a second).  The values below live in heavier
modules; each is copied here and ``tests/test_cli_imports.py`` checks that every copy
still equals its original, so a change there fails the test instead of the help going
stale.

Examples
--------
>>> DEFAULT_MAX_CYCLES
2000000000
"""

from __future__ import annotations

#: :data:`ais5000.machine.DEFAULT_MAX_CYCLES`
DEFAULT_MAX_CYCLES = 2_000_000_000
#: :data:`host.runner.MAX_CYCLES_LIMIT`
MAX_CYCLES_LIMIT = 10**12
#: :data:`host.runner.TRACED_DEFAULT_MAX_CYCLES`
TRACED_DEFAULT_MAX_CYCLES = 10_000_000

#: :data:`host.pebble_pond.inputs.LIMITS`
POND_LIMITS = {"points": 20000, "pair_points": 3000, "rows": 8192, "cols": 8192,
               "file_bytes": 64 << 20, "frame_bytes": 1 << 30}
#: the keys of :data:`host.pebble_pond.METRICS`, in order
POND_METRICS = ("octagonal", "octagonal-cross-first", "chessboard", "city-block",
                "octagonal-2of5", "octagonal-5of12", "hexadecagonal-x2", "hexadecagonal-x4")
#: :data:`host.pebble_pond.catalogue.PRODUCTS`
POND_PRODUCTS = {
    "gabriel": "GG(k): the edges whose midpoint at most k other waves covered (messages)",
    "vtK": "VT(K), the order-K Voronoi tessellation: the K first waves per pixel (wave "
           "planes)",
    "covariance": "co-variance histogram in (r = meeting step, theta) and in r (messages)",
    "collinear": "near collinear sets of sources (messages' t and theta)",
    "coconvex": "co-convex sets: rings of sources whose waves enclose an empty region (wave "
                "planes)",
    "crossings": "wave crossings clustered into near co-circular groups (wave planes)",
    "triggers": "meeting spikes and lattice regularity as trigger strings (messages)",
}

#: :data:`host.verify.OPS`
VERIFY_OPS = ("erode", "dilate", "hit_or_miss", "opening", "closing", "binary_erosion",
              "binary_dilation", "grey_erosion", "grey_dilation", "thin", "skeletonize",
              "distance_transform_cdt", "executors")
#: :data:`host.verify.DEFAULT_PES`
VERIFY_DEFAULT_PES = 8192

#: :func:`host.examples.describe`
EXAMPLES_DESCRIPTION = "\n".join([
    "horse.png    scikit-image's horse silhouette, binary (328x400)",
    "in.png       the horse at 64x100, binary: the input of prog.asm",
    "bar.png      6x8 binary, a vertical bar: the tutorial's input for first.asm",
    "camera.png   scikit-image's camera at 256x256, grey",
    "first.asm    the tutorial's first program (ROWS from the input, or --param ROWS=6)",
    "bad.asm      a program with a mistake: ais5000 asm bad.asm exits 2",
    "prog.asm     shift down one row, ROWS = 64 by default",
    "tri.json     three points of a triangle on 16x16, for docs/pebble_pond.md",
    "erode3.asm   the language reference's first example, 3x3 square erosion",
    "points.json  12 points (x, y) on a 16x24 image, for ais5000 pond",
    "many.json    1000 points on 1024x1024, for ais5000 pond --algorithm labels",
    "model.png    the horse at half size, dark on light: a model for ais5000 match",
    "scene.png    the horse rotated, scaled, occluded, among coins: a scene",
])

#: :data:`host.classifiers.point_classes.SOURCES`
CLASSIFY_SOURCES = ("auto", "array", "reference")
#: :data:`host.classifiers.ga.CROWDING_POOLS`
CLASSIFY_CROWDING_POOLS = ("all", "accurate")
#: the keys of :data:`host.cli.classify.CLASSES`, in order
CLASSIFY_CLASSES = ("triangles", "vertical-horizontal", "a-or-b", "conjunction")
