"""From source text to a :class:`ais5000.Program`.

Pass 1 walks the parsed lines in order: it expands ``.include``, ``.macro`` calls and
``.rept`` blocks, defines constants (``.equ``, ``.param``, ``.plane``, evaluated when
reached, so they may use only names defined above them), allocates planes and gives every
label its address (one word per instruction).  Pass 2 encodes each instruction from the
instruction table, when every label is known (so branches may jump forward).

Everything about instructions comes from :mod:`ais5000.isa`: the mnemonics, the operand
kinds and the encoding field each fills.  Only the operand *kinds* have code here, one
encoder each; an instruction added to the table with existing kinds assembles as it is.
"""


from __future__ import annotations

import os

from ais5000.program import Program

from .passes import Assembler
from .source_text import (
    INT_MAX,
    INT_MIN,
    KIND_PHRASES,
    MAX_EXPANDED_LINES,
    MAX_EXPANSION_DEPTH,
    MAX_INCLUDE_BYTES,
    MAX_INCLUDE_DEPTH,
    MAX_LINE_LENGTH,
    MAX_LITERAL_LENGTH,
    MAX_PARSED_CHARS,
    MAX_PLANE_BITS,
    MAX_REPT,
    MAX_SHIFT,
    MAX_SOURCE_BYTES,
    MAX_TOKENS,
    MAX_TOTAL_INCLUDE_BYTES,
    MAX_WORDS,
    PE_SOURCE_NAMES,
    _file_name,
    bundled_programs_folder,
    check_text,
    decode_source,
    display_name,
    error_at,
    include_folders,
    read_source,
    register_name,
    repr_path,
    source_lines,
    split_arguments,
    substitute,
)


def assemble(source: str, *, params: dict | None = None, path=None,
             include_path=None) -> Program:
    """See :func:`asm.assemble`."""
    return assemble_tracked(source, params=params, path=path, include_path=include_path)[0]


def assemble_tracked(source: str, *, params: dict | None = None, path=None,
                     include_path=None) -> tuple[Program, list[tuple[str, int, int]]]:
    """:func:`assemble`, and the (path, mtime_ns, size) of every file it included."""
    file = _file_name(path)
    check_text(source, file)
    asm = Assembler(params=params, file=file, include_path=include_path,
                    max_words=MAX_WORDS)
    asm.run(source_lines(source, file), file if path is not None else None)
    name = os.path.basename(file) if path is not None else "<source>"
    return asm.finish(name), list(asm.included_files)


def declared_params(source: str, *, path=None, include_path=None) -> dict[str, int | None]:
    """See :func:`asm.declared_params`."""
    return declared_params_tracked(source, path=path, include_path=include_path)[0]


def declared_params_tracked(source: str, *, path=None, include_path=None
                            ) -> tuple[dict[str, int | None], list[tuple[str, int, int]]]:
    """:func:`declared_params`, and the files it included (as :func:`assemble_tracked`)."""
    file = _file_name(path)
    check_text(source, file)
    asm = Assembler(params=None, file=file, declare_only=True, include_path=include_path,
                    max_words=MAX_WORDS)
    asm.run(source_lines(source, file), file if path is not None else None)
    return dict(asm.declared), list(asm.included_files)


__all__ = [
    "INT_MAX",
    "INT_MIN",
    "KIND_PHRASES",
    "MAX_EXPANDED_LINES",
    "MAX_EXPANSION_DEPTH",
    "MAX_INCLUDE_BYTES",
    "MAX_INCLUDE_DEPTH",
    "MAX_LINE_LENGTH",
    "MAX_LITERAL_LENGTH",
    "MAX_PARSED_CHARS",
    "MAX_PLANE_BITS",
    "MAX_REPT",
    "MAX_SHIFT",
    "MAX_SOURCE_BYTES",
    "MAX_TOKENS",
    "MAX_TOTAL_INCLUDE_BYTES",
    "MAX_WORDS",
    "PE_SOURCE_NAMES",
    "Assembler",
    "assemble",
    "assemble_tracked",
    "bundled_programs_folder",
    "check_text",
    "declared_params",
    "declared_params_tracked",
    "decode_source",
    "display_name",
    "error_at",
    "include_folders",
    "read_source",
    "register_name",
    "repr_path",
    "source_lines",
    "split_arguments",
    "substitute",
]
