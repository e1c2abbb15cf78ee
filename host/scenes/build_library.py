"""The bundled model library, built from a few shape parameters.

``python -m host.scenes.build_library`` rewrites ``host/scenes/library/*.json``.  Aircraft
differ in fuselage length, wing span, wing sweep and chord, and tail; two pairs are close
look-alikes (``airliner`` / ``airliner-stretch``: the same wing on a fuselage 18 % longer;
``fighter`` / ``fighter-delta``: the same fuselage with a swept or a delta wing).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from host.scenes.models import LIBRARY_DIR, Model


def _wing(x_root: float, chord_root: float, chord_tip: float, half_span: float,
          sweep_deg: float, y0: float = 0.0) -> list[np.ndarray]:
    """Left and right wing polygons; x_root is the leading edge at the root."""
    dx = half_span * math.tan(math.radians(sweep_deg))
    right = np.array([[x_root, y0], [x_root - dx, half_span],
                      [x_root - dx - chord_tip, half_span], [x_root - chord_root, y0]])
    left = right * [1, -1]
    return [right, left]


def aircraft(name: str, length: float, width: float, half_span: float, sweep: float,
             chord_root: float, chord_tip: float, wing_x: float, tail_span: float,
             tail_chord: float, tail_sweep: float, *, fin: float = 0.0,
             description: str = "") -> Model:
    """A top view of an aircraft: fuselage, wings, tailplane (and a fin stub)."""
    L, w = length / 2, width / 2
    fuselage = np.array([[L, 0], [L - 0.6 * width * 1.5, -w], [-L + 2, -w * 0.7],
                         [-L, 0], [-L + 2, w * 0.7], [L - 0.6 * width * 1.5, w]])
    rw, lw = _wing(wing_x, chord_root, chord_tip, half_span, sweep, y0=w * 0.5)
    rw[[0, 3], 1] = 0.0
    lw[[0, 3], 1] = 0.0
    rt, lt = _wing(-L + tail_chord + 2, tail_chord, tail_chord * 0.5, tail_span, tail_sweep)
    parts = {"fuselage": fuselage, "right wing": rw, "left wing": lw,
             "right tailplane": rt, "left tailplane": lt}
    if fin:
        parts["fin"] = np.array([[-L + fin + 4, -1.5], [-L + 1, -1.5], [-L + 1, 1.5],
                                 [-L + fin + 4, 1.5]])
    return Model(name, parts, category="aircraft", description=description)


def _rect(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def _disk(cx, cy, r, n=24) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


def default_models() -> list[Model]:
    """The bundled models.

    Returns
    -------
    list of Model

    Examples
    --------
    >>> len(default_models()) >= 8
    True
    """
    ms = [
        aircraft("airliner", 72, 9, 34, 28, 20, 6, 10, 13, 8, 30,
                 description="twin-engine airliner, moderate sweep"),
        aircraft("airliner-stretch", 85, 9, 34, 28, 20, 6, 12, 13, 8, 30,
                 description="look-alike of airliner: the same wing, fuselage 18 % longer"),
        aircraft("bomber", 74, 10, 48, 36, 24, 7, 12, 16, 9, 35,
                 description="long-range bomber: long, strongly swept wing"),
        aircraft("transport", 66, 11, 44, 3, 14, 9, 8, 15, 9, 5, fin=6,
                 description="turboprop transport: straight high-aspect wing"),
        aircraft("fighter", 52, 8, 18, 40, 18, 5, 0, 10, 7, 40,
                 description="fighter: small swept wing, tailplane"),
        aircraft("fighter-delta", 52, 8, 19, 58, 30, 3, 6, 0.1, 0.1, 0,
                 description="look-alike of fighter: delta wing, no tailplane"),
        aircraft("light", 38, 7, 22, 0, 8, 6, 8, 9, 6, 0,
                 description="light aircraft: straight wing, long tailplane arm"),
    ]
    ms[5].parts.pop("right tailplane")
    ms[5].parts.pop("left tailplane")
    ms.append(Model("fuel-truck", {"tank": _rect(-16, -6, 10, 6), "cab": _rect(12, -5, 20, 5),
                                   "hitch": _rect(9, -2, 13, 2)},
                    category="vehicle", description="tanker truck: tank and cab"))
    ms.append(Model("hangar", {"hall": _rect(-45, -30, 45, 30),
                               "annex": _rect(-30, 30, 5, 46),
                               "apron stub": _rect(45, -8, 56, 8)},
                    category="building", description="hangar with an annex and a door apron"))
    ms.append(Model("fuel-tanks", {"tank a": _disk(-24, 0, 14), "tank b": _disk(24, 0, 14),
                                   "pipe": _rect(-12, -2, 12, 2),
                                   "pump house": _rect(-5, 2, 5, 16)},
                    category="storage", description="two storage tanks, pipe and pump house"))
    return ms


def write(folder: str | Path = LIBRARY_DIR) -> list[Path]:
    """Write every default model as ``<name>.json`` in ``folder``.

    Parameters
    ----------
    folder : str or Path

    Returns
    -------
    list of Path

    Examples
    --------
    >>> import tempfile
    >>> len(write(tempfile.mkdtemp())) >= 8
    True
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for m in default_models():
        p = folder / f"{m.name}.json"
        m.save(p)
        out.append(p)
    return out


if __name__ == "__main__":  # pragma: no cover
    for p in write():
        print(p)
