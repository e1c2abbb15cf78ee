"""The AIS-5000 linear-array machine model: state, instruction table, executors, host port.

>>> from ais5000 import Machine, isa
>>> Machine(pes=64).pes
64
"""

from importlib import metadata as _metadata

from . import isa
from .errors import MachineFault, MachineInputError, StateFileError
from .machine import CLOCK_HZ, DEFAULT_MAX_CYCLES, MAX_CYCLES, Machine, RunStats
from .program import Plane, Program, SourceLocation
from .state import MachineState

#: Used when the package is run from a source tree without being installed.
_FALLBACK_VERSION = "0.1.0"
try:
    __version__: str = _metadata.version("ais5000")
except _metadata.PackageNotFoundError:  # pragma: no cover - not installed
    __version__ = _FALLBACK_VERSION

__all__ = [
    "CLOCK_HZ",
    "DEFAULT_MAX_CYCLES",
    "MAX_CYCLES",
    "Machine",
    "MachineFault",
    "MachineInputError",
    "MachineState",
    "Plane",
    "Program",
    "RunStats",
    "SourceLocation",
    "StateFileError",
    "__version__",
    "isa",
]
