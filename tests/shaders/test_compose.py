"""Shader composition: exactly the code a variant needs, and it compiles."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models import default_registry
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.scene.material import resolve_material
from vislight.shaders.compose import BLOCK_BASE, compose, parse_compile_log, uniform_values

DIRECTIONAL = Light("directional")
POINT = Light("point", position=(1, 2, 3))
SPOT = Light("spot", position=(1, 2, 3), direction=(1, 2, 3), cutoff=20)
ATTENUATED = Light("point", position=(1, 2, 3), attenuation=(1, 0.2, 0.0))


def names(shader):
    return {n for n, _ in shader.uniforms}


def test_diffuse_only_model_has_no_specular_code():
    sh = compose(
        default_registry().get("oren-nayar"),
        [DIRECTIONAL],
        diffuse_texture=True,
        specular_texture=True,
    )
    assert sh.terms == ("diffuse",)
    assert "vl_specular" not in sh.implementation and "vl_sum_s" not in sh.implementation
    assert "vl_ks" not in names(sh) and "vl_light0_specular" not in names(sh)
    assert sh.samplers == ("vl_tex_diffuse",)  # a specular map is not sampled by a diffuse model
    assert {
        "u_sigma",
        "vl_kd",
        "vl_ka",
        "vl_ambient",
        "vl_light0_diffuse",
        "vl_light0_dir",
    } <= names(sh)


def test_specular_model_reuses_lambert_snippet():
    lambert = default_registry().get("lambert")
    sh = compose(default_registry().get("phong"), [DIRECTIONAL])
    assert [b.owner for b in sh.blocks] == [
        "vislight prelude",
        "lambert",
        "phong",
        "vislight",
        "vislight",
    ]
    assert lambert.glsl in sh.declarations
    assert sh.declarations.count("float vl_diffuse(") == 1
    assert not sh.samplers and "texture(" not in sh.implementation


def test_light_code_is_specialised_per_kind():
    model = default_registry().get("blinn-phong")
    sh = compose(model, [DIRECTIONAL, POINT, SPOT, ATTENUATED])
    u = names(sh)
    assert "vl_light0_dir" in u and "vl_light0_pos" not in u
    assert "vl_light1_pos" in u and "vl_light1_dir" not in u and "vl_light1_cos_cutoff" not in u
    assert {"vl_light2_pos", "vl_light2_dir", "vl_light2_cos_cutoff", "vl_light2_exponent"} <= u
    assert "vl_light3_atten" in u and not any(n.endswith("_atten") for n in u - {"vl_light3_atten"})
    assert sh.implementation.count("vl_diffuse(vl_n, l, vl_v)") == 4
    # Values never change the variant; structure does.
    assert (
        compose(model, [DIRECTIONAL.with_(intensity=3.0, direction=(1, 0, 0))]).key
        == compose(model, [DIRECTIONAL]).key
    )
    assert compose(model, [POINT]).key != compose(model, [DIRECTIONAL]).key


def test_uniforms_come_from_the_schema():
    ward = default_registry().get("ward")
    sh = compose(ward, [DIRECTIONAL])
    types = dict(sh.uniforms)
    assert types["u_alpha"] == "float" and types["u_form"] == "int"
    vals = uniform_values(
        sh, ward.resolve({"form": "normalized"}), resolve_material(), [DIRECTIONAL], 0.1
    )
    assert vals["u_form"] == 1 and vals["vl_ambient"] == (0.1, 0.1, 0.1)
    assert set(vals) | {"vl_ortho", "vl_light0_dir"} == names(sh)
    assert "uniform float u_alpha;" in sh.source()
    assert "#define FORM_NORMALIZED 1" in sh.declarations


def test_compile_log_maps_to_snippet_lines():
    sh = compose(default_registry().get("phong"), [DIRECTIONAL])
    log = (
        f"0:{3 * BLOCK_BASE + 2}(7): error: `foo' undeclared\n0:{2 * BLOCK_BASE + 1}(1): error: bad"
    )
    assert parse_compile_log(log, sh) == [
        "phong line 2, column 7: `foo' undeclared",
        "lambert line 1, column 1: bad",
    ]
    assert sh.map_line(145) == ("VTK shader", 145)


@pytest.mark.parametrize(
    "name", ["lambert", "wrap", "oren-nayar", "minnaert", "phong", "blinn-phong", "ward"]
)
def test_every_variant_compiles_and_lights_add_up(renderer, name):
    """Each model with each light kind, and with three lights at once, compiles; lights add
    linearly."""
    images = []
    lights = [
        Light("directional", direction=(0.2, 0.3, 1.0)),
        Light("point", position=(-2, 1, 3)),
        Light("spot", position=(0, 3, 3), cutoff=40, exponent=2, attenuation=(1, 0.1, 0.01)),
    ]
    for ls in ([lights[0]], [lights[1]], [lights[2]], lights):
        renderer.load(
            Scene.single(
                mesh="sphere",
                model=name,
                lights=ls,
                ambient=0.0,
                view="front",
                projection="ortho",
            )
        )
        images.append(renderer.render().linear)
    total = images[0] + images[1] + images[2]
    assert np.abs(images[3] - total).max() < 1e-4
    assert all(img.max() > 0.05 for img in images)
