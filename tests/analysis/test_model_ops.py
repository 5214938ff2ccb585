"""Instruction counts of each model's composed fragment shader (vislight.analysis.ops,
vislight.render.program): deterministic, ordered as the models' work, per variant, in
``vislight models --json``, and absent (null, one line) without the tools."""

from __future__ import annotations

import json

import pytest

from vislight.analysis import ops
from vislight.render.offscreen import OffscreenRenderer
from vislight.render.program import fragment_source
from vislight.shaders import spirv

pytestmark = pytest.mark.gpu
needs_tools = pytest.mark.skipif(
    bool(spirv.missing_tools()), reason="glslang-tools / spirv-tools missing"
)
ORDERED = ["lambert", "blinn-phong", "cook-torrance", "measured"]


@pytest.fixture(scope="module")
def counts():
    return ops.all_model_ops(ORDERED)


@pytest.fixture(scope="module")
def textured():
    return ops.all_model_ops(["lambert", "blinn-phong"], textured=True)


def test_the_source_is_the_models_own_program_after_vtks_replacements():
    with OffscreenRenderer(ops.OPS_SIZE) as r:
        r.load(ops.ops_scene("cook-torrance"))
        src = fragment_source(r)
    assert src.startswith("#version")
    assert "vl_specular" in src and "//VTK::Light::Impl" not in src  # replaced, composed


@needs_tools
def test_more_work_counts_more_and_the_counts_are_deterministic(counts):
    weighted = [counts[m]["weighted"] for m in ORDERED]
    assert weighted == sorted(weighted) and len(set(weighted)) == len(weighted), counts
    for m in ORDERED:
        c = counts[m]
        assert set(c) == {*spirv.CLASSES, "weighted"}
        assert c["arithmetic"] > 0 and c["weighted"] == spirv.weighted(c)
    spirv._MEMO.clear()
    assert ops.model_ops("blinn-phong") == counts["blinn-phong"]  # the same program again


@needs_tools
def test_a_variant_without_a_texture_reads_fewer_textures(counts, textured):
    for m in ("lambert", "blinn-phong"):
        assert counts[m]["texture"] < textured[m]["texture"], (counts[m], textured[m])


@needs_tools
def test_models_json_has_each_models_ops(capsys):
    from vislight.cli import main

    assert main(["models", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    by = {d["name"]: d["ops"] for d in doc}
    assert set(by) >= set(ORDERED)
    for name, c in by.items():
        assert list(c) == ["arithmetic", "transcendental", "texture", "control", "weighted"], name
        assert all(isinstance(c[k], int) for k in spirv.CLASSES) and isinstance(
            c["weighted"], float
        )
    assert by["lambert"]["weighted"] < by["cook-torrance"]["weighted"] < by["measured"]["weighted"]


def test_without_the_tools_counts_are_null_and_one_line_says_so(monkeypatch, tmp_path, capsys):
    from vislight.cli import main

    monkeypatch.setattr(spirv.shutil, "which", lambda name: None)
    with OffscreenRenderer(ops.OPS_SIZE) as r:
        r.load(ops.ops_scene("lambert"))
        assert ops.renderer_ops(r) is None
    assert ops.all_model_ops(["lambert"]) == {"lambert": None}
    assert main(["models", "--json"]) == 0
    out = capsys.readouterr()
    assert all(d["ops"] is None for d in json.loads(out.out))
    lines = [line for line in out.err.splitlines() if "instruction counts" in line]
    assert len(lines) == 1 and "glslang-tools" in lines[0]
