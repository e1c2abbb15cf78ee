"""Program files: reading sources and object files, and resolving what ``program`` names.

One rule for every command: the content decides, not the suffix.  An object file is JSON
starting with ``{`` (after white space); anything else is an assembly source.  Files are
bounded (:data:`MAX_PROGRAM_BYTES`) and read with one-line errors.  :mod:`host.runner`
re-exports everything here.
"""

from __future__ import annotations

import inspect
import json
import os
import stat
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import asm
import programs as bundled
from ais5000 import Program
from host.errors import UserError

#: Parameters the runner fills from the inputs' shape when a program declares them.
SHAPE_PARAMS = ("ROWS", "COLS")


#: Largest program file read (source or object file), in bytes.
MAX_PROGRAM_BYTES = 16 << 20
_PATH_SUFFIXES = (".asm", ".aso", ".json", ".inc", ".s", ".txt")


def is_object_text(text: str) -> bool:
    """Whether ``text`` is an object file: JSON starting with ``{`` (after white space).

    Parameters
    ----------
    text : str
        The content of a program file.

    Returns
    -------
    bool
        True for an object file, False for an assembly source.

    Examples
    --------
    >>> is_object_text('  {"format": "ais5000-object"}')
    True
    >>> is_object_text("halt\\n")
    False
    """
    return text.lstrip().startswith("{")


def read_program_text(path: str | os.PathLike) -> str:
    """The text of a program file (source or object file), with one-line errors.

    Parameters
    ----------
    path : str or os.PathLike
        A regular UTF-8 file of at most :data:`MAX_PROGRAM_BYTES` bytes.

    Returns
    -------
    str
        Its content.

    Raises
    ------
    host.errors.UserError
        If the file is missing, a folder or special file, unreadable ("permission
        denied"), too large or not UTF-8.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "a.asm")
    >>> _ = open(p, "w").write("halt\\n")
    >>> read_program_text(p)
    'halt\\n'
    """
    text = os.fspath(path)
    try:
        st = os.stat(text)
        if stat.S_ISDIR(st.st_mode):
            raise UserError(f"{text}: is a folder, not a program")
        if not stat.S_ISREG(st.st_mode):
            raise UserError(f"{text}: not a regular file (programs are read from regular "
                            "files)")
        if st.st_size > MAX_PROGRAM_BYTES:
            raise UserError(f"{text}: the file is {st.st_size} bytes, more than the limit of "
                            f"{MAX_PROGRAM_BYTES} bytes for a program")
        with open(text, "rb") as f:
            data = f.read(MAX_PROGRAM_BYTES + 1)
    except UserError:
        raise
    except FileNotFoundError:
        raise UserError(f"{text}: no such program file") from None
    except PermissionError:
        raise UserError(f"{text}: permission denied") from None
    except OSError as exc:
        raise UserError(f"{text}: cannot read it ({(exc.strerror or str(exc)).lower()})") \
            from None
    except ValueError:  # an embedded NUL character
        raise UserError(f"{text!r}: not a valid path") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UserError(f"{text}: not UTF-8 text (byte {exc.start}); neither an assembly "
                        "source nor an object file") from None


def object_from_text(text: str, where: str) -> Program:
    """An assembled :class:`Program` from the JSON text of an object file.

    Parameters
    ----------
    text : str
        The file's content.
    where : str
        The file's name, for the messages.

    Returns
    -------
    ais5000.Program
        The program.

    Raises
    ------
    host.errors.UserError
        If the text is not JSON or not a valid object file.

    Examples
    --------
    >>> object_from_text("{", "a.aso")
    Traceback (most recent call last):
    ...
    host.errors.UserError: a.aso: not an ais5000 object file (invalid JSON: ... at line 1)
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{where}: not an ais5000 object file (invalid JSON: {exc.msg} at "
                        f"line {exc.lineno})") from None
    except RecursionError:
        raise UserError(f"{where}: not an ais5000 object file (JSON nested too "
                        "deeply)") from None
    try:
        asm.validate_object(data, file=where)
    except asm.AsmError as exc:
        raise UserError(str(exc)) from None
    try:
        return Program.from_dict(data)
    except ValueError as exc:
        raise UserError(f"{where}: {exc}") from None
    except (TypeError, KeyError, AttributeError, IndexError) as exc:
        raise UserError(f"{where}: malformed ais5000 object file ({type(exc).__name__}: "
                        f"{exc})") from None


def include_kwargs(func: Callable[..., Any],
                   include_path: Sequence[str | os.PathLike] | None, *,
                   required: bool = True) -> dict[str, Any]:
    """``{"include_path": [...]}`` for ``func`` when given (``{}`` when None).

    Parameters
    ----------
    func : callable
        The assembler function that will receive it (``asm.assemble`` ...).
    include_path : sequence of paths or None
        The ``-I`` folders.
    required : bool
        Whether ``func`` must take them (else they are left out when it does not).

    Returns
    -------
    dict
        Keyword arguments to pass on.

    Raises
    ------
    host.errors.UserError
        If folders are given but ``func`` takes no ``include_path``.

    Examples
    --------
    >>> include_kwargs(asm.assemble, None)
    {}
    """
    if include_path is None:
        return {}
    try:
        takes = "include_path" in inspect.signature(func).parameters
    except (TypeError, ValueError):
        takes = True
    if not takes and not required:
        return {}
    if not takes:
        raise UserError("--include-dir: this version of the assembler does not search "
                        "include folders (asm.assemble has no include_path)")
    return {"include_path": [os.fspath(d) for d in include_path]}


def _looks_like_path(program: str | os.PathLike) -> bool:
    if isinstance(program, os.PathLike):
        return True
    text = str(program)
    return "\n" not in text and (os.path.sep in text or text.endswith(_PATH_SUFFIXES)
                                 or os.path.lexists(text))


def load_program(program: Program | str | os.PathLike, *,
                 params: Mapping[str, int] | None = None,
                 shape: tuple[int, int] | None = None,
                 include_path: Sequence[str | os.PathLike] | None = None) -> Program:
    """Resolve ``program`` to an assembled :class:`Program`.

    Parameters
    ----------
    program : Program, str or os.PathLike
        A Program; a path to a program file (an assembly source or an ``ais5000 asm``
        object file: the content decides, an object file is JSON starting with ``{``);
        the name of a bundled program (``programs/``); or source text (anything with a
        newline).
    params : mapping, optional
        Values of ``.param`` names.
    shape : (rows, cols), optional
        The inputs' shape: fills ``ROWS`` / ``COLS`` where the source declares them and
        ``params`` does not give them.
    include_path : sequence of paths, optional
        Folders searched for ``.include`` files (passed to the assembler only if given).

    Returns
    -------
    ais5000.Program
        The assembled program.

    Raises
    ------
    host.errors.UserError
        For a missing or unreadable file, an unknown bundled name, params for an object
        file, or ``ROWS``/``COLS`` needed but not known.
    asm.AsmError
        For an error in the source.

    Examples
    --------
    >>> load_program("invert", shape=(4, 8)).name
    'invert.asm'
    >>> len(load_program(".plane P, 1\\nhalt\\n"))
    1
    """
    params = dict(params or {})
    if isinstance(program, Program):
        if params:
            raise UserError("params can only be given with a program's source, not an "
                            "assembled Program")
        return program
    if not isinstance(program, (str, os.PathLike)):
        raise UserError(f"program must be a path, a bundled program name, source text or a "
                        f"Program, not {type(program).__name__}")
    path: str | None = None
    if _looks_like_path(program):
        path = os.fspath(program)
        source = read_program_text(path)
        if is_object_text(source):
            if params:
                raise UserError(f"{path}: an object file is already assembled; --param "
                                "does not apply")
            return object_from_text(source, path)
    elif "\n" not in str(program):
        path, source = _bundled_source(str(program))
    else:
        source = str(program)
    _fill_shape_params(source, path, params, shape, include_path)
    return asm.assemble(source, params=params, path=path,
                        **include_kwargs(asm.assemble, include_path))


#: bundled name -> (path, (inode, mtime_ns, size), text) of its last read
_BUNDLED: dict[str, tuple[str, tuple[int, int, int], str]] = {}
_BUNDLED_MAX = 256


def _bundled_source(name: str) -> tuple[str, str]:
    """(path, text) of bundled program ``name``, read again only when the file changed.

    A call by name used to search the package folders through importlib.resources and
    read the file every time (about half of a small run_program call).  The cached text
    is used while the file's inode, modification time and size are the same (the rule
    of the assembler's cache for include files); otherwise the name is looked up again.
    """
    got = _BUNDLED.get(name)
    if got is not None:
        path, sig, text = got
        try:
            st = os.stat(path)
        except OSError:
            st = None
        if st is not None and (st.st_ino, st.st_mtime_ns, st.st_size) == sig:
            return path, text
        _BUNDLED.pop(name, None)
    ref = bundled.path(name)
    if ref is None:
        raise UserError(f"no program file or bundled program named {name!r} "
                        f"(bundled: {', '.join(bundled.names()) or 'none'})")
    path = str(ref)
    try:
        st = os.stat(path)
    except OSError:  # not a plain file (a zip install): read it through resources
        return path, ref.read_text(encoding="utf-8")
    text = ref.read_text(encoding="utf-8")
    if len(_BUNDLED) >= _BUNDLED_MAX:
        _BUNDLED.clear()
    _BUNDLED[name] = (path, (st.st_ino, st.st_mtime_ns, st.st_size), text)
    return path, text


def _fill_shape_params(source: str, path: str | None, params: dict[str, int],
                       shape: tuple[int, int] | None,
                       include_path: Sequence[str | os.PathLike] | None) -> None:
    declared = asm.declared_params(source, path=path,
                                   **include_kwargs(asm.declared_params, include_path,
                                                   required=False))
    if shape is not None:
        for name, value in zip(SHAPE_PARAMS, shape):
            if name in declared and name not in params:
                params[name] = int(value)
        return
    for name in SHAPE_PARAMS:
        if declared.get(name, 0) is None and name not in params:
            raise UserError(f"{name} comes from the input images' shape and no input image "
                            f"was given: supply the program's inputs, or set {name} "
                            f"(--param {name}=N on the command line)")
