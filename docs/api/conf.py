"""Sphinx configuration of the API reference (built by CI with warnings as errors).

Build: ``python -m sphinx -W -b html docs/api docs/api/_build``.
"""

import os
import sys

sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))

project = "ais5000"
author = "the ais5000 developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.viewcode"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True  # an Attributes section as fields, not a second description
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True,
                           "ignore-module-all": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
exclude_patterns = ["_build"]
html_theme = "alabaster"
# Parameter and attribute names such as ``rows`` or ``x`` occur on several classes; an
# ambiguous cross-reference between them is harmless, every other warning is an error.
suppress_warnings = ["ref.python"]
