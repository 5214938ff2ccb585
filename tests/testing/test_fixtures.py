"""vislight.testing.fixtures, the pytest plugin: the test's models registered, the registry kept.

The fixtures' own behaviour across tests is checked in a pytest subprocess running a
test file written here (the registry of one test must not leak into the next, which
only a run of several tests shows); :func:`registry_kept` is also checked directly.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from importlib import metadata

import numpy as np
import pytest

from vislight.models import LightingModel, PluginError, Registry, default_registry
from vislight.models.lambert import Lambert
from vislight.testing import fixtures, plugin
from vislight.testing.fixtures import registry_kept


class _Dim(LightingModel):
    name = "dim-fixtures-test"
    terms = ("diffuse",)
    needs = ()
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }"

    def diffuse(self, n, l, v, p):
        return 0.5 * np.maximum(np.sum(n * l, -1), 0.0)


class _OtherLambert(_Dim):
    name = "lambert"


def _state(reg: Registry):
    return (
        [(name, reg.get(name), reg.source(name)) for name in reg.names()],
        list(reg.errors),
    )


def test_registry_kept_adds_replaces_and_puts_everything_back():
    reg = Registry()
    reg.register(Lambert, "entry point lambert")
    reg.errors.append(PluginError("boom", "entry point boom", "RuntimeError: no"))
    before = _state(reg)
    with registry_kept(reg, [_Dim, _OtherLambert], "the test") as kept:
        assert kept is reg
        assert (
            reg.get("dim-fixtures-test") is _Dim and reg.source("dim-fixtures-test") == "the test"
        )
        assert reg.get("lambert") is _OtherLambert  # the test's class replaces the registered one
        reg.register(type("Late", (_Dim,), {"name": "late-fixtures-test"}))  # the test's own
        reg.unregister("lambert")
        reg.errors.append(PluginError("x", "y", "z"))
    assert _state(reg) == before


def test_registry_kept_restores_after_an_error():
    reg = Registry()
    with pytest.raises(RuntimeError), registry_kept(reg, [_Dim]):
        raise RuntimeError("the test failed")
    assert len(reg) == 0


def test_models_of_a_test_are_marker_and_module_classes(request):
    models = fixtures.models_of_test(request)
    assert models == [Lambert, _Dim, _OtherLambert]  # the module's model classes, in order


@pytest.mark.vislight_models([Lambert])
def test_marker_models_come_first(request):
    assert fixtures.models_of_test(request)[0] is Lambert


def test_the_plugin_is_the_fixtures_module_and_the_old_name_re_exports_it():
    eps = {e.name: e.value for e in metadata.entry_points(group="pytest11")}
    assert eps.get("vislight") == "vislight.testing.fixtures"
    for name in plugin.__all__:
        assert getattr(plugin, name) is getattr(fixtures, name)


INNER = '''
import numpy as np
import pytest

from vislight.models import LightingModel, default_registry, register
from vislight.models.lambert import Lambert
from vislight.scene import Light, Scene


class Dim(LightingModel):
    """Lambert at half strength: what the renderer shows must be this class."""

    name = "dim-inner"
    terms = ("diffuse",)
    needs = ()
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }"

    def diffuse(self, n, l, v, p):
        return 0.5 * np.maximum(np.sum(n * l, -1), 0.0)


# in a list, not a module global: only the marker names it
MARKED = [type("Marked", (Dim,), {"name": "marked-inner"})]


class LocalLambert(Dim):
    name = "lambert"


def _state():
    reg = default_registry()
    return [(n, reg.get(n), reg.source(n)) for n in reg.names()], list(reg.errors)


BEFORE = _state()  # as the first fixture finds it


def _scene(model):
    return Scene.single(mesh="sphere", model=model, ambient=0.0, projection="ortho",
                        lights=[Light("directional", direction=(0.0, 0.0, 1.0))])


@pytest.mark.vislight_models(MARKED)
def test_1_module_and_marked_models_render_by_name(vislight_renderer):
    assert vislight_renderer.registry is default_registry()
    vislight_renderer.load(_scene("dim-inner"))
    dim = vislight_renderer.render().linear
    vislight_renderer.load(_scene("marked-inner"))
    assert np.array_equal(vislight_renderer.render().linear, dim)
    vislight_renderer.load(_scene("lambert"))  # the module's own class of that name
    assert np.allclose(vislight_renderer.render().linear, dim, atol=1e-6)
    assert 0.35 < dim.max() < 0.45  # kd 0.8 at half strength
    register(type("Own", (Dim,), {"name": "own-inner"}))  # registered by the test itself
    default_registry().errors.append("an error of the test")


def test_2_nothing_leaked(vislight_renderer):
    reg = default_registry()
    assert "marked-inner" not in reg and "own-inner" not in reg
    assert reg.get("dim-inner") is Dim  # this test's module names it again


def test_3_registry_exactly_as_found_without_the_fixture():
    assert _state() == BEFORE
    assert "dim-inner" not in default_registry() and default_registry().get("lambert") is Lambert


def test_4_scene_renderer_holds_only_the_tests_models(vislight_scene_renderer):
    assert set(vislight_scene_renderer.registry.names()) == {"dim-inner", "lambert"}
    assert vislight_scene_renderer.registry.get("lambert") is LocalLambert


def test_6_check_model_leaves_no_trace(vislight_check_model):
    vislight_check_model(MARKED[0], kinds=("numpy", "light"))
    assert "marked-inner" not in default_registry()
'''


@pytest.mark.gpu
def test_fixtures_register_the_tests_models_and_leave_the_registry_as_found(tmp_path):
    (tmp_path / "test_inner.py").write_text(textwrap.dedent(INNER))
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:randomly"]
        + ["test_inner.py"],
        capture_output=True,
        text=True,
        env=dict(os.environ),
        cwd=tmp_path,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "5 passed" in proc.stdout.strip().splitlines()[-1]


def test_default_registry_untouched_here():
    assert "dim-fixtures-test" not in default_registry()
