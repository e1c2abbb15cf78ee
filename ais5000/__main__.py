"""``python -m ais5000``: the command line (``host.cli``), imported only when run."""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    """Run the ``ais5000`` command line with ``argv`` (default: ``sys.argv[1:]``).

    Parameters
    ----------
    argv : list of str, optional

    Returns
    -------
    int
        The exit status.

    Examples
    --------
    From a shell: ``python -m ais5000 run programs/erode3.asm --help``.
    """
    from host.cli import (
        main as cli_main,  # the machine package never imports host at import
    )

    return cli_main(argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
