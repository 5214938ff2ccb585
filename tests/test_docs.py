"""The docs are true: every ``vislight.x.y`` they name exists.

* Every dotted reference starting with ``vislight.`` in a docstring, comment or string of
  ``vislight/``, in ``docs/*.md`` and in ``README.md`` resolves: to an importable module, or
  to an attribute chain on one (a class, function, method, property, constant, a dataclass
  field or an attribute a class sets on ``self``). Every path ``vislight/...`` names an
  existing file or folder. Command-line words (``vislight render``) are neither.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import importlib.util
import inspect
import io
import re
import tokenize
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "vislight"

#: A dotted name ``vislight.a.b``: not part of a longer name, a path or a file name.
DOTTED = re.compile(r"(?<![\w./$-])vislight(?:\.[A-Za-z_]\w*)+")
#: A path inside the package, ``vislight/render/shading.py`` or ``vislight/ui/``.
PATH = re.compile(r"(?<![\w./$~-])vislight/[\w./-]*")
#: Dotted names in vislight's strings that are not Python: the ``[vislight]`` table's keys of a
#: scene file (the key paths of reading errors) and the logger of VTK's messages.
NOT_PYTHON = {"vislight.format", "vislight.version", "vislight.vtk"}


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
