"""The registry: entry points for built-ins and third parties alike; broken plugins are isolated."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vislight.models import DuplicateModelError, LightingModel, Registry, default_registry
from vislight.render.offscreen import OffscreenRenderer
from vislight.render.shading import ShaderCompileError
from vislight.scene.document import Scene
from vislight.scene.lights import Light

ROOT = Path(__file__).resolve().parents[2]
BUILTINS = ["lambert", "wrap", "oren-nayar", "minnaert", "phong", "blinn-phong", "ward"]

GOOD = '''
import numpy as np
from vislight.models import LightingModel, FloatParam

class Flat(LightingModel):
    """A constant diffuse term."""
    name = "flat-test"
    terms = ("diffuse",)
    params = (FloatParam("level", 0.5, 0.0, 1.0),)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return u_level; }"
    def diffuse(self, n, l, v, p):
        return np.full(n.shape[:-1], p["level"])
'''

BAD_GLSL = '''
import numpy as np
from vislight.models import LightingModel

class BadGlsl(LightingModel):
    name = "bad-glsl"
    terms = ("diffuse",)
    glsl = """\\
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  float x = dot(n, l);
  return x * undefined_thing;
}
"""
    def diffuse(self, n, l, v, p):
        return np.zeros(n.shape[:-1])
'''

BAD_SCHEMA = """
from vislight.models import LightingModel, FloatParam

class BadSchema(LightingModel):
    name = "bad-schema"
    terms = ("diffuse",)
    params = (FloatParam("gain", 5.0, 0.0, 1.0),)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 1.0; }"
"""

IMPORT_FAILS = "import numpy\nraise RuntimeError('plugin exploded on import')\n"


def test_builtins_come_through_entry_points():
    reg = Registry().load_entry_points()
    assert reg.names()[:7] == BUILTINS
    for name in BUILTINS:
        assert reg.source(name).startswith(f"entry point {name} = vislight.models.")
    assert reg.errors == []


def test_broken_plugins_are_reported_and_the_rest_keep_working(plugin_path, renderer):
    plugin_path("good_plugin", "good_plugin", GOOD, {"flat-test": "good_plugin:Flat"})
    plugin_path(
        "schema_plugin", "schema_plugin", BAD_SCHEMA, {"bad-schema": "schema_plugin:BadSchema"}
    )
    plugin_path("boom_plugin", "boom_plugin", IMPORT_FAILS, {"boom": "boom_plugin:Boom"})
    plugin_path("glsl_plugin", "glsl_plugin", BAD_GLSL, {"bad-glsl": "glsl_plugin:BadGlsl"})
    reg = Registry().load_entry_points()
    assert set(BUILTINS) | {"flat-test", "bad-glsl"} <= set(reg.names())
    errors = {e.name: e for e in reg.errors}
    assert set(errors) == {"bad-schema", "boom"}
    assert (
        "parameter 'gain'" in errors["bad-schema"].reason
        and "outside [0.0, 1.0]" in errors["bad-schema"].reason
    )
    assert "RuntimeError: plugin exploded on import" in errors["boom"].reason
    assert "boom_plugin:Boom" in errors["boom"].source
    with pytest.raises(KeyError, match="not available"):
        reg.get("boom")

    # The GLSL error is reported with the snippet's own line number ...
    r = OffscreenRenderer((48, 48), reg)
    try:
        r.load(Scene.single(mesh="sphere", model="flat-test", lights=[Light("directional")]))
        good = r.render().linear
        r.load(Scene.single(mesh="sphere", model="bad-glsl", lights=[Light("directional")]))
        with pytest.raises(ShaderCompileError) as info:
            r.render()
        assert info.value.model == "bad-glsl"
        assert any(
            e.startswith("bad-glsl line 3") and "undefined_thing" in e for e in info.value.entries
        ), info.value.entries
        # ... the renderer went back to the last good shader, and other models still render.
        again = r.render().linear
        assert np.array_equal(again, good)
        r.load(Scene.single(mesh="sphere", model="lambert", lights=[Light("directional")]))
        assert r.render().linear.max() > 0.5
    finally:
        r.close()


def test_duplicate_names_are_errors_naming_both_sources(plugin_path):
    dup = GOOD.replace('"flat-test"', '"lambert"')
    plugin_path("dup_plugin", "dup_plugin", dup, {"lambert2": "dup_plugin:Flat"})
    reg = Registry().load_entry_points()
    assert reg.get("lambert").__module__ == "vislight.models.lambert"  # the built-in wins
    (err,) = [e for e in reg.errors if e.name == "lambert"]
    assert "vislight.models.lambert:Lambert" in err.reason and "dup_plugin:Flat" in err.reason

    class Again(LightingModel):
        name = "lambert"
        terms = ("diffuse",)
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.0; }"

        def diffuse(self, n, l, v, p):
            return n[..., 0] * 0

    with pytest.raises(
        DuplicateModelError,
        match=r"model name 'lambert' is taken: entry point lambert = .* and register\(\)",
    ):
        reg.register(Again)


def test_register_at_run_time(renderer):
    reg = default_registry()

    @reg.register
    class Half(LightingModel):
        name = "half-lambert-test"
        terms = ("diffuse",)
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }"

        def diffuse(self, n, l, v, p):
            return 0.5 * np.maximum(np.sum(n * l, -1), 0)

    try:
        assert "half-lambert-test" in reg
        renderer.load(
            Scene.single(
                mesh="sphere",
                model="half-lambert-test",
                lights=[Light("directional", direction=(0, 0, 1))],
                view="front",
                projection="ortho",
                ambient=0.0,
            )
        )
        img = renderer.render().linear
        c = img.shape[0] // 2
        assert abs(img[c, c, 0] - 0.5 * 0.8) < 0.01
    finally:
        reg.unregister("half-lambert-test")


@pytest.fixture(scope="module")
def toon_install(tmp_path_factory):
    """The example third-party package, installed with pip from its own pyproject.toml."""
    target = tmp_path_factory.mktemp("site")
    cmd = [
        sys.executable,
        "-m",
        "pip",
        "install",
        "--quiet",
        "--no-deps",
        "--no-build-isolation",
        "--no-index",
        "--target",
        str(target),
        str(ROOT / "examples" / "vislight-toon"),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return target


def _vislight(args, pythonpath=None, **kw):
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = str(pythonpath) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(
        [sys.executable, "-m", "vislight.cli", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        **kw,
    )


def test_third_party_package_appears_and_renders(toon_install, tmp_path):
    proc = _vislight(["models", "--json"], toon_install)
    assert proc.returncode == 0, proc.stderr
    models = {m["name"]: m for m in json.loads(proc.stdout)}
    assert "toon" in models and set(BUILTINS) <= set(models)
    toon = models["toon"]
    assert toon["terms"] == ["diffuse", "specular"]
    assert [p["name"] for p in toon["params"]] == ["bands", "spot_size"]
    out = tmp_path / "toon.npy"
    proc = _vislight(
        [
            "render",
            "--model",
            "toon",
            "--mesh",
            "sphere",
            "--set",
            "bands=2",
            "--size",
            "64",
            "--raw",
            str(out),
            "--light",
            "directional",
            "--projection",
            "ortho",
            "--no-markers",
        ],
        toon_install,
    )
    assert proc.returncode == 0, proc.stderr
    img = np.load(out)
    # Two bands: the lit sphere shows only a handful of distinct tones (plus ambient and highlight).
    tones = np.unique(np.round(img[img.max(axis=2) > 0][:, 0], 3))
    assert 2 <= len(tones) <= 6, tones


def test_cli_warns_about_broken_plugins_and_lists_the_rest(plugin_path):
    folder = plugin_path(
        "boom_plugin2", "boom_plugin2", IMPORT_FAILS, {"boom2": "boom_plugin2:Boom"}
    )
    proc = _vislight(["models", "--json"], folder)
    assert proc.returncode == 0, proc.stderr
    assert {m["name"] for m in json.loads(proc.stdout)} >= set(BUILTINS)
    warning = [l for l in proc.stderr.splitlines() if "boom2" in l]
    assert warning and "RuntimeError: plugin exploded on import" in warning[0]
    proc = _vislight(["render", "--model", "boom2", "--size", "16"], folder, cwd=folder)
    assert proc.returncode == 1 and "model 'boom2' is not available" in proc.stderr
