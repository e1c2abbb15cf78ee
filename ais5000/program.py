"""An assembled program: what the assembler produces and the machine loads."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import isa


@dataclass(frozen=True)
class SourceLocation:
    """Where an instruction came from: file, line (1-based), column, and the line's text."""

    file: str
    line: int
    column: int = 1
    text: str = ""

    def __str__(self) -> str:
        return f"{self.file}:{self.line}"


@dataclass(frozen=True)
class Plane:
    """A block of PE memory reserved by ``.plane NAME, rows[, bits]``.

    ``address`` is row 0 of bit plane 0; bit plane j starts at ``address + j * (rows + 2)``;
    each bit plane has a zero guard row at ``-1`` and at ``rows``.
    """

    name: str
    address: int
    rows: int
    bits: int = 1

    def plane_address(self, bit: int) -> int:
        return self.address + bit * (self.rows + 2)

    @property
    def end(self) -> int:
        """One past the last address used, guard rows included."""
        return self.address - 1 + self.bits * (self.rows + 2)


@dataclass
class Program:
    """Machine code plus everything the host needs to run it.

    Attributes
    ----------
    words : np.ndarray of uint64, one encoded instruction each.
    locations : one :class:`SourceLocation` per instruction.
    labels : label name -> instruction address.
    planes : plane name -> :class:`Plane`.
    inputs, outputs : plane names marked ``.input`` / ``.output``, in declaration order.
    params : the value each ``.param`` took.
    symbols : every constant (``.equ``, ``.param``, ``.plane``) by name.
    name : a short name for messages (file name or ``<source>``).
    """

    words: np.ndarray
    locations: list[SourceLocation]
    labels: dict[str, int] = field(default_factory=dict)
    planes: dict[str, Plane] = field(default_factory=dict)
    inputs: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    params: dict[str, int] = field(default_factory=dict)
    symbols: dict[str, int] = field(default_factory=dict)
    name: str = "<source>"

    def __post_init__(self) -> None:
        self.words = np.asarray(self.words, dtype=np.uint64)
        if len(self.locations) != len(self.words):
            raise ValueError("one source location per instruction is required")
        self._decoded: np.ndarray | None = None
        self._fields: list[dict[str, int]] | None = None
        self._plans: dict[tuple, Any] = {}

    def __len__(self) -> int:
        return len(self.words)

    def _decode_all(self) -> list[dict[str, int]]:
        # each word decoded once (the words are fixed once the program is built)
        if self._fields is None:
            self._fields = [isa.decode(int(w)) for w in self.words]
        return self._fields

    @property
    def decoded(self) -> np.ndarray:
        """(n, len(isa.DECODED_COLUMNS)) int64 array of decoded fields, cached (read-only).

        Examples
        --------
        >>> import asm
        >>> bool(asm.assemble("li r1, 3\\nhalt").decoded[0, 0] == isa.OP_LI)
        True
        """
        if self._decoded is None:
            cols = isa.DECODED_COLUMNS
            arr = np.array([[f[c] for c in cols] for f in self._decode_all()],
                           dtype=np.int64).reshape(len(self.words), len(cols))
            arr.flags.writeable = False
            self._decoded = arr
        return self._decoded

    def fields(self, pc: int) -> dict[str, int]:
        """The decoded fields of the instruction at ``pc`` (a fresh dict).

        Examples
        --------
        >>> import asm
        >>> asm.assemble("li r1, 3\\nhalt").fields(0)["imm"]
        3
        """
        return dict(self._decode_all()[pc])

    def plan(self, mem_bits: int, subsections: int = 1) -> np.ndarray:
        """The fast executor's plan of this program (:func:`ais5000.fast.plan`), cached per
        ``(mem_bits, subsections)``.

        Examples
        --------
        >>> import asm
        >>> p = asm.assemble("halt")
        >>> p.plan(16) is p.plan(16)
        True
        """
        key = (int(mem_bits), int(subsections))
        got = self._plans.get(key)
        if got is None:
            from .plan import plan

            got = plan(self.decoded, mem_bits, subsections)
            self._plans[key] = got
        return got

    def traced_tables(self, subsections: int = 1) -> tuple[list[dict[str, int]],
                                                            list[str | None], list[int],
                                                            dict[int, str]]:
        """What the traced executor needs, cached per ``subsections``: the fields of every
        instruction, its operand problem (or None), its cycles, and a label per address.

        Examples
        --------
        >>> import asm
        >>> asm.assemble("x: halt").traced_tables()[2:]
        ([1], {0: 'x'})
        """
        key = ("traced", int(subsections))
        got = self._plans.get(key)
        if got is None:
            fields = self._decode_all()
            problems = [isa.operand_problem(f) for f in fields]
            costs = [isa.instruction_cycles(f["opcode"], p is None and isa.reads_neighbour(f),
                                            subsections) for f, p in zip(fields, problems)]
            labels: dict[int, str] = {}
            for name, addr in self.labels.items():
                labels.setdefault(addr, name)
            got = (fields, problems, costs, labels)
            self._plans[key] = got
        return got

    @property
    def mem_required(self) -> int:
        """One past the highest PE-memory address any plane uses (0 if none)."""
        return max((p.end for p in self.planes.values()), default=0)

    # --- object files ------------------------------------------------------------------
    OBJECT_FORMAT = "ais5000-object"
    #: Version 2 (model v2) may hold the opcodes of byte mode (0x21..); version 1 files hold
    #: only model v1 opcodes and still load.
    OBJECT_VERSION = 2
    OBJECT_VERSIONS = (1, 2)

    def to_dict(self) -> dict:
        """A JSON-ready dict (the ``ais5000 asm -o`` object file format, version 2)."""
        return {
            "format": self.OBJECT_FORMAT,
            "version": self.OBJECT_VERSION,
            "name": self.name,
            "words": [f"{int(w):016x}" for w in self.words],
            "locations": [[loc.file, loc.line, loc.column, loc.text] for loc in self.locations],
            "labels": dict(self.labels),
            "planes": {n: [p.address, p.rows, p.bits] for n, p in self.planes.items()},
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "params": dict(self.params),
            "symbols": dict(self.symbols),
        }

    @classmethod
    def from_dict(cls, d: dict) -> Program:
        """Rebuild a program from :meth:`to_dict` output; ValueError if it is not one."""
        if not isinstance(d, dict) or d.get("format") != cls.OBJECT_FORMAT:
            raise ValueError("not an ais5000 object file")
        version = d.get("version")
        if version not in cls.OBJECT_VERSIONS:
            raise ValueError(f"object file version {version} is not supported "
                             f"(this build reads versions 1 and 2)")
        try:
            words = np.array([int(w, 16) for w in d["words"]], dtype=np.uint64)
            for w in words:
                if version == 1 and int(w) >> 56 >= isa.BYTE_FIRST:
                    raise ValueError(f"opcode {int(w) >> 56:#04x} is a model v2 instruction "
                                     "in a version 1 object file")
                isa.decode(int(w))
            locs = [SourceLocation(str(f), int(ln), int(c), str(t))
                    for f, ln, c, t in d["locations"]]
            planes = {n: Plane(n, int(a), int(r), int(b)) for n, (a, r, b) in d["planes"].items()}
            labels = {k: int(v) for k, v in d["labels"].items()}
            return cls(words=words, locations=locs, labels=labels,
                       planes=planes, inputs=list(d["inputs"]), outputs=list(d["outputs"]),
                       params={k: int(v) for k, v in d["params"].items()},
                       symbols={k: int(v) for k, v in d.get("symbols", {}).items()},
                       name=str(d.get("name", "<object>")))
        except (KeyError, TypeError, ValueError, isa.EncodingError) as exc:
            raise ValueError(f"malformed ais5000 object file ({exc})") from None
