"""The AIS-5000 assembler: source text to :class:`ais5000.Program`, and back.

The language is docs/asm.md (the core language plus ``.rept`` and ``.word``); the
grammar is ``asm/grammar.lark``; every mnemonic, operand kind and encoding field comes from
the one instruction table :mod:`ais5000.isa`.

Examples
--------
>>> import asm
>>> program = asm.assemble('''
... .param ROWS
... .plane SRC, ROWS
... .input SRC
...         li   r1, 0
... row:    ld   a, [SRC + r1]
...         addi r1, r1, 1
...         blt  r1, ROWS, row
...         halt
... ''', params={"ROWS": 4})
>>> len(program), program.labels["row"], program.planes["SRC"].address
(5, 1, 1)
"""

from __future__ import annotations

import os

from ais5000.program import Program

from . import assembler as _assembler
from . import cache as _cache
from .disasm import disassemble, listing
from .errors import AsmError
from .objfile import ObjectFileError, read_object, validate_object

__all__ = ["AsmError", "ObjectFileError", "Program", "assemble", "assemble_file",
           "declared_params", "disassemble", "listing", "read_object", "validate_object"]


def assemble(source: str, *, params: dict | None = None, path=None,
             include_path=None) -> Program:
    """Assemble source text into a program.

    Parameters
    ----------
    source : str
        The program text.
    params : dict of str to int, optional
        Values for the ``.param`` names the program declares (``ROWS`` ...).  A name the
        program does not declare is an error.
    path : str or path-like, optional
        Where the text came from: used in messages and locations, and its folder is the
        first place ``.include`` looks (text without a path has no such folder).
    include_path : sequence of str or path-like, optional
        More folders ``.include`` may read from, searched in order after the including
        file's folder and before the bundled programs (the command line's ``-I DIR``).
        A single path is taken as a one-folder list; each must be an existing folder.
        An include name must be relative and, with symbolic links resolved, stay inside
        the folder it is found in; only regular files are read, with the limits of
        docs/limits.md.

    Returns
    -------
    Program
        Words, one source location per word, labels, planes, inputs, outputs, params and
        symbols.

    Raises
    ------
    AsmError
        For any error in the source, the params or the include_path; nothing else for bad
        input, and within the limits of docs/limits.md (source size, expansion, value
        range), so every source assembles or fails quickly.

    Examples
    --------
    >>> import asm
    >>> program = asm.assemble("start: li r1, 3\\n  loop r1, start\\n  HALT ; stop")
    >>> [hex(int(w)) for w in program.words]
    ['0x1010000000000003', '0x1c10000000000000', '0x1f00000000000000']
    >>> program.locations[1]
    SourceLocation(file='<source>', line=2, column=3, text='  loop r1, start')
    """
    if not isinstance(source, str):
        raise TypeError(f"source must be str, not {type(source).__name__}")
    return _cache.assemble(source, params, path, include_path)


def assemble_file(path, *, params: dict | None = None, include_path=None) -> Program:
    """Assemble the source file at ``path`` (see :func:`assemble`).

    Only a regular file of at most ``MAX_SOURCE_BYTES`` of UTF-8 text is read.

    Examples
    --------
    >>> import asm, tempfile, os
    >>> folder = tempfile.mkdtemp()
    >>> with open(os.path.join(folder, "stop.asm"), "w") as f:
    ...     _ = f.write("halt\\n")
    >>> asm.assemble_file(os.path.join(folder, "stop.asm")).name
    'stop.asm'
    """
    text = _assembler.read_source(path)
    return _assembler.assemble(text, params=params, path=os.fspath(path),
                               include_path=include_path)


def declared_params(source: str, *, path=None, include_path=None) -> dict[str, int | None]:
    """The ``.param`` names a source declares, with their defaults (None: no default).

    Includes and macros are expanded; a default that depends on a parameter without a
    value is None.  The host uses this to fill ``ROWS``/``COLS`` from an input's shape.

    Examples
    --------
    >>> import asm
    >>> asm.declared_params(".param ROWS\\n.param BITS, 8\\n.param TWICE, 2 * ROWS")
    {'ROWS': None, 'BITS': 8, 'TWICE': None}
    """
    if not isinstance(source, str):
        raise TypeError(f"source must be str, not {type(source).__name__}")
    return _cache.declared_params(source, path, include_path)
