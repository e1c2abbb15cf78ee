"""Errors the host side raises for bad input (the command line turns them into exit 2),
and the flag a Ctrl-C sets."""

import threading

#: Set by the command line's SIGINT handler (:func:`host.cli.main`) beside raising
#: KeyboardInterrupt, so that a Ctrl-C which some library swallowed while the command was
#: starting (an import, a cache load) still stops the run: :mod:`host.runner` checks it
#: before every slice (:func:`raise_if_interrupted`).
interrupt_requested = threading.Event()


def raise_if_interrupted() -> None:
    """Raise KeyboardInterrupt if a Ctrl-C was requested (:data:`interrupt_requested`).

    Raises
    ------
    KeyboardInterrupt
        once the flag is set.

    Examples
    --------
    >>> raise_if_interrupted()     # no Ctrl-C: nothing happens
    """
    if interrupt_requested.is_set():
        raise KeyboardInterrupt


class UserError(ValueError):
    """Bad input from a user: a one-line message that says what is wrong and where.

    The command line prints ``ais5000: error: <message>`` and exits with status 2.

    Examples
    --------
    >>> str(UserError("in.png: no such file"))
    'in.png: no such file'
    >>> isinstance(UserError("x"), ValueError)
    True
    """
