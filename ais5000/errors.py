"""What the machine refuses, and the one text of every fault, shared by both executors.

:class:`MachineFault` is a stop of a running program (it names the pc, the source line and
the cycle); :class:`MachineInputError` is an input refused before anything runs (a run
argument, a machine state file).  Both are ``MachineFault`` so that the command line reports
either as one line with exit status 2; the input errors are also ``ValueError``.

The fault texts below are the only place each is written: the traced executor raises them
as it meets them, the fast executor's stop codes are turned into the same texts.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from .program import SourceLocation

#: Fault kinds (``MachineFault.kind``) of a running program.
FAULT_KINDS = ("address", "pc", "stack", "opcode", "budget")


class MachineFault(RuntimeError):
    """The machine stopped on a fault; names the pc, the source file and line, the cycle.

    Parameters
    ----------
    kind : str
        One of :data:`FAULT_KINDS`.
    message : str
        What went wrong, without the place (one of the texts of this module).
    pc : int
        The pc of the faulting instruction (it has not executed).
    location : SourceLocation or None
        Where that instruction came from, if the pc is inside the program.
    cycle : int
        The machine's cycle count when it stopped.

    Examples
    --------
    >>> str(MachineFault("pc", pc_text(2, 2), 2, None, 2))
    'machine fault: pc 2 outside the program (0..1) at pc 2, cycle 2'
    """

    def __init__(self, kind: str, message: str, pc: int | None,
                 location: SourceLocation | None, cycle: int | None):
        where = f" ({location})" if location is not None else ""
        super().__init__(f"machine fault: {message} at pc {pc}{where}, cycle {cycle}")
        self.kind = kind
        self.pc = pc
        self.location = location
        self.cycle = cycle


class MachineInputError(MachineFault, ValueError):
    """An input the machine refuses before it runs anything (no pc, no cycle).

    Parameters
    ----------
    message : str
        One line saying what was refused and why.

    Examples
    --------
    >>> isinstance(MachineInputError("max_cycles must be ..."), ValueError)
    True
    """

    def __init__(self, message: str):
        Exception.__init__(self, message)
        self.kind = "input"
        self.pc = None
        self.location = None
        self.cycle = None


class StateFileError(MachineInputError):
    """A machine state file that cannot be loaded or saved; names the file and the field.

    Parameters
    ----------
    path : str or Path
        The file.
    problem : str
        What is wrong, naming the field where there is one.

    Examples
    --------
    >>> str(StateFileError("s.npz", "field 'pes': 7 is not a legal PE count"))
    "machine state s.npz: field 'pes': 7 is not a legal PE count"
    """

    def __init__(self, path: str | Path, problem: str):
        super().__init__(f"machine state {path}: {problem}")
        self.path = str(path)
        self.problem = problem


# --- the fault texts ----------------------------------------------------------------------

def address_text(address: int, mem_bits: int) -> str:
    """A memory operand outside PE memory."""
    return f"address {address} out of range 0..{mem_bits - 1}"


def pc_text(pc: int, length: int) -> str:
    """The pc left the program."""
    return f"pc {pc} outside the program (0..{length - 1})"


def budget_text(budget: int) -> str:
    """The run used its cycle budget without halting."""
    return f"cycle budget of {budget} cycles exceeded (the program did not halt)"


def stack_overflow_text(depth: int) -> str:
    """``call`` with a full call stack."""
    return f"call stack overflow (depth {depth})"


STACK_UNDERFLOW_TEXT = "ret with an empty call stack"


def transpose_rows_text(stride: int) -> str:
    """``tp`` with a stride that names one row twice (stride 0)."""
    return f"transpose stride {stride} names one row twice"
