"""``python -m host.cli``: the ``ais5000`` command line."""

import sys

from host.cli import main

sys.exit(main())
