"""An in-memory cache of assembled programs: the same source assembles once per process.

Keyed by the source text, the params, the path, the include path and the model version of
the instruction table; an entry also remembers the (path, mtime, size) of every file its
``.include`` directives read, and the places they looked at and found nothing, and is not
used when one of those files changed or one of those places now holds a file.  At most
:data:`MAX_ENTRIES` programs are kept, least recently used first out.

A hit returns a new :class:`~ais5000.Program` that shares the cached one's read-only words
and its decoded fields and executor plans (so a machine that loads it does not decode or
plan it again) but owns its own lists and dicts: a caller that edits the labels, planes or
params of what it got cannot change what the next caller gets.
"""

from __future__ import annotations

import os
import threading
from collections import OrderedDict

from ais5000 import isa
from ais5000.program import Program

from . import assembler as _assembler

#: Most programs kept.
MAX_ENTRIES = 64

_lock = threading.Lock()
_entries: OrderedDict[tuple, tuple[Program, list[tuple[str, int, int]]]] = OrderedDict()
#: hits and misses since the process started (or :func:`clear`)
stats = {"hits": 0, "misses": 0}


def _key(source: str, params, path, include_path) -> tuple | None:
    try:
        p = None if params is None else tuple(sorted(dict(params).items()))
        if include_path is None or isinstance(include_path, (str, os.PathLike)):
            inc = None if include_path is None else (os.fspath(include_path),)
        else:
            inc = tuple(os.fspath(x) for x in include_path)
        key = (source, p, None if path is None else os.fspath(path), inc,
               isa.MODEL_VERSION, len(isa.INSTRUCTIONS))
        hash(key)
    except (TypeError, ValueError, AttributeError):
        return None  # unusual arguments: assemble without the cache (it reports errors)
    return key


def _unchanged(deps: list[tuple[str, int, int]]) -> bool:
    for real, mtime, size in deps:
        if mtime == -1:
            if os.path.lexists(real):
                return False
            continue
        try:
            info = os.stat(real)
        except OSError:
            return False
        if (info.st_mtime_ns, info.st_size) != (mtime, size):
            return False
    return True


def share(program: Program) -> Program:
    """A program sharing ``program``'s read-only words, decoded fields and plans, with its
    own copies of everything a caller might edit.

    Parameters
    ----------
    program : Program

    Returns
    -------
    Program

    Examples
    --------
    >>> import asm
    >>> a = asm.assemble("x: halt")
    >>> b = share(a)
    >>> b.labels["y"] = 0
    >>> "y" in a.labels, b.words is a.words
    (False, True)
    """
    program.words.flags.writeable = False
    other = Program(words=program.words, locations=list(program.locations),
                    labels=dict(program.labels), planes=dict(program.planes),
                    inputs=list(program.inputs), outputs=list(program.outputs),
                    params=dict(program.params), symbols=dict(program.symbols),
                    name=program.name)
    program.decoded  # noqa: B018 - decode once, in the shared copy
    other._fields = program._fields
    other._decoded = program._decoded
    other._plans = program._plans
    return other


def assemble(source: str, params, path, include_path) -> Program:
    """:func:`asm.assemble` through the cache (see the module docstring).

    Examples
    --------
    >>> import asm
    >>> asm.assemble("halt").words is asm.assemble("halt").words
    True
    """
    key = _key(source, params, path, include_path)
    if key is None:
        return _assembler.assemble(source, params=params, path=path,
                                   include_path=include_path)
    with _lock:
        got = _entries.get(key)
        if got is not None and _unchanged(got[1]):
            _entries.move_to_end(key)
            stats["hits"] += 1
            return share(got[0])
    program, deps = _assembler.assemble_tracked(source, params=params, path=path,
                                                include_path=include_path)
    with _lock:
        stats["misses"] += 1
        _entries[key] = (program, deps)
        _entries.move_to_end(key)
        while len(_entries) > MAX_ENTRIES:
            _entries.popitem(last=False)
        return share(program)


_declared: OrderedDict[tuple, tuple[dict, list[tuple[str, int, int]]]] = OrderedDict()


def declared_params(source: str, path, include_path) -> dict[str, int | None]:
    """:func:`asm.declared_params` through a cache like that of :func:`assemble` (a copy of
    the cached dict).

    Examples
    --------
    >>> declared_params(".param ROWS\\nhalt", None, None)
    {'ROWS': None}
    """
    key = _key(source, None, path, include_path)
    if key is None:
        return _assembler.declared_params(source, path=path, include_path=include_path)
    with _lock:
        got = _declared.get(key)
        if got is not None and _unchanged(got[1]):
            _declared.move_to_end(key)
            return dict(got[0])
    found, deps = _assembler.declared_params_tracked(source, path=path,
                                                     include_path=include_path)
    with _lock:
        _declared[key] = (found, deps)
        while len(_declared) > MAX_ENTRIES:
            _declared.popitem(last=False)
        return dict(found)


def clear() -> None:
    """Forget every cached program and reset :data:`stats`.

    Examples
    --------
    >>> clear(); stats["hits"]
    0
    """
    with _lock:
        _entries.clear()
        _declared.clear()
        stats.update(hits=0, misses=0)
