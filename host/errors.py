"""Errors the host side raises for bad input (the command line turns them into exit 2)."""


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
