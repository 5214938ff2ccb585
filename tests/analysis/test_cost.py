"""Issue 5: the Mitsuba reference (alignment, convergence, cancellation, cache), fitting, the cost
study.

Renders are tiny (64-96 pixels, 8-16 spp): the full study is a benchmark
(``vislight cost``), not a test.
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("mitsuba")

from vislight.analysis.cost import StudyConfig, run_study  # noqa: E402
from vislight.analysis.cost_report import format_table, pareto_front, write_plot  # noqa: E402
from vislight.analysis.fit import BRDFTable, fit_model, model_brdf_cos, object_mask, rel_rmse  # noqa: E402
from vislight.models import default_registry  # noqa: E402
from vislight.reference import (
    PRESETS,
    ReferenceCancelled,
    brdf_directions,
    render_reference,  # noqa: E402
    spec_from_scene,
)
from vislight.scene.document import Scene  # noqa: E402
from vislight.scene.lights import Light  # noqa: E402
from vislight.shaders import spirv  # noqa: E402

pytestmark = pytest.mark.gpu

SIZE = (88, 88)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("reference-cache")


def _vislight(renderer_size, scene):
    from vislight.render.offscreen import OffscreenRenderer

    with OffscreenRenderer(renderer_size) as r:
        r.load(scene)
        return r.render()


@pytest.mark.parametrize("mesh", ["sphere", "torus"])
def test_lambert_matches_mitsuba_diffuse(mesh, cache):
    """A vislight Lambert render and Mitsuba 'diffuse' agree per pixel within 2 % relative RMSE."""
    scene = Scene.single(
        mesh=mesh,
        model="lambert",
        ambient=0.0,
        material={"kd": (0.9, 0.6, 0.3)},
        lights=[Light("point", intensity=1.3)],
    )
    ours = _vislight(SIZE, scene)
    spec = spec_from_scene(scene, SIZE, "diffuse", min_spp=8, max_spp=16, brdf_samples=0)
    ref = render_reference(spec, cache=cache)
    mask = object_mask(ours.coverage, ref.coverage)
    assert mask.sum() > 0.25 * SIZE[0] * SIZE[1] * (0.5 if mesh == "torus" else 1.0)
    err = rel_rmse(ours.linear, ref.image, mask)
    assert err < 0.02, err
    # Not vacuous: a unit slip (the 1/pi, or a 1/d^2 fall-off) is far outside the tolerance.
    assert rel_rmse(ours.linear / np.pi, ref.image, mask) > 0.5
    d = np.linalg.norm(np.asarray(scene.lights[0].resolved(radius=1.0).position))
    assert rel_rmse(ours.linear / d**2, ref.image, mask) > 0.5
    # The background is black in both, and the silhouettes coincide.
    assert float(ref.image[~ours.coverage & (ref.coverage == 0)].max(initial=0.0)) == 0.0
    assert np.mean(ours.coverage != (ref.coverage > 0.5)) < 0.03


def test_our_integrator_matches_mitsubas_direct(cache):
    """Directional light, convex object: Mitsuba's own 'direct' + 'directional' emitter
    (irradiance pi * Id) equals our integrator (no shadow rays) pixel for pixel."""
    scene = Scene.single(
        mesh="sphere",
        ambient=0.0,
        lights=[Light("directional", direction=(0.4, 0.5, 0.77), intensity=0.8)],
    )
    common = dict(min_spp=8, max_spp=8, brdf_samples=0)
    theirs = render_reference(
        spec_from_scene(scene, (64, 64), "principled", shadows=True, **common), cache=cache
    )
    ours = render_reference(
        spec_from_scene(scene, (64, 64), "principled", shadows=False, **common), cache=cache
    )
    assert theirs.integrator == "direct" and ours.integrator.startswith("vislight_direct")
    mask = object_mask(ours.coverage > 0.999, theirs.coverage)
    assert mask.sum() > 1000
    assert rel_rmse(ours.image, theirs.image, mask) < 0.01


def test_progressive_doubling_and_estimate(cache):
    scene = Scene.single(mesh="torus", ambient=0.0)
    spec = spec_from_scene(
        scene,
        (48, 48),
        "roughplastic-ggx-0.2",
        min_spp=8,
        max_spp=32,
        target_error=0.0,
        brdf_samples=0,
    )
    seen = []
    ref = render_reference(spec, cache=cache, progress=lambda f, m: seen.append((f, m)))
    assert [h["spp"] for h in ref.history] == [8, 16, 32] and ref.spp == 32
    errs = [h["estimated_error"] for h in ref.history]
    assert all(0 < e < 0.05 for e in errs) and errs[-1] < errs[0]
    assert ref.estimated_error == errs[-1]
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0 and len(fractions) >= 8
    assert any("estimated error" in m for _, m in seen)


def test_cache_hit_and_key(tmp_path):
    scene = Scene.single(mesh="sphere", ambient=0.0)
    spec = spec_from_scene(scene, (32, 32), "diffuse", min_spp=8, max_spp=8, brdf_samples=16)
    first = render_reference(spec, cache=tmp_path)
    assert not first.cached and len(list(tmp_path.glob("*.npz"))) == 1
    t0 = time.perf_counter()
    second = render_reference(spec, cache=tmp_path)
    assert second.cached and time.perf_counter() - t0 < 1.0
    assert np.array_equal(first.image, second.image) and np.array_equal(
        first.brdf["value"], second.brdf["value"]
    )
    # Everything that affects the render is in the key; nothing else is.
    other = [
        replace(spec, preset="principled"),
        replace(spec, max_spp=16),
        replace(spec, lights=[dict(spec.lights[0], intensity=2.0)]),
        replace(spec, size=(32, 31)),
        replace(spec, normals=-spec.normals),
        replace(spec, integrator="path"),
    ]
    keys = {s.key() for s in other}
    assert spec.key() not in keys and len(keys) == len(other)
    assert (
        spec_from_scene(scene, (32, 32), "diffuse", min_spp=8, max_spp=8, brdf_samples=16).key()
        == spec.key()
    )
    assert render_reference(spec, cache=tmp_path, use_cache=False).cached is False


def test_cancel_stops_the_child_and_caches_nothing(tmp_path):
    scene = Scene.single(mesh="torus", ambient=0.0)
    spec = spec_from_scene(
        scene, (128, 128), "principled", min_spp=8, max_spp=1024, target_error=0.0, brdf_samples=0
    )
    stop = threading.Event()
    started = []

    def progress(f, m):
        started.append(f)
        if f > 0:
            stop.set()  # cancel once the first chunk is in

    t0 = time.perf_counter()
    with pytest.raises(ReferenceCancelled):
        render_reference(spec, cache=tmp_path, progress=progress, cancel=stop)
    assert time.perf_counter() - t0 < 60
    assert started and max(started) < 0.5
    assert not list(tmp_path.glob("*.npz"))


def test_fit_recovers_known_parameters():
    """Fit each model to its own NumPy output: the parameters and kd, ks come back."""
    reg = default_registry()
    wi, wo = brdf_directions(3000, seed=3)
    cases = [
        ("cook-torrance", {"distribution": "ggx", "alpha": 0.35, "f0": 0.2}, 0.5, 0.8),
        ("cook-torrance", {"distribution": "beckmann", "alpha": 0.12, "f0": 0.6}, 0.3, 0.4),
        ("blinn-phong-normalized", {"shininess": 80.0}, 0.6, 0.3),
        ("oren-nayar", {"sigma": 0.5}, 0.7, 0.0),
    ]
    for name, values, kd, ks in cases:
        m = reg.get(name)
        table = BRDFTable(wi, wo, np.zeros((len(wi), 3)))
        table.value = model_brdf_cos(m, values, (kd, kd * 0.5, kd), ks, table)
        fit = fit_model(m, table)
        for k, v in values.items():
            if isinstance(v, float):
                assert fit.params[k] == pytest.approx(v, rel=2e-3), (name, k, fit.params)
            else:
                assert fit.params[k] == v, (name, fit.params)
        assert np.allclose(fit.material["kd"], (kd, kd * 0.5, kd), rtol=2e-3)
        if "specular" in m.supplied_terms():
            assert np.allclose(fit.material["ks"], ks, rtol=2e-3)
        assert fit.brdf_l2 < 1e-6


def test_cook_torrance_fit_to_mitsuba_roughplastic(cache):
    """Against Mitsuba's bsdf.eval: GGX Cook-Torrance finds the roughplastic coat's alpha."""
    scene = Scene.single(mesh="sphere", ambient=0.0)
    spec = spec_from_scene(
        scene, (16, 16), "roughplastic-ggx-0.2", min_spp=8, max_spp=8, brdf_samples=4096
    )
    ref = render_reference(spec, cache=cache)
    table = BRDFTable.from_reference(ref.brdf)
    ct = fit_model(default_registry().get("cook-torrance"), table)
    lam = fit_model(default_registry().get("lambert"), table)
    assert ct.params["distribution"] == "ggx"
    assert ct.params["alpha"] == pytest.approx(0.2, abs=0.03)
    assert 0.5 < np.mean(ct.material["ks"]) * 1 and 0.02 < ct.params["f0"] < 0.1
    assert ct.brdf_l2 < 0.3 * lam.brdf_l2


@pytest.fixture(scope="module")
def study(cache):
    config = StudyConfig(
        scene=Scene.single(mesh="torus"),
        size=(64, 64),
        preset="roughplastic-ggx-0.2",
        models=["lambert", "phong", "cook-torrance"],
        frames=3,
        min_spp=8,
        max_spp=8,
        brdf_samples=2048,
        compile_times=True,
        use_cache=False,
        reference_budget=0.0,  # stops at max_spp (refinement: test_cost_noise.py)
    )
    seen = []
    result = run_study(config, progress=lambda f, m: seen.append(f))
    return result, seen


def test_study_json_schema(study):
    result, seen = study
    doc = json.loads(json.dumps(result.to_json()))
    assert {"device", "reference", "models"} <= set(doc)
    assert isinstance(doc["device"], str) and doc["device"] not in ("", "unknown")
    assert {"preset", "spp", "estimated_error"} <= set(doc["reference"])
    assert doc["reference"]["preset"] == "roughplastic-ggx-0.2" and doc["reference"]["spp"] == 8
    assert [m["name"] for m in doc["models"]] == ["lambert", "phong", "cook-torrance"]
    for m in doc["models"]:
        assert {"name", "params", "ms_per_frame", "ns_per_pixel", "rel_rmse", "brdf_l2"} <= set(m)
        assert m["ms_per_frame"] > 0 and 0 < m["rel_rmse"] < 1 and m["brdf_l2"] > 0
        assert "kd" in m["params"] and "ks" in m["params"]
        assert m["compile_ms"] >= 0
    by = {m["name"]: m for m in doc["models"]}
    assert by["lambert"]["ratio_to_lambert"] == pytest.approx(1.0)
    assert by["cook-torrance"]["params"]["distribution"] == "ggx"
    # The physically based model fits a physically based material best, in both errors.
    assert by["cook-torrance"]["brdf_l2"] < by["lambert"]["brdf_l2"]
    assert by["cook-torrance"]["rel_rmse"] < by["lambert"]["rel_rmse"]
    assert seen == sorted(seen) and seen[-1] == 1.0
    # issue 25: the instruction counts of each row's program, the error net of the noise
    if not spirv.missing_tools():
        w = [by[n]["ops"]["weighted"] for n in ("lambert", "phong", "cook-torrance")]
        assert w == sorted(w) and len(set(w)) == 3
    assert doc["reference"]["ended_by"] in ("spp", "target") and doc["reference"]["noise"] > 0
    for m in doc["models"]:
        lo, hi = m["rel_rmse_net_ci"]
        assert 0 <= lo <= m["rel_rmse_net"] <= hi and m["rel_rmse_net"] <= m["rel_rmse"]
        assert m["reference_noise"] == pytest.approx(doc["reference"]["noise"])
    text = format_table(result)
    assert "cook-torrance" in text and "alpha=" in text and "ns/pixel" in text


def test_study_plot(study, tmp_path):
    result, _ = study
    path = write_plot(result, tmp_path / "cost.png")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000


def test_pareto_front():
    pts = [(1.0, 0.5), (2.0, 0.6), (3.0, 0.1), (0.5, 0.9), (4.0, 0.1)]
    assert pareto_front(pts) == [3, 0, 2]


def test_cli_cost(tmp_path, monkeypatch, capsys):
    from vislight.cli import main

    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path / "cache"))
    assert main(["cost", "--list-references"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == list(PRESETS) and "diffuse" in listed
    assert {
        "roughplastic-ggx-0.2",
        "roughplastic-beckmann-0.1",
        "roughconductor-ggx-0.2",
        "principled",
    } <= set(listed)
    assert main(["cost", "--reference", "nonsense"]) == 1
    assert "unknown preset" in capsys.readouterr().err
    rc = main(
        [
            "cost",
            "--mesh",
            "sphere",
            "--reference",
            "diffuse",
            "--models",
            "lambert,wrap",
            "--size",
            "40",
            "--frames",
            "2",
            "--spp",
            "8",
            "--reference-budget",
            "0",
            "--no-compile-times",
            "--json",
            str(tmp_path / "c.json"),
            "--plot",
            str(tmp_path / "c.png"),
        ]
    )
    out = capsys.readouterr()
    assert rc == 0
    assert (
        "lambert" in out.out and "wrap" in out.out and "%" in out.err
    )  # table on stdout, progress on stderr
    doc = json.loads((tmp_path / "c.json").read_text())
    assert doc["reference"]["preset"] == "diffuse"
    lam = doc["models"][0]
    assert lam["rel_rmse"] < 0.02  # Lambert against Mitsuba's diffuse: the alignment, end to end
    assert lam["params"]["kd"] == pytest.approx([0.8, 0.8, 0.8], abs=2e-3)
    assert (tmp_path / "c.png").stat().st_size > 10000
