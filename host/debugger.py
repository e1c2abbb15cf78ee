"""A debugger for array programs: step, break, watch, print, show, diff and step back.

:class:`Debugger` holds a machine with a program loaded and its inputs written, and runs it
with the traced executor (:meth:`ais5000.Machine.step`), one instruction at a time, so it
can stop anywhere.  :meth:`Debugger.command` runs one command line and returns its text;
``ais5000 debug`` (:mod:`host.cli.debug`) is the same commands at a prompt with readline
history and completion, or from a script (``--commands FILE``).  The commands:

``step [n]``, ``next`` (over a ``call``), ``continue``, ``break LABEL | FILE:LINE | @CYCLE``,
``watch rN | a..e | [ADDR] | PLANE[+ROW]``, ``delete N``, ``info``, ``print rN | a..e | pc |
flag | [ADDR] | PLANE[+ROW]`` (``/b`` after a name prints bytes per group), ``show PLANE
[--png FILE]``, ``save FILE``, ``diff FILE``, ``list``, ``reverse-step [n]``.

>>> import numpy as np
>>> d = Debugger("li r1, 3\\nagain: loop r1, again\\nhalt", pes=8)
>>> print(d.command("break again"))
breakpoint 1 at pc 1 (<source>:2)
>>> print(d.command("continue"))
breakpoint 1: cycle=1 pc=1 <source>:2  loop r1, again
>>> print(d.command("print r1"))
r1 = 3
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ais5000 import Machine, MachineFault, MachineState, isa
from ais5000.program import Program
from ais5000.state import REGISTER_NAMES, unpack_plane

from .debugger_view import MachineView
from .errors import UserError

__all__ = ["Debugger", "MachineView"]

#: Instructions between two snapshots for ``reverse-step`` (doubles when memory runs out).
SNAPSHOT_EVERY = 64
#: Most bytes the snapshots of one session may hold.
MAX_SNAPSHOT_BYTES = 64 << 20
#: Most instructions one ``continue`` or ``next`` runs before it stops by itself.
MAX_CONTINUE = 10_000_000
#: PEs ``print`` shows of a row (the rest is elided).
PRINT_PES = 64


@dataclass
class _Break:
    number: int
    pc: int | None = None
    cycle: int | None = None
    text: str = ""


@dataclass
class _Watch:
    number: int
    what: str
    value: Any = None


class Debugger:
    """A machine, a program and its inputs, under a debugger's control.

    Parameters
    ----------
    program : str, Path or Program
        What :func:`host.runner.load_program` accepts: a path, a bundled program name,
        source text or an assembled program.
    inputs : mapping of str to array, optional
        ``.input`` plane name -> image, as for :func:`host.runner.run_program`.
    params : mapping of str to int, optional
        ``.param`` values (``ROWS`` defaults to the inputs' rows).
    pes, mem_bits, subsections : int
        The machine (``mem_bits`` defaults as for ``ais5000 run``).

    Raises
    ------
    UserError
        For a program or inputs that ``ais5000 run`` would refuse.

    Examples
    --------
    >>> d = Debugger("li r1, 7\\nhalt", pes=8)
    >>> print(d.command("step"))
    cycle=1 pc=1 <source>:2  halt
    >>> print(d.command("print r1"))
    r1 = 7
    """

    def __init__(self, program: Any, inputs: Mapping[str, np.ndarray] | None = None, *,
                 params: Mapping[str, int] | None = None, pes: int = 1024,
                 mem_bits: int | None = None, subsections: int = 1):
        from .runner import _check_plane_input, _input_shape, load_program

        inputs = dict(inputs or {})
        self.program: Program = load_program(program, params=params,
                                             shape=_input_shape(inputs))
        for name in inputs:
            if name not in self.program.inputs:
                raise UserError(f"unknown input {name!r} (the program's inputs are: "
                                f"{', '.join(self.program.inputs) or 'none'})")
        bits = mem_bits if mem_bits is not None else max(32768, self.program.mem_required)
        try:
            self.machine = Machine(pes=pes, mem_bits=bits, subsections=subsections)
            self.machine.load(self.program)
        except ValueError as exc:
            raise UserError(str(exc)) from None
        for name, value in inputs.items():
            plane = self.program.planes[name]
            arr = _check_plane_input(name, value, plane.bits, plane.rows, self.machine.pes)
            if plane.bits == 1:
                self.machine.write_plane(plane.address, arr)
            else:
                self.machine.write_planes(plane.address, plane.rows + 2, arr, plane.bits)
        self.breaks: list[_Break] = []
        self.watches: list[_Watch] = []
        self._numbers = 0
        self._every = SNAPSHOT_EVERY
        self._snapshots: dict[int, MachineState] = {0: self.machine.state.copy()}
        self.last_stop = ""

    # --- where the machine is -----------------------------------------------------------
    def where(self) -> str:
        """The next instruction: cycle, pc, source line and its disassembly.

        Returns
        -------
        str

        Examples
        --------
        >>> Debugger("halt\\n", pes=8).where()
        'cycle=0 pc=0 <source>:1  halt'
        """
        m, p = self.machine, self.program
        if m.halted:
            return f"halted at cycle {m.cycles}"
        if not 0 <= m.pc < len(p):
            return f"cycle={m.cycles} pc={m.pc} (outside the program)"
        loc = p.locations[m.pc]
        return (f"cycle={m.cycles} pc={m.pc} {loc.file}:{loc.line}  "
                f"{isa.format_instruction(p.fields(m.pc), self._labels())}")

    def _labels(self) -> dict[int, str]:
        return self.program.traced_tables(self.machine.subsections)[3]

    # --- running ------------------------------------------------------------------------
    def _one(self) -> str | None:
        """Run one instruction; the reason to stop, or None to go on."""
        m = self.machine
        if m.halted:
            return "the program has halted"
        try:
            stats = m.step(1)
        except MachineFault as fault:
            return str(fault)
        count = m.instructions
        if count % self._every == 0:
            self._snapshot(count)
        if stats.stop in ("halt", "sync"):
            return stats.stop
        for w in self.watches:
            now = self._value(w.what)
            if not _same(now, w.value):
                old, w.value = w.value, now
                return f"watchpoint {w.number}: {w.what} {_short(old)} -> {_short(now)}"
        for b in self.breaks:
            if b.pc is not None and m.pc == b.pc:
                return f"breakpoint {b.number}"
            if b.cycle is not None and m.cycles >= b.cycle and b.text != "hit":
                b.text = "hit"
                return f"breakpoint {b.number} (cycle {b.cycle})"
        return None

    def _snapshot(self, count: int) -> None:
        self._snapshots[count] = self.machine.state.copy()
        size = sum(s.bank.nbytes for s in self._snapshots.values())
        if size > MAX_SNAPSHOT_BYTES:
            self._every *= 2
            self._snapshots = {k: v for k, v in self._snapshots.items()
                               if k % self._every == 0}

    def _report(self, reason: str | None) -> str:
        self.last_stop = reason or ""
        if reason is None or reason == "sync":
            return (f"{reason}: " if reason else "") + self.where()
        if reason == "halt":
            return f"halted at cycle {self.machine.cycles}"
        if reason.startswith(("breakpoint", "watchpoint")):
            return f"{reason}: {self.where()}"
        return reason

    def step(self, count: int = 1) -> str:
        """Run ``count`` instructions (fewer if one stops the machine); where it is now.

        Examples
        --------
        >>> Debugger("li r1, 2\\nagain: addi r2, r2, 1\\nloop r1, again\\nhalt\\n", pes=8).step(2)
        'cycle=2 pc=2 <source>:3  loop r1, again'
        """
        reason = None
        for _ in range(count):
            reason = self._one()
            if reason is not None:
                break
        if reason is not None and reason.startswith(("breakpoint", "watchpoint")):
            return self._report(reason)
        return self._report(reason)

    def cont(self) -> str:
        """Run until a breakpoint, a watchpoint, halt, sync or a fault.

        Examples
        --------
        >>> Debugger("li r1, 2\\nagain: addi r2, r2, 1\\nloop r1, again\\nhalt\\n", pes=8).cont()
        'halted at cycle 6'
        """
        for _ in range(MAX_CONTINUE):
            reason = self._one()
            if reason is not None:
                return self._report(reason)
        return f"stopped after {MAX_CONTINUE} instructions: {self.where()}"

    def next(self) -> str:
        """Like :meth:`step`, but runs a ``call`` through to its return.

        Examples
        --------
        >>> Debugger("call f\\nhalt\\nf: li r1, 1\\nret\\n", pes=8).next()
        'cycle=3 pc=1 <source>:2  halt'
        """
        m = self.machine
        if m.halted or not 0 <= m.pc < len(self.program) \
                or self.program.fields(m.pc)["opcode"] != isa.OP_CALL:
            return self.step(1)
        back, depth = m.pc + 1, int(m.state.scalars[3])
        for _ in range(MAX_CONTINUE):
            reason = self._one()
            if reason is not None:
                return self._report(reason)
            if m.pc == back and int(m.state.scalars[3]) == depth:
                return self._report(None)
        return f"stopped after {MAX_CONTINUE} instructions: {self.where()}"

    def reverse_step(self, count: int = 1) -> str:
        """Go back ``count`` instructions: the latest snapshot before, then forward.

        Examples
        --------
        >>> d = Debugger("li r1, 2\\nagain: addi r2, r2, 1\\nloop r1, again\\nhalt\\n", pes=8)
        >>> _ = d.cont()
        >>> d.reverse_step(2)
        'cycle=4 pc=2 <source>:3  loop r1, again'
        """
        target = max(0, self.machine.instructions - count)
        start = max(k for k in self._snapshots if k <= target)
        program = self.machine.program
        self.machine.state = self._snapshots[start].copy()
        self.machine.program = program
        while self.machine.instructions < target:
            self.machine.step(1)
        for w in self.watches:
            w.value = self._value(w.what)
        self._snapshots = {k: v for k, v in self._snapshots.items() if k <= target}
        return self.where()

    # --- breakpoints and watchpoints ------------------------------------------------------
    def break_at(self, spec: str) -> str:
        """A breakpoint at a label, a FILE:LINE or a cycle (``@CYCLE``).

        Examples
        --------
        >>> d = Debugger("li r1, 2\\nagain: addi r2, r2, 1\\nloop r1, again\\nhalt\\n", pes=8)
        >>> d.break_at("<source>:3"), d.break_at("@4")
        ('breakpoint 1 at pc 2 (<source>:3)', 'breakpoint 2 at cycle 4')
        """
        self._numbers += 1
        n = self._numbers
        if spec.startswith("@"):
            cycle = _integer(spec[1:], "a cycle after @")
            self.breaks.append(_Break(n, cycle=cycle))
            return f"breakpoint {n} at cycle {cycle}"
        pc = self._pc_of(spec)
        self.breaks.append(_Break(n, pc=pc))
        return f"breakpoint {n} at pc {pc} ({self.program.locations[pc]})"

    def _pc_of(self, spec: str) -> int:
        p = self.program
        if spec in p.labels:
            return p.labels[spec]
        file, sep, line = spec.rpartition(":")
        if sep and line.isdigit():
            for pc, loc in enumerate(p.locations):
                if loc.line == int(line) and (loc.file == file or loc.file.endswith("/" + file)):
                    return pc
            raise UserError(f"no instruction at {spec}")
        raise UserError(f"{spec!r} is neither a label, FILE:LINE nor @CYCLE")

    def watch(self, what: str) -> str:
        """A watchpoint: stop when the value of ``what`` (as for ``print``) changes.

        Examples
        --------
        >>> d = Debugger("li r1, 2\\nagain: addi r2, r2, 1\\nloop r1, again\\nhalt\\n", pes=8)
        >>> d.watch("r2"), d.cont()
        ('watchpoint 1: r2 = 0', 'watchpoint 1: r2 0 -> 1: cycle=2 pc=2 <source>:3  loop r1, again')
        """
        value = self._value(what)
        self._numbers += 1
        self.watches.append(_Watch(self._numbers, what, value))
        return f"watchpoint {self._numbers}: {what} = {_short(value)}"

    def delete(self, number: int) -> str:
        """Remove breakpoint or watchpoint ``number``.

        Examples
        --------
        >>> d = Debugger("li r1, 2\\nagain: addi r2, r2, 1\\nloop r1, again\\nhalt\\n", pes=8)
        >>> _ = d.watch("r2"); d.delete(1)
        'deleted 1'
        """
        before = len(self.breaks) + len(self.watches)
        self.breaks = [b for b in self.breaks if b.number != number]
        self.watches = [w for w in self.watches if w.number != number]
        if len(self.breaks) + len(self.watches) == before:
            raise UserError(f"no breakpoint or watchpoint {number}")
        return f"deleted {number}"

    def info(self) -> str:
        """The breakpoints and watchpoints, one a line.

        Examples
        --------
        >>> d = Debugger("li r1, 2\\nagain: addi r2, r2, 1\\nloop r1, again\\nhalt\\n", pes=8)
        >>> _ = d.break_at("again"); print(d.info())
        1: break at pc 1 (<source>:2)
        """
        lines = [f"{b.number}: break at " + (f"cycle {b.cycle}" if b.pc is None else
                                             f"pc {b.pc} ({self.program.locations[b.pc]})")
                 for b in self.breaks]
        lines += [f"{w.number}: watch {w.what} = {_short(w.value)}" for w in self.watches]
        return "\n".join(lines) or "no breakpoints or watchpoints"

    # --- values -------------------------------------------------------------------------
    def _value(self, what: str) -> Any:
        """int for controller registers, pc and flag; a bool or uint8 array for rows."""
        m = self.machine
        name, _, fmt = what.partition("/")
        if fmt not in ("", "b"):
            raise UserError(f"unknown format /{fmt} (only /b, bytes per group)")
        low = name.lower()
        if low.startswith("r") and low[1:].isdigit():
            if int(low[1:]) >= isa.CONTROLLER_REGISTERS:
                raise UserError(f"there is no controller register {name}")
            return m.get_register(int(low[1:]))
        if low in ("pc", "flag", "cycles"):
            return {"pc": m.pc, "flag": m.flag, "cycles": m.cycles}[low]
        row = self._row(name)
        if fmt == "b":
            return np.ascontiguousarray(row).view(np.uint8)[: m.pes // 8].copy()
        return unpack_plane(row[None, :], m.pes)[0]

    def _row(self, name: str) -> np.ndarray:
        s = self.machine.state
        if name.lower() in isa.PE_REGISTERS:
            return s.regs[REGISTER_NAMES.index(name.upper())]
        if name.startswith("[") and name.endswith("]"):
            addr = _integer(name[1:-1], "a memory address")
        else:
            plane, _, row = name.partition("+")
            if plane not in self.program.planes:
                raise UserError(f"{name!r} is not a register, [address] or plane name")
            addr = self.program.planes[plane].address + (_integer(row, "a row") if row else 0)
        if not 0 <= addr < s.mem_bits:
            raise UserError(f"address {addr} is outside memory 0..{s.mem_bits - 1}")
        return s.mem[addr]

    def print_(self, what: str) -> str:
        """``what = value``: a number, a row of bits ('0'/'1' per PE) or bytes per group.

        Examples
        --------
        >>> d = Debugger("bli a, 5\\nhalt\\n", pes=16)
        >>> _ = d.step(); d.print_("a"), d.print_("a/b")
        ('a = 1010000010100000', 'a/b = 5 5')
        """
        return f"{what} = {_long(self._value(what))}"

    def show(self, plane: str, png: str | None = None) -> str:
        """A plane as text (``#`` and ``.`` for bits; numbers for a k-bit plane), or saved
        as a PNG.

        Examples
        --------
        >>> d = Debugger(".plane P, 1\\nld a, 1\\nst [P], a\\nhalt\\n", pes=8)
        >>> _ = d.cont(); d.show("P")
        '########'
        """
        if plane not in self.program.planes:
            raise UserError(f"no plane {plane!r} (planes: {', '.join(self.program.planes)})")
        p, m = self.program.planes[plane], self.machine
        width = m.pes
        io = m.state.io_cycles
        if p.bits == 1:
            arr = m.read_plane(p.address, p.rows, width)
        else:
            arr = m.read_planes(p.address, p.rows + 2, p.rows, width, p.bits)
        m.state.io_cycles = io          # looking is free: no host-port cycles counted
        if png is not None:
            from .images import save_array

            save_array(png, arr)
            return f"wrote {png} ({p.rows} x {width})"
        if p.bits == 1:
            return "\n".join("".join("#" if v else "." for v in r) for r in arr)
        return "\n".join(" ".join(f"{int(v):3d}" for v in r) for r in arr)

    # --- states -------------------------------------------------------------------------
    def save(self, path: str) -> str:
        """Save the machine state (``.npz``) for a later :meth:`diff`.

        Examples
        --------
        >>> import tempfile, os
        >>> d = Debugger("li r1, 1\\nhalt\\n", pes=8)
        >>> path = os.path.join(tempfile.mkdtemp(), "s.npz")
        >>> d.save(path) == "saved " + path
        True
        """
        self.machine.save_state(path)
        return f"saved {path}"

    def diff(self, path: str) -> str:
        """The first difference between the machine and a saved state, or "no difference".

        Examples
        --------
        >>> import tempfile, os
        >>> d = Debugger("li r1, 1\\nhalt\\n", pes=8)
        >>> path = os.path.join(tempfile.mkdtemp(), "s.npz")
        >>> _ = d.save(path); _ = d.step()
        >>> d.diff(path).endswith("controller r1: 1 != 0")
        True
        """
        other = MachineState.load(path)
        d = self.machine.state.first_difference(other)
        return "no difference" if d is None else f"now vs {path}: {d}"

    def list_(self, around: int = 3) -> str:
        """The listing around pc: address, cycles, source line; ``=>`` marks pc.

        Examples
        --------
        >>> print(Debugger("li r1, 1\\nhalt\\n", pes=8).list_())
        =>    0   1  <source>:1  li r1, 1
              1   1  <source>:2  halt
        """
        p, pc = self.program, self.machine.pc
        costs = p.traced_tables(self.machine.subsections)[2]
        lines = []
        for k in range(max(0, pc - around), min(len(p), pc + around + 1)):
            loc = p.locations[k]
            mark = "=>" if k == pc else "  "
            lines.append(f"{mark} {k:4d} {costs[k]:3d}  {loc.file}:{loc.line}  "
                         f"{loc.text.strip()}")
        return "\n".join(lines)

    # --- one command line -----------------------------------------------------------------
    def command(self, line: str) -> str:
        """Run one command line; its output (an error is one line starting ``error:``).

        Parameters
        ----------
        line : str

        Returns
        -------
        str

        Examples
        --------
        >>> Debugger("halt\\n", pes=8).command("frobnicate")
        "error: unknown command 'frobnicate' (help lists the commands)"
        """
        words = line.split()
        if not words:
            return ""
        verb, rest = words[0], words[1:]
        handler = _COMMANDS.get(verb)
        if handler is None:
            return f"error: unknown command {verb!r} (help lists the commands)"
        try:
            return handler(self, rest)
        except (UserError, ValueError, MachineFault, OSError) as exc:
            return "error: " + str(exc).splitlines()[0]

    def _repr_html_(self) -> str:
        return MachineView(self.machine, self.program)._repr_html_()


def _integer(text: str, what: str) -> int:
    try:
        return int(text, 0)
    except ValueError:
        raise UserError(f"{text!r} is not {what}") from None


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and \
            a.shape == b.shape and bool((a == b).all())
    return bool(a == b)


def _long(v: Any) -> str:
    if isinstance(v, np.ndarray) and v.dtype == np.uint8:
        return " ".join(str(int(x)) for x in v)
    if isinstance(v, np.ndarray):
        text = "".join("1" if x else "0" for x in v[:PRINT_PES])
        return text + (f"... ({int(v.sum())} of {v.size} set)" if v.size > PRINT_PES else "")
    return str(v)


def _short(v: Any) -> str:
    if isinstance(v, np.ndarray):
        text = _long(v)
        return text if len(text) <= 40 else text[:37] + "..."
    return str(v)


def _count(rest: list[str]) -> int:
    n = _integer(rest[0], "a count") if rest else 1
    if n < 1:
        raise UserError(f"the count must be at least 1, not {n}")
    return n


def _one_arg(rest: list[str], what: str) -> str:
    if len(rest) != 1:
        raise UserError(f"give {what}")
    return rest[0]


def _show(d: Debugger, rest: list[str]) -> str:
    if not rest:
        raise UserError("give a plane name (and --png FILE)")
    png = None
    if len(rest) == 3 and rest[1] == "--png":
        png = rest[2]
    elif len(rest) != 1:
        raise UserError("show PLANE [--png FILE]")
    return d.show(rest[0], png)


_COMMANDS = {
    "step": lambda d, r: d.step(_count(r)), "s": lambda d, r: d.step(_count(r)),
    "next": lambda d, r: d.next(), "n": lambda d, r: d.next(),
    "continue": lambda d, r: d.cont(), "c": lambda d, r: d.cont(),
    "break": lambda d, r: d.break_at(_one_arg(r, "a LABEL, FILE:LINE or @CYCLE")),
    "b": lambda d, r: d.break_at(_one_arg(r, "a LABEL, FILE:LINE or @CYCLE")),
    "watch": lambda d, r: d.watch(_one_arg(r, "a register, [ADDR] or PLANE[+ROW]")),
    "delete": lambda d, r: d.delete(_integer(_one_arg(r, "a number"), "a number")),
    "info": lambda d, r: d.info(),
    "print": lambda d, r: d.print_(_one_arg(r, "a register, pc, flag, [ADDR] or PLANE[+ROW]")),
    "p": lambda d, r: d.print_(_one_arg(r, "a register, pc, flag, [ADDR] or PLANE[+ROW]")),
    "show": _show,
    "save": lambda d, r: d.save(_one_arg(r, "a file name")),
    "diff": lambda d, r: d.diff(_one_arg(r, "a saved state file")),
    "list": lambda d, r: d.list_(), "l": lambda d, r: d.list_(),
    "reverse-step": lambda d, r: d.reverse_step(_count(r)),
    "rs": lambda d, r: d.reverse_step(_count(r)),
    "where": lambda d, r: d.where(),
}
#: The command names, for completion and help.
COMMANDS = tuple(sorted(k for k in _COMMANDS if len(k) > 2))
