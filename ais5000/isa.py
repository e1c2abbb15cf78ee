"""The one instruction table of the AIS-5000 model.

Every instruction is one :class:`~ais5000.isa_records.Instruction` record (re-exported
here): mnemonic, opcode, the kinds of its operands and the encoding field each fills, its
cost in cycles, the name of its semantics and a one-line description.  The executors
dispatch from it, the assembler encodes from it, the disassembler decodes from it and
``docs/isa.md`` is generated from it (``python -m ais5000.isa > docs/isa.md``).

Instruction word (64 bits), two formats:

``array``       opcode[63:56] dst[55:52] s1[51:48] s2[47:44] s3[43:40] tt[39:32]
                ix_en[31] ix[30:27] base[23:0] (signed)
``controller``  opcode[63:56] ra[55:52] rb[51:48] rc[47:44] cmp_imm[43]
                target[39:24] imm[23:0] (signed)
``byte``        the fields of ``array`` (model v2: byte-parallel mode, indirect addressing
                and the 8x8 transpose; opcodes 0x21..)
"""

from __future__ import annotations

from .isa_records import Field, Instruction

# --- operand codes ------------------------------------------------------------------

#: PE registers, in encoding order.
PE_REGISTERS = ("a", "b", "c", "d", "e")
#: PE source operand codes: registers, neighbour reads, constants and memory.
#: ``bleft`` / ``bright`` (model v2) are the byte-wide links between PE groups: register A
#: of the 8 PEs of group g-1 / g+1, so a group reads its neighbour group's byte.
SOURCE_CODES = {"a": 0, "b": 1, "c": 2, "d": 3, "e": 4, "left": 5, "right": 6,
                "0": 7, "1": 8, "mem": 9, "bleft": 10, "bright": 11}
SOURCE_NAMES = {v: k for k, v in SOURCE_CODES.items()}
SRC_A, SRC_B, SRC_C, SRC_D, SRC_E, SRC_LEFT, SRC_RIGHT, SRC_ZERO, SRC_ONE, SRC_MEM, \
    SRC_BLEFT, SRC_BRIGHT = range(12)
#: The highest valid source operand code.
SRC_LAST = SRC_BRIGHT
#: Source codes that read a neighbour (PE or group) through the links.
NEIGHBOUR_SOURCES = (SRC_LEFT, SRC_RIGHT, SRC_BLEFT, SRC_BRIGHT)

#: PEs sharing one byte-wide memory (a group; US 5,129,092, EP 0293700).
GROUP = 8

#: The model version of this table (2: byte mode, indirect addressing, the transpose and
#: subsections).
MODEL_VERSION = 2

CONTROLLER_REGISTERS = 16
CALL_STACK_DEPTH = 16

# --- encoding formats ---------------------------------------------------------------

OPCODE = Field("opcode", 63, 56)

FORMATS: dict[str, tuple[Field, ...]] = {
    "array": (Field("dst", 55, 52), Field("s1", 51, 48), Field("s2", 47, 44),
              Field("s3", 43, 40), Field("tt", 39, 32), Field("ix_en", 31, 31),
              Field("ix", 30, 27), Field("base", 23, 0, signed=True)),
    "byte": (Field("dst", 55, 52), Field("s1", 51, 48), Field("s2", 47, 44),
             Field("s3", 43, 40), Field("tt", 39, 32), Field("ix_en", 31, 31),
             Field("ix", 30, 27), Field("base", 23, 0, signed=True)),
    "controller": (Field("ra", 55, 52), Field("rb", 51, 48), Field("rc", 47, 44),
                   Field("cmp_imm", 43, 43), Field("target", 39, 24),
                   Field("imm", 23, 0, signed=True)),
}

#: Column order of a decoded program (one int64 row per instruction), shared by both
#: executors: opcode, then the fields of both formats (unused ones are 0).
DECODED_COLUMNS = ("opcode", "dst", "s1", "s2", "s3", "tt", "ix_en", "ix", "base",
                   "ra", "rb", "rc", "cmp_imm", "target", "imm")

# --- operand kinds ------------------------------------------------------------------
# An operand is "kind:field".  Kinds:
#   preg   a PE register a b c d e                         -> field = register code
#   psrc   a PE register, left, right, 0, 1 or [memory]   -> field = source code (9 = memory)
#   mem    a memory operand [expr], [expr + rN], [rN]      -> fields base, ix_en, ix
#   tt     an 8-bit truth table                            -> field tt
#   bit    0 or 1                                           -> field tt
#   creg   a controller register r0..r15                   -> field
#   imm    an integer expression                           -> field imm
#   reg_or_imm  a controller register, or an expression    -> field rb, or imm with cmp_imm=1
#   label  a code address (label or expression)            -> field target
#   xmem   an indirect memory operand [expr + x], [expr + rN + x] with x a PE register:
#          each group of 8 PEs adds the byte it holds in x      -> fields base, ix_en, ix,
#                                                                  and the named field = x

OPERAND_KINDS = ("preg", "psrc", "mem", "tt", "bit", "creg", "imm", "reg_or_imm", "label",
                 "xmem")


# Two-input Boolean functions of the array: name -> (truth of (s1, s2) in order 00 01 10 11).
BOOLEAN2 = {
    "and": (0, 0, 0, 1), "or": (0, 1, 1, 1), "xor": (0, 1, 1, 0), "andn": (0, 0, 1, 0),
    "orn": (1, 0, 1, 1), "nand": (1, 1, 1, 0), "nor": (1, 0, 0, 0), "xnor": (1, 0, 0, 1),
}

def _i(mnemonic: str, opcode: int, fmt: str, operands: tuple[str, ...], cycles: int,
       semantics: str, summary: str) -> Instruction:
    return Instruction(mnemonic, opcode, fmt, operands, cycles, semantics, summary)


#: The instruction table, one record per instruction. The opcode is part of the record
#: (object files store it), never derived from the record's position: a new instruction takes
#: the next free opcode of its format (array 0x01.., controller 0x10..; a test refuses gaps).
INSTRUCTIONS: tuple[Instruction, ...] = (
    _i("ld", 0x01, "array", ("preg:dst", "psrc:s1"), 1, "load", "x <- src"),
    _i("st", 0x02, "array", ("mem:", "psrc:s1"), 1, "store", "memory <- x where E = 1"),
    _i("not", 0x03, "array", ("preg:dst", "psrc:s1"), 1, "not", "x <- not s"),
    _i("and", 0x04, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2", "x <- s1 and s2"),
    _i("or", 0x05, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2", "x <- s1 or s2"),
    _i("xor", 0x06, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2", "x <- s1 xor s2"),
    _i("andn", 0x07, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2",
       "x <- s1 and not s2"),
    _i("orn", 0x08, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2",
       "x <- s1 or not s2"),
    _i("nand", 0x09, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2",
       "x <- not (s1 and s2)"),
    _i("nor", 0x0A, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2",
       "x <- not (s1 or s2)"),
    _i("xnor", 0x0B, "array", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "bool2",
       "x <- not (s1 xor s2)"),
    _i("lut", 0x0C, "array", ("preg:dst", "tt:tt", "psrc:s1", "psrc:s2", "psrc:s3"), 1, "lut",
       "x <- bit (s1*4 + s2*2 + s3) of the truth table tt"),
    _i("fadd", 0x0D, "array", ("psrc:s1", "psrc:s2"), 1, "fadd",
       "a <- s1 xor s2 xor c ; c <- majority(s1, s2, c)"),
    _i("gor", 0x0E, "array", (), 1, "gor", "F <- OR over all PEs of A"),
    _i("edge", 0x0F, "array", ("bit:tt",), 1, "edge", "value the end PEs read for left / right"),
    _i("li", 0x10, "controller", ("creg:ra", "imm:imm"), 1, "li", "rd <- constant"),
    _i("mov", 0x11, "controller", ("creg:ra", "creg:rb"), 1, "mov", "rd <- rs"),
    _i("addi", 0x12, "controller", ("creg:ra", "creg:rb", "imm:imm"), 1, "addi",
       "rd <- rs + constant"),
    _i("add", 0x13, "controller", ("creg:ra", "creg:rb", "creg:rc"), 1, "add", "rd <- rs + rt"),
    _i("sub", 0x14, "controller", ("creg:ra", "creg:rb", "creg:rc"), 1, "sub", "rd <- rs - rt"),
    _i("b", 0x15, "controller", ("label:target",), 1, "jump", "jump"),
    _i("beq", 0x16, "controller", ("creg:ra", "reg_or_imm:rb", "label:target"), 1, "branch",
       "branch if rs == (rt or constant)"),
    _i("bne", 0x17, "controller", ("creg:ra", "reg_or_imm:rb", "label:target"), 1, "branch",
       "branch if rs != (rt or constant)"),
    _i("blt", 0x18, "controller", ("creg:ra", "reg_or_imm:rb", "label:target"), 1, "branch",
       "branch if rs < (rt or constant)"),
    _i("bge", 0x19, "controller", ("creg:ra", "reg_or_imm:rb", "label:target"), 1, "branch",
       "branch if rs >= (rt or constant)"),
    _i("bf", 0x1A, "controller", ("label:target",), 1, "branch_flag", "branch if F = 1"),
    _i("bnf", 0x1B, "controller", ("label:target",), 1, "branch_flag", "branch if F = 0"),
    _i("loop", 0x1C, "controller", ("creg:ra", "label:target"), 1, "loop",
       "rd <- rd - 1; branch if rd != 0"),
    _i("call", 0x1D, "controller", ("label:target",), 1, "call",
       "push the return address; jump"),
    _i("ret", 0x1E, "controller", (), 1, "ret", "pop the return address; jump there"),
    _i("halt", 0x1F, "controller", (), 1, "halt", "stop the machine"),
    _i("sync", 0x20, "controller", (), 1, "sync",
       "pause and hand control to the host (it reads or writes PE memory and controller "
       "registers through the port, then resumes at the next instruction)"),
    # --- model v2: byte-parallel mode (each group of 8 PEs is one byte; PE 8g+j holds bit
    # j of group g's byte), indirect addressing and the 8x8 transpose ---
    _i("badd", 0x21, "byte", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "byte2",
       "bytes: x <- (s1 + s2) mod 256"),
    _i("bsub", 0x22, "byte", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "byte2",
       "bytes: x <- (s1 - s2) mod 256"),
    _i("badds", 0x23, "byte", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "byte2",
       "bytes: x <- min(s1 + s2, 255)"),
    _i("bmin", 0x24, "byte", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "byte2",
       "bytes: x <- min(s1, s2)"),
    _i("bmax", 0x25, "byte", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "byte2",
       "bytes: x <- max(s1, s2)"),
    _i("bcge", 0x26, "byte", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "byte2",
       "bytes: x <- 255 if s1 >= s2 else 0"),
    _i("bceq", 0x27, "byte", ("preg:dst", "psrc:s1", "psrc:s2"), 1, "byte2",
       "bytes: x <- 255 if s1 == s2 else 0"),
    _i("bmin3", 0x28, "byte", ("preg:dst", "psrc:s1", "psrc:s2", "psrc:s3"), 1, "byte2",
       "bytes: x <- min(s1, s2, s3)"),
    _i("bmax3", 0x29, "byte", ("preg:dst", "psrc:s1", "psrc:s2", "psrc:s3"), 1, "byte2",
       "bytes: x <- max(s1, s2, s3)"),
    _i("bany", 0x2A, "byte", ("preg:dst", "psrc:s1"), 1, "byte2",
       "bytes: x <- 255 if s1 != 0 else 0 (a group select: ld e from it)"),
    _i("bli", 0x2B, "byte", ("preg:dst", "tt:tt"), 1, "bli", "bytes: x <- the constant in "
       "every group"),
    _i("ldx", 0x2C, "byte", ("preg:dst", "xmem:s2"), 1, "ldx",
       "bytes: x <- memory[address + byte of the index register], per group"),
    _i("stx", 0x2D, "byte", ("xmem:s2", "psrc:s1"), 1, "stx",
       "bytes: memory[address + byte of the index register] <- s where E = 1, per group"),
    _i("tp", 0x2E, "byte", ("mem:", "creg:s2"), 16, "tp",
       "transpose the 8x8 bit block of every group over rows address + k * rS, k = 0..7, "
       "where E = 1"),
)
BY_MNEMONIC: dict[str, Instruction] = {i.mnemonic: i for i in INSTRUCTIONS}
BY_OPCODE: dict[int, Instruction] = {i.opcode: i for i in INSTRUCTIONS}
#: Opcode by mnemonic.
OP: dict[str, int] = {i.mnemonic: i.opcode for i in INSTRUCTIONS}

# Opcode constants for the executors (numba folds module-level ints into constants).
# Generated from INSTRUCTIONS by `python -m ais5000.isa --constants`; a test keeps it fresh.
# BEGIN GENERATED OPCODE CONSTANTS
OP_LD = 0x01
OP_ST = 0x02
OP_NOT = 0x03
OP_AND = 0x04
OP_OR = 0x05
OP_XOR = 0x06
OP_ANDN = 0x07
OP_ORN = 0x08
OP_NAND = 0x09
OP_NOR = 0x0A
OP_XNOR = 0x0B
OP_LUT = 0x0C
OP_FADD = 0x0D
OP_GOR = 0x0E
OP_EDGE = 0x0F
OP_LI = 0x10
OP_MOV = 0x11
OP_ADDI = 0x12
OP_ADD = 0x13
OP_SUB = 0x14
OP_B = 0x15
OP_BEQ = 0x16
OP_BNE = 0x17
OP_BLT = 0x18
OP_BGE = 0x19
OP_BF = 0x1A
OP_BNF = 0x1B
OP_LOOP = 0x1C
OP_CALL = 0x1D
OP_RET = 0x1E
OP_HALT = 0x1F
OP_SYNC = 0x20
OP_BADD = 0x21
OP_BSUB = 0x22
OP_BADDS = 0x23
OP_BMIN = 0x24
OP_BMAX = 0x25
OP_BCGE = 0x26
OP_BCEQ = 0x27
OP_BMIN3 = 0x28
OP_BMAX3 = 0x29
OP_BANY = 0x2A
OP_BLI = 0x2B
OP_LDX = 0x2C
OP_STX = 0x2D
OP_TP = 0x2E
#: The highest opcode of an array instruction: the array opcodes are 0x01..ARRAY_LAST.
ARRAY_LAST = 0x0F
#: The first opcode of a byte-mode instruction (model v2): byte opcodes are BYTE_FIRST..
BYTE_FIRST = 0x21
# END GENERATED OPCODE CONSTANTS


def opcode_constants() -> str:
    """The text of the generated ``OP_*`` block of this module, from :data:`INSTRUCTIONS`.

    Returns
    -------
    str
        The lines between the ``BEGIN`` and ``END GENERATED OPCODE CONSTANTS`` markers.

    Examples
    --------
    >>> opcode_constants().splitlines()[0]
    'OP_LD = 0x01'
    """
    lines = [f"OP_{i.mnemonic.upper()} = 0x{i.opcode:02X}" for i in INSTRUCTIONS]
    last = max(i.opcode for i in INSTRUCTIONS if i.format == "array")
    first = min(i.opcode for i in INSTRUCTIONS if i.format == "byte")
    lines += [("#: The highest opcode of an array instruction: the array opcodes are "
              "0x01..ARRAY_LAST."), f"ARRAY_LAST = 0x{last:02X}",
              ("#: The first opcode of a byte-mode instruction (model v2): byte opcodes are "
               "BYTE_FIRST.."), f"BYTE_FIRST = 0x{first:02X}"]
    return "\n".join(lines) + "\n"


# --- controller registers ------------------------------------------------------------------

#: Width of a controller register: 32-bit two's complement, arithmetic wraps around.
CTRL_BITS = 32
CTRL_MIN = -(1 << (CTRL_BITS - 1))
CTRL_MAX = (1 << (CTRL_BITS - 1)) - 1


def wrap(value: int) -> int:
    """A controller register result wrapped around to :data:`CTRL_BITS` bits (signed).

    Both executors use it (the fast one compiled); ``value`` must fit int64.

    Parameters
    ----------
    value : int
        The exact result of ``li``, ``mov``, ``addi``, ``add``, ``sub`` or ``loop``.

    Returns
    -------
    int
        ``value`` modulo 2**32, in ``CTRL_MIN..CTRL_MAX``.

    Examples
    --------
    >>> wrap(CTRL_MAX + 1) == CTRL_MIN, wrap(-5)
    (True, -5)
    """
    return ((value + 0x80000000) & 0xFFFFFFFF) - 0x80000000


def branch_taken(opcode: int, x: int, y: int, flag: int) -> bool:
    """Whether a conditional branch is taken: the one definition both executors use.

    Parameters
    ----------
    opcode : int
        ``beq``, ``bne``, ``blt``, ``bge`` (compare ``x`` with ``y``), ``bf`` or ``bnf``
        (test ``flag``).
    x, y : int
        The compared register and the register or constant it is compared with.
    flag : int
        The flag F.

    Returns
    -------
    bool

    Examples
    --------
    >>> branch_taken(OP_BLT, 2, 3, 0), branch_taken(OP_BNF, 0, 0, 1)
    (True, False)
    """
    if opcode == OP_BEQ:
        return x == y
    if opcode == OP_BNE:
        return x != y
    if opcode == OP_BLT:
        return x < y
    if opcode == OP_BGE:
        return x >= y
    if opcode == OP_BF:
        return flag == 1
    return flag == 0


def byte_alu(opcode: int, x: int, y: int, z: int) -> int:
    """The result of a byte-mode ALU instruction on one group's bytes: the one definition
    both executors use (the fast one compiled).

    Parameters
    ----------
    opcode : int
        ``badd``, ``bsub``, ``badds``, ``bmin``, ``bmax``, ``bcge``, ``bceq``, ``bmin3``,
        ``bmax3`` or ``bany``.
    x, y, z : int
        The group's bytes of s1, s2 and s3 (0..255; unused ones are ignored).

    Returns
    -------
    int
        0..255.

    Examples
    --------
    >>> byte_alu(OP_BADDS, 200, 100, 0), byte_alu(OP_BSUB, 3, 5, 0), byte_alu(OP_BMIN3, 9, 4, 7)
    (255, 254, 4)
    """
    if opcode == OP_BADD:
        return (x + y) & 255
    if opcode == OP_BSUB:
        return (x - y) & 255
    if opcode == OP_BADDS:
        return x + y if x + y < 255 else 255
    if opcode == OP_BMIN:
        return x if x < y else y
    if opcode == OP_BMAX:
        return x if x > y else y
    if opcode == OP_BCGE:
        return 255 if x >= y else 0
    if opcode == OP_BCEQ:
        return 255 if x == y else 0
    if opcode == OP_BMIN3:
        m = x if x < y else y
        return m if m < z else z
    if opcode == OP_BMAX3:
        m = x if x > y else y
        return m if m > z else z
    return 255 if x != 0 else 0


#: Subsections a machine may run (images up to this many times the PE count wide).
MAX_SUBSECTIONS = 64


def instruction_cycles(opcode: int, neighbour: bool, subsections: int) -> int:
    """Cycles of one instruction on a machine that runs ``subsections`` subsections.

    An array (or byte) instruction is applied to each subsection in turn, so it costs its
    table cycles once per subsection; one that reads a neighbour (``left``, ``right``,
    ``bleft``, ``bright``) first moves the edge columns through the co-memories, one more
    cycle per subsection (EP 0293701; the cost is an assumption).  Controller instructions
    cost their table cycles.  The one definition both executors use.

    Parameters
    ----------
    opcode : int
    neighbour : bool
        Whether an operand reads a neighbour.
    subsections : int
        1 (no subsections) to :data:`MAX_SUBSECTIONS`.

    Returns
    -------
    int

    Examples
    --------
    >>> instruction_cycles(OP_AND, True, 1), instruction_cycles(OP_AND, True, 3)
    (1, 6)
    >>> instruction_cycles(OP_LI, False, 3)
    1
    """
    spec = BY_OPCODE[opcode]
    if spec.format == "controller":
        return spec.cycles
    if subsections == 1:
        return spec.cycles
    return subsections * (spec.cycles + (1 if neighbour else 0))


def reads_neighbour(fields: dict[str, int]) -> bool:
    """Whether a decoded instruction has an operand that reads a neighbour.

    Parameters
    ----------
    fields : dict
        The output of :func:`decode`.

    Returns
    -------
    bool

    Examples
    --------
    >>> reads_neighbour(decode(encode("ld", dst=0, s1=SRC_BLEFT)))
    True
    """
    spec = BY_OPCODE[fields["opcode"]]
    return any(kind == "psrc" and fields[name] in NEIGHBOUR_SOURCES
               for kind, name in zip(spec.operand_kinds, spec.operand_fields))


def operand_problem(fields: dict[str, int]) -> str | None:
    """What is wrong with the operand codes of a decoded instruction, or None.

    A register field above ``e`` or a source code above ``mem`` cannot be assembled but can
    be written into an object file; both executors refuse such an instruction with this text
    (an ``opcode`` fault) before it executes.

    Parameters
    ----------
    fields : dict
        The output of :func:`decode`.

    Returns
    -------
    str or None

    Examples
    --------
    >>> operand_problem(decode(encode("ld", dst=9, s1=0)))
    'bad destination register code 9'
    """
    spec = BY_OPCODE[fields["opcode"]]
    for kind, name in zip(spec.operand_kinds, spec.operand_fields):
        if kind == "preg" and fields[name] >= len(PE_REGISTERS):
            return f"bad destination register code {fields[name]}"
        if kind == "xmem" and fields[name] >= len(PE_REGISTERS):
            return f"bad index register code {fields[name]}"
        if kind == "psrc" and fields[name] > SRC_LAST:
            return f"bad source operand code {fields[name]}"
    return None


# --- encode / decode ----------------------------------------------------------------


class EncodingError(ValueError):
    """A field value does not fit its encoding field."""


def encode(mnemonic: str, **fields: int) -> int:
    """Encode one instruction from its field values into a 64-bit word.

    >>> hex(encode("halt"))
    '0x1f00000000000000'
    """
    spec = BY_MNEMONIC[mnemonic]
    word = spec.opcode << OPCODE.lo
    known = {f.name: f for f in FORMATS[spec.format]}
    for name, value in fields.items():
        if name not in known:
            raise EncodingError(f"{mnemonic} has no field {name!r}")
        f = known[name]
        if not f.min <= value <= f.max:
            raise EncodingError(
                f"{name} = {value} does not fit the {f.width}-bit field "
                f"({f.min}..{f.max})")
        word |= (value & ((1 << f.width) - 1)) << f.lo
    return word


def decode(word: int) -> dict[str, int]:
    """Decode a 64-bit word to a dict of all decoded columns (unused ones 0)."""
    word = int(word)
    opcode = (word >> OPCODE.lo) & 0xFF
    if opcode not in BY_OPCODE:
        raise EncodingError(f"unknown opcode {opcode:#04x} in word {word:#018x}")
    spec = BY_OPCODE[opcode]
    out = {name: 0 for name in DECODED_COLUMNS}
    out["opcode"] = opcode
    for f in FORMATS[spec.format]:
        v = (word >> f.lo) & ((1 << f.width) - 1)
        if f.signed and v >= 1 << (f.width - 1):
            v -= 1 << f.width
        out[f.name] = v
    return out


# The text forms (disassembly, docs/isa.md) live in ais5000/isa_text.py.
def format_memory(fields: dict[str, int]) -> str:
    """:func:`ais5000.isa_text.format_memory`: the memory operand as assembly text."""
    from . import isa_text

    return isa_text.format_memory(fields)


def format_instruction(fields: dict, labels: dict[int, str] | None = None) -> str:
    """:func:`ais5000.isa_text.format_instruction`: one instruction as assembly text."""
    from . import isa_text

    return isa_text.format_instruction(fields, labels)


def isa_markdown() -> str:
    """:func:`ais5000.isa_text.isa_markdown`: the text of docs/isa.md."""
    from . import isa_text

    return isa_text.isa_markdown()

if __name__ == "__main__":  # pragma: no cover
    import sys

    if sys.argv[1:] == ["--constants"]:
        print(opcode_constants(), end="")
    else:
        print(isa_markdown(), end="")
