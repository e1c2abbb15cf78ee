"""The AIS-5000 machine: load a program, move planes through the host port, run it.

Two executors, chosen once before a run: the fast one (:mod:`ais5000.fast`, numba) and the
traced one (:mod:`ais5000.semantics`, NumPy, one trace line per instruction).  They give the
same states and the same cycle counts.
"""

from __future__ import annotations

import mmap
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from . import errors, fast, isa
from .errors import MachineFault, MachineInputError
from .plan import cost_table
from .program import Program
from .semantics import BY_MNEMONIC as _SEMANTICS
from .semantics import Step, Stop
from .state import (
    MAX_COUNT,
    S_CYCLES,
    S_INSTRUCTIONS,
    S_PC,
    S_SP,
    MachineState,
    pack_plane,
    unpack_plane,
)

#: Clock of the modelled hardware (machine.md: 10 MHz, an assumption).
CLOCK_HZ = 10_000_000
#: Default cycle budget of one run: 2e9 cycles = 200 s of hardware time.
DEFAULT_MAX_CYCLES = 2_000_000_000
#: The largest cycle budget of one run (cycle counters then never overflow int64).
MAX_CYCLES = MAX_COUNT

__all__ = ["CLOCK_HZ", "DEFAULT_MAX_CYCLES", "MAX_CYCLES", "Machine", "MachineFault",
           "RunStats"]


@dataclass
class RunStats:
    """What one call of :meth:`Machine.run` did, and the machine's totals after it."""

    stop: str            # "halt" or "sync"
    cycles: int          # compute cycles of this call
    instructions: int    # instructions of this call
    wall_s: float
    total_cycles: int
    total_instructions: int
    io_cycles: int       # host-port cycles so far (not part of compute cycles)
    executor: str

    @property
    def hw_s(self) -> float:
        """Hardware time of this call's compute cycles at the modelled clock."""
        return self.cycles / CLOCK_HZ


_STOP_NAMES = {
    fast.STOP_ADDRESS: "address", fast.STOP_PC: "pc", fast.STOP_STACK_OVER: "stack",
    fast.STOP_STACK_UNDER: "stack", fast.STOP_OPCODE: "opcode", fast.STOP_BUDGET: "budget",
}


def check_budget(max_cycles: object) -> int:
    """The cycle budget of one run, checked: an int from 0 to :data:`MAX_CYCLES`.

    Parameters
    ----------
    max_cycles : int or None
        None means :data:`DEFAULT_MAX_CYCLES`.

    Returns
    -------
    int

    Raises
    ------
    MachineInputError
        (a ``ValueError``) for anything else.

    Examples
    --------
    >>> check_budget(None) == DEFAULT_MAX_CYCLES
    True
    >>> check_budget(-5)
    Traceback (most recent call last):
    ...
    ais5000.errors.MachineInputError: max_cycles must be an int from 0 to 2**62, not -5
    """
    if max_cycles is None:
        return DEFAULT_MAX_CYCLES
    if (isinstance(max_cycles, bool) or not isinstance(max_cycles, (int, np.integer))
            or not 0 <= max_cycles <= MAX_CYCLES):
        raise MachineInputError(f"max_cycles must be an int from 0 to 2**62, not "
                                f"{max_cycles!r}")
    return int(max_cycles)

_COSTS = cost_table()


def _clear_bank(bank: np.ndarray) -> None:
    """Zero every row of a state's bank (see :meth:`Machine.reset_in_place`)."""
    flat = bank.base
    mapped = getattr(flat.base, "obj", None) if isinstance(flat, np.ndarray) else None
    if isinstance(flat, np.ndarray) and isinstance(mapped, mmap.mmap) and \
            hasattr(mmap, "MADV_REMOVE") and flat.nbytes == len(mapped) == bank.nbytes:
        try:
            mapped.madvise(mmap.MADV_REMOVE)
            return
        except OSError:  # a kernel without it for this mapping: clear by hand
            pass
    bank.fill(0)


class Machine:
    """An AIS-5000 linear array of ``pes`` bit-serial PEs with ``mem_bits`` bits each.

    Examples
    --------
    >>> import numpy as np
    >>> from ais5000 import Machine
    >>> from asm import assemble
    >>> prog = assemble(".plane P, 2\\n.input P\\n.output P\\nld a, [P]\\nnot a, a\\n"
    ...                 "st [P], a\\nhalt\\n")
    >>> m = Machine(pes=8)
    >>> m.load(prog)
    >>> m.write_plane(prog.planes["P"].address, np.array([[1, 0, 1, 0, 0, 0, 0, 0]], bool))
    >>> stats = m.run()
    >>> m.read_plane(prog.planes["P"].address, 1, 8).astype(int).tolist()
    [[0, 1, 0, 1, 1, 1, 1, 1]]
    >>> stats.cycles
    4
    """

    def __init__(self, pes: int = 1024, mem_bits: int = 32768, subsections: int = 1):
        if (isinstance(subsections, bool) or not isinstance(subsections, (int, np.integer))
                or not 1 <= subsections <= isa.MAX_SUBSECTIONS):
            raise MachineInputError(f"subsections must be an int from 1 to "
                                    f"{isa.MAX_SUBSECTIONS}, not {subsections!r}")
        if not isinstance(pes, (int, np.integer)) or isinstance(pes, bool):
            raise MachineInputError(f"pes must be an int, not {pes!r}")
        self.state = MachineState(int(pes) * int(subsections), mem_bits, int(subsections))
        self.program: Program | None = None
        self._tmp = np.zeros((2, self.state.words), dtype=np.uint64)

    # --- configuration -------------------------------------------------------------
    #: Columns the program sees: the physical PEs times the subsections (model v2: the
    #: machine runs an image that wide as subsections, invisibly to the program).
    pes = property(lambda self: self.state.pes)
    #: Subsections (1: every column has its own PE).
    subsections = property(lambda self: self.state.subsections)
    #: Physical PEs of the array.
    array_pes = property(lambda self: self.state.pes // self.state.subsections)
    mem_bits = property(lambda self: self.state.mem_bits)
    cycles = property(lambda self: self.state.cycles)
    instructions = property(lambda self: self.state.instructions)
    io_cycles = property(lambda self: self.state.io_cycles)
    halted = property(lambda self: self.state.halted)
    pc = property(lambda self: self.state.pc)
    flag = property(lambda self: self.state.flag)

    def load(self, program: Program) -> None:
        """Load a program: controller and PE registers reset, PE memory kept."""
        if program.mem_required > self.mem_bits:
            raise ValueError(f"{program.name} needs {program.mem_required} bits of PE memory "
                             f"but the machine has {self.mem_bits}")
        self.program = program
        self.state.reset_registers()

    def reset(self) -> None:
        """Everything to its reset state: memory zeroed, registers reset, counters 0."""
        self.state = MachineState(self.pes, self.mem_bits, self.subsections)

    def reset_in_place(self) -> None:
        """As :meth:`reset`, but keeping the state object and its memory block.

        PE memory is cleared by handing the pages of its anonymous memory map back to the
        kernel (``madvise(MADV_REMOVE)``: the next read of a page sees zeros), so a large
        memory is cleared in microseconds whatever the last run wrote; a small or copied
        memory is filled with zeros.  The result equals a new machine's state
        (``tests/test_runner_reuse.py``).  Used by :func:`host.runner.run_program` to run
        one small program after another without building a machine each time.

        Examples
        --------
        >>> m = Machine(pes=8, mem_bits=4)
        >>> m.write_plane(0, np.ones((2, 8), bool)); m.set_register(1, 5)
        >>> m.reset_in_place()
        >>> m.state == Machine(pes=8, mem_bits=4).state
        True
        """
        st = self.state
        _clear_bank(st.bank)
        st._set_bank(st.bank)
        st.ctrl[:] = 0
        st.stack[:] = 0
        st.scalars[:] = 0
        st.io_cycles = 0
        st.reset_registers()
        self._tmp[:] = 0
        self.program = None

    # --- controller registers ------------------------------------------------------
    def get_register(self, n: int) -> int:
        """The value of controller register ``rn``.

        Examples
        --------
        >>> Machine(pes=8, mem_bits=1).get_register(3)
        0
        """
        return int(self.state.ctrl[self._register_number(n)])

    def set_register(self, n: int, value: int) -> None:
        """Set controller register ``rn`` (as the host does through the port after ``sync``).

        Raises
        ------
        ValueError
            If ``n`` is not 0..15 or ``value`` does not fit the 32-bit register.

        Examples
        --------
        >>> m = Machine(pes=8, mem_bits=1)
        >>> m.set_register(2, -7); m.get_register(2)
        -7
        """
        n = self._register_number(n)
        if not isa.CTRL_MIN <= int(value) <= isa.CTRL_MAX:
            raise ValueError(f"r{n} = {value} does not fit the {isa.CTRL_BITS}-bit controller "
                             f"register ({isa.CTRL_MIN}..{isa.CTRL_MAX})")
        self.state.ctrl[n] = np.int64(value)

    @staticmethod
    def _register_number(n: int) -> int:
        if not 0 <= int(n) < isa.CONTROLLER_REGISTERS:
            raise ValueError(f"controller register r{n} does not exist "
                             f"(r0..r{isa.CONTROLLER_REGISTERS - 1})")
        return int(n)

    # --- host port -----------------------------------------------------------------
    def _check_rows(self, address: int, rows: int) -> None:
        if rows < 0 or address < 0 or address + rows > self.mem_bits:
            raise ValueError(f"host port: rows {address}..{address + rows - 1} are outside "
                             f"PE memory 0..{self.mem_bits - 1}")

    def write_plane(self, address: int, bits: np.ndarray) -> None:
        """Write a (rows, width) bool plane at ``address`` (row y at address + y).

        PEs past ``width`` get 0. Costs one I/O cycle per row (the byte-wide port writes one
        address in all PE groups per cycle).
        """
        bits = np.asarray(bits)
        if bits.ndim != 2:
            raise ValueError(f"host port: a plane is 2-D (rows, width), not shape {bits.shape}")
        rows, width = bits.shape
        if width > self.pes:
            raise ValueError(f"host port: plane is {width} wide but the machine has "
                             f"{self.pes} PEs")
        self._check_rows(address, rows)
        self.state.mem[address:address + rows] = pack_plane(bits.astype(bool), self.pes)
        self.state.io_cycles += rows

    def read_plane(self, address: int, rows: int, width: int | None = None) -> np.ndarray:
        """Read ``rows`` rows from ``address`` as a (rows, width) bool array; 1 I/O cycle a row."""
        width = self.pes if width is None else width
        if not 0 <= width <= self.pes:
            raise ValueError(f"host port: width {width} outside 0..{self.pes}")
        self._check_rows(address, rows)
        self.state.io_cycles += rows
        return unpack_plane(self.state.mem[address:address + rows], width)

    def write_bytes(self, address: int, values: np.ndarray) -> None:
        """Write a (rows, groups) uint8 array in byte layout: row y at ``address + y``, the
        byte of group g (PEs 8g..8g+7, PE 8g+j its bit j) from ``values[y, g]``.

        Groups past ``values.shape[1]`` get 0. One I/O cycle per row (the byte-wide port
        writes one address in all groups per cycle).

        Examples
        --------
        >>> m = Machine(pes=16, mem_bits=2)
        >>> m.write_bytes(0, np.array([[5, 200]], np.uint8))
        >>> m.read_bytes(0, 1).tolist()
        [[5, 200]]
        """
        values = np.asarray(values)
        if values.ndim != 2 or values.shape[1] > self.pes // isa.GROUP:
            raise ValueError(f"host port: byte rows are 2-D with at most "
                             f"{self.pes // isa.GROUP} groups, not shape {values.shape}")
        if values.size and (values.min() < 0 or values.max() > 255):
            raise ValueError("host port: byte values must be 0..255")
        rows, groups = values.shape
        self._check_rows(address, rows)
        block = np.zeros((rows, self.state.words * 8), dtype=np.uint8)
        block[:, :groups] = values
        self.state.mem[address:address + rows] = block.view(np.uint64)
        self.state.io_cycles += rows

    def read_bytes(self, address: int, rows: int) -> np.ndarray:
        """Read ``rows`` rows from ``address`` in byte layout as (rows, groups) uint8;
        one I/O cycle a row."""
        self._check_rows(address, rows)
        self.state.io_cycles += rows
        block = np.ascontiguousarray(self.state.mem[address:address + rows])
        return block.view(np.uint8)[:, : self.pes // isa.GROUP].copy()

    def write_planes(self, address: int, stride: int, values: np.ndarray, bits: int) -> None:
        """Write an integer image as ``bits`` bit planes, plane j at address + j * stride."""
        values = np.asarray(values)
        for j in range(bits):
            self.write_plane(address + j * stride, ((values >> j) & 1).astype(bool))

    def read_planes(self, address: int, stride: int, rows: int, width: int,
                    bits: int) -> np.ndarray:
        """Read ``bits`` bit planes into an integer image (least significant plane first)."""
        dtype = np.uint8 if bits <= 8 else np.uint16 if bits <= 16 else np.uint32
        out = np.zeros((rows, width), dtype=dtype)
        for j in range(bits):
            out |= np.left_shift(self.read_plane(address + j * stride, rows, width).astype(dtype),
                                 dtype(j))
        return out

    # --- running -------------------------------------------------------------------
    def run(self, max_cycles: int | None = None, *,
            trace: TextIO | Callable[[str], None] | None = None,
            executor: str | None = None, profile: np.ndarray | None = None) -> RunStats:
        """Run from the current pc until ``halt`` or ``sync``.

        Parameters
        ----------
        max_cycles : the cycle budget of this call (default :data:`DEFAULT_MAX_CYCLES`);
            running past it is a :class:`MachineFault`.
        trace : a text file or a callable that receives one line per instruction; selects
            the traced executor.
        executor : "fast" or "traced" (default: traced if ``trace`` or ``profile`` is given,
            else fast).
        profile : an int64 array with one entry per instruction; each instruction executed
            adds its cycles to its entry (selects the traced executor).

        After ``sync`` the host may use the port and the controller registers, then call
        ``run`` again to continue with the next instruction.
        """
        if self.program is None:
            raise ValueError("no program loaded")
        if self.state.halted:
            raise ValueError("the machine has halted; load a program again to rerun it")
        budget = check_budget(max_cycles)
        sp = int(self.state.scalars[S_SP])
        if not 0 <= sp <= isa.CALL_STACK_DEPTH or self.state.pc < 0:
            raise MachineInputError(f"machine state: stack pointer {sp} or pc {self.state.pc} "
                                    f"is outside its range; reload the program or the state")
        executor = executor or ("traced" if trace is not None or profile is not None else "fast")
        if profile is not None and executor != "traced":
            raise ValueError("a profile needs the traced executor")
        start_cycles, start_instr = self.state.cycles, self.state.instructions
        t0 = time.perf_counter()
        if executor == "fast":
            stop = self._run_fast(budget)
        elif executor == "traced":
            stop = self._run_traced(budget, trace, profile)
        else:
            raise ValueError(f"executor must be 'fast' or 'traced', not {executor!r}")
        wall = time.perf_counter() - t0
        if stop == "halt":
            self.state.halted = True
        return RunStats(stop=stop, cycles=self.state.cycles - start_cycles,
                        instructions=self.state.instructions - start_instr, wall_s=wall,
                        total_cycles=self.state.cycles,
                        total_instructions=self.state.instructions,
                        io_cycles=self.state.io_cycles, executor=executor)

    def step(self, count: int = 1, *, trace: TextIO | Callable[[str], None] | None = None
             ) -> RunStats:
        """Run at most ``count`` instructions with the traced executor (a debugger's step).

        Parameters
        ----------
        count : int
            Instructions to run (at least 1).
        trace : a text file or a callable for one trace line per instruction.

        Returns
        -------
        RunStats
            ``stop`` is "step" when ``count`` instructions ran without a halt or sync.

        Raises
        ------
        MachineFault
            On a fault, as :meth:`run`.

        Examples
        --------
        >>> from asm import assemble
        >>> m = Machine(pes=8, mem_bits=1)
        >>> m.load(assemble("li r1, 2\\nli r2, 3\\nhalt"))
        >>> m.step().stop, m.pc, m.step(5).stop, m.cycles
        ('step', 1, 'halt', 3)
        """
        if self.program is None:
            raise ValueError("no program loaded")
        if self.state.halted:
            raise ValueError("the machine has halted; load a program again to rerun it")
        if count < 1:
            raise ValueError(f"step count must be at least 1, not {count}")
        start_cycles, start_instr = self.state.cycles, self.state.instructions
        t0 = time.perf_counter()
        stop = self._run_traced(DEFAULT_MAX_CYCLES, trace, None, limit=count)
        if stop == "halt":
            self.state.halted = True
        return RunStats(stop=stop, cycles=self.state.cycles - start_cycles,
                        instructions=self.state.instructions - start_instr,
                        wall_s=time.perf_counter() - t0, total_cycles=self.state.cycles,
                        total_instructions=self.state.instructions,
                        io_cycles=self.state.io_cycles, executor="traced")

    def _fault(self, kind: str, message: str) -> MachineFault:
        pc = self.state.pc
        loc = None
        if self.program is not None and 0 <= pc < len(self.program):
            loc = self.program.locations[pc]
        return MachineFault(kind, message, pc, loc, self.state.cycles)

    def _run_fast(self, budget: int) -> str:
        s = self.state
        assert self.program is not None
        plan = self.program.plan(s.mem_bits, s.subsections)
        code = fast.run_kernel(plan, _COSTS, s.bank, s.mem_bits, s.ctrl, s.stack,
                               s.scalars, s.pes, budget, self._tmp)
        if code == fast.STOP_HALT:
            return "halt"
        if code == fast.STOP_SYNC:
            return "sync"
        if code == fast.STOP_STATE:
            raise MachineInputError("machine state: the fast executor refused its arrays or "
                                    "its stack pointer; reload the program or the state")
        raise self._fault(_STOP_NAMES[code], self._fault_message(code, budget))

    def _fault_message(self, code: int, budget: int) -> str:
        s = self.state
        pc = s.pc
        assert self.program is not None
        if code == fast.STOP_PC:
            return errors.pc_text(pc, len(self.program))
        if code == fast.STOP_BUDGET:
            return errors.budget_text(budget)
        f = self.program.fields(pc)
        if code == fast.STOP_ADDRESS:
            # the reference semantics, on a copy, says which address and how
            try:
                _SEMANTICS[isa.BY_OPCODE[f["opcode"]].mnemonic](Step(s.copy(), 0), f)
            except Stop as st:
                return st.message
            return "address fault"  # pragma: no cover - the executors disagree
        if code == fast.STOP_STACK_OVER:
            return errors.stack_overflow_text(isa.CALL_STACK_DEPTH)
        if code == fast.STOP_STACK_UNDER:
            return errors.STACK_UNDERFLOW_TEXT
        return isa.operand_problem(f) or f"bad instruction {self.program.words[pc]:#018x}"

    def _run_traced(self, budget: int, trace, profile=None, limit: int | None = None) -> str:
        s = self.state
        prog = self.program
        assert prog is not None
        n = len(prog)
        emit = None
        if trace is not None:
            emit = trace if callable(trace) else (lambda line: trace.write(line + "\n"))
        fields_cache, problems, costs, labels = prog.traced_tables(s.subsections)
        end = s.cycles + budget
        cpu = Step(s, n)
        ran = 0
        while True:
            if limit is not None and ran >= limit:
                return "step"
            ran += 1
            pc = s.pc
            if not 0 <= pc < n:
                raise self._fault("pc", errors.pc_text(pc, n))
            f = fields_cache[pc]
            spec = isa.BY_OPCODE[f["opcode"]]
            if s.cycles + costs[pc] > end:
                raise self._fault("budget", errors.budget_text(budget))
            problem = problems[pc]
            if problem is not None:
                raise self._fault("opcode", problem)
            cpu.next_pc = pc + 1
            stop = None
            try:
                wrote = _SEMANTICS[spec.mnemonic](cpu, f)
            except Stop as st:
                if st.reason not in ("halt", "sync"):
                    raise self._fault(st.reason, st.message) from None
                stop = st.reason
                wrote = stop
                cpu.next_pc = pc if stop == "halt" else pc + 1
            if emit is not None:
                loc = prog.locations[pc]
                emit(f"cycle={s.cycles:<9d} pc={pc:<5d} {loc.file}:{loc.line:<4d} "
                     f"{isa.format_instruction(f, labels):<28s} | {wrote}")
            s.scalars[S_CYCLES] += costs[pc]
            if profile is not None:
                profile[pc] += costs[pc]
            s.scalars[S_INSTRUCTIONS] += 1
            s.scalars[S_PC] = cpu.next_pc
            if stop is not None:
                return stop

    # --- state ---------------------------------------------------------------------
    def copy(self) -> Machine:
        other = Machine.__new__(Machine)
        other.state = self.state.copy()
        other.program = self.program
        other._tmp = np.zeros((2, other.state.words), dtype=np.uint64)
        return other

    def save_state(self, path) -> None:
        self.state.save(path)

    def load_state(self, path) -> None:
        state = MachineState.load(path)
        self.state = state
        self._tmp = np.zeros((2, state.words), dtype=np.uint64)
