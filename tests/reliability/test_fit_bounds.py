"""Fits that end on a parameter's bound stay inside its range exactly, for every registered
model (the log-scaled axis used to overshoot ``max`` by rounding, and the fitted values then
failed validation: ``shininess=10000 is above its maximum 10000``)."""

from __future__ import annotations

import json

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
    proc = run_cli([*argv, "--json", "c.json"], ws, child_env(tmp_path))
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = json.loads((ws / "c.json").read_text())
    assert [m["name"] for m in doc["models"]] == models.split(",")
    for m, model in zip(doc["models"], models.split(",")):
        params = {k: v for k, v in m["params"].items() if k not in ("kd", "ks")}
        default_registry().get(model).resolve(params)  # every fitted value within range
