"""Fits that end on a parameter's bound stay inside its range exactly, for every registered
model (the log-scaled axis used to overshoot ``max`` by rounding, and the fitted values then
failed validation: ``shininess=10000 is above its maximum 10000``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from reliability.catalogue import child_env, run_cli
from vislight.analysis.fit import BRDFTable, fit_model, model_brdf_cos
from vislight.models import default_registry
from vislight.reference import brdf_directions

MODELS = [m for m in default_registry() if any(p.type == "float" for p in m.all_params())]
CASES = [
    (m, p, bound)
    for m in MODELS
    for p in m.all_params()
    if p.type == "float"
    for bound in ("min", "max")
]


@pytest.mark.parametrize(
    "model,param,bound", CASES, ids=[f"{m.name}-{p.name}-{b}" for m, p, b in CASES]
)
def test_a_fit_that_ends_on_a_bound_stays_inside_it(model, param, bound):
    """The reference is the model itself with ``param`` at its bound: the fit ends there."""
    wi, wo = brdf_directions(384, seed=1)
    truth = {param.name: getattr(param, bound)}
    table = BRDFTable(wi, wo, None)
    table.value = model_brdf_cos(model, truth, 0.6, 0.3, table)
    fit = fit_model(model, table, grid=6)
    for p in model.all_params():
        if p.type == "float":
            v = fit.params[p.name]
            assert p.min <= v <= p.max, (p.name, v, p.min, p.max)
    assert model.resolve(fit.params) == fit.params  # valid as it is, applied anywhere
    assert fit.brdf_l2 < 0.05, fit


@pytest.mark.gpu
def test_the_cost_study_of_the_issue_runs(ws, tmp_path):
    """``vislight cost --mesh sphere --reference diffuse --models lambert,wrap,oren-nayar,
    blinn-phong`` (smaller and shorter): every model fitted, the report written."""
    models = "lambert,wrap,oren-nayar,blinn-phong"
    argv = ["cost", "--mesh", "sphere", "--reference", "diffuse", "--models", models]
    argv += ["--size", "48", "--frames", "2", "--spp", "8", "--no-compile-times"]
    argv += ["--reference-budget", "0"]
    proc = run_cli([*argv, "--json", "c.json"], ws, child_env(tmp_path))
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = json.loads((ws / "c.json").read_text())
    assert [m["name"] for m in doc["models"]] == models.split(",")
    for m, model in zip(doc["models"], models.split(",")):
        params = {k: v for k, v in m["params"].items() if k not in ("kd", "ks")}
        default_registry().get(model).resolve(params)  # every fitted value within range


def _many(n_floats: int, n_choices: int):
    """A model of ``n_floats`` float and ``n_choices`` two-way choice parameters (Lambert's
    diffuse term, whatever the values: every fit is cheap per evaluation)."""
    from vislight.models import ChoiceParam, FloatParam, LightingModel
    from vislight.models.glsl import dot

    params = tuple(FloatParam(f"a{i}", 0.5, 0.0, 1.0, 0.01) for i in range(n_floats)) + tuple(
        ChoiceParam(f"c{i}", "x", ("x", "y")) for i in range(n_choices)
    )

    class Many(LightingModel, abstract=True):
        name = "many"
        label = "Many parameters"
        terms = ("diffuse",)
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0); }"

        def diffuse(self, n, l, v, p):
            return np.maximum(dot(n, l), 0.0)

    Many.params = params
    return Many


@pytest.mark.bad_input
def test_a_model_with_many_float_parameters_fits_in_bounded_evaluations():
    """20 float parameters: the grid of two ticks per axis would be 2**20 start points (the fit
    ran for ever); a fixed sample of 400 is taken instead, the same each time."""
    model = _many(20, 0)
    wi, wo = brdf_directions(64, seed=1)
    table = BRDFTable(wi, wo, None)
    table.value = model_brdf_cos(model, {}, 0.6, 0.0, table)
    fit = fit_model(model, table)
    assert fit.evaluations < 400 + 200 * 22, fit.evaluations
    assert fit.brdf_l2 < 1e-6
    assert fit_model(model, table).params == fit.params


@pytest.mark.bad_input
def test_a_model_with_too_many_choice_combinations_is_refused_in_one_line():
    model = _many(1, 11)  # 2048 combinations, each a fit of its own
    wi, wo = brdf_directions(64, seed=1)
    table = BRDFTable(wi, wo, None)
    table.value = model_brdf_cos(model, {}, 0.6, 0.0, table)
    with pytest.raises(ValueError, match=r"model 'many': its choices make 2048 combinations"):
        fit_model(model, table)
