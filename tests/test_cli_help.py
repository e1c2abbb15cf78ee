"""Every ``ais5000`` option says what it does and what happens when it is not given.

The rule (CONTRIBUTING.md, "Help texts"), checked on every parser of the command line:
each subcommand of :data:`host.cli.SUBCOMMAND_MODULES` and each nested one
(``classify train``, ``batch morph``, ...), as argparse renders the help:

* every argument has a help text;
* an argument that takes a value and may be left out (an option that is not required, a
  positional with ``nargs="?"`` or ``"*"``) states its default: the word "default" in the
  help, usually ``(default %(default)s)`` or ``(default: what happens)``;
* a flag (``store_true``, ``store_false``, ``store_const``, ``count``, ...) has no
  default worth printing, so its help says what happens without it: "default: ..."
  or "without it, ...";
* the rendered help never says a Python value for the default ("default None",
  "default: False"): it says what that means ("default: none", "default: text").

Every subcommand that prints results has ``--json`` (the one exception is named below
with its reason).
"""

from __future__ import annotations

import argparse
import re

import pytest

from host.cli import SUBCOMMAND_MODULES, build_parser

#: Leaf subcommands without ``--json``, and why.
NO_JSON = {
    "ais5000 debug": "an interactive debugger: it prints a prompt and machine state as the "
                     "user steps, not a result",
}
_FLAGS = (argparse._StoreTrueAction, argparse._StoreFalseAction, argparse._StoreConstAction,
          argparse._CountAction, argparse._AppendConstAction)
_SKIP = (argparse._HelpAction, argparse._VersionAction, argparse._SubParsersAction)
_PYTHON_DEFAULT = re.compile(r"\bdefault\b\W*(None|True|False)\b")


def _parsers(parser: argparse.ArgumentParser, path: str):
    """(command path, parser) for ``parser`` and every subparser below it, once each."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            seen = set()
            for name, sub in action.choices.items():
                if id(sub) not in seen:
                    seen.add(id(sub))
                    yield from _parsers(sub, f"{path} {name}")


def _is_group(parser: argparse.ArgumentParser) -> bool:
    return any(isinstance(a, argparse._SubParsersAction) for a in parser._actions)


PARSERS = dict(_parsers(build_parser(), "ais5000"))
LEAVES = sorted(p for p, parser in PARSERS.items() if not _is_group(parser))


def _name(action: argparse.Action) -> str:
    return "/".join(action.option_strings) or action.dest


def _rendered(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    """The help text as ``--help`` prints it (``%(default)s`` etc. filled in)."""
    return parser._get_formatter()._expand_help(action)


def _may_be_left_out(action: argparse.Action) -> bool:
    if action.option_strings:
        return not action.required
    return action.nargs in ("?", "*")


def help_problems(path: str, parser: argparse.ArgumentParser) -> list[str]:
    """What is wrong with the help texts of one parser's arguments (empty: nothing)."""
    problems = []
    for action in parser._actions:
        if isinstance(action, _SKIP) or action.help == argparse.SUPPRESS:
            continue
        where = f"{path} {_name(action)}"
        text = _rendered(parser, action) if action.help else ""
        if not text.strip():
            problems.append(f"{where}: no help text")
            continue
        low = text.lower()
        if isinstance(action, _FLAGS):
            if "default" not in low and "without" not in low:
                problems.append(f"{where}: a flag; say what happens without it "
                                f"('default: ...'): {text!r}")
        elif _may_be_left_out(action) and "default" not in low:
            problems.append(f"{where}: does not state its default: {text!r}")
        if _PYTHON_DEFAULT.search(text):
            problems.append(f"{where}: says a Python value for the default; say what it "
                            f"means: {text!r}")
    return problems


def test_the_walk_reaches_every_module_and_the_nested_subcommands():
    # a subcommand per module at least, and the groups' subcommands beneath them
    assert len([p for p in PARSERS if p.count(" ") == 1]) >= len(SUBCOMMAND_MODULES)
    for nested in ("ais5000 classify train", "ais5000 classify test", "ais5000 classify lcs",
                   "ais5000 batch morph", "ais5000 demo"):
        assert nested in PARSERS, sorted(PARSERS)


@pytest.mark.parametrize("path", sorted(PARSERS))
def test_every_option_states_its_default(path):
    problems = help_problems(path, PARSERS[path])
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", LEAVES)
def test_every_subcommand_that_prints_results_has_json(path):
    options = {o for a in PARSERS[path]._actions for o in a.option_strings}
    if path in NO_JSON:
        assert "--json" not in options, f"{path} has --json now: drop it from NO_JSON"
    else:
        assert "--json" in options, f"{path} has no --json"


def test_the_checker_finds_what_the_rule_forbids():
    p = argparse.ArgumentParser(prog="x")
    p.add_argument("--a", default=3, help="no value stated")
    p.add_argument("--b", default=None, help="a value (default %(default)s)")
    p.add_argument("--c", action="store_true", help="do c")
    p.add_argument("--d", action="store_true", help="do d (default %(default)s)")
    p.add_argument("--e", help="")
    p.add_argument("--f", type=int, default=2, help="fine (default %(default)s)")
    p.add_argument("--g", action="store_true", help="do g (default: do not)")
    p.add_argument("h", help="a required positional needs no default")
    p.add_argument("i", nargs="?", default="x", help="an optional positional")
    found = "\n".join(help_problems("x", p))
    for bad in ("--a:", "--b:", "--c:", "--d:", "--e:", "x i:"):
        assert bad in found, (bad, found)
    for good in ("--f:", "--g:", "x h:"):
        assert good not in found, (good, found)
