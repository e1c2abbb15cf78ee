"""The array programs, as data: ``.asm`` sources and shared ``.inc`` include files.

Found through :mod:`importlib.resources` so that a wheel install works.
"""

from __future__ import annotations

from importlib import resources


def path(name: str):
    """The path of program ``name`` (with or without ``.asm``), or None if there is none."""
    fname = name if name.endswith((".asm", ".inc")) else name + ".asm"
    ref = resources.files(__name__).joinpath(fname)
    return ref if ref.is_file() else None


def names() -> list[str]:
    """The names of all bundled programs."""
    return sorted(p.name[:-4] for p in resources.files(__name__).iterdir()
                  if p.name.endswith(".asm"))
