"""The host computer's side: running programs from NumPy, program wrappers, references,
matching, feature extraction, the classifier system, plots and the command line.

>>> from host import run_program
"""

from .errors import UserError
from .runner import Result, load_program, run_program

__all__ = ["Result", "UserError", "load_program", "run_program"]
