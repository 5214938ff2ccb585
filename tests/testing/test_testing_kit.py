"""vislight.testing, the kit for plugin authors: check_model, the NumPy contract, the pytest plugin.

The example plugin's own tests (examples/vislight-toon/tests) run here as a
real pytest subprocess against the example put on PYTHONPATH with its entry
point metadata.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from vislight.analysis.contract import check_claims, check_numpy
from vislight.models import FloatParam, LightingModel, Registry, default_registry
from vislight.models.glsl import dot
from vislight.testing import KINDS, check_model
from vislight.testing.kit import registered

ROOT = Path(__file__).resolve().parents[2]
TOON = ROOT / "examples" / "vislight-toon"


class GrazingNaN(LightingModel):
    """Broken twice: NumPy is NaN where n.l = 0, and the GLSL gives half of the NumPy value."""

    name = "grazing-nan-test"
    terms = ("diffuse",)
    needs = ()
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }"

    def diffuse(self, n, l, v, p):
        c = dot(n, l)
        with np.errstate(invalid="ignore"):
            return np.maximum(c, 0.0) * (c / c)


class HalfOnGPU(LightingModel):
    """Finite NumPy code, but the GLSL is not its twin (Lambert / 2)."""

    name = "half-on-gpu-test"
    terms = ("diffuse",)
    needs = ()
    glsl = GrazingNaN.glsl

    def diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0)


def _failed(excinfo) -> dict[tuple[str, str], str]:
    """``(kind, case) -> line`` of the failure table in an AssertionError from check_model."""
    out = {}
    for line in str(excinfo.value).splitlines()[3:]:
        parts = line.split()
        out[(parts[1], parts[2])] = line
    return out


@pytest.mark.gpu
def test_check_model_catches_nan_at_grazing_and_gpu_not_numpy():
    with pytest.raises(AssertionError) as info:
        check_model(GrazingNaN, kinds=("numpy", "direction", "parameter"))
    msg = str(info.value)
    assert msg.startswith("check_model(grazing-nan-test): ")
    assert "|GPU-NumPy|" in msg.splitlines()[1]  # a table
    failed = _failed(info)
    assert "non-finite or negative" in failed[("numpy", "defaults")]
    assert "non-finite or negative" in failed[("direction", "grazing-light")]
    assert ("parameter", "defaults") in failed

    with pytest.raises(AssertionError) as info:
        check_model(HalfOnGPU, kinds=("numpy", "direction"))
    failed = _failed(info)
    assert not any(kind == "numpy" for kind, _ in failed)  # the NumPy code itself is fine
    ratio = float(failed[("direction", "normal-incidence")].split()[5])
    assert ratio > 50  # 0.5 off where D = 1, the allowed difference is 4e-3 + 1e-5


@pytest.mark.gpu
def test_vislight_check_model_fixture_passes_a_builtin(vislight_check_model):
    rows = vislight_check_model(default_registry().get("lambert"))
    assert {r.kind for r in rows} == set(KINDS) | {"reciprocity", "energy"}
    assert all(r.ok for r in rows)


@pytest.mark.gpu
def test_check_model_with_a_renderer_registers_the_model_for_the_scenes(renderer):
    assert HalfOnGPU.name not in renderer.registry
    with pytest.raises(AssertionError) as info:
        check_model(HalfOnGPU, kinds=("light",), renderer=renderer)
    assert ("light", "directional-zero-length") in _failed(info)  # rendered (kd D / 2), compared
    assert HalfOnGPU.name not in renderer.registry


def test_registered_puts_back_what_was_there():
    reg = Registry()
    reg.register(HalfOnGPU)

    class Other(HalfOnGPU):
        name = "half-on-gpu-test"

    with registered(reg, Other) as r:
        assert r.get("half-on-gpu-test") is Other
    assert reg.get("half-on-gpu-test") is HalfOnGPU
    with registered(reg, HalfOnGPU):
        assert reg.get("half-on-gpu-test") is HalfOnGPU
    assert reg.get("half-on-gpu-test") is HalfOnGPU


def _lambert_variant(name, **attrs):
    base = {
        "name": name,
        "terms": ("diffuse",),
        "needs": (),
        "glsl": "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0); }",
    }
    return type("Variant", (LightingModel,), {**base, **attrs})


def test_numpy_contract_shape_broadcasting_and_inputs():
    good = _lambert_variant("good-test", diffuse=lambda self, n, l, v, p: np.maximum(dot(n, l), 0))
    assert all(r.ok for r in check_numpy(good)) and len(check_numpy(good)) == 1

    def scalar(self, n, l, v, p):
        return float(np.mean(np.maximum(dot(n, l), 0.0)))

    def rows_only(self, n, l, v, p):
        return np.maximum(n[:, 2] * l[:, 2], 0.0)  # indexes rows: no single vector n

    def in_place(self, n, l, v, p):
        l *= 1.0 + 1e-3
        return np.maximum(dot(n, l), 0.0)

    def negative(self, n, l, v, p):
        return dot(n, l)

    for method, fragment in (
        (scalar, "diffuse returns shape () for inputs of shape"),
        (rows_only, "raises IndexError"),
        (in_place, "diffuse changes its input arrays"),
        (negative, "non-finite or negative values"),
    ):
        (row,) = check_numpy(
            _lambert_variant(f"bad-{method.__name__.replace('_', '-')}-test", diffuse=method)
        )
        assert not row.ok and fragment in row.note, (method.__name__, row.note)

    with pytest.raises(AssertionError, match=r"check_model\(bad-negative-test\): 1 of 1 checks"):
        check_model(_lambert_variant("bad-negative-test", diffuse=negative), kinds=("numpy",))


def test_numpy_contract_covers_every_parameter_setting():
    def breaks_at_max(self, n, l, v, p):
        d = np.maximum(dot(n, l), 0.0)
        with np.errstate(all="ignore"):
            return d / (1.0 - p["g"]) if p["g"] == 1.0 else d

    m = _lambert_variant(
        "breaks-at-max-test", params=(FloatParam("g", 0.5, 0.0, 1.0, 0.01),), diffuse=breaks_at_max
    )
    rows = {r.case: r for r in check_numpy(m)}
    assert [c for c, r in rows.items() if not r.ok] == ["g=1 (max)"]


def test_claims_are_known_applicable_and_true():
    lam = lambda self, n, l, v, p: np.maximum(dot(n, l), 0.0)  # noqa: E731
    wrapped = lambda self, n, l, v, p: np.maximum(dot(n, l) + 0.5, 0.0) / 1.5  # noqa: E731
    ok = _lambert_variant("claims-ok-test", diffuse=lam, claims={"reciprocal": {}})
    assert [r.kind for r in check_claims(ok)] == ["claims", "reciprocity"]
    assert all(r.ok for r in check_claims(ok))
    for claims, fragment in (
        ({"reciprocity": {}}, "unknown claim 'reciprocity'"),
        ({"reciprocal": {"form": "exact"}}, "which none of the parameter settings has"),
        ({"reciprocal": True}, "must be a dict of parameter values"),
    ):
        rows = check_claims(_lambert_variant("claims-bad-test", diffuse=lam, claims=claims))
        assert not rows[0].ok and fragment in rows[0].note, rows[0].note
    # Wrap-around lighting is neither reciprocal nor energy-conserving
    false = _lambert_variant(
        "claims-false-test",
        diffuse=wrapped,
        claims={"reciprocal": {}, "energy-conserving": {}},
    )
    with pytest.raises(AssertionError) as info:
        check_model(false, kinds=("claims",))
    assert {k for k, _ in _failed(info)} == {"reciprocity", "energy"}


def test_check_model_refuses_unknown_kinds():
    with pytest.raises(ValueError, match="unknown kind 'gpu'"):
        check_model(HalfOnGPU, kinds=("gpu",))


def test_the_pytest_plugin_is_registered():
    eps = {e.name: e.value for e in metadata.entry_points(group="pytest11")}
    assert eps.get("vislight") == "vislight.testing.fixtures"


@pytest.mark.gpu
def test_the_toon_examples_own_tests_pass(tmp_path):
    """``pytest examples/vislight-toon`` in a subprocess: the example on PYTHONPATH with its entry
    point metadata (as an installed distribution would have), vislight's plugin from its own."""
    project = tomllib.loads((TOON / "pyproject.toml").read_text())["project"]
    info = tmp_path / f"vislight_toon-{project['version']}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {project['name']}\nVersion: {project['version']}\n"
    )
    lines = ["[vislight.models]"]
    lines += [f"{k} = {v}" for k, v in project["entry-points"]["vislight.models"].items()]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), str(TOON), env.get("PYTHONPATH", "")])
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "-p",
            "no:xvfb",
            str(TOON),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    summary = proc.stdout.strip().splitlines()[-1]
    assert "passed" in summary and "failed" not in summary and "skipped" not in summary, summary
    assert int(summary.split()[0]) >= 6


class WrongTwice(LightingModel):
    """The GLSL of the diffuse term is half its NumPy twin; the NumPy specular is NaN at n.l = 0;
    the diffuse term's exact formula (Lambert) says the GPU is the side that is off."""

    name = "wrong-twice-test"
    terms = ("diffuse", "specular")
    needs = ()
    glsl = (
        "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return 0.5 * max(dot(n, l), 0.0); }\n"
        "float vl_specular(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0); }\n"
    )

    def diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0)

    def specular(self, n, l, v, p):
        c = dot(n, l)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.maximum(c, 0.0) * (c / c)

    def exact_diffuse(self, n, l, v, p):
        return np.maximum(dot(n, l), 0.0)


@pytest.mark.gpu
def test_check_models_table_names_term_side_and_worst_input(vislight_check_model):
    with pytest.raises(AssertionError) as info:
        vislight_check_model(WrongTwice, kinds=("numpy", "direction"), cases=["normal-incidence"])
    failed = _failed(info)
    numpy_row = failed[("numpy", "defaults")]
    assert "specular: non-finite or negative values" in numpy_row
    assert numpy_row.endswith("| specular: numpy")  # the contract checks the NumPy twin alone
    line = failed[("direction", "normal-incidence")]
    assert "specular: NumPy non-finite or negative (defaults, normal-incidence) at n=(" in line
    assert "diffuse: GPU off the exact formula (defaults, normal-incidence) at n=(" in line
    got = re.search(r"GPU off the .* \[\]: GPU ([\d.]+), NumPy ([\d.]+), exact ([\d.]+)", line)
    gpu, numpy_, exact = (float(x) for x in got.groups())
    assert numpy_ == exact == pytest.approx(1.0, abs=1e-5) and gpu == pytest.approx(0.5, abs=1e-5)
