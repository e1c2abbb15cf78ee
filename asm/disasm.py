"""Disassembly (source text that assembles back to the same words) and listings."""

from __future__ import annotations

import re

from ais5000 import isa
from ais5000.program import Program

from .assembler import assemble, display_name, register_name
from .errors import AsmError

_NAME = re.compile(r"[A-Za-z_.][A-Za-z0-9_.]*\Z")
_DIRECTIVES = {".equ", ".param", ".plane", ".input", ".output", ".include", ".macro", ".endm",
               ".rept", ".endr", ".word"}


def _usable_name(name: str) -> bool:
    return (bool(_NAME.match(name)) and register_name(name) is None
            and name.lower() not in _DIRECTIVES)


def _plane_lines(program: Program) -> tuple[list[str], bool]:
    """``.plane``/``.input``/``.output`` lines, and whether they re-create the same layout."""
    planes = sorted(program.planes.values(), key=lambda p: p.address)
    lines: list[str] = []
    next_address = 0
    exact = True
    for p in planes:
        if p.address != next_address + 1 or not _usable_name(p.name) or p.rows < 1 or p.bits < 1:
            exact = False
        next_address = p.address - 1 + p.bits * (p.rows + 2)
        lines.append(f".plane {p.name}, {p.rows}" + (f", {p.bits}" if p.bits != 1 else "")
                     + f"   ; address {p.address}")
    for kind, names in (("input", program.inputs), ("output", program.outputs)):
        for name in names:
            if name not in program.planes or names.count(name) > 1:
                exact = False
            lines.append(f".{kind} {name}")
    if not exact:
        lines = ["; " + line for line in lines]
    return lines, exact


def disassemble(program: Program) -> str:
    """Assembly source for ``program`` that assembles back to the identical words.

    Branch targets get labels ``L<address>:`` (the program's own label names follow as a
    comment), memory addresses are numbers, each instruction carries its source place as a
    comment.  Planes, inputs and outputs become ``.plane``/``.input``/``.output``
    directives when they re-create the same addresses (always, for assembled programs),
    else comments; parameters are listed as comments (their values are already folded
    into the words).  A word that would not assemble back to itself (possible only in a
    hand-made object file) is written as ``.word 0x...``.

    Examples
    --------
    >>> import asm
    >>> p = asm.assemble("top: addi r1, r1, 1\\n bne r1, 3, top\\n halt")
    >>> print(asm.disassemble(p).split("\\n", 1)[1])  # doctest: +NORMALIZE_WHITESPACE
    L0:     ; top
            addi r1, r1, 1      ; <source>:1
            bne r1, 3, L0       ; <source>:2
            halt                ; <source>:3
    <BLANKLINE>
    """
    count = len(program.words)
    decoded = [isa.decode(int(w)) for w in program.words]
    targets: set[int] = set()
    for fields in decoded:
        spec = isa.BY_OPCODE[fields["opcode"]]
        for kind, name in zip(spec.operand_kinds, spec.operand_fields):
            if kind == "label" and 0 <= fields[name] <= count:
                targets.add(fields[name])
    prefix = "L"
    while any(re.fullmatch(re.escape(prefix) + r"[0-9]+", name)
              for name in list(program.planes) + list(program.symbols)):
        prefix += "_"
    names = {t: f"{prefix}{t}" for t in sorted(targets)}
    original: dict[int, list[str]] = {}
    for name, address in program.labels.items():
        shown = display_name(name)
        if shown not in original.setdefault(address, []):
            original[address].append(shown)

    header = [f"; disassembly of {program.name} ({count} instructions) by asm.disassemble"]
    if program.params:
        header.append("; assembled with " + ", ".join(f"{k} = {v}"
                                                      for k, v in program.params.items()))
    plane_lines, _exact = _plane_lines(program)
    raw: set[int] = set()
    for _attempt in range(count + 1):
        lines = list(header) + plane_lines
        line_of_pc: dict[int, int] = {}
        for pc in range(count + 1):
            if pc in names:
                note = f"     ; {', '.join(original[pc])}" if original.get(pc) else ""
                lines.append(f"{names[pc]}:{note}")
            if pc == count:
                break
            text = isa.format_instruction(decoded[pc], names)
            if pc in raw or "?" in text:
                text = f".word 0x{int(program.words[pc]):016x}"
            loc = program.locations[pc] if pc < len(program.locations) else None
            comment = f"; {loc.file}:{loc.line}" if loc is not None else ""
            line_of_pc[len(lines) + 1] = pc
            lines.append(f"        {text:<19} {comment}".rstrip())
        source = "\n".join(lines) + "\n"
        try:
            again = assemble(source)
        except AsmError as exc:
            failing_pc = line_of_pc.get(exc.line)
            if failing_pc is None or failing_pc in raw:
                if plane_lines and not plane_lines[0].startswith(";"):
                    plane_lines = ["; " + line for line in plane_lines]
                    continue
                raise  # pragma: no cover - an instruction line that does not even parse
            raw.add(failing_pc)
            continue
        bad = [pc for pc in range(count) if int(again.words[pc]) != int(program.words[pc])]
        if not bad:
            return source
        raw.update(bad)
    raise AssertionError("disassembly did not converge")  # pragma: no cover


def listing(program: Program) -> str:
    """One line per instruction: address, encoding (16 hex digits), cycles, file:line, source.

    Examples
    --------
    >>> import asm
    >>> print(asm.listing(asm.assemble("  li r1, 5\\n  halt")))  # doctest: +NORMALIZE_WHITESPACE
    ; listing of <source>: address  encoding  cycles  source
    0000  1010000000000005   1  <source>:1   li r1, 5
    0001  1f00000000000000   1  <source>:2   halt
    ; 2 instructions, 2 cycles if run straight through
    """
    places = [f"{loc.file}:{loc.line}" for loc in program.locations]
    width = max((len(p) for p in places), default=0)
    out = [f"; listing of {program.name}: address  encoding  cycles  source"]
    for p in sorted(program.planes.values(), key=lambda p: p.address):
        io = [k for k, names in (("input", program.inputs), ("output", program.outputs))
              if p.name in names]
        out.append(f"; plane {p.name}: address {p.address}, {p.rows} rows, {p.bits} bit"
                   f"{'' if p.bits == 1 else 's'}" + (f" ({', '.join(io)})" if io else ""))
    total = 0
    for pc, word in enumerate(program.words):
        spec = isa.BY_OPCODE[isa.decode(int(word))["opcode"]]
        total += spec.cycles
        text = program.locations[pc].text.strip() if pc < len(program.locations) else ""
        out.append(f"{pc:04d}  {int(word):016x}  {spec.cycles:>2}  {places[pc]:<{width}}  "
                   f"{text}".rstrip())
    out.append(f"; {len(program.words)} instructions, {total} cycles if run straight through")
    return "\n".join(out) + "\n"
