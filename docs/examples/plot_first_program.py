"""
Write and trace a first program
===============================

The tutorial's first program (``first.asm``: mark the pixels that have a set pixel
directly above them) written to a file, run on a 6 x 8 image with the traced executor,
its trace kept, and its cycles counted per source line. Left: input and output; right:
where the cycles go.

Run: ``python docs/examples/plot_first_program.py OUTDIR``
"""

from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np

from host import run_program
from host.examples import FIRST_ASM
from host.plots import pyplot, save_figure
from host.runner import profile_by_line


def bar() -> np.ndarray:
    """A 6 x 8 image with a vertical bar three pixels long (the tutorial's bar.png)."""
    img = np.zeros((6, 8), bool)
    img[1:4, 2] = True
    return img


def main(out: Path) -> dict:
    """Write, run, trace and profile the program; draw; print and return the numbers."""
    source = out / "first.asm"
    source.write_text(FIRST_ASM, encoding="utf-8")
    img = bar()
    trace = io.StringIO()
    result = run_program(str(source), {"SRC": img}, pes=8, trace=trace, profile=True)
    lines = profile_by_line(result.program, result.profile)
    trace_lines = trace.getvalue().splitlines()
    numbers = {"cycles": result.stats["cycles"], "io_cycles": result.stats["io_cycles"],
               "trace_lines": len(trace_lines),
               "output_pixels": int(result.outputs["DST"].sum())}
    plt = pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), gridspec_kw={"width_ratios": [1, 1.4]})
    both = img.astype(int) + result.outputs["DST"].astype(int)
    cmap = ListedColormap(["#ffffff", "#56b4e9", "#d55e00"])  # Okabe-Ito
    axes[0].imshow(both, cmap=cmap, vmin=0, vmax=2, interpolation="nearest")
    axes[0].set_title("input bar and the output pixels")
    axes[0].set_xlabel("column (PE)")
    axes[0].set_ylabel("row")
    axes[0].legend(handles=[Patch(color="#56b4e9", label="SRC only"),
                            Patch(color="#d55e00", label="SRC and DST (set pixel above)")],
                   loc="lower right", fontsize=8)
    labels = [f"line {line}: {text.strip()[:32]}" for _, line, text, _ in lines]
    cycles = [c for *_, c in lines]
    axes[1].barh(range(len(lines)), cycles, color="#0072b2", label="cycles at this line")
    axes[1].set_yticks(range(len(lines)), labels, fontsize=8)
    axes[1].invert_yaxis()
    axes[1].set_xlabel("cycles")
    axes[1].set_title(f"{result.stats['cycles']} cycles = li + 6 rows x 4 + halt")
    axes[1].legend(loc="lower right", fontsize=8)
    fig.suptitle("first.asm on the emulated AIS-5000, traced and profiled")
    fig.tight_layout()
    save_figure(fig, out / "first_program.png")
    print("first trace lines:")
    for line in trace_lines[:6]:
        print("   ", line)
    for name, value in numbers.items():
        print(f"{name} = {value}")
    for _, line, _, c in lines:
        print(f"line_{line}_cycles = {c}")
    return numbers


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
