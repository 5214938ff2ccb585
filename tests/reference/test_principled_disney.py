"""Mitsuba's 'principled' presets and their vislight counterpart, the disney model
(vislight.reference.presets.Preset.counterpart): the same BRDF (exactly for a metal; within
Mitsuba's exact dielectric Fresnel otherwise) and the same picture, rendered small."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mitsuba")

from vislight.analysis.fit import BRDFTable, model_brdf_cos, object_mask, rel_rmse  # noqa: E402
from vislight.models import default_registry  # noqa: E402
from vislight.reference import PRESETS, render_reference, spec_from_scene  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402
from vislight.scene.lights import Light  # noqa: E402

pytestmark = pytest.mark.gpu

KD = (0.8, 0.5, 0.3)
SIZE = (96, 96)  # the metal's highlight spans pixels (48 px: 6.7 % from pixel averaging alone)


def _scene(preset):
    name, values = PRESETS[preset].counterpart(KD)
    return Scene.single(
        mesh="sphere",
        model=name,
        params=values,
        ambient=0.0,
        material={"kd": KD},
        lights=[Light("point", intensity=1.3)],
    )


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    cache = tmp_path_factory.mktemp("principled-cache")
    out = {}
    for preset in ("principled", "principled-metal"):
        spec = spec_from_scene(_scene(preset), SIZE, preset, min_spp=16, max_spp=16,
                               brdf_samples=1024)  # fmt: skip
        out[preset] = render_reference(spec, cache=cache)
    return out


def test_only_the_principled_presets_have_a_counterpart():
    have = {name for name, p in PRESETS.items() if p.counterpart(KD) is not None}
    assert have == {"principled", "principled-metal"}
    assert PRESETS["principled"].counterpart(KD) == (
        "disney",
        {"roughness": 0.4, "metallic": 0.0, "specular": 0.5, "base_color": KD},
    )


@pytest.mark.parametrize("preset, tolerance", [("principled-metal", 1e-5), ("principled", 0.08)])
def test_the_same_brdf_as_mitsuba(references, preset, tolerance):
    """Mitsuba's bsdf.eval against disney's D + S at 1024 direction pairs: a metal to float
    precision; a dielectric within Mitsuba's exact Fresnel (Burley: Schlick's)."""
    table = BRDFTable.from_reference(references[preset].brdf)
    name, values = PRESETS[preset].counterpart(KD)
    disney = default_registry().get(name)
    scale = np.sqrt(np.mean(table.value**2))
    err = np.sqrt(np.mean((model_brdf_cos(disney, values, 1, 1, table) - table.value) ** 2))
    assert err / scale < tolerance
    # not vacuous: another roughness is far off
    other = dict(values, roughness=values["roughness"] + 0.2)
    off = np.sqrt(np.mean((model_brdf_cos(disney, other, 1, 1, table) - table.value) ** 2))
    assert off / scale > 3 * tolerance and off / scale > 0.05
    ratio = np.median(model_brdf_cos(disney, values, 1, 1, table) / table.value, axis=0)
    assert np.allclose(ratio, 1.0, atol=2e-3)


@pytest.mark.parametrize("preset", ["principled-metal", "principled"])
def test_the_same_picture_as_mitsuba(references, preset):
    """A small render of disney with the counterpart's values against Mitsuba's image."""
    from vislight.render.offscreen import OffscreenRenderer

    with OffscreenRenderer(SIZE) as r:
        r.load(_scene(preset))
        ours = r.render()
    ref = references[preset]
    mask = object_mask(ours.coverage, ref.coverage)
    assert mask.sum() > 0.25 * SIZE[0] * SIZE[1]
    err = rel_rmse(ours.linear, ref.image, mask)
    assert err < 0.03, err
    assert rel_rmse(ours.linear * 0.8, ref.image, mask) > 0.1  # the tolerance is tight enough
