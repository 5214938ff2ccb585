"""The second example plugin package, examples/vislight-schlick, as a user installs and tests it.

``pip install`` from its own pyproject.toml (into a folder on ``PYTHONPATH``: its entry
point as an installed distribution has it), ``vislight models`` lists it, and its own
tests (``pytest examples/vislight-schlick``: ``vislight_check_model``, ``vislight_gpu``,
``vislight_renderer``) pass in a subprocess with vislight's pytest plugin.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCHLICK = ROOT / "examples" / "vislight-schlick"


@pytest.fixture(scope="module")
def schlick_install(tmp_path_factory):
    """The example package, installed with pip from its own pyproject.toml."""
    target = tmp_path_factory.mktemp("site")
    cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps"]
    cmd += ["--no-build-isolation", "--no-index", "--target", str(target), str(SCHLICK)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return target


def _env(site: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")])
    return env


def test_installed_schlick_is_listed_with_lamberts_diffuse_term(schlick_install):
    proc = subprocess.run(
        [sys.executable, "-m", "vislight.cli", "models", "--json"],
        capture_output=True,
        text=True,
        env=_env(schlick_install),
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    models = {m["name"]: m for m in json.loads(proc.stdout)}
    schlick = models["schlick"]
    assert schlick["terms"] == ["diffuse", "specular"] and schlick["diffuse_from"] == "lambert"
    assert [p["name"] for p in schlick["params"]] == ["roughness", "f0"]
    assert "Z(t) = r / (1 + r t^2 - t^2)^2" in schlick["formula"]


@pytest.mark.gpu
def test_the_schlick_examples_own_tests_pass(schlick_install, tmp_path):
    """``pytest examples/vislight-schlick`` against the installed package, entry point
    included (its test of the entry point would fail without it)."""
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xvfb"]
        + ["--rootdir", str(SCHLICK), str(SCHLICK / "tests")],
        capture_output=True,
        text=True,
        env=_env(schlick_install),
        cwd=tmp_path,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    summary = proc.stdout.strip().splitlines()[-1]
    assert "passed" in summary and "failed" not in summary and "skipped" not in summary, summary
    assert int(summary.split()[0]) >= 11


FOLDER_MODEL = """
import numpy as np
from vislight.models import LightingModel
from vislight.models.glsl import dot


class HalfLambert(LightingModel):
    name = "half-lambert-folder"
    terms = ("diffuse",)
    needs = ()
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }"

    def diffuse(self, n, l, v, p):
        return 0.5 * np.maximum(dot(n, l), 0.0)
"""

FOLDER_TEST = """
from half_lambert import HalfLambert
from vislight.scene import Light, Scene


def test_checks(vislight_check_model):
    vislight_check_model(HalfLambert, kinds=("numpy", "direction"))


def test_renders(vislight_renderer):
    vislight_renderer.load(Scene.single(mesh="sphere", model="half-lambert-folder",
                                        lights=[Light("directional")]))
    assert 0.3 < vislight_renderer.render().linear.max() < 0.5
"""


@pytest.mark.gpu
def test_a_plugin_folder_file_tested_as_docs_plugins_md_says(tmp_path):
    """docs/plugins.md's recipe: the file, ``pytest.ini`` with ``pythonpath = .``, the tests in
    a subfolder; the folder still holds exactly one plugin (no register() in the file)."""
    from vislight.models import Registry
    from vislight.models.plugins import load_plugins

    folder = tmp_path / "my-plugins"
    (folder / "tests").mkdir(parents=True)
    (folder / "half_lambert.py").write_text(FOLDER_MODEL)
    (folder / "pytest.ini").write_text("[pytest]\npythonpath = .\n")
    (folder / "tests" / "test_half_lambert.py").write_text(FOLDER_TEST)
    reg = Registry()
    load_plugins(reg, [folder], user=False)
    assert reg.names() == ["half-lambert-folder"] and not reg.errors
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xvfb"],
        capture_output=True,
        text=True,
        cwd=folder,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "2 passed" in proc.stdout.strip().splitlines()[-1]
