"""The package's shape: layers, no import cycles, lazy imports only for heavy packages, modules
and functions of one concept's size, no private names across modules, Qt only in the UI.

The layers themselves are an import-linter contract (``[tool.importlinter]`` in
pyproject.toml, run by ``make test``); this test runs it too and checks what import-linter
does not: cycles between modules counting function-level imports, what a function-level
import may defer, module and function sizes and private names.
"""

from __future__ import annotations

import ast
import functools
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "vislight"
#: Third-party packages slow to import (or only present for some work): the only reason a
#: module may import something inside a function.
HEAVY = {"qtpy", "PySide6", "pyvistaqt", "pyvista", "vtk", "vtkmodules", "mitsuba", "drjit",
         "matplotlib", "trimesh", "h5py", "dask", "distributed", "imageio", "pyqtgraph",
         }  # fmt: skip
QT = {"qtpy", "PySide6", "pyvistaqt"}
#: A module over this many lines is more than one concept (split it where a concept ends).
MAX_MODULE_LINES = 800
#: A function or method over this many lines (``def`` to its last line) is more than one
#: step (break it into named steps).
MAX_FUNCTION_LINES = 100
#: What may be longer, each with the reason it is one concept that long: a module by its
#: name, a function as ``module:qualname``. Keep it short: a split is the default answer.
LONG_ALLOWED: dict[str, str] = {
    # One concept, the plugin base class: its module docstring is the plugin reference (about
    # 110 lines) and each declaration has its numpydoc section; the code is under 500 lines.
    "vislight.models.base": "the plugin base class and its reference documentation",
}


@functools.cache
def parse(text: str) -> ast.Module:
    """``ast.parse(text)``, once per text for the whole session (the tests here walk every
    module several times; none changes a tree)."""
    return ast.parse(text)


def statements(tree: ast.AST):
    """Every statement of ``tree``, nested ones too (an import is a statement, and a statement
    is only ever inside another one, an ``except`` or a ``case``: the expressions, most of a
    tree, are not walked)."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.stmt, ast.excepthandler, ast.match_case)):
            if isinstance(node, ast.stmt):
                yield node
            yield from statements(node)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports(path: Path, name: str):
    """``(target, names, top_level, line)`` of every import statement in a module."""
    tree = parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    top = {id(n) for n in tree.body}
    for node in statements(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, (), id(node) in top, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield target, tuple(a.name for a in node.names), id(node) in top, node.lineno


def resolve(target: str, names, known) -> list[str]:
    """The vislight modules an import statement imports."""
    out = [target] if target in known else []
    out += [f"{target}.{n}" for n in names if f"{target}.{n}" in known]
    return out


def graph():
    known = modules()
    edges: dict[str, set[str]] = {m: set() for m in known}
    for m, path in known.items():
        for target, names, _top, _line in imports(path, m):
            edges[m].update(t for t in resolve(target, names, known) if t != m)
    return known, edges


def test_no_import_cycles_counting_function_level_imports():
    _known, edges = graph()
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in edges:
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def test_function_level_imports_only_defer_heavy_packages():
    known, _ = graph()
    top_heavy: dict[str, bool] = {}

    def heavy(m: str, seen=()) -> bool:
        """Whether importing ``m`` imports a heavy package (at the top level, transitively)."""
        if m in top_heavy:
            return top_heavy[m]
        result = False
        for target, names, top, _ in imports(known[m], m):
            if not top:
                continue
            if target.split(".")[0] in HEAVY:
                result = True
            for t in resolve(target, names, known):
                if t not in seen and heavy(t, (*seen, m)):
                    result = True
        top_heavy[m] = result
        return result

    bad = []
    for m, path in known.items():
        for target, names, top, line in imports(path, m):
            if top or target.split(".")[0] in HEAVY or target == "__future__":
                continue
            inner = resolve(target, names, known)
            if target.split(".")[0] != "vislight":
                bad.append(f"{m}:{line} imports {target} inside a function")
            elif inner and not any(heavy(t) for t in inner):
                bad.append(f"{m}:{line} imports {', '.join(inner)} inside a function")
    assert not bad, "\n".join(bad)


def functions(tree: ast.AST, prefix: str = ""):
    """``(qualname, lines)`` of every function and method in ``tree``, nested ones too."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            name = f"{prefix}{node.name}"
            if not isinstance(node, ast.ClassDef):
                yield name, node.end_lineno - node.lineno + 1
            yield from functions(node, f"{name}.")
        else:
            yield from functions(node, prefix)


def sizes(known: dict[str, Path]) -> dict[str, int]:
    """The lines of every module (by name) over :data:`MAX_MODULE_LINES` and of every function
    (``module:qualname``) over :data:`MAX_FUNCTION_LINES`."""
    out = {}
    for m, path in known.items():
        text = path.read_text(encoding="utf-8")
        if (n := len(text.splitlines())) > MAX_MODULE_LINES:
            out[m] = n
        for name, n in functions(parse(text)):
            if n > MAX_FUNCTION_LINES:
                out[f"{m}:{name}"] = n
    return out


def test_no_module_or_function_is_too_long():
    """A module over 800 lines or a function over 100 is more than one concept, unless
    :data:`LONG_ALLOWED` says why it is one; an entry there that is no longer long goes."""
    big = sizes(modules())
    bad = [f"{name}: {n} lines" for name, n in big.items() if name not in LONG_ALLOWED]
    assert not bad, "too long (split it, or say in LONG_ALLOWED why it is one concept):\n" + (
        "\n".join(bad)
    )
    stale = sorted(set(LONG_ALLOWED) - set(big))
    assert not stale, f"LONG_ALLOWED names what is no longer too long: {stale}"


def test_the_size_rule_counts_functions_methods_and_modules(tmp_path):
    """Functions, methods and nested functions from ``def`` to their last line; modules by
    their lines; exactly at the limit is allowed."""

    def block(indent: int, n: int) -> str:
        return "".join(f"{' ' * indent}x{i} = {i}\n" for i in range(n))

    limit = MAX_FUNCTION_LINES
    small = tmp_path / "small.py"
    small.write_text(
        f"def at_limit():\n{block(4, limit - 1)}\n"
        f"class C:\n    def long(self):\n{block(8, limit)}\n"
        f"def outer():\n    def inner():\n{block(8, limit)}    return inner\n"
    )
    big = tmp_path / "big.py"
    big.write_text("x = 0\n" * (MAX_MODULE_LINES + 1))
    exact = tmp_path / "exact.py"
    exact.write_text("x = 0\n" * MAX_MODULE_LINES)
    assert sizes({"pkg.small": small, "pkg.big": big, "pkg.exact": exact}) == {
        "pkg.small:C.long": limit + 1,
        "pkg.small:outer.inner": limit + 1,
        "pkg.small:outer": limit + 3,
        "pkg.big": MAX_MODULE_LINES + 1,
    }


def test_no_private_name_is_imported_across_modules():
    files = [
        p for d in ("vislight", "tests", "benchmarks", "scripts") for p in (ROOT / d).rglob("*.py")
    ]
    bad = []
    for path in files:
        tree = parse(path.read_text())
        for node in statements(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("vislight"):
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: {a.name}")
    assert not bad, "\n".join(bad)


def test_qt_only_in_the_ui():
    bad = []
    for m, path in modules().items():
        if m.startswith("vislight.ui"):
            continue
        for target, _names, _top, line in imports(path, m):
            if target.split(".")[0] in QT:
                bad.append(f"{m}:{line} imports {target}")
    assert not bad, "\n".join(bad)


@pytest.mark.skipif(shutil.which("lint-imports", path=str(Path(sys.executable).parent)) is None,
                    reason="import-linter is not installed")  # fmt: skip
def test_import_linter_contracts_hold():
    exe = Path(sys.executable).parent / "lint-imports"
    proc = subprocess.run([str(exe), "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_test_modules_have_unique_names():
    """pytest imports test modules by basename (no ``__init__.py`` in tests/): two files with
    one name in different folders stop the whole run at collection."""
    seen: dict[str, Path] = {}
    clashes = []
    for path in sorted((ROOT / "tests").rglob("test_*.py")):
        if path.name in seen:
            clashes.append(f"{seen[path.name].relative_to(ROOT)} and {path.relative_to(ROOT)}")
        seen.setdefault(path.name, path)
    assert not clashes, "test modules share a name: " + "; ".join(clashes)


def test_every_module_is_on_the_architecture_page():
    """docs/architecture.md lists every module (a built-in model file counts as
    ``vislight.models.<name>``): a new module gets its line, a removed one loses it."""
    page = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"`(vislight(?:\.[a-z_]+)*)`", page))
    registry = {"base", "schema", "registry", "glsl", "plugins"}
    missing = []
    for name, path in modules().items():
        if name.startswith("vislight.models.") and name.count(".") == 2:
            if path.stem not in registry and path.stem != "__init__":
                continue  # one built-in model per file: `vislight.models.<name>`
        if name.endswith(".__main__"):
            continue
        if name not in listed:
            missing.append(name)
    assert not missing, "not on docs/architecture.md: " + ", ".join(missing)
    gone = sorted(m for m in listed if m not in modules() and m.count(".") >= 1)
    assert not gone, "docs/architecture.md lists modules that do not exist: " + ", ".join(gone)


def test_the_main_window_is_a_view():
    """The main window builds widgets and forwards to vislight.app: under 400 lines."""
    lines = len((PACKAGE / "ui" / "main_window.py").read_text(encoding="utf-8").splitlines())
    assert lines < 400, f"vislight/ui/main_window.py has {lines} lines"


# ----------------------------------------------------------------------
# tests/ mirrors the package: a folder per subpackage, a test module importing every module
#: Non-UI modules no test module has to import, each with why. Keep it short and honest.
UNTESTED_ALONE = {
    # `python -m vislight.cli`: importing it runs the command line; tests/models/test_registry.py
    # runs it as a child process.
    "vislight.cli.__main__": "runs the CLI when imported",
}


def _imported_by_tests() -> set[str]:
    """Every ``vislight`` module a file in tests/ imports directly (``import a.b``,
    ``from a.b import c`` where ``c`` may itself be a module), at any depth of the file."""
    out: set[str] = set()
    for path in (ROOT / "tests").rglob("*.py"):
        for node in statements(parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                out.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                out.add(node.module)
                out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def test_tests_mirror_every_package_and_import_every_module():
    """Each subpackage ``vislight/<x>/`` has its ``tests/<x>/``, and each module outside
    ``vislight.ui`` (whose widgets are tested through the window) is imported by some test
    module, so that it has tests of its own: a package counts as imported with any of its
    modules (importing one runs the package), :data:`UNTESTED_ALONE` lists the exceptions."""
    folders = [
        p.name
        for p in sorted(PACKAGE.iterdir())
        if (p / "__init__.py").is_file() and not (ROOT / "tests" / p.name).is_dir()
    ]
    assert not folders, "subpackages without a tests/ folder: " + ", ".join(folders)
    imported = _imported_by_tests()
    missing = [
        name
        for name in modules()
        if name != "vislight.ui"
        and not name.startswith("vislight.ui.")
        and name not in UNTESTED_ALONE
        and not any(m == name or m.startswith(name + ".") for m in imported)
    ]
    assert not missing, "modules no test imports (give each tests of its own): " + ", ".join(
        missing
    )


def test_every_builtin_model_has_its_own_test_module_through_check_model():
    """As a plugin of Mitsuba 3 has its test file: ``tests/models/test_<module>.py`` for each
    built-in model, running it through the plugin author's ``check_model`` kit."""
    from vislight.models import default_registry

    missing = []
    for model in default_registry():
        if not model.__module__.startswith("vislight.models."):
            continue
        stem = model.__module__.rsplit(".", 1)[1]
        path = ROOT / "tests" / "models" / f"test_{stem}.py"
        text = path.read_text(encoding="utf-8") if path.is_file() else ""
        if not re.search(r"\bvislight_check_model\(|\bcheck_model\(", text):
            missing.append(f"{model.name} ({path.relative_to(ROOT)})")
    assert not missing, "built-in models without a check_model test module: " + ", ".join(missing)
