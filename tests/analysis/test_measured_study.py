"""Measured materials as references: the fits, ``vislight cost --reference merl:NAME`` and
``vislight study`` (one worker and two give the same numbers; the cache resumes)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vislight.analysis.cost import StudyConfig, run_study
from vislight.analysis.fit import BRDFTable, fit_model
from vislight.analysis.study import MaterialsStudyConfig, run_materials_study, select_materials
from vislight.cli import main
from vislight.models import default_registry, measured_data
from vislight.reference.exact import measured_brdf_table
from vislight.scene.document import Scene


def _table(name: str) -> BRDFTable:
    return BRDFTable.from_reference(measured_brdf_table(measured_data.material(name), 4096))


def test_lambert_fits_the_diffuse_ball_and_cook_torrance_a_glossy_paint():
    reg = default_registry()
    ball = _table("white-diffuse-bball")
    lam = fit_model(reg.get("lambert"), ball)
    # Lambert's kd is its albedo: it comes back as the measured ball's, and the fit is close
    np.testing.assert_allclose(
        lam.material["kd"], measured_data.material("white-diffuse-bball").albedo, rtol=0.06
    )
    assert lam.brdf_l2 < 0.25 * np.sqrt(np.mean(ball.value**2)) * np.pi
    paint = _table("gold-metallic-paint")
    lam_paint = fit_model(reg.get("lambert"), paint)
    ct = fit_model(reg.get("cook-torrance"), paint)
    assert ct.brdf_l2 < 0.35 * lam_paint.brdf_l2  # a highlight Lambert has not got
    assert lam_paint.brdf_l2 > 2 * lam.brdf_l2  # and a glossy paint is far from Lambertian
    assert 0.1 < ct.params["alpha"] < 0.5
    assert sum(ct.material["ks"]) > 2 * sum(ct.material["kd"])  # metallic: mostly specular
    red, green, blue = ct.material["ks"]
    assert red > green > blue  # gold


def test_cost_with_a_merl_reference_is_exact_and_fits_both_ways():
    config = StudyConfig(
        scene=Scene.single(mesh="sphere"),
        size=(64, 64),
        preset="merl:gold-metallic-paint",
        models=["lambert", "cook-torrance", "measured"],
        frames=1,
        compile_times=False,
    )
    res = run_study(config)
    ref = res.reference
    assert ref.variant == "exact" and ref.spp == 0 and ref.brdf is not None
    assert [(m.name, m.fit) for m in res.models] == [
        (n, f) for f in ("brdf", "image") for n in ("lambert", "cook-torrance", "measured")
    ]
    doc = res.to_json()
    assert {m["fit"] for m in doc["models"]} == {"brdf", "image"}
    # The measured model rendered on the GPU is the exact reference, pixel for pixel.
    for fit in ("brdf", "image"):
        m = res.model("measured", fit)
        assert m.params["material"] == "gold-metallic-paint"
        assert m.rel_rmse < 0.01 and m.brdf_l2 < 1e-3
    # Fitting in the image does at least as well in the image as fitting in BRDF space.
    ct_b, ct_i = res.model("cook-torrance", "brdf"), res.model("cook-torrance", "image")
    assert ct_i.rel_rmse <= ct_b.rel_rmse * 1.02
    assert res.model("lambert", "brdf").rel_rmse > ct_b.rel_rmse


def test_cost_rejects_an_unknown_measured_reference(capsys):
    assert main(["cost", "--reference", "merl:white-difuse-bball"]) == 1
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "closest: white-diffuse-bball" in err
    assert main(["cost", "--reference", "rgl:chrome"]) == 1
    assert "use merl:chrome" in capsys.readouterr().err


def test_material_selection():
    assert len(select_materials("merl")) == 100
    assert len(select_materials("all")) == 159
    assert [m.name for m in select_materials("chrome, notebook")] == ["chrome", "notebook"]
    with pytest.raises(ValueError, match="closest"):
        select_materials("chrome,notebok")


def _study(**kw):
    base = dict(
        materials=["white-diffuse-bball", "gold-metallic-paint", "notebook"],
        models=["lambert", "blinn-phong"],
        size=(48, 48),
        frames=1,
        brdf_samples=512,
        grid=6,
        use_cache=False,
    )
    base.update(kw)
    return run_materials_study(MaterialsStudyConfig(**base))


def test_a_two_worker_cluster_gives_the_numbers_of_one_worker():
    two = _study(workers=2)
    one = _study(workers=1)
    assert json.dumps(two.materials) == json.dumps(one.materials)
    doc = two.to_json()
    assert list(doc) == ["device", "materials", "summary"]
    assert [m["name"] for m in doc["materials"]] == [
        "white-diffuse-bball",
        "gold-metallic-paint",
        "notebook",
    ]
    row = doc["materials"][1]
    assert row["source"] == "merl" and doc["materials"][2]["source"] == "nielsen"
    assert [list(m) for m in row["models"]] == [["name", "params", "brdf_l2", "rel_rmse"]] * 2
    assert "shininess" in row["models"][1]["params"] and "kd" in row["models"][1]["params"]
    assert [list(s) for s in doc["summary"]] == [
        ["model", "median_brdf_l2", "p90_brdf_l2", "median_rel_rmse", "ms_per_frame", "ops"]
    ] * 2
    lam, bp = doc["summary"]
    assert bp["median_brdf_l2"] < lam["median_brdf_l2"]
    assert lam["ms_per_frame"] > 0


def test_an_interrupted_study_resumes_from_the_cache(tmp_path):
    first = _study(workers=0, use_cache=True, cache=tmp_path, materials=["notebook"])
    assert first.cached_jobs == 0 and len(list(tmp_path.glob("*.json"))) == 2
    # "interrupted" after one material: the next run computes only the new one
    again = _study(workers=0, use_cache=True, cache=tmp_path, materials=["notebook", "chrome"])
    assert again.cached_jobs == 2 and again.jobs == 4
    assert again.materials[0] == first.materials[0]
    image = _study(workers=0, use_cache=True, cache=tmp_path, materials=["notebook"], fit="image")
    assert image.cached_jobs == 0  # another fit is another job


def test_cli_study(tmp_path, capsys):
    out, plot = tmp_path / "s.json", tmp_path / "s.png"
    args = [
        "study",
        "--materials",
        "bluebook,notebook",
        "--models",
        "lambert,wrap",
        "--workers",
        "0",
        "--size",
        "32",
        "--frames",
        "1",
        "--brdf-samples",
        "256",
        "--json",
        str(out),
        "--plot",
        str(plot),
        "--no-cache",
    ]
    assert main(args) == 0
    doc = json.loads(out.read_text())
    assert [m["name"] for m in doc["materials"]] == ["bluebook", "notebook"]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "median BRDF L2" in capsys.readouterr().out
    assert main(["study", "--materials", "merl", "--models", "lambrt"]) == 1
    assert "unknown model 'lambrt'" in capsys.readouterr().err


def test_mitsuba_with_the_network_plugin_agrees_with_the_exact_reference():
    """Where integration is needed the reference is Mitsuba with a BSDF plugin evaluating the
    same network: with the direct integrator it reproduces the exact reference."""
    pytest.importorskip("mitsuba")
    from vislight.analysis.cost import study_scene
    from vislight.analysis.fit import object_mask
    from vislight.reference import render_reference, spec_from_scene
    from vislight.reference.exact import exact_reference
    from vislight.render.offscreen import OffscreenRenderer

    scene = study_scene(Scene.single(mesh="sphere", model="lambert"))
    m = measured_data.material("white-diffuse-bball")
    spec = spec_from_scene(
        scene, (32, 32), "merl:white-diffuse-bball", max_spp=16, min_spp=16, brdf_samples=16
    )
    mitsuba = render_reference(spec, use_cache=False)
    assert mitsuba.variant == "scalar_rgb" and mitsuba.spp == 16
    with OffscreenRenderer((32, 32)) as r:
        r.load(scene)
        exact, _ = exact_reference(r, m, brdf_samples=16)
    mask = object_mask(exact.coverage > 0, mitsuba.coverage)
    a, b = mitsuba.image[mask], exact.image[mask]
    assert mask.sum() > 300
    assert np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)) < 0.03
    np.testing.assert_allclose(mitsuba.brdf["value"], exact.brdf["value"][:16], rtol=1e-12)
