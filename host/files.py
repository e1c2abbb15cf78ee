"""Writing output files safely.

Every output of the command line goes through here.  The rules (docs/limits.md, "Command
line and files"):

* An output is written to a short-named temporary file in the destination folder and
  renamed into place, so a failed or interrupted run never leaves a partial file and never
  leaves the temporary file behind.
* Only regular files are replaced.  A folder, a FIFO, a device or a socket at the output
  path is refused ("not a regular file"): ``-o DST=/dev/null`` is an error, never a
  replaced device.
* A symbolic link is followed: the file it points to is replaced (atomically, in the
  target's folder) and the link stays.  A link to anything but a regular file (or to a
  missing file in an existing folder) is refused like that thing.
* A file with more than one hard link is refused: replacing it would silently break the
  links, and writing in place would not be atomic.
* A replaced file keeps its permission bits (and, when run as root, its owner and group);
  a new file gets the usual ``0o666 & ~umask``.
* :func:`check_output_path` checks all of this (and the suffix, the folder, the name's
  length) *before* a command runs, so a run with one bad output path writes nothing.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import stat
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, TextIO

from host.errors import UserError

#: What the kinds of special files are called in messages.
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _kind(mode: int) -> str:
    for test, name in _KINDS:
        if test(mode):
            return name
    return "a special file"


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return 255


def _os_reason(exc: OSError) -> str:
    if isinstance(exc, PermissionError):
        return "permission denied"
    return (exc.strerror or str(exc)).lower()


def check_output_path(path: str | os.PathLike, *, suffixes: Sequence[str] | None = None,
                      what: str = "output") -> Path:
    """Check that ``path`` can be written as an output, before anything runs.

    Parameters
    ----------
    path : str or os.PathLike
        The output path.  A symbolic link is followed.
    suffixes : sequence of str, optional
        The allowed suffixes (lower case, with the dot); None allows any.
    what : str
        What the path is (a flag such as ``--output DST``), for the messages.

    Returns
    -------
    pathlib.Path
        The path to replace: ``path`` with symbolic links resolved.

    Raises
    ------
    host.errors.UserError
        If the path is empty, a folder, a special file, a file with several hard links, in
        a missing or read-only folder, has a name too long for its folder, or has a suffix
        not in ``suffixes``.

    Examples
    --------
    >>> import tempfile, os
    >>> folder = tempfile.mkdtemp()
    >>> check_output_path(os.path.join(folder, "out.png"), suffixes=[".png"]).name
    'out.png'
    >>> check_output_path(folder)
    Traceback (most recent call last):
    ...
    host.errors.UserError: output ...: is a folder, not a file
    """
    text = os.fspath(path)
    if not text:
        raise UserError(f"{what}: the path is empty")
    if "\x00" in text:
        raise UserError(f"{what} {text!r}: the path contains a NUL character")
    given = Path(text)
    try:
        is_dir = given.is_dir()
    except OSError as exc:  # a name too long, ...
        raise UserError(f"{what} {text}: {_os_reason(exc)}") from None
    if text.endswith(os.sep) or is_dir:
        raise UserError(f"{what} {text}: is a folder, not a file")
    target = Path(os.path.realpath(text))
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise UserError(f"{what} {text}: {_os_reason(exc)}") from None
    if st is not None:
        if not stat.S_ISREG(st.st_mode):
            raise UserError(f"{what} {text}: not a regular file (it is {_kind(st.st_mode)}); "
                            "outputs only replace regular files")
        if st.st_nlink > 1:
            raise UserError(f"{what} {text}: the file has {st.st_nlink} hard links; replacing "
                            "it would break them (remove it first or choose another name)")
    if suffixes is not None:
        suffix = given.suffix.lower()
        if suffix not in suffixes:
            shown = f"unknown output suffix {suffix!r}" if suffix else "no suffix"
            raise UserError(f"{what} {text}: {shown} (write {' or '.join(suffixes)})")
    folder = target.parent
    if not folder.is_dir():
        raise UserError(f"{what} {text}: the folder {given.parent} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UserError(f"{what} {text}: the folder {given.parent} is not writable "
                        "(permission denied)")
    limit = _name_max(folder)
    if len(os.fsencode(target.name)) > limit:
        raise UserError(f"{what} {text}: the file name is {len(os.fsencode(target.name))} "
                        f"bytes long; the folder allows at most {limit}")
    return target


def _keep_owner_and_mode(tmp: str, target: Path) -> None:
    try:
        st = os.stat(target)
    except FileNotFoundError:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual permissions
        return
    os.chmod(tmp, stat.S_IMODE(st.st_mode))
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        os.chown(tmp, st.st_uid, st.st_gid)


@contextlib.contextmanager
def _temporary_beside(target: Path, what: str) -> Iterator[tuple[int, str]]:
    """A short-named temporary file in ``target``'s folder, removed unless renamed."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".ais5000-", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise UserError(f"{what} {target}: cannot create a file in {target.parent} "
                        f"({_os_reason(exc)})") from None
    try:
        yield fd, tmp
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _commit(tmp: str, target: Path, what: str, given: str) -> None:
    try:
        _keep_owner_and_mode(tmp, target)
        os.replace(tmp, target)
    except OSError as exc:
        raise UserError(f"{what} {given}: cannot write it ({_os_reason(exc)})") from None


def atomic_write_bytes(path: str | os.PathLike, data: bytes, *, what: str = "output") -> None:
    """Write ``data`` to ``path`` atomically (see the module's rules).

    Parameters
    ----------
    path : str or os.PathLike
        The output file; a symbolic link is followed.
    data : bytes
        The whole content.
    what : str
        What the path is, for the messages.

    Raises
    ------
    host.errors.UserError
        If :func:`check_output_path` refuses the path or the write fails (the message names
        the reason, e.g. "permission denied", "no space left on device").

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "a.bin")
    >>> atomic_write_bytes(p, b"abc")
    >>> open(p, "rb").read()
    b'abc'
    """
    target = check_output_path(path, what=what)
    with _temporary_beside(target, what) as (fd, tmp):
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
        except OSError as exc:
            raise UserError(f"{what} {os.fspath(path)}: cannot write it "
                            f"({_os_reason(exc)})") from None
        _commit(tmp, target, what, os.fspath(path))


def atomic_write_text(path: str | os.PathLike, text: str, *, what: str = "output") -> None:
    """Write ``text`` as UTF-8 to ``path`` atomically (see :func:`atomic_write_bytes`).

    Parameters
    ----------
    path : str or os.PathLike
        The output file.
    text : str
        The content.
    what : str
        What the path is, for the messages.

    Raises
    ------
    host.errors.UserError
        As :func:`atomic_write_bytes`.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "a.txt")
    >>> atomic_write_text(p, "hello")
    >>> open(p).read()
    'hello'
    """
    atomic_write_bytes(path, text.encode("utf-8"), what=what)


def atomic_write_json(path: str | os.PathLike, obj: Any, *, what: str = "output") -> None:
    """Write ``obj`` as indented JSON to ``path`` atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The output file.
    obj : object
        Anything :func:`json.dumps` accepts.
    what : str
        What the path is, for the messages.

    Raises
    ------
    host.errors.UserError
        As :func:`atomic_write_bytes`.

    Examples
    --------
    >>> import tempfile, os, json
    >>> p = os.path.join(tempfile.mkdtemp(), "a.json")
    >>> atomic_write_json(p, {"a": 1})
    >>> json.load(open(p))
    {'a': 1}
    """
    atomic_write_text(path, json.dumps(obj, indent=2) + "\n", what=what)


class _BoundedText:
    """A text file that refuses to grow past ``limit`` bytes (counted as UTF-8)."""

    def __init__(self, f: TextIO, limit: int | None, what: str, flag: str | None):
        self._f = f
        self._limit = limit
        self._what = what
        self._flag = flag
        self.written = 0

    def write(self, text: str) -> int:
        self.written += len(text.encode("utf-8"))
        if self._limit is not None and self.written > self._limit:
            how = f"; raise it with {self._flag}" if self._flag else ""
            raise UserError(f"{self._what}: the file would exceed {self._limit} bytes{how} "
                            "(nothing was written)")
        return self._f.write(text)

    def flush(self) -> None:
        self._f.flush()


@contextlib.contextmanager
def atomic_open_text(path: str | os.PathLike, *, what: str = "output",
                     max_bytes: int | None = None,
                     limit_flag: str | None = None) -> Iterator[_BoundedText]:
    """A text file that appears at ``path`` only if the ``with`` block completes.

    On any exception (a fault, Ctrl-C, the size limit) the temporary file is removed and
    nothing appears at ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The output file (checked as by :func:`check_output_path`).
    what : str
        What the path is, for the messages.
    max_bytes : int, optional
        Refuse to write more than this many bytes (a :class:`host.errors.UserError`).
    limit_flag : str, optional
        The flag that raises ``max_bytes``, named in the message.

    Yields
    ------
    file-like
        An object with ``write(str)`` and ``flush()``.

    Raises
    ------
    host.errors.UserError
        If the path is refused, the write fails or the size limit is reached.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "t.txt")
    >>> with atomic_open_text(p) as f:
    ...     _ = f.write("line\\n")
    >>> open(p).read()
    'line\\n'
    """
    target = check_output_path(path, what=what)
    with _temporary_beside(target, what) as (fd, tmp):
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                yield _BoundedText(f, max_bytes, f"{what} {os.fspath(path)}", limit_flag)
        except OSError as exc:
            if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EACCES):
                raise UserError(f"{what} {os.fspath(path)}: cannot write it "
                                f"({_os_reason(exc)})") from None
            raise
        _commit(tmp, target, what, os.fspath(path))
