"""The array programs, as data: ``.asm`` sources and shared ``.inc`` include files.

Hand-written programs live here; programs made by :mod:`host.morphology.generator` live
in ``generated/`` and are found by name the same way.  Found through
:mod:`importlib.resources` so that a wheel install works.
"""

from __future__ import annotations

from importlib import resources
from importlib.abc import Traversable

#: The folders searched for a program name, in order.
FOLDERS = ("", "generated")


def _folder(sub: str) -> Traversable:
    root = resources.files(__name__)
    return root.joinpath(sub) if sub else root


def path(name: str) -> Traversable | None:
    """The path of program ``name`` (with or without ``.asm``), or None if there is none.

    Examples
    --------
    >>> path("copy").name
    'copy.asm'
    >>> path("thin").parent.name
    'generated'
    >>> path("no such program") is None
    True
    """
    fname = name if name.endswith((".asm", ".inc")) else name + ".asm"
    if "/" in fname or "\\" in fname:
        return None
    for sub in FOLDERS:
        ref = _folder(sub).joinpath(fname)
        if ref.is_file():
            return ref
    return None


def names() -> list[str]:
    """The names of all bundled programs, hand-written and generated.

    Examples
    --------
    >>> {"copy", "thin"} <= set(names())
    True
    """
    return sorted(p.name[:-4] for sub in FOLDERS for p in _folder(sub).iterdir()
                  if p.name.endswith(".asm"))
