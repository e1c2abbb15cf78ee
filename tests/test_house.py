"""The habits that keep the house readable: imports point one way, functions and modules
stay short enough to hold in one's head, public functions say what they do.

The layers, from the top: ``host.cli`` (the command line) -> the domain packages
(``host.morphology``, ``host.pebble_pond``, ``host.matching``, ``host.classifiers``, ...)
-> the host's base (``host.runner``, ``host.images``, ``host.files``, ``host.plots``,
``host.errors``) -> ``asm`` -> ``ais5000``.  A module may import its own layer and the
layers below it, never one above.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ais5000", "asm", "programs", "host")

#: Longest function outside numba kernels, and the longest kernel, in lines.
MAX_FUNCTION_LINES = 80
MAX_KERNEL_LINES = 150
#: Longest module, in lines.
MAX_MODULE_LINES = 600
#: Known exceptions, each with the length it may not grow past and why it is allowed.
KNOWN_LONG = {
    # The fast executor's one dispatch loop: split into inlined numba helpers it measured
    # about 2x slower per instruction (a reference count per helper call taking arrays).
    "ais5000/fast.py:run_kernel": 250,
}

BASE = {"host", "host.runner", "host.program_files", "host.images", "host.files", "host.plots",
        "host.errors"}


def _modules() -> list[tuple[str, Path]]:
    out = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out.append((".".join(parts), path))
    return out


def _layer(module: str) -> int:
    """0 = ais5000, 1 = asm and programs, 2 = the host's base, 3 = domain, 4 = cli."""
    if module.startswith("ais5000"):
        return 0
    if module.startswith(("asm", "programs")):
        return 1
    if module == "host" or any(module == b or module.startswith(b + ".") for b in BASE - {"host"}):
        return 2
    if module.startswith("host.cli"):
        return 4
    return 3


def _imports(path: Path, module: str) -> list[tuple[str, int]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            found.append((name, node.lineno))
            found += [(f"{name}.{alias.name}", node.lineno) for alias in node.names]
    return [(n, line) for n, line in found if n.split(".")[0] in PACKAGES]


#: Entry points that start the command line from below it, on purpose.
ENTRY_POINTS = {"ais5000.__main__"}
#: The compatibility table of old module names in ``host/__init__.py`` names modules as
#: strings, not imports; nothing else is exempt.


def test_imports_point_one_way():
    wrong = []
    for module, path in _modules():
        if module in ENTRY_POINTS:
            continue
        for name, line in _imports(path, module):
            target = name
            # "from host import morphology" imports the package host.morphology
            if _layer(target) > _layer(module):
                wrong.append(f"{path.relative_to(ROOT)}:{line}: {module} imports {target}")
    assert not wrong, "imports that point up a layer:\n" + "\n".join(wrong)


def _functions(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node


def _is_kernel(node: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    for dec in node.decorator_list:
        target = dec.func if isinstance(dec, ast.Call) else dec
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in {"njit", "jit", "vectorize", "guvectorize"}:
            return True
    return False


def test_no_function_is_too_long_to_read():
    long = []
    for _, path in _modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for fn in _functions(tree):
            lines = (fn.end_lineno or fn.lineno) - fn.lineno + 1
            limit = MAX_KERNEL_LINES if _is_kernel(fn) else MAX_FUNCTION_LINES
            limit = KNOWN_LONG.get(f"{path.relative_to(ROOT)}:{fn.name}", limit)
            if lines > limit:
                long.append(f"{path.relative_to(ROOT)}:{fn.lineno}: {fn.name} has {lines} "
                            f"lines (limit {limit})")
    assert not long, "\n".join(long)


def test_no_module_is_too_long_to_read():
    long = [f"{path.relative_to(ROOT)}: {n} lines" for _, path in _modules()
            if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES]
    assert not long, "\n".join(long)


def _public_callables(tree: ast.Module):
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            yield node


def test_every_public_function_and_class_has_a_docstring():
    missing = []
    for module, path in _modules():
        if any(part.startswith("_") and part != "__init__" for part in module.split(".")):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in _public_callables(tree):
            if not ast.get_docstring(node):
                missing.append(f"{path.relative_to(ROOT)}:{node.lineno}: {node.name}")
    assert not missing, "public names without a docstring:\n" + "\n".join(missing)


@pytest.mark.parametrize("text", ["design/", "shared/design", "issue 1", "issue 2",
                                  "issue 3", "issue 4", "issue 5", "issue 6"])
def test_docs_and_code_speak_of_the_project_alone(text):
    hits = []
    docs = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs").rglob("*.md"))]
    for path in [*docs, *(p for _, p in _modules())]:
        if not path.exists():
            continue
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if text in line:
                hits.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()}")
    assert not hits, "\n".join(hits)
