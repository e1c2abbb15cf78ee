"""The AIS-5000 linear-array machine model: state, instruction table, executors, host port.

>>> from ais5000 import Machine, isa
>>> Machine(pes=64).pes
64
"""

from . import isa
from .machine import CLOCK_HZ, DEFAULT_MAX_CYCLES, Machine, MachineFault, RunStats
from .program import Plane, Program, SourceLocation
from .state import MachineState

__all__ = ["isa", "CLOCK_HZ", "DEFAULT_MAX_CYCLES", "Machine", "MachineFault", "MachineState",
           "RunStats", "Plane", "Program", "SourceLocation"]
