"""The cost study of model specs (vislight cost --models microfacet:d=...): one row per spec,
its values held by the fit, its own shader variant timed; a bad spec is one line."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("mitsuba")

from vislight.analysis.cost import StudyConfig, run_study  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402

pytestmark = pytest.mark.gpu

SPECS = [
    "cook-torrance",
    "microfacet:d=ggx:g=smith-ggx:f=schlick",
    "microfacet:d=beckmann:g=implicit:f=none",
]


def test_each_spec_is_a_row_with_its_values_held(tmp_path):
    config = StudyConfig(
        scene=Scene.single(mesh="sphere"),
        size=(48, 48),
        preset="roughplastic-ggx-0.2",
        models=SPECS,
        frames=3,
        min_spp=8,
        max_spp=8,
        brdf_samples=1024,
        compile_times=True,
        use_cache=False,
    )
    result = run_study(config)
    doc = json.loads(json.dumps(result.to_json()))
    rows = {m["name"]: m for m in doc["models"]}
    assert list(rows) == SPECS
    ggx, beckmann = rows[SPECS[1]], rows[SPECS[2]]
    assert {k: ggx["params"][k] for k in "dgf"} == {"d": "ggx", "g": "smith-ggx", "f": "schlick"}
    assert {k: beckmann["params"][k] for k in "dgf"} == {
        "d": "beckmann", "g": "implicit", "f": "none",
    }  # fmt: skip
    assert ggx["label"] == "Microfacet (D, G, F terms) (d=ggx, g=smith-ggx, f=schlick)"
    for row in rows.values():
        assert row["ms_per_frame"] > 0 and row["compile_ms"] >= 0 and row["brdf_l2"] > 0
    # GGX / Smith-GGX / Schlick is cook-torrance's GGX: the same fit, the same error
    assert rows["cook-torrance"]["params"]["distribution"] == "ggx"
    assert ggx["brdf_l2"] == pytest.approx(rows["cook-torrance"]["brdf_l2"], rel=1e-3)
    assert ggx["params"]["alpha"] == pytest.approx(rows["cook-torrance"]["params"]["alpha"])


def test_a_bad_spec_on_the_command_line_is_one_error_line(tmp_path, monkeypatch, capsys):
    from vislight.cli import main

    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path / "cache"))
    assert main(["cost", "--models", "lambert,microfacet:d=phong", "--size", "16"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "vislight: error: --models: model spec 'microfacet:d=phong': d: 'phong' is not one "
        "of ggx, beckmann, blinn-phong"
    ]
