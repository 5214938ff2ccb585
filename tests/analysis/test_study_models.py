"""The study with Ngan's seven models: every registered analytic model by default, the new
models' rows (their own parameters, finite errors, better than Lambert on a glossy paint), and
the plot's second panel, Ngan et al.'s figure (each model's error on every material, the
materials sorted by one model's error, log scale)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis.study import (
    MaterialsStudyConfig,
    default_models,
    run_materials_study,
    sort_model,
    study_figure,
    write_study_plot,
)
from vislight.cli import main
from vislight.models import default_registry

NGAN = ("ward", "ward-duer", "blinn-phong", "cook-torrance", "lafortune", "ashikhmin-shirley", "he")


def test_the_default_models_are_every_registered_model_but_measured():
    names = [m.name for m in default_registry()]
    got = default_models()
    assert got == [n for n in names if n != "measured"]
    assert set(NGAN) <= set(got)


def test_ngans_new_models_fit_a_glossy_paint_in_the_study():
    study = run_materials_study(
        MaterialsStudyConfig(
            materials=["gold-metallic-paint", "white-diffuse-bball"],
            models=["lambert", "ward-duer", "lafortune", "ashikhmin-shirley", "he"],
            size=(32, 32),
            frames=0,
            brdf_samples=512,
            grid=6,
            workers=0,
            use_cache=False,
        )
    )
    paint = study.materials[0]["models"]
    assert [m["name"] for m in paint] == [
        "lambert", "ward-duer", "lafortune", "ashikhmin-shirley", "he"
    ]  # fmt: skip
    own = {"ward-duer": {"alpha"}, "lafortune": {"cxy", "cz", "n"},
           "ashikhmin-shirley": {"nu", "nv", "rs"}, "he": {"sigma", "tau", "eta"}}  # fmt: skip
    for row in paint[1:]:
        assert own[row["name"]] | {"kd", "ks"} == set(row["params"])
        assert math.isfinite(row["brdf_l2"]) and math.isfinite(row["rel_rmse"])
        assert row["brdf_l2"] < 0.5 * paint[0]["brdf_l2"]  # a highlight Lambert has not got
    assert all(math.isfinite(s["median_brdf_l2"]) for s in study.summary)


def _doc():
    """A study of three models on five materials with known errors."""
    errors = {
        "a": [0.03, 0.01, 0.02, 0.05, 0.04],
        "b": [0.02, 0.03, 0.01, 0.06, 0.2],
        "c": [0.1, 0.2, 0.3, 0.4, 0.5],
    }
    materials = [
        {
            "name": f"m{i}",
            "source": "merl",
            "models": [
                {"name": k, "params": {}, "brdf_l2": v[i], "rel_rmse": 0.1}
                for k, v in errors.items()
            ],
        }
        for i in range(5)
    ]
    summary = [
        {
            "model": k,
            "median_brdf_l2": float(np.median(v)),
            "p90_brdf_l2": float(np.percentile(v, 90)),
            "median_rel_rmse": 0.1,
            "ms_per_frame": 1.0 + j,
        }
        for j, (k, v) in enumerate(errors.items())
    ]
    return {"device": "test", "materials": materials, "summary": summary}, errors


def test_ngans_figure_sorts_the_materials_by_one_models_error():
    doc, errors = _doc()
    assert sort_model(doc) == "a"  # the lowest median
    for key in ("a", "b"):
        fig = study_figure(doc, key)
        cost, ngan = fig.axes
        assert cost.get_xscale() == "log" and cost.get_yscale() == "log"
        assert ngan.get_yscale() == "log"
        assert key in ngan.get_xlabel()
        lines = {line.get_label(): line.get_ydata() for line in ngan.get_lines()}
        assert set(lines) == {"a", "b", "c"}
        order = np.argsort(errors[key])
        for name, ys in lines.items():  # every model's errors, in the sort model's order
            assert list(ys) == [errors[name][i] for i in order]
        assert list(lines[key]) == sorted(errors[key])
        assert [t.get_text() for t in ngan.get_legend().get_texts()] == ["a", "b", "c"]
    with pytest.raises(ValueError, match="'z' is not a model of the study"):
        sort_model(doc, "z")


def test_the_plot_is_two_panels_side_by_side(tmp_path):
    doc, _ = _doc()
    out = write_study_plot(doc, tmp_path / "s.png")
    from matplotlib.image import imread

    img = imread(out)  # floats in [0, 1]
    assert img.shape[:2] == (600, 1500)
    # both halves carry a plot: dark lines and text on the white figure in each, and colour
    for half in (img[:, :750, :3], img[:, 750:, :3]):
        assert (half.sum(axis=-1) < 0.8).mean() > 0.005
        assert (half.max(axis=-1) - half.min(axis=-1) > 0.3).mean() > 0.001


def test_cli_sort_by_names_a_model_of_the_study(capsys):
    args = ["study", "--materials", "notebook", "--models", "lambert", "--sort-by", "ward"]
    assert main(args) == 1
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--sort-by: 'ward' is not a model of the study" in err
