"""Machine state: one plain object holding everything the AIS-5000 model remembers.

PE memory and PE registers are bit-packed: PE ``c`` is bit ``c % 64`` of word ``c // 64``
of a row of ``words = ceil(pes / 64)`` uint64 words.  Bits past the last PE (padding) have
no meaning: they are masked out whenever the state is read, compared or saved.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import isa
from .errors import StateFileError

#: Version of the ``.npz`` state format written by :meth:`MachineState.save`.  Version 2
#: (model v2) adds the field ``subsections``; version 1 files load as one subsection.
STATE_FORMAT_VERSION = 2
#: The state format versions :meth:`MachineState.load` reads.
STATE_FORMAT_VERSIONS = (1, 2)

REGISTER_NAMES = ("A", "B", "C", "D", "E")
REG_A, REG_B, REG_C, REG_D, REG_E = range(5)

# Scalar slots of the controller, shared by both executors.
S_PC, S_FLAG, S_EDGE, S_SP, S_CYCLES, S_INSTRUCTIONS = range(6)
N_SCALARS = 6

MIN_PES, MAX_PES = 8, 8192
MAX_MEM_BITS = 1 << 23

# Rows of the bank after PE memory, relative to mem_bits: the registers A..E, then the rows
# the fast executor uses for neighbour reads (PE and group links) and constants.
ROW_A, ROW_LEFT, ROW_RIGHT, ROW_ZERO, ROW_ONES, ROW_BLEFT, ROW_BRIGHT = 0, 5, 6, 7, 8, 9, 10
BANK_EXTRA_ROWS = 11


#: Banks at least this large are fresh anonymous memory maps (see :func:`zeroed`).
MMAP_BYTES = 1 << 20


def zeroed(rows: int, words: int) -> np.ndarray:
    """A (rows, words) uint64 array of zeros.

    Large ones are anonymous memory maps: the kernel gives zeroed pages when they are first
    touched, so a machine with a large PE memory is created in microseconds.  (``np.zeros``
    of a few MiB, once the C library has raised its mmap threshold after a free of that
    size, clears every byte: about 1 ms for the default 1024-PE machine.)

    Examples
    --------
    >>> zeroed(3, 2).sum(), zeroed(1 << 15, 16).shape
    (np.uint64(0), (32768, 16))
    """
    nbytes = rows * words * 8
    if nbytes < MMAP_BYTES:
        return np.zeros((rows, words), dtype=np.uint64)
    import mmap

    buf = mmap.mmap(-1, nbytes)
    return np.frombuffer(buf, dtype=np.uint64).reshape(rows, words)


def words_for(pes: int) -> int:
    """The number of uint64 words of a bit-packed PE row of ``pes`` PEs.

    Parameters
    ----------
    pes : int
        The number of PEs (image columns).

    Returns
    -------
    int
        ``ceil(pes / 64)``.

    Examples
    --------
    >>> words_for(64), words_for(72)
    (1, 2)
    """
    return (pes + 63) // 64


@functools.lru_cache(maxsize=64)
def padding_mask(pes: int) -> np.ndarray:
    """A row with ones exactly at the bits that are real PEs (cached, read-only).

    Examples
    --------
    >>> hex(int(padding_mask(72)[1]))
    '0xff'
    """
    mask = np.full(words_for(pes), np.uint64(0xFFFFFFFFFFFFFFFF), dtype=np.uint64)
    rem = pes % 64
    if rem:
        mask[-1] = np.uint64((1 << rem) - 1)
    mask.flags.writeable = False
    return mask


def pack_plane(bits: np.ndarray, pes: int) -> np.ndarray:
    """Pack a (rows, width) bool array into (rows, words) uint64; width <= pes."""
    rows, width = bits.shape
    padded = np.zeros((rows, words_for(pes) * 64), dtype=bool)
    padded[:, :width] = bits
    packed = np.packbits(padded.reshape(rows, -1, 64), axis=2, bitorder="little")
    return packed.view("<u8").reshape(rows, -1).astype(np.uint64)


def unpack_plane(words: np.ndarray, width: int) -> np.ndarray:
    """Unpack (rows, words) uint64 into a (rows, width) bool array."""
    words = np.ascontiguousarray(words, dtype="<u8")
    rows = words.shape[0]
    as_bytes = words.view(np.uint8).reshape(rows, -1)
    bits = np.unpackbits(as_bytes, axis=1, bitorder="little")
    return bits[:, :width].astype(bool)


@dataclass
class Difference:
    """Where two machine states first differ."""

    what: str  # "memory", "register A", "controller r3", "pc", ...
    address: int | None = None
    pe: int | None = None
    left: int | None = None
    right: int | None = None

    def __str__(self) -> str:
        where = self.what
        if self.address is not None:
            where += f" at address {self.address}"
        if self.pe is not None:
            where += f" in PE {self.pe}"
        return f"{where}: {self.left} != {self.right}"


class MachineState:
    """All the state of the model: PE memory and registers, the controller, the counters."""

    def __init__(self, pes: int = 1024, mem_bits: int = 32768, subsections: int = 1):
        if not isinstance(pes, (int, np.integer)) or pes % 8 or not MIN_PES <= pes <= MAX_PES:
            raise ValueError(f"pes must be a multiple of 8 from {MIN_PES} to {MAX_PES}, not {pes}")
        if not isinstance(mem_bits, (int, np.integer)) or not 1 <= mem_bits <= MAX_MEM_BITS:
            raise ValueError(f"mem_bits must be from 1 to {MAX_MEM_BITS}, not {mem_bits}")
        if (not isinstance(subsections, (int, np.integer))
                or not 1 <= subsections <= isa.MAX_SUBSECTIONS
                or pes % (8 * subsections)):
            raise ValueError(f"subsections must be from 1 to {isa.MAX_SUBSECTIONS} and divide "
                             f"the {pes} columns into multiples of 8 PEs, not {subsections}")
        #: columns the program sees (PEs times subsections) and the number of subsections
        self.subsections = int(subsections)
        self.pes = int(pes)
        self.mem_bits = int(mem_bits)
        self.words = words_for(self.pes)
        self._set_bank(zeroed(self.mem_bits + BANK_EXTRA_ROWS, self.words))
        self.ctrl = np.zeros(isa.CONTROLLER_REGISTERS, dtype=np.int64)
        self.stack = np.zeros(isa.CALL_STACK_DEPTH, dtype=np.int64)
        self.scalars = np.zeros(N_SCALARS, dtype=np.int64)
        self.io_cycles = 0
        self.halted = False
        self.reset_registers()

    def _set_bank(self, bank: np.ndarray) -> None:
        # One array holds PE memory, the PE registers and the executors' scratch rows, so
        # that the fast executor names every operand by a row number (no array views).
        self.bank = bank
        self.mem = bank[: self.mem_bits]
        self.regs = bank[self.mem_bits: self.mem_bits + 5]
        bank[self.mem_bits + ROW_ONES - ROW_A] = np.uint64(0xFFFFFFFFFFFFFFFF)
        bank[self.mem_bits + ROW_ZERO - ROW_A] = 0

    # --- reset ---------------------------------------------------------------------
    def reset_registers(self) -> None:
        """PE registers to their reset values (E = 1, others 0) and the controller to 0."""
        self.regs[:] = 0
        self.regs[REG_E] = padding_mask(self.pes)
        self.ctrl[:] = 0
        self.stack[:] = 0
        pc_cycles = self.scalars[[S_CYCLES, S_INSTRUCTIONS]].copy()
        self.scalars[:] = 0
        self.scalars[[S_CYCLES, S_INSTRUCTIONS]] = pc_cycles
        self.halted = False

    # --- scalar views --------------------------------------------------------------
    pc = property(lambda s: int(s.scalars[S_PC]))
    flag = property(lambda s: int(s.scalars[S_FLAG]))
    edge = property(lambda s: int(s.scalars[S_EDGE]))
    cycles = property(lambda s: int(s.scalars[S_CYCLES]))
    instructions = property(lambda s: int(s.scalars[S_INSTRUCTIONS]))

    # --- copy, compare, save, load -------------------------------------------------
    def copy(self) -> MachineState:
        other = MachineState.__new__(MachineState)
        other.pes, other.mem_bits, other.words = self.pes, self.mem_bits, self.words
        other.subsections = self.subsections
        other._set_bank(self.bank.copy())
        other.ctrl = self.ctrl.copy()
        other.stack = self.stack.copy()
        other.scalars = self.scalars.copy()
        other.io_cycles = self.io_cycles
        other.halted = self.halted
        return other

    def first_difference(self, other: MachineState) -> Difference | None:
        """The first place where two states differ (memory by address then PE), or None."""
        if (self.pes, self.mem_bits) != (other.pes, other.mem_bits):
            return Difference("shape", left=self.pes, right=other.pes)
        if self.subsections != other.subsections:
            return Difference("subsections", left=self.subsections, right=other.subsections)
        mask = padding_mask(self.pes)
        for name, a, b in (("memory", self.mem, other.mem),):
            diff = (a ^ b) & mask
            rows = np.flatnonzero(diff.any(axis=1))
            if rows.size:
                r = int(rows[0])
                pe = _first_bit(diff[r])
                return Difference(name, address=r, pe=pe, left=_bit(a[r], pe), right=_bit(b[r], pe))
        for k, regname in enumerate(REGISTER_NAMES):
            diff = (self.regs[k] ^ other.regs[k]) & mask
            if diff.any():
                pe = _first_bit(diff)
                return Difference(f"register {regname}", pe=pe, left=_bit(self.regs[k], pe),
                                  right=_bit(other.regs[k], pe))
        for k in range(isa.CONTROLLER_REGISTERS):
            if self.ctrl[k] != other.ctrl[k]:
                return Difference(f"controller r{k}", left=int(self.ctrl[k]),
                                  right=int(other.ctrl[k]))
        names = ("pc", "flag F", "edge", "stack pointer", "cycles", "instructions")
        for k, n in enumerate(names):
            if self.scalars[k] != other.scalars[k]:
                return Difference(n, left=int(self.scalars[k]), right=int(other.scalars[k]))
        sp = int(self.scalars[S_SP])
        for k in range(sp):
            if self.stack[k] != other.stack[k]:
                return Difference(f"call stack entry {k}", left=int(self.stack[k]),
                                  right=int(other.stack[k]))
        if self.io_cycles != other.io_cycles:
            return Difference("io cycles", left=self.io_cycles, right=other.io_cycles)
        return None

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MachineState) and self.first_difference(other) is None

    def save(self, path: str | Path) -> None:
        """Save to ``.npz`` (format version :data:`STATE_FORMAT_VERSION`), atomically.

        Parameters
        ----------
        path : str or Path
            The file to write; its folder must exist.

        Raises
        ------
        StateFileError
            If ``path`` is a folder, its folder does not exist or the file cannot be
            written; no temporary file is left behind.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> d = pathlib.Path(tempfile.mkdtemp())
        >>> MachineState(pes=8, mem_bits=4).save(d / "s.npz")
        >>> MachineState.load(d / "s.npz").pes
        8
        """
        import io
        import os
        import tempfile

        path = Path(path)
        if path.is_dir():
            raise StateFileError(path, "is a folder, not a file")
        folder = path.parent
        if not folder.is_dir():
            raise StateFileError(path, f"folder {folder} does not exist")
        mask = padding_mask(self.pes)
        buf = io.BytesIO()
        np.savez_compressed(buf, format_version=np.int64(STATE_FORMAT_VERSION),
                            pes=np.int64(self.pes), mem_bits=np.int64(self.mem_bits),
                            mem=self.mem & mask, regs=self.regs & mask, ctrl=self.ctrl,
                            stack=self.stack, scalars=self.scalars,
                            io_cycles=np.int64(self.io_cycles), halted=np.bool_(self.halted),
                            subsections=np.int64(self.subsections))
        tmp = None
        try:
            fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + path.name, suffix=".tmp")
            with os.fdopen(fd, "wb") as f:
                f.write(buf.getvalue())
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual permissions
            os.replace(tmp, path)
            tmp = None
        except OSError as exc:
            raise StateFileError(path, f"cannot be written ({exc.strerror or exc})") from None
        finally:
            if tmp is not None and os.path.exists(tmp):
                os.unlink(tmp)

    @classmethod
    def load(cls, path: str | Path) -> MachineState:
        """Load a state saved by :meth:`save`, checking every field before using it.

        Parameters
        ----------
        path : str or Path
            An ``.npz`` file written by :meth:`save`.

        Returns
        -------
        MachineState

        Raises
        ------
        StateFileError
            (a ``ValueError`` and a ``MachineFault``) naming the file and the first field
            that is missing, extra, of the wrong type or shape, or out of range; or saying
            the file is missing, a folder, too large, or not an ``.npz`` archive.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> bad = pathlib.Path(tempfile.mkdtemp()) / "bad.npz"
        >>> _ = bad.write_text("hello")
        >>> MachineState.load(bad)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ais5000.errors.StateFileError: machine state ...bad.npz: not an .npz archive
        """
        return _load_state(cls, Path(path))


# --- loading a state file, defensively -----------------------------------------------------

#: Largest pc (and call-stack entry) a state file may hold; the executors check the pc
#: against the loaded program at every instruction fetch.
MAX_PC = (1 << 32) - 1
#: Largest cycle, instruction and I/O cycle count a state file may hold (and the largest
#: cycle budget of one run): counters then never overflow int64.
MAX_COUNT = 1 << 62
#: Largest ``.npz`` accepted: the uncompressed state of the largest legal machine plus slack.
MAX_STATE_FILE_BYTES = (MAX_MEM_BITS + BANK_EXTRA_ROWS) * words_for(MAX_PES) * 8 + (1 << 20)

_SCALAR_RANGES = (("pc", 0, MAX_PC), ("flag F", 0, 1), ("edge", 0, 1),
                  ("stack pointer", 0, isa.CALL_STACK_DEPTH), ("cycles", 0, MAX_COUNT),
                  ("instructions", 0, MAX_COUNT))
_FIELDS = ("format_version", "pes", "mem_bits", "mem", "regs", "ctrl", "stack", "scalars",
           "io_cycles", "halted")


def _load_state(cls: type[MachineState], path: Path) -> MachineState:
    import zipfile

    if path.is_dir():
        raise StateFileError(path, "is a folder, not a state file")
    if not path.is_file():
        raise StateFileError(path, "no such file")
    size = path.stat().st_size
    if size > MAX_STATE_FILE_BYTES:
        raise StateFileError(path, f"{size} bytes is larger than any machine state "
                                   f"({MAX_STATE_FILE_BYTES} bytes at most)")
    try:
        with zipfile.ZipFile(path) as z:
            return _read_members(cls, path, z)
    except zipfile.BadZipFile:
        raise StateFileError(path, "not an .npz archive") from None
    except StateFileError:
        raise
    except (OSError, EOFError, ValueError) as exc:
        raise StateFileError(path, f"unreadable ({exc})") from None


class _Members:
    """The ``.npy`` members of a state archive, each read with a size limit and checked."""

    def __init__(self, path: Path, z):
        self.path, self.z = path, z
        self.names = z.namelist()
        self.members = {n[:-4]: n for n in self.names if n.endswith(".npy")}

    def read(self, name: str, limit: int) -> np.ndarray:
        path = self.path
        info = self.z.getinfo(self.members[name])
        if info.file_size > limit + 4096:
            raise StateFileError(path, f"field {name!r} is {info.file_size} bytes, more than "
                                       "its shape allows")
        with self.z.open(info) as f:
            try:
                return np.lib.format.read_array(f, allow_pickle=False)
            except (ValueError, OSError, EOFError) as exc:
                raise StateFileError(path, f"field {name!r} is not a NumPy array ({exc})") \
                    from None

    def integer(self, name: str, lo: int, hi: int) -> int:
        a = self.read(name, 8)
        if a.shape != () or a.dtype != np.int64:
            raise StateFileError(self.path, f"field {name!r} must be one int64, not "
                                            f"{a.dtype} of shape {a.shape}")
        v = int(a)
        if not lo <= v <= hi:
            raise StateFileError(self.path, f"field {name!r} = {v} is outside {lo}..{hi}")
        return v

    def array(self, name: str, dtype: type, shape: tuple[int, ...]) -> np.ndarray:
        a = self.read(name, int(np.prod(shape)) * 8)
        if a.dtype != np.dtype(dtype) or a.shape != shape:
            raise StateFileError(self.path, f"field {name!r} must be {np.dtype(dtype)} of "
                                            f"shape {shape}, not {a.dtype} of shape {a.shape}")
        return a


def _read_version(m: _Members) -> int:
    """The archive's format version, after checking it holds exactly that version's fields."""
    path = m.path
    if "format_version" not in m.members:
        raise StateFileError(path, "field 'format_version' is missing (not a machine state)")
    version = m.integer("format_version", -(1 << 63), (1 << 63) - 1)
    if version not in STATE_FORMAT_VERSIONS:
        raise StateFileError(path, f"format version {version} is not supported (this build "
                                   f"reads versions "
                                   f"{', '.join(map(str, STATE_FORMAT_VERSIONS))})")
    fields = _FIELDS + (("subsections",) if version >= 2 else ())
    extra = sorted(set(m.names) - {f + ".npy" for f in fields})
    if extra:
        raise StateFileError(path, f"unexpected field {extra[0]!r}")
    for name in fields:
        if name not in m.members:
            raise StateFileError(path, f"field {name!r} is missing")
    return version


def _read_controller(m: _Members) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The controller registers, the call stack and the scalars, each range-checked."""
    path = m.path
    ctrl = m.array("ctrl", np.int64, (isa.CONTROLLER_REGISTERS,))
    bad = np.flatnonzero((ctrl < isa.CTRL_MIN) | (ctrl > isa.CTRL_MAX))
    if bad.size:
        k = int(bad[0])
        raise StateFileError(path, f"field 'ctrl': r{k} = {int(ctrl[k])} does not fit the "
                                   f"{isa.CTRL_BITS}-bit controller register "
                                   f"({isa.CTRL_MIN}..{isa.CTRL_MAX})")
    stack = m.array("stack", np.int64, (isa.CALL_STACK_DEPTH,))
    bad = np.flatnonzero((stack < 0) | (stack > MAX_PC))
    if bad.size:
        k = int(bad[0])
        raise StateFileError(path, f"field 'stack': entry {k} = {int(stack[k])} is outside "
                                   f"0..{MAX_PC}")
    scalars = m.array("scalars", np.int64, (N_SCALARS,))
    for k, (what, lo, hi) in enumerate(_SCALAR_RANGES):
        if not lo <= int(scalars[k]) <= hi:
            raise StateFileError(path, f"field 'scalars': {what} = {int(scalars[k])} is "
                                       f"outside {lo}..{hi}")
    return ctrl, stack, scalars


def _read_members(cls: type[MachineState], path: Path, z) -> MachineState:
    m = _Members(path, z)
    version = _read_version(m)
    pes = m.integer("pes", MIN_PES, MAX_PES)
    if pes % 8:
        raise StateFileError(path, f"field 'pes' = {pes} is not a multiple of 8")
    mem_bits = m.integer("mem_bits", 1, MAX_MEM_BITS)
    words = words_for(pes)
    mem = m.array("mem", np.uint64, (mem_bits, words))
    regs = m.array("regs", np.uint64, (len(REGISTER_NAMES), words))
    ctrl, stack, scalars = _read_controller(m)
    io_cycles = m.integer("io_cycles", 0, MAX_COUNT)
    halted = m.read("halted", 1)
    if halted.shape != () or halted.dtype != np.bool_:
        raise StateFileError(path, f"field 'halted' must be one bool, not {halted.dtype} of "
                                   f"shape {halted.shape}")
    subsections = m.integer("subsections", 1, isa.MAX_SUBSECTIONS) if version >= 2 else 1
    if pes % (8 * subsections):
        raise StateFileError(path, f"field 'subsections' = {subsections} does not divide the "
                                   f"{pes} columns into groups of 8 PEs")
    state = cls(pes, mem_bits, subsections)
    mask = padding_mask(pes)
    state.mem[:] = mem & mask
    state.regs[:] = regs & mask
    state.ctrl[:] = ctrl
    state.stack[:] = stack
    state.scalars[:] = scalars
    state.io_cycles = io_cycles
    state.halted = bool(halted)
    return state


def _first_bit(row: np.ndarray) -> int:
    w = int(np.flatnonzero(row)[0])
    v = int(row[w])
    return w * 64 + ((v & -v).bit_length() - 1)


def _bit(row: np.ndarray, pe: int) -> int:
    return (int(row[pe // 64]) >> (pe % 64)) & 1
