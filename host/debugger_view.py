"""A Jupyter display of a machine: every plane of its program as an image (used by
:class:`host.debugger.Debugger`, which re-exports :class:`MachineView`)."""

from __future__ import annotations

import base64
import io

import numpy as np

from ais5000 import Machine
from ais5000.program import Program

__all__ = ["MachineView"]


class MachineView:
    """A Jupyter display of a machine: every plane of the program as an image.

    Parameters
    ----------
    machine : Machine
    program : Program

    Examples
    --------
    >>> from host.debugger import Debugger
    >>> d = Debugger(".plane P, 2\\nhalt", pes=8)
    >>> "<img" in MachineView(d.machine, d.program)._repr_html_()
    True
    """

    def __init__(self, machine: Machine, program: Program):
        self.machine = machine
        self.program = program

    def _png(self, arr: np.ndarray) -> str:
        from PIL import Image

        scale = 255 if arr.dtype == bool else 1
        img = Image.fromarray((arr.astype(np.uint16) * scale).clip(0, 255).astype(np.uint8))
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        return base64.b64encode(buf.getvalue()).decode("ascii")

    def _repr_html_(self) -> str:
        m = self.machine
        cells = []
        io_before = m.state.io_cycles
        for name, p in self.program.planes.items():
            if p.bits == 1:
                arr = m.read_plane(p.address, p.rows, m.pes)
            else:
                arr = m.read_planes(p.address, p.rows + 2, p.rows, m.pes, min(p.bits, 8))
            cells.append(f"<figure style='display:inline-block;margin:4px'>"
                         f"<img src='data:image/png;base64,{self._png(arr)}' "
                         f"style='image-rendering:pixelated;width:{max(64, m.pes)}px'/>"
                         f"<figcaption>{name} ({p.rows} x {m.pes}, {p.bits} bit)"
                         f"</figcaption></figure>")
        m.state.io_cycles = io_before
        head = (f"<p>pc {m.pc}, cycle {m.cycles}, {m.pes} PEs"
                f"{', halted' if m.halted else ''}</p>")
        return head + "".join(cells)
