"""Checking and reading ``ais5000 asm -o`` object files (JSON of ``Program.to_dict()``).

:func:`validate_object` checks every field of a decoded object before
``Program.from_dict`` builds from it; :func:`read_object` reads a file with a size limit,
parses the JSON and validates it.  Both raise :class:`ObjectFileError`, which is an
:class:`asm.AsmError` *and* a ``ValueError``, naming the file and the field.
"""

from __future__ import annotations

import json
import os
import re
import stat

from ais5000 import isa
from ais5000.program import Program

from .assembler import MAX_WORDS
from .errors import AsmError
from .parser import INT_MAX, INT_MIN

#: Largest object file read, in bytes.
MAX_OBJECT_BYTES = 16 * 1024 * 1024
_WORD = re.compile(r"[0-9a-fA-F]{1,16}\Z")


class ObjectFileError(AsmError, ValueError):
    """A file that is not a valid object file: ``str()`` is ``file: field 'x': problem``."""


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _describe(value) -> str:
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class _Checker:
    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, field: str, problem: str) -> ObjectFileError:
        return ObjectFileError(f"object file field '{field}': {problem}", file=self.file)

    def typed(self, value, kind: type, field: str, what: str):
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            raise self.fail(field, f"expected {what}, got {_describe(value)}")
        return value

    def integer(self, value, field: str, low: int = INT_MIN, high: int = INT_MAX) -> int:
        if not _is_int(value):
            raise self.fail(field, f"expected an integer, got {_describe(value)}")
        if not low <= value <= high:
            raise self.fail(field, f"value {_describe(value)} out of range ({low}..{high})")
        return value

    def name_map(self, obj: dict, key: str, low: int = INT_MIN, high: int = INT_MAX) -> None:
        mapping = self.typed(obj.get(key, {}), dict, key, "a map of name to integer")
        for name, value in mapping.items():
            self.integer(value, f"{key}.{name}", low, high)


def validate_object(obj, *, file: str = "<object>") -> None:
    """Check a decoded object file field by field.

    Parameters
    ----------
    obj : object
        What ``json.load`` returned for the file.
    file : str
        The file's name, for messages.

    Raises
    ------
    ObjectFileError
        At the first bad field: wrong format or version, a word that is not 1..16 hex
        digits or does not decode, a list where a map belongs, a negative or huge plane
        address, counts that disagree, more than ``MAX_WORDS`` words.

    Examples
    --------
    >>> import asm
    >>> from asm.objfile import validate_object
    >>> obj = asm.assemble("halt").to_dict()
    >>> validate_object(obj)
    >>> obj["words"] = ["-1"]
    >>> validate_object(obj, file="x.aso")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    asm.objfile.ObjectFileError: x.aso: object file field 'words[0]': expected 1..16 hex ...
    """
    c = _Checker(file)
    _check_header(c, obj)
    words = _check_words(c, obj)
    _check_locations(c, obj, len(words))
    labels = c.typed(obj.get("labels"), dict, "labels", "a map of label to address")
    for name, value in labels.items():
        c.integer(value, f"labels.{name}", 0, len(words))
    planes = _check_planes(c, obj)
    for key in ("inputs", "outputs"):
        marked = c.typed(obj.get(key), list, key, "a list of plane names")
        for i, name in enumerate(marked):
            if not isinstance(name, str) or name not in planes:
                raise c.fail(f"{key}[{i}]", f"expected the name of a plane, got {_describe(name)}")
    c.typed(obj.get("params"), dict, "params", "a map of name to integer")
    c.name_map(obj, "params")
    c.name_map(obj, "symbols")


def _check_header(c: _Checker, obj) -> None:
    """The top level is a map with the object format, a known version and maybe a name."""
    if not isinstance(obj, dict):
        raise c.fail("(top level)", f"expected a map (a JSON object), got {_describe(obj)}")
    if obj.get("format") != Program.OBJECT_FORMAT:
        raise c.fail("format", f"expected {Program.OBJECT_FORMAT!r}, got "
                               f"{_describe(obj.get('format'))}")
    if not _is_int(obj.get("version")) or obj["version"] not in Program.OBJECT_VERSIONS:
        raise c.fail("version", f"expected 1 or {Program.OBJECT_VERSION}, got "
                                f"{_describe(obj.get('version'))}")
    if "name" in obj:
        c.typed(obj["name"], str, "name", "a string")


def _check_words(c: _Checker, obj: dict) -> list:
    """The ``words``: at most MAX_WORDS hex strings, each an instruction of the version."""
    words = c.typed(obj.get("words"), list, "words", "a list of 16-hex-digit strings")
    if len(words) > MAX_WORDS:
        raise c.fail("words", f"{len(words)} words; at most {MAX_WORDS}")
    for i, word in enumerate(words):
        if not isinstance(word, str) or not _WORD.match(word):
            raise c.fail(f"words[{i}]", f"expected 1..16 hex digits, got {_describe(word)}")
        try:
            isa.decode(int(word, 16))
        except isa.EncodingError as exc:
            raise c.fail(f"words[{i}]", f"not an instruction word ({exc})") from None
        if obj["version"] == 1 and int(word, 16) >> 56 >= isa.BYTE_FIRST:
            raise c.fail(f"words[{i}]", f"opcode {int(word, 16) >> 56:#04x} is a model v2 "
                                        "instruction; a version 1 object file cannot hold it")
    return words


def _check_locations(c: _Checker, obj: dict, n_words: int) -> None:
    """The ``locations``: one [file, line, column, text] per word."""
    locations = c.typed(obj.get("locations"), list, "locations",
                        "a list of [file, line, column, text]")
    if len(locations) != n_words:
        raise c.fail("locations", f"{len(locations)} locations for {n_words} words "
                                  "(one per word)")
    for i, loc in enumerate(locations):
        where = f"locations[{i}]"
        if not isinstance(loc, list) or len(loc) != 4:
            raise c.fail(where, f"expected [file, line, column, text], got {_describe(loc)}")
        c.typed(loc[0], str, where + "[0]", "a file name")
        c.integer(loc[1], where + "[1]", 0)
        c.integer(loc[2], where + "[2]", 0)
        c.typed(loc[3], str, where + "[3]", "the source text")


def _check_planes(c: _Checker, obj: dict) -> dict:
    """The ``planes``: each [address, rows, bits] inside the 64-bit address range."""
    planes = c.typed(obj.get("planes"), dict, "planes", "a map of plane to [address, rows, bits]")
    for name, value in planes.items():
        where = f"planes.{name}"
        if not isinstance(value, list) or len(value) != 3:
            raise c.fail(where, f"expected [address, rows, bits], got {_describe(value)}")
        address = c.integer(value[0], where + "[0] (address)", 1)
        rows = c.integer(value[1], where + "[1] (rows)", 1)
        bits = c.integer(value[2], where + "[2] (bits)", 1, 64)
        if address - 1 + bits * (rows + 2) > INT_MAX:
            raise c.fail(where, "the plane ends past the 64-bit address range")
    return planes


def read_object(path) -> Program:
    """Read, check and load the object file at ``path``.

    Only a regular file of at most :data:`MAX_OBJECT_BYTES` is read.

    Raises
    ------
    ObjectFileError
        If it cannot be read, is not JSON, or fails :func:`validate_object`.
    """
    file = os.fspath(path)
    try:
        info = os.stat(file)
        if not stat.S_ISREG(info.st_mode):
            raise ObjectFileError("not a regular file", file=file)
        with open(file, "rb") as fh:
            data = fh.read(MAX_OBJECT_BYTES + 1)
    except OSError as exc:
        raise ObjectFileError(f"cannot read it ({exc.strerror or exc})", file=file) from None
    if len(data) > MAX_OBJECT_BYTES:
        raise ObjectFileError(f"object file too large (more than {MAX_OBJECT_BYTES} bytes)",
                              file=file)
    try:
        obj = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise ObjectFileError("not an ais5000 object file (not UTF-8 text)", file=file) from None
    except json.JSONDecodeError as exc:
        raise ObjectFileError(f"not an ais5000 object file (invalid JSON: {exc.msg} at line "
                              f"{exc.lineno})", file=file) from None
    except (RecursionError, ValueError) as exc:
        what = "nested too deeply" if isinstance(exc, RecursionError) else "a number too long"
        raise ObjectFileError(f"not an ais5000 object file (JSON {what})", file=file) from None
    validate_object(obj, file=file)
    try:
        program = Program.from_dict(obj)
    except ValueError as exc:  # pragma: no cover - validate_object checks what from_dict needs
        raise ObjectFileError(str(exc), file=file) from None
    return program
