"""Assembly source generators for the morphology programs of :mod:`host.morphology`.

Each function here returns the source text of one array program (the language of
docs/asm.md); the wrappers assemble and run it on the emulated machine. Generated programs
follow the conventions of the hand-written ones in ``programs/``:

- a binary image is a plane, row y at ``NAME + y``, with zero guard rows at -1 and ROWS;
- rows run bottom-up: controller register r1 = y + 1 counts ROWS down to 1, so one
  ``loop r1`` instruction is both the row counter and the address index, and row y + dy of
  plane P is the operand ``[P + dy - 1 + r1]``;
- a loop body whose registers rotate roles from row to row is written out once per
  rotation (no register copies); the row loop then costs one cycle per row.

Every pass over the image costs ``setup + per_row * ROWS``; :class:`Source` keeps the
per-row cost of each pass it emits so a program's cycle count has a closed form
(:attr:`Source.cost`), which the tests assert against the emulator.
"""

from __future__ import annotations

from host.morphology.binary_programs import (  # noqa: F401  (re-exported)
    binary_program,
    combine_pass,
    copy_pass,
    distance_program,
    reconstruct_program,
    step,
    translates,
    valid_columns,
)
from host.morphology.grey_programs import (  # noqa: F401
    TT_GE,
    TT_SELECT,
    at_bit,
    grey_copy,
    grey_pair,
    grey_program,
    grey_programs,
    grey_shift,
    grey_step,
    ignores_reflected_border,
)
from host.morphology.source import TT_AND3, TT_MUX, TT_OR3, Source, at, truth_table  # noqa: F401
from host.morphology.thinning import (  # noqa: F401
    SKELETONIZE_TABLE,
    THIN_BITS,
    best_row_order,
    build_bdd,
    neighbourhood_pass,
    skeletonize_tables,
    thin_program,
)


# --- the generated programs shipped in programs/generated/ ----------------------------------------
def shipped_programs() -> dict[str, str]:
    """The generated programs kept as files in ``programs/generated/`` (their source does not depend
    on the image): name -> source text. ``python -m host.morphology.generator`` rewrites them."""
    from host.morphology.thin_tables import G123_LUT, G123P_LUT

    return {
        "reconstruct8": reconstruct_program("square3").text(),
        "reconstruct4": reconstruct_program("cross3").text(),
        "thin": thin_program([G123_LUT, G123P_LUT]).text(),
        "skeletonize": thin_program(skeletonize_tables()).text(),
    }


def cost_model(text: str) -> tuple[int, int]:
    """The (constant, per row) cost model a generated program states in its header."""
    import re

    m = re.search(r"^; cost model: constant (\d+), per row (\d+)$", text, re.M)
    if m is None:
        raise ValueError("not a generated program (no cost model line)")
    return int(m.group(1)), int(m.group(2))


def write_shipped_programs(folder=None) -> list[str]:
    """Write :func:`shipped_programs` into ``programs/generated/``; returns the paths written."""
    import os

    import programs

    folder = folder or os.path.join(os.path.dirname(programs.__file__), "generated")
    paths = []
    for name, text in shipped_programs().items():
        path = os.path.join(folder, f"{name}.asm")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        paths.append(path)
    return paths


if __name__ == "__main__":  # pragma: no cover
    for p in write_shipped_programs():
        print(p)
