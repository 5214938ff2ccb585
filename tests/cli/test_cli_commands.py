"""Each command module of vislight.cli by itself: its parser and its run function (or the
function it is built on), on the cheapest work that shows what it does. The commands end to end
through ``vislight.cli.main`` are in test_cli.py."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vislight.cli import CliError, build_parser
from vislight.cli import app as cli_app
from vislight.cli import cost as cli_cost
from vislight.cli import materials as cli_materials
from vislight.cli import models as cli_models
from vislight.cli import plot as cli_plot
from vislight.cli import render as cli_render
from vislight.cli import scene as cli_scene
from vislight.cli import study as cli_study
from vislight.models import LightingModel, Registry, default_registry
from vislight.reference.presets import PRESETS
from vislight.scene.document import Scene
from vislight.scene.lights import Light


def parse(*argv):
    return build_parser().parse_args(list(argv))


def test_app_options_and_a_bad_screenshot_before_qt(tmp_path):
    args = parse("--left", "phong", "--mesh", "cube", "--difference")
    assert (args.left, args.app_mesh, args.difference, args.right) == ("phong", "cube", True, None)
    args = parse("--screenshot", str(tmp_path))
    with pytest.raises(CliError, match="--screenshot: .* is a folder, not a file"):
        cli_app.run(args)


def test_cost_lists_the_references(capsys):
    assert cli_cost.run(parse("cost", "--list-references")) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == list(PRESETS)
    with pytest.raises(CliError, match="--reference: unknown preset 'plastic'"):
        cli_cost.run(parse("cost", "--reference", "plastic"))


def test_materials_lists_a_source_as_text_and_json(capsys):
    assert cli_materials.run(parse("materials", "--source", "nielsen", "--json")) == 0
    mats = json.loads(capsys.readouterr().out)
    assert mats and {m["source"] for m in mats} == {"nielsen"}
    assert cli_materials.run(parse("materials", "--source", "nielsen")) == 0
    out = capsys.readouterr().out
    assert f"\n{len(mats)} materials; neural BRDFs of " in out
    assert out.startswith(mats[0]["name"])


@pytest.mark.gpu
def test_check_models_names_the_model_whose_glsl_does_not_compile():
    class Broken(LightingModel):
        name = "broken-cli-models-test"
        terms = ("diffuse",)
        needs = ()
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return nope; }"

        def diffuse(self, n, l, v, p):
            return np.zeros(np.shape(n)[:-1])

    reg = Registry()
    reg.register(default_registry().get("lambert"))
    reg.register(Broken)
    failures = cli_models.check_models(reg)
    assert list(failures) == ["broken-cli-models-test"] and "nope" in failures[Broken.name]


def test_plot_document_of_a_polar_curve():
    from vislight.analysis.brdf_plots import Brdf, polar

    brdf = Brdf.of(default_registry().get("lambert"))
    doc = cli_plot.plot_document("polar", brdf, polar(brdf, 30.0, step_deg=10.0), 30.0, 0.0)
    assert (doc["kind"], doc["model"], doc["theta_in_deg"], doc["phi_in_deg"]) == (
        "polar",
        "lambert",
        30.0,
        0.0,
    )
    assert doc["material"]["kd"] == [0.8, 0.8, 0.8] and doc["samples"]
    assert "polar" in cli_plot.KINDS


@pytest.mark.gpu
def test_render_writes_the_image(tmp_path, capsys):
    out = tmp_path / "r.png"
    raw = tmp_path / "r.npy"
    args = parse(
        "render", "--model", "lambert", "--size", "24", "--out", str(out), "--raw", str(raw)
    )
    assert cli_render.run_render(args) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
    img = np.load(raw)
    assert img.shape[:2] == (24, 24) and np.isfinite(img).all() and img.max() > 0


def test_scene_info_describes_each_object():
    scene = Scene.single(mesh="sphere", model="phong", lights=[Light("directional")])
    info = cli_scene.scene_info(scene, default_registry())
    (obj,) = info["objects"]
    assert obj["model"] == "phong" and obj["glsl_lines"] > 0
    assert set(obj["reasons"]) == set(obj["effects"])
    assert any(u.endswith(" u_shininess") for u in obj["uniforms"])
    assert info["shadows"] is False


def test_study_refuses_bad_options_before_any_work():
    with pytest.raises(CliError, match="--workers: -1 is negative"):
        cli_study.run(parse("study", "--materials", "chrome", "--workers", "-1"))
    with pytest.raises(CliError, match="--frames must be at least 0"):
        cli_study.run(parse("study", "--materials", "chrome", "--frames", "-2"))
