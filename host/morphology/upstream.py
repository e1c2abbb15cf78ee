"""The upstream measure: SciPy's own ``test_morphology.py`` with the array substituted.

:func:`run_upstream` imports the installed ``scipy/ndimage/tests/test_morphology.py``,
replaces the ``ndimage`` name in its namespace by a :class:`Proxy` and runs its tests with
pytest in-process. The proxy sends every call of a function ``host.morphology`` also has
(``binary_*``, ``grey_*``, ``morphological_gradient``, the top-hats,
``distance_transform_cdt``) on a 2-D input both to real SciPy and to ``host.morphology``
(on copies of the arguments), compares the two results and records the outcome; the test
always receives SciPy's result, so the test suite itself runs as upstream wrote it. Calls
of other functions, of non-2-D inputs, and calls the project refuses (a ``UserError``) go
to SciPy only and are counted with the reason.

Examples
--------
>>> import numpy as np
>>> p = Proxy(pes=8)
>>> a = np.zeros((4, 6), bool); a[1:3, 1:5] = True
>>> int(p.binary_erosion(a).sum())
0
>>> p.record.counts()["equal"], p.record.counts()["routed"]
(1, 1)
"""

from __future__ import annotations

import collections
import contextlib
import copy
import os
import re
import sys
import time
from typing import Any

import numpy as np

from host.errors import UserError

#: the scipy.ndimage functions the project also has
ROUTED = ("binary_erosion", "binary_dilation", "binary_opening", "binary_closing",
          "binary_hit_or_miss", "binary_propagation", "grey_erosion", "grey_dilation",
          "grey_opening", "grey_closing", "morphological_gradient", "white_tophat",
          "black_tophat", "distance_transform_cdt", "binary_fill_holes",
          "morphological_laplace")
#: keywords naming an array the function writes into
OUT_KEYWORDS = ("output", "distances")


class Record:
    """The outcomes of the proxy's calls.

    Attributes
    ----------
    routed, equal : calls run on both sides, and those whose results agree.
    different : reproducers (runnable Python) of the calls whose results differ.
    refused : reason -> count, for calls the project refused.
    not_2d, passthrough : counts of calls of non-2-D inputs / other functions.
    scipy_raised : calls SciPy itself refused, and whether the project refused them too.

    Examples
    --------
    >>> Record().counts()["routed"]
    0
    """

    def __init__(self) -> None:
        self.routed = 0
        self.equal = 0
        self.different: list[str] = []
        self.refused: collections.Counter = collections.Counter()
        self.not_2d: collections.Counter = collections.Counter()
        self.passthrough: collections.Counter = collections.Counter()
        self.scipy_raised: collections.Counter = collections.Counter()
        self.by_function: collections.Counter = collections.Counter()
        self.test = ""

    def counts(self) -> dict[str, Any]:
        """The summary as a JSON-ready dict.

        Returns
        -------
        dict
            ``routed``, ``equal``, ``different``, ``refused`` (reason -> count),
            ``not_2d``, ``passthrough``, ``scipy_raised``, ``by_function``.

        Examples
        --------
        >>> sorted(Record().counts())[:3]
        ['by_function', 'different', 'equal']
        """
        return {"routed": self.routed, "equal": self.equal,
                "different": len(self.different), "refused": dict(self.refused),
                "not_2d": dict(self.not_2d), "passthrough": dict(self.passthrough),
                "scipy_raised": dict(self.scipy_raised),
                "by_function": dict(self.by_function)}


def _reason(err: BaseException) -> str:
    """A reason category: the message with its numbers and quoted values blanked."""
    msg = str(err).splitlines()[0] if str(err) else type(err).__name__
    msg = re.sub(r"'[^']*'|\([^)]*\)|-?\d+", "_", msg)
    return f"{type(err).__name__}: {msg}"[:120]


def _code(value: Any) -> str:
    """Python source for an argument value (arrays with their dtype)."""
    if isinstance(value, np.ndarray):
        return f"np.array({value.tolist()!r}, dtype=np.{value.dtype.name})"
    if isinstance(value, type):
        return f"np.{value.__name__}" if value.__module__ == "numpy" else value.__name__
    if isinstance(value, np.dtype):
        return f"np.dtype({value.name!r})"
    if isinstance(value, (tuple, list)):
        inner = ", ".join(_code(v) for v in value)
        return f"({inner},)" if isinstance(value, tuple) else f"[{inner}]"
    return repr(value)


def reproducer(name: str, args: tuple, kwargs: dict) -> str:
    """Runnable Python that prints both sides of a call.

    Parameters
    ----------
    name : the scipy.ndimage function.
    args, kwargs : the call's arguments (before either side ran).

    Returns
    -------
    str
        Three lines of Python.

    Examples
    --------
    >>> print(reproducer("binary_erosion", (np.ones((1, 2), bool),), {}))
    import numpy as np; from scipy import ndimage; from host import morphology
    a, k = (np.array([[True, True]], dtype=np.bool),), {}
    print(morphology.binary_erosion(*a, **k)); print(ndimage.binary_erosion(*a, **k))
    """
    a = _code(tuple(args))
    k = "{" + ", ".join(f"{key!r}: {_code(v)}" for key, v in kwargs.items()) + "}"
    return ("import numpy as np; from scipy import ndimage; from host import morphology\n"
            f"a, k = {a}, {k}\n"
            f"print(morphology.{name}(*a, **k)); print(ndimage.{name}(*a, **k))")


def _outcome(result: Any, kwargs: dict) -> Any:
    """What a call produced: its return value, or the array it wrote into."""
    if result is None:
        for key in OUT_KEYWORDS:
            if isinstance(kwargs.get(key), np.ndarray):
                return kwargs[key]
    return result


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, tuple) or isinstance(b, tuple):
        return (isinstance(a, tuple) and isinstance(b, tuple) and len(a) == len(b)
                and all(_same(x, y) for x, y in zip(a, b)))
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and bool(np.array_equal(a, b))


class Proxy:
    """Stands for ``scipy.ndimage``: routed functions run on both sides and are compared.

    Parameters
    ----------
    pes : PEs of the emulated machine.
    record : where outcomes go (a new :class:`Record` by default).

    Examples
    --------
    >>> Proxy().generate_binary_structure(2, 1).sum()   # not routed: SciPy's
    np.int64(5)
    """

    def __init__(self, pes: int = 64, record: Record | None = None) -> None:
        from scipy import ndimage

        self._real = ndimage
        self.pes = pes
        self.record = record or Record()

    def __getattr__(self, name: str) -> Any:
        real = getattr(self._real, name)
        if name not in ROUTED:
            self.record.passthrough[name] += 1
            return real

        def call(*args, **kwargs):
            return self._call(name, real, args, kwargs)

        call.__name__ = name
        return call

    def _call(self, name: str, real, args: tuple, kwargs: dict) -> Any:
        from host import morphology as hm

        rec = self.record
        inp: Any = args[0] if args else kwargs.get("input")
        if np.ndim(inp) != 2:
            rec.not_2d[f"{name} {np.ndim(inp)}-D"] += 1
            return real(*args, **kwargs)
        pargs, pkw = copy.deepcopy(args), copy.deepcopy(kwargs)
        shown = (copy.deepcopy(args), copy.deepcopy(kwargs))
        if pkw.get("axes") is not None and sorted(np.atleast_1d(pkw["axes"]) % 2) == [0, 1]:
            del pkw["axes"]                      # both axes of a 2-D image: the default
        elif "axes" in pkw and pkw["axes"] is None:
            del pkw["axes"]
        mine, refused = None, None
        try:
            mine = _outcome(getattr(hm, name)(*pargs, pes=self.pes, **pkw), pkw)
        except (UserError, TypeError, ValueError) as err:
            refused = err
        try:
            result = real(*args, **kwargs)
        except Exception:
            rec.scipy_raised[f"{name}: project {'refused' if refused else 'accepted'}"
                             f" ({rec.test})"] += 1
            raise
        if refused is not None:
            rec.refused[f"{name}: {_reason(refused)}"] += 1
            return result
        rec.routed += 1
        rec.by_function[name] += 1
        if _same(mine, _outcome(result, kwargs)):
            rec.equal += 1
        else:
            rec.different.append(f"# {rec.test}\n" + reproducer(name, *shown))
        return result


def upstream_file() -> str:
    """The installed ``scipy/ndimage/tests/test_morphology.py``.

    Returns
    -------
    str
        Its path.

    Raises
    ------
    UserError
        if SciPy was installed without its tests.

    Examples
    --------
    >>> upstream_file().endswith("test_morphology.py")
    True
    """
    import scipy.ndimage

    path = os.path.join(os.path.dirname(scipy.ndimage.__file__), "tests", "test_morphology.py")
    if not os.path.exists(path):
        raise UserError(f"verify --upstream: SciPy's tests are not installed ({path} is "
                        "missing)")
    return path


class _Plugin:
    """pytest plugin: puts the proxy into the test module and counts the outcomes."""

    def __init__(self, proxy: Proxy) -> None:
        self.proxy = proxy
        self.outcomes: collections.Counter = collections.Counter()
        self.modules: list = []

    def pytest_collection_modifyitems(self, items) -> None:
        for item in items:
            mod = getattr(item, "module", None)
            if mod is not None and mod not in self.modules and hasattr(mod, "ndimage"):
                self.modules.append((mod, mod.ndimage))
                mod.ndimage = self.proxy

    def pytest_runtest_setup(self, item) -> None:
        self.proxy.record.test = item.nodeid.split("::", 1)[-1]

    def pytest_runtest_logreport(self, report) -> None:
        if report.when == "call" or report.outcome != "passed":
            self.outcomes[report.outcome] += 1

    def pytest_sessionfinish(self) -> None:
        for mod, real in self.modules:
            mod.ndimage = real


def upstream_argv(path: str, scipy_dir: str, quiet: bool = True,
                  select: str | None = None) -> list[str]:
    """The arguments of the in-process pytest run of SciPy's test file.

    The run reads no configuration file (``-c`` the null device): a configuration found
    above the installed scipy (a virtual environment inside a checkout of this project
    finds its ``pyproject.toml``) would otherwise add its options, and ``-n auto`` would
    run SciPy's tests in worker processes where the proxy is not installed, so no call
    would be routed. xdist is blocked for the same reason, and ``PYTEST_ADDOPTS`` is
    cleared while the run lasts (:func:`run_upstream`).

    Parameters
    ----------
    path : SciPy's ``test_morphology.py``.
    scipy_dir : the folder holding the scipy package: the run's rootdir and confcutdir.
    quiet : pass ``-q -q``.
    select : a ``-k`` expression, or None for every test.

    Returns
    -------
    list of str

    Examples
    --------
    >>> argv = upstream_argv("t.py", "/site")
    >>> argv[argv.index("-c") + 1] == os.devnull, "no:xdist" in argv
    (True, True)
    """
    argv = [path, "-c", os.devnull, "-p", "no:cacheprovider", "-p", "no:randomly",
            "-p", "no:xdist", "-W", "ignore", "--rootdir", scipy_dir, "--confcutdir", scipy_dir]
    argv += ["-q", "-q"] if quiet else []
    argv += ["-k", select] if select else []
    return argv


def run_upstream(pes: int = 64, select: str | None = None, quiet: bool = True) -> dict:
    """Run SciPy's morphology tests with the array substituted; the counts.

    Parameters
    ----------
    pes : PEs of the emulated machine.
    select : a pytest ``-k`` expression (None: every test).
    quiet : pass ``-q -q`` to pytest.

    Returns
    -------
    dict
        :meth:`Record.counts` plus ``tests`` (pytest outcomes), ``reproducers``,
        ``file``, ``seconds``.

    Raises
    ------
    UserError
        if SciPy's tests are not installed.

    Examples
    --------
    Not run as a doctest (a pytest run inside pytest shares its global mark registry;
    ``tests/test_scipy_upstream.py`` runs it through the command line instead):

    >>> r = run_upstream(pes=8, select="test_binary_erosion01")  # doctest: +SKIP
    >>> r["routed"] > 0 and r["routed"] == r["equal"]  # doctest: +SKIP
    True
    """
    import pytest

    path = upstream_file()
    proxy = Proxy(pes=pes)
    plugin = _Plugin(proxy)
    # SciPy's fixtures (``xp``) and marks live in scipy/conftest.py: root the run at the
    # scipy package, or pytest's rootdir (from the working directory and the venv's place)
    # may sit below it and every test then errors with "fixture 'xp' not found"
    scipy_dir = os.path.dirname(os.path.dirname(os.path.dirname(path)))
    argv = upstream_argv(path, scipy_dir, quiet, select)
    t0 = time.perf_counter()
    saved = os.environ.pop("PYTEST_ADDOPTS", None)
    try:
        with contextlib.redirect_stdout(sys.stderr):     # pytest's dots are the progress
            pytest.main(argv, plugins=[plugin])
    finally:
        if saved is not None:
            os.environ["PYTEST_ADDOPTS"] = saved
    out = proxy.record.counts()
    out.update(tests=dict(plugin.outcomes), reproducers=proxy.record.different,
               file=path, seconds=round(time.perf_counter() - t0, 1))
    return out


def summary(report: dict) -> str:
    """The printed summary of :func:`run_upstream`'s report.

    Parameters
    ----------
    report : the dict :func:`run_upstream` returns.

    Returns
    -------
    str
        Lines of text.

    Examples
    --------
    >>> r = dict(Record().counts(), tests={}, reproducers=[], file="f", seconds=0.0)
    >>> summary(r).splitlines()[1]
    'routed 0, equal 0, different 0'
    """
    lines = [f"upstream: {report['file']} ({report['seconds']} s), pytest outcomes "
             f"{report['tests']}",
             f"routed {report['routed']}, equal {report['equal']}, different "
             f"{report['different']}"]
    lines.append("routed by function: " + ", ".join(
        f"{k} {v}" for k, v in sorted(report["by_function"].items())))
    for title, key in (("refused", "refused"), ("not 2-D", "not_2d"),
                       ("SciPy raised", "scipy_raised"), ("not routed", "passthrough")):
        total = sum(report[key].values())
        lines.append(f"{title}: {total}")
        lines += [f"  {v:5d}  {k}" for k, v in sorted(report[key].items(),
                                                      key=lambda kv: -kv[1])]
    return "\n".join(lines)
