"""Shared fixtures (one off-screen renderer per test session: EGL, llvmpipe here), and the
``gpu`` marker, put on every test that opens an OpenGL context.

A test is marked ``gpu`` at collection when its own code or a fixture it uses (directly or
through other fixtures) creates a renderer, a Qt view or a window, runs a rendering command or
a child ``vislight`` process (:data:`GL_CODE`). That rule is checked as the tests run: a test
that is not marked but creates a pyvista plotter (every OpenGL window in vislight is one) fails
and says so.
"""

from __future__ import annotations

import inspect
import os
import re
import tempfile
from pathlib import Path

import pytest

#: The user's materials folder (MERL tables, vislight.models.user_materials) of the whole
#: session: an empty folder of its own, never the user's (tests that add tables set
#: XDG_DATA_HOME under their tmp_path: the ``user_merl`` fixture).
os.environ["XDG_DATA_HOME"] = tempfile.mkdtemp(prefix="vislight-tests-data-")

#: Code that opens an OpenGL context, here or in a child process.
GL_CODE = re.compile(
    r"OffscreenRenderer|DifferenceRenderer|GPUEvaluator|FloatWindow|pv\.Plotter|QtInteractor|QtMainWindow|"
    r"make_window|render_scene|\bmain\(|subprocess|run_study|run_materials_study|check_model|qtbot|"
    r"\bvislight_(gpu|renderer|check_model)\b"
)

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"


def _source(obj) -> str:
    try:
        return inspect.getsource(obj)
    except (OSError, TypeError):
        return ""


def _code(fn, module, seen: set) -> str:
    """The source of ``fn`` and of the functions of its module that it calls, recursively."""
    if fn is None or id(fn) in seen:
        return ""
    seen.add(id(fn))
    text = _source(fn)
    names = set(re.findall(r"\b([A-Za-z_]\w*)\s*\(", text))
    for name in names:
        obj = getattr(module, name, None)
        if inspect.isfunction(obj) and obj.__module__ == getattr(module, "__name__", None):
            text += _code(obj, module, seen)
    return text


def _opens_gl(item) -> bool:
    module = getattr(item, "module", None)
    seen: set = set()
    if GL_CODE.search(_code(getattr(item, "function", None), module, seen)):
        return True
    defs = getattr(getattr(item, "_fixtureinfo", None), "name2fixturedefs", None)
    if defs is None:  # another pytest: mark rather than miss
        return True
    return any(
        GL_CODE.search(_code(d.func, inspect.getmodule(d.func), seen))
        for fds in defs.values()
        for d in fds
    )


def pytest_collection_modifyitems(items):
    for item in items:
        if _opens_gl(item):
            item.add_marker(pytest.mark.gpu)


_PLOTTERS = [0]


def _count_plotters() -> None:
    from pyvista.plotting.plotter import BasePlotter

    if getattr(BasePlotter.__init__, "vislight_counted", False):
        return
    original = BasePlotter.__init__

    def counted(self, *args, **kwargs):
        _PLOTTERS[0] += 1
        original(self, *args, **kwargs)

    counted.vislight_counted = True
    BasePlotter.__init__ = counted


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    _count_plotters()
    before = _PLOTTERS[0]
    yield
    _check_marked(item, before, "set-up")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    before = _PLOTTERS[0]
    yield
    _check_marked(item, before, "test")


def _check_marked(item, before: int, when: str) -> None:
    if _PLOTTERS[0] > before and item.get_closest_marker("gpu") is None:
        pytest.fail(
            f"{item.nodeid}: its {when} opened an OpenGL context but it is not marked gpu "
            "(extend GL_CODE in tests/conftest.py)",
            pytrace=False,
        )


@pytest.fixture(autouse=True)
def _default_registry_as_it_was():
    """Each test leaves the process-wide registry as it found it: a window that reloads plugin
    folders adds their models and errors to it, and a later test would list them."""
    from vislight.models.registry import default_registry

    reg = default_registry()
    models, sources, errors = dict(reg._models), dict(reg._sources), list(reg.errors)
    yield
    reg._models.clear()
    reg._models.update(models)
    reg._sources.clear()
    reg._sources.update(sources)
    reg.errors[:] = errors


@pytest.fixture(scope="session")
def renderer():
    """A 160x160 off-screen renderer reused by the GPU tests."""
    from vislight.render.offscreen import OffscreenRenderer

    r = OffscreenRenderer((160, 160))
    yield r
    r.close()


@pytest.fixture
def plugin_path(tmp_path, monkeypatch):
    """Make a folder importable and visible to importlib.metadata; returns a writer of plugins."""
    monkeypatch.syspath_prepend(str(tmp_path))

    def write(dist: str, module: str, source: str, entry_points: dict[str, str]):
        (tmp_path / f"{module}.py").write_text(source)
        info = tmp_path / f"{dist}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
        lines = ["[vislight.models]"] + [f"{k} = {v}" for k, v in entry_points.items()]
        (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
        return tmp_path

    return write


@pytest.fixture(scope="session")
def merl_table_file(tmp_path_factory):
    """A full-size MERL table of ``helpers.merl_analytic``, written once per session (35 MB)."""
    from helpers import write_merl_analytic

    return write_merl_analytic(tmp_path_factory.mktemp("merl") / "analytic-lobe.binary")


@pytest.fixture
def user_merl(tmp_path, monkeypatch, merl_table_file):
    """The session's MERL table added as the user material ``analytic-lobe`` in a materials
    folder of this test's own (``XDG_DATA_HOME`` under ``tmp_path``); the measured model's
    choices include it for the test. Returns the material's name."""
    from vislight.models import user_materials
    from vislight.models.measured import refresh_materials

    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    user_materials.add(merl_table_file)
    refresh_materials()
    yield "analytic-lobe"
    monkeypatch.undo()
    refresh_materials()
