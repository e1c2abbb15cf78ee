"""The AIS-5000 linear-array machine model: state, instruction table, executors, host port."""

from . import isa
from .program import Plane, Program, SourceLocation

__all__ = ["isa", "Plane", "Program", "SourceLocation"]
