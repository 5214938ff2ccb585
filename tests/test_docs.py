"""The docs are true: every ``vislight.x.y`` they name exists, and the plugin-facing API is
documented.

* Every dotted reference starting with ``vislight.`` in a docstring, comment or string of
  ``vislight/``, in ``docs/*.md`` and in ``README.md`` resolves: to an importable module, or
  to an attribute chain on one (a class, function, method, property, constant, a dataclass
  field or an attribute a class sets on ``self``). Every path ``vislight/...`` names an
  existing file or folder. Command-line words (``vislight render``) are neither.
* Every public name of the plugin-facing packages (:data:`PLUGIN_API`) has a docstring.
* Their docstrings' examples run (``doctest``).
"""

from __future__ import annotations

import ast
import dataclasses
import doctest
import importlib
import importlib.util
import inspect
import io
import re
import tokenize
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "vislight"

#: A dotted name ``vislight.a.b``: not part of a longer name, a path or a file name.
DOTTED = re.compile(r"(?<![\w./$-])vislight(?:\.[A-Za-z_]\w*)+")
#: A path inside the package, ``vislight/render/shading.py`` or ``vislight/ui/``.
PATH = re.compile(r"(?<![\w./$~-])vislight/[\w./-]*")
#: Dotted names in vislight's strings that are not Python: the ``[vislight]`` table's keys of a
#: scene file (the key paths of reading errors), the logger of VTK's messages and the
#: entry-point group of the microfacet model's term plugins (vislight.models.terms).
NOT_PYTHON = {"vislight.format", "vislight.version", "vislight.vtk", "vislight.terms"}
#: The packages a plugin author imports: every public name in them has a docstring.
PLUGIN_API = ("vislight.models", "vislight.scene", "vislight.testing")


def python_texts(path: Path):
    """``(line, text)`` of every string constant (docstrings included) and every comment."""
    source = path.read_text()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            yield node.lineno, node.value
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            yield tok.start[0], tok.string


def documents():
    """``(file, line, text)`` of every text that may name a part of vislight."""
    for path in sorted(PACKAGE.rglob("*.py")):
        for line, text in python_texts(path):
            yield path, line, text
    for path in [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md"]:
        for line, text in enumerate(path.read_text().splitlines(), 1):
            yield path, line, text


def references():
    """``{reference: [where, ...]}`` of every dotted name and every package path."""
    found: dict[str, list[str]] = {}
    for path, line, text in documents():
        for pattern in (DOTTED, PATH):
            for match in pattern.finditer(text):
                ref = match.group().rstrip(".-")
                if ref in NOT_PYTHON:
                    continue
                at = line + text.count("\n", 0, match.start())
                found.setdefault(ref, []).append(f"{path.relative_to(ROOT)}:{at}")
    return found


def is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:
        return False


@cache
def self_attributes(cls: type) -> frozenset[str]:
    """The names a class's methods assign on ``self`` (instance attributes)."""
    names: set[str] = set()
    for klass in cls.__mro__:
        try:
            tree = ast.parse(inspect.getsource(klass).lstrip())
        except (OSError, TypeError, SyntaxError):
            continue
        for node in ast.walk(tree):
            targets = (
                node.targets
                if isinstance(node, ast.Assign)
                else [node.target]
                if isinstance(node, ast.AnnAssign | ast.AugAssign)
                else []
            )
            for t in targets:
                if isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name):
                    if t.value.id == "self":
                        names.add(t.attr)
    return frozenset(names)


def has_attribute(obj, name: str) -> bool:
    if hasattr(obj, name):
        return True
    if not inspect.isclass(obj):
        return False
    if dataclasses.is_dataclass(obj) and name in {f.name for f in dataclasses.fields(obj)}:
        return True
    if any(name in getattr(k, "__annotations__", {}) for k in obj.__mro__):
        return True
    return name in self_attributes(obj)


def attribute(obj, name: str):
    value = getattr(obj, name, None)
    return value if value is not None else object()  # an instance attribute: no deeper names


def resolves(ref: str) -> bool:
    if "/" in ref:
        return (ROOT / ref).exists()
    parts = ref.split(".")
    for i in range(len(parts), 0, -1):
        module = ".".join(parts[:i])
        if not is_module(module):
            continue
        if i == len(parts):
            return True
        obj = importlib.import_module(module)
        for name in parts[i:]:
            if not has_attribute(obj, name):
                return False
            obj = attribute(obj, name)
        return True
    return False


def test_the_patterns_find_references_and_skip_command_lines_and_other_paths():
    text = (
        "see :func:`vislight.models.glsl.dot`, vislight.scene. Run `vislight render`, "
        "edit vislight/render/shading.py, not ~/.config/vislight/x or examples/vislight-toon."
    )
    assert DOTTED.findall(text) == ["vislight.models.glsl.dot", "vislight.scene"]
    assert PATH.findall(text) == ["vislight/render/shading.py"]


def test_the_resolver_tells_existing_names_from_stale_ones():
    for ref in (
        "vislight.scene",
        "vislight.cli.__main__",  # found, not imported (it would run the command)
        "vislight.scene.document.Scene.for_side",  # a method
        "vislight.scene.document.Scene.objects",  # a dataclass field
        "vislight.models.base.LightingModel.name",
        "vislight/render/shading.py",
    ):
        assert resolves(ref), ref
    for ref in (
        "vislight.compose",
        "vislight.scene.document.Nope",
        "vislight.scene.document.Scene.nope",
        "vislight/render/nope.py",
    ):
        assert not resolves(ref), ref


def test_every_vislight_reference_in_the_docs_resolves():
    found = references()
    assert len(found) > 100  # the scan sees the docs
    stale = {ref: where for ref, where in sorted(found.items()) if not resolves(ref)}
    assert not stale, "references to nothing:\n" + "\n".join(
        f"  {ref}  ({', '.join(where)})" for ref, where in stale.items()
    )


def public_modules():
    """Every public module of :data:`PLUGIN_API`, as ``(name, path)``."""
    for package in PLUGIN_API:
        folder = ROOT / package.replace(".", "/")
        for path in sorted(folder.rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = list(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
            if not any(p.startswith("_") for p in parts):
                yield ".".join(parts), path


def undocumented(tree: ast.Module, module: str) -> list[str]:
    """The public definitions of one module's source without a docstring.

    Modules, classes, functions, methods and properties: what ``ast`` sees defined
    (imported names are documented where they are defined). A dataclass's fields are
    documented in its class docstring, not one by one.
    """
    missing = [] if ast.get_docstring(tree) else [module]

    def walk(body, prefix):
        for node in body:
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                continue
            if node.name.startswith("_"):
                continue
            decorators = {ast.unparse(d) for d in getattr(node, "decorator_list", [])}
            if any(d.endswith(".setter") or d.endswith(".deleter") for d in decorators):
                continue  # documented on its getter
            if "overload" in decorators or "typing.overload" in decorators:
                continue
            name = f"{prefix}.{node.name}"
            if not ast.get_docstring(node):
                missing.append(name)
            if isinstance(node, ast.ClassDef):
                walk(node.body, name)

    walk(tree.body, module)
    return missing


def test_undocumented_finds_what_has_no_docstring():
    tree = ast.parse(
        '"""A module."""\n'
        "def f(): pass\n"
        "def _g(): pass\n"
        "class C:\n"
        '    """A class."""\n'
        "    def m(self): pass\n"
        "    @property\n"
        "    def p(self):\n"
        '        """A property."""\n'
        "    @p.setter\n"
        "    def p(self, v): pass\n"
    )
    assert undocumented(tree, "x") == ["x.f", "x.C.m"]
    assert undocumented(ast.parse("class D: pass"), "y") == ["y", "y.D"]


def test_every_public_name_of_the_plugin_api_has_a_docstring():
    missing = []
    for module, path in public_modules():
        missing += undocumented(ast.parse(path.read_text()), module)
    assert not missing, f"{len(missing)} public names without a docstring:\n  " + "\n  ".join(
        missing
    )


@pytest.mark.parametrize("module", [m for m, _p in public_modules()])
def test_the_plugin_api_examples_run(module):
    mod = importlib.import_module(module)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out = io.StringIO()
    for test in finder.find(mod, module):  # each in a copy of its module's globals
        if test.examples:
            runner.run(test, out=out.write)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, out.getvalue()
