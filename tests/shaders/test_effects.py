"""Effect sets: each effect is compiled in exactly when a scene calls for it, and the
specialised shader renders what the all-effects uber-shader renders."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models import default_registry
from vislight.models.base import LightingModel
from vislight.models.schema import FloatParam, SchemaError
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.scene.material import resolve_material
from vislight.shaders.compose import compose, compose_effects, uniform_values
from vislight.shaders.effects import UBER_LIGHTS, derive
from vislight.shaders.equation import shade

REG = default_registry()
DIRECTIONAL = Light("directional", direction=(0.3, 0.4, 1.0))
POINT = Light("point", position=(-2.0, 1.5, 3.0))
SPOT = Light("spot", position=(0.5, 2.5, 3.0), cutoff=25, exponent=3)
ATTENUATED = Light("point", position=(2.0, 1.0, 2.5), attenuation=(1.0, 0.15, 0.02))


def uniforms(sh):
    return {n for n, _ in sh.uniforms}


def owners(sh):
    return [b.owner for b in sh.blocks]


def test_lambert_under_one_directional_light_is_minimal():
    fx = derive(REG.get("lambert"), [DIRECTIONAL])
    assert fx.names == ("diffuse", "light0:directional")
    sh = compose_effects(fx)
    assert owners(sh) == ["vislight prelude", "lambert", "vislight", "vislight"]
    # No view vector (Lambert declares it needs none), no specular, no textures, no position math.
    assert uniforms(sh) == {"vl_ka", "vl_ambient", "vl_kd", "vl_light0_diffuse", "vl_light0_dir"}
    assert sh.samplers == ()
    assert "const vec3 vl_v = vec3(0.0, 0.0, 1.0);" in sh.implementation
    assert "vl_light0_pos" not in sh.implementation and "vl_specular" not in sh.implementation


def test_specular_term_only_when_ks_positive():
    phong = REG.get("phong")
    off = derive(phong, [POINT], {"ks": 0.0}, specular_texture=True)
    on = derive(phong, [POINT], {"ks": (0.0, 0.2, 0.0)}, specular_texture=True)
    assert "specular" not in off and "specular-map" not in off and "view-vector" not in off
    assert {"specular", "specular-map", "view-vector"} <= set(on.names)
    assert "ks" in on.reason("specular") and "phong" in on.reason("view-vector")
    sh_off, sh_on = compose_effects(off), compose_effects(on)
    # Without the term, Phong's snippet and its parameter are not in the program at all.
    assert owners(sh_off) == ["vislight prelude", "lambert", "vislight", "vislight"]
    assert owners(sh_on) == ["vislight prelude", "lambert", "phong", "vislight", "vislight"]
    assert uniforms(sh_on) - uniforms(sh_off) == {
        "u_shininess",
        "vl_ks",
        "vl_light0_specular",
        "vl_ortho",
    }
    assert sh_off.samplers == () and sh_on.samplers == ("vl_tex_specular",)
    assert sh_off.key != sh_on.key and sh_off.glsl_lines < sh_on.glsl_lines
    vals = uniform_values(sh_off, phong.resolve(), resolve_material({"ks": 0.0}), [POINT], 0.1)
    assert set(vals) <= uniforms(sh_off) and "u_shininess" not in vals


def test_textures_and_light_kinds():
    bp = REG.get("blinn-phong")
    fx = derive(bp, [DIRECTIONAL, POINT, SPOT, ATTENUATED], diffuse_texture=True)
    assert fx.names == (
        "diffuse",
        "specular",
        "diffuse-texture",
        "view-vector",
        "half-vector",
        "light0:directional",
        "light1:point",
        "light2:spot",
        "light3:point",
        "light3:attenuation",
    )
    sh = compose_effects(fx)
    u = uniforms(sh)
    assert sh.samplers == ("vl_tex_diffuse",)
    assert "vl_light0_dir" in u and "vl_light0_pos" not in u
    assert "vl_light1_pos" in u and "vl_light1_cos_cutoff" not in u and "vl_light1_atten" not in u
    assert {"vl_light2_dir", "vl_light2_cos_cutoff", "vl_light2_exponent"} <= u
    assert [n for n in u if n.endswith("_atten")] == ["vl_light3_atten"]
    assert sh.implementation.count("vl_diffuse(vl_n, l, vl_v)") == 4  # code for exactly 4 lights
    assert fx.key() == sh.key and sh.key.effects == fx.compiled
    # Values never change the variant; kinds and attenuation do.
    moved = derive(
        bp,
        [DIRECTIONAL.with_(intensity=2.0), POINT.with_(position=(0, 0, 9)), SPOT, ATTENUATED],
        {"ks": 0.9},
        diffuse_texture=True,
    )
    assert moved.key() == fx.key()
    assert (
        derive(bp, [DIRECTIONAL, POINT, SPOT, POINT]).key()
        != derive(bp, [DIRECTIONAL, POINT, SPOT, ATTENUATED]).key()
    )


def test_plugin_needs_and_shadows_reported():
    class Tilted(LightingModel):
        name = "tilted-test"
        terms = ("diffuse",)
        needs = ("half-vector",)
        params = (FloatParam("t", 0.5, 0.0, 1.0),)
        glsl = (
            "float vl_diffuse(vec3 n, vec3 l, vec3 v) "
            "{ return max(dot(n, normalize(l + v)), 0.0) * u_t; }\n"
        )

        def diffuse(self, n, l, v, p):
            h = l + v
            return np.maximum((n * h).sum(-1) / np.linalg.norm(h, axis=-1), 0.0) * p["t"]

    fx = derive(Tilted, [POINT], shadow_lights=[0], receivers=True)
    assert {"view-vector", "half-vector"} <= set(fx.names)
    # A point light's shadows are compiled too (a spot map aimed at the objects); with nothing to
    # shade (one object) they are not called for: the same program as without.
    assert {"shadows", "light0:shadow"} <= set(fx.compiled) and compose_effects(fx).vtk_shadows
    alone = derive(Tilted, [POINT], shadow_lights=[0], receivers=False)
    assert "shadows" not in alone and alone.key() == derive(Tilted, [POINT]).key()
    assert "vl_ortho" in uniforms(compose_effects(fx))
    # A spot light's and a directional light's shadows are compiled: VTK's factor k follows the
    # headlight.
    fx = derive(Tilted, [POINT, SPOT, DIRECTIONAL], shadow_lights=[1, 2], receivers=True)
    assert {"shadows", "light1:shadow", "light2:shadow"} <= set(fx.compiled)
    assert (fx.shadow_factor(0), fx.shadow_factor(1), fx.shadow_factor(2)) == (None, 1, 2)
    sh, plain = compose_effects(fx), compose_effects(derive(Tilted, [POINT, SPOT, DIRECTIONAL]))
    assert sh.vtk_shadows and not plain.vtk_shadows and sh.key != plain.key
    assert uniforms(sh) - uniforms(plain) == {
        "vl_shadow_aspect"
    }  # VTK's maps; ours: the viewport's aspect
    # VTK's factor<k> is replaced by a lookup in map k - 1 that corrects its aspect-ratio error.
    assert sh.implementation.count("#ifdef VL_SHADOWS") == 2
    assert "shadowMap0" in sh.implementation and "shadowMap1" in sh.implementation
    assert "shadowMap" not in plain.implementation and "shadowMap2" not in sh.implementation
    uber = compose_effects(fx, all_effects=True)
    assert uber.vtk_shadows and uber.key.effects == ("shadows", "light1:shadow", "light2:shadow")

    class Silent(Tilted):
        name = "silent-test"
        needs = None

    assert "assumed" in derive(Silent, [POINT]).reason("view-vector")

    with pytest.raises(SchemaError, match="needs"):

        class Bad(Tilted):
            name = "bad-needs-test"
            needs = ("tangent-space-of-doom",)


def test_uber_shader_holds_every_effect():
    sh = compose(REG.get("lambert"), [DIRECTIONAL], all_effects=True)
    u = uniforms(sh)
    assert sh.key.all_effects and sh.key.slots == UBER_LIGHTS
    assert {"vl_fx_texd", "vl_fx_view", "vl_ortho"} <= u and sh.samplers == ("vl_tex_diffuse",)
    for i in range(UBER_LIGHTS):
        assert {
            f"vl_light{i}_{x}"
            for x in ("on", "kind", "fx_atten", "pos", "dir", "atten", "cos_cutoff")
        } <= u
    # Same program for every scene of a model: only the switch values differ.
    other = compose(REG.get("lambert"), [SPOT, ATTENUATED], True, True, {"ks": 0}, all_effects=True)
    assert other.key == sh.key
    vals = uniform_values(
        other, REG.get("lambert").resolve(), resolve_material(), [SPOT, ATTENUATED], 0.1
    )
    assert (vals["vl_fx_texd"], vals["vl_fx_view"]) == (1, 0)
    assert [vals[f"vl_light{i}_on"] for i in range(4)] == [1, 1, 0, 0]
    assert (vals["vl_light0_kind"], vals["vl_light1_kind"]) == (2, 1)
    assert (vals["vl_light0_fx_atten"], vals["vl_light1_fx_atten"]) == (0, 1)
    spec = compose(REG.get("ward"), [POINT], all_effects=True)
    assert {"vl_fx_specular", "vl_fx_texs", "vl_ks"} <= uniforms(spec) and len(spec.samplers) == 2


# ----------------------------------------------------------------------
# On the GPU (llvmpipe here): 64x64 float read-back
@pytest.fixture(scope="module")
def small():
    from vislight.render.offscreen import OffscreenRenderer

    r = OffscreenRenderer((64, 64))
    yield r
    r.close()


SCENES = {
    "planet-point-textured": Scene.single(mesh="planet", model="phong", lights=[POINT]),
    "torus-three-lights": Scene.single(
        mesh="torus",
        model="blinn-phong",
        lights=[DIRECTIONAL, SPOT, ATTENUATED],
        diffuse_texture=None,
        specular_texture=None,
        view="iso",
    ),
    "rock-ks0": Scene.single(
        mesh="rock",
        model="ward",
        material={"ks": 0.0},
        lights=[SPOT],
        projection="ortho",
    ),
    "sphere-lambert": Scene.single(
        mesh="sphere",
        model="lambert",
        lights=[POINT.with_(attenuation=(1, 0.3, 0))],
    ),
    "cube-oren-nayar": Scene.single(
        mesh="cube",
        model="oren-nayar",
        params={"sigma": 0.5},
        lights=[DIRECTIONAL, POINT],
        view="iso",
    ),
}


@pytest.mark.parametrize("name", sorted(SCENES))
def test_specialised_render_equals_all_effects_render(small, name):
    scene = SCENES[name]
    small.load(scene)
    fx = small.shader.effects
    assert not small.shader.shader.key.all_effects
    spec = small.render().linear
    small.load(scene, all_effects=True)
    assert small.shader.shader.key.all_effects and small.shader.effects.compiled == fx.compiled
    uber = small.render().linear
    small.load(scene)  # leave the module's renderer specialised
    assert spec.max() > 0.05 and (spec > 0).mean() > 0.1
    assert np.abs(spec - uber).max() <= 2e-6 * max(1.0, float(spec.max()))


def test_uber_switches_are_live_and_needs_are_right(small):
    """Forcing a switch changes the uber image where it should, and only there."""
    scene = Scene.single(mesh="sphere", model="phong", material={"ks": 0.6}, lights=[POINT])
    small.load(scene, all_effects=True)
    both = small.render().linear
    u = small.shader.actor.GetShaderProperty().GetFragmentCustomUniforms()
    u.SetUniformi("vl_fx_specular", 0)
    no_spec = small.render().linear
    no_ks = scene.copy()
    no_ks.objects[0].material = {"ks": 0.0}
    small.load(no_ks)
    diffuse_only = small.render().linear
    assert np.abs(both - no_spec).max() > 0.05  # the highlight is gone
    assert np.abs(no_spec - diffuse_only).max() <= 2e-6
    # Lambert declares it needs no view vector: computing it changes nothing.
    small.load(Scene.single(mesh="sphere", model="lambert", lights=[POINT]), all_effects=True)
    off = small.render().linear
    small.shader.actor.GetShaderProperty().GetFragmentCustomUniforms().SetUniformi("vl_fx_view", 1)
    assert np.array_equal(small.render().linear, off)
    small.load(Scene.single(mesh="sphere", model="lambert", lights=[POINT]))


def test_ks_from_zero_recompiles_once(small):
    small.load(Scene.single(mesh="sphere", model="phong", material={"ks": 0.0}, lights=[POINT]))
    sh = small.shader
    n = sh.compile_count
    sh.set_material(ks=(0.5, 0.5, 0.5))
    assert sh.compile_count == n + 1 and "specular" in sh.effects
    sh.set_material(ks=(0.9, 0.1, 0.1))
    assert sh.compile_count == n + 1  # a value change: uniforms only
    assert small.render().linear.max() > 0.1


class _KdOnly(LightingModel):
    """A Blinn-style test model scaled by kd and ks but by no texture and no ambient term."""

    name = "kd-only-test"
    terms = ("diffuse", "specular")
    needs = ("half-vector",)
    uses_material = ("ks", "kd")
    glsl = (
        "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0); }\n"
        "float vl_specular(vec3 n, vec3 l, vec3 v) "
        "{ return max(dot(n, l), 0.0) * pow(max(dot(n, normalize(l + v)), 0.0), 8.0); }\n"
    )

    def diffuse(self, n, l, v, p):
        return np.maximum((n * l).sum(-1), 0.0)

    def specular(self, n, l, v, p):
        h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
        return np.maximum((n * l).sum(-1), 0.0) * np.maximum((n * h).sum(-1), 0.0) ** 8


def test_a_model_uses_only_the_material_it_declares():
    """uses_material: the factors left out are not compiled (no uniform, no texture lookup, no
    ambient term; a texture it ignores is listed, not compiled) and are 1 in NumPy."""
    assert _KdOnly.uses_material == ("kd", "ks")  # in the equation's order
    mat = {"ka": 0.5, "kd": 0.7, "ks": 0.4}
    fx = derive(_KdOnly, [POINT], mat, diffuse_texture=True, specular_texture=True)
    assert "diffuse-texture" in fx.names and "diffuse-texture" not in fx.compiled
    assert "not scaled by it" in fx.reason("diffuse-texture")
    assert "specular-map" not in fx.compiled
    for all_effects in (False, True):
        sh = compose_effects(fx, all_effects)
        assert not sh.samplers, all_effects
        assert {"vl_ka", "vl_ambient", "vl_fx_texd", "vl_fx_texs"}.isdisjoint(uniforms(sh))
        assert {"vl_kd", "vl_ks"} <= uniforms(sh)
        assert "vl_texd" not in sh.implementation and "vl_texs" not in sh.implementation
        values = uniform_values(sh, {}, resolve_material(mat), [POINT], 0.3)
        assert "vl_ka" not in values and "vl_ambient" not in values
    colour = [x for x in compose_effects(fx).implementation.splitlines() if "vl_color =" in x]
    assert colour == ["  vec3 vl_color = vl_kd * vl_sum_d + vl_ks * vl_sum_s;"]
    # every analytic model uses the whole material: its colour line is the thesis's
    full = compose(REG.get("phong"), [POINT], diffuse_texture=True, specular_texture=True)
    assert "vec3 vl_color = vl_texd * (vl_ka * vl_ambient + vl_kd * vl_sum_d) + vl_texs * " in (
        full.implementation
    )
    # NumPy: the textures and ka x Ia leave the colour as it is; kd and ks scale it
    rng = np.random.default_rng(5)
    n = rng.normal(size=(40, 3)) + (0, 0, 2)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    p = np.zeros((40, 3))
    base = shade(_KdOnly, n, p, v, [POINT], {}, {"ka": 0.0, "kd": 1.0, "ks": 0.0}, 0.0)
    tex = rng.uniform(0.1, 1.0, (40, 3))
    got = shade(_KdOnly, n, p, v, [POINT], {}, mat, 0.3, tex_d=tex, tex_s=tex)
    spec = shade(_KdOnly, n, p, v, [POINT], {}, {"ka": 0.0, "kd": 0.0, "ks": 1.0}, 0.0)
    np.testing.assert_allclose(got, 0.7 * base + 0.4 * spec, rtol=1e-12)
    assert spec.max() > 0.1


def test_uses_material_is_checked():
    for bad in ("kd", ("kd", "albedo")):
        with pytest.raises(SchemaError, match="uses_material"):

            class Bad(_KdOnly):
                name = "bad-material-test"
                uses_material = bad


def test_a_model_not_scaled_by_ks_keeps_its_specular_term_at_ks_0():
    class NoKs(_KdOnly):
        name = "no-ks-test"
        uses_material = ("kd",)

    fx = derive(NoKs, [POINT], {"ks": 0.0})
    assert "specular" in fx.compiled and "ks does not scale it" in fx.reason("specular")
    sh = compose_effects(fx)
    assert "vl_ks" not in uniforms(sh)
    assert "vl_color = vl_kd * vl_sum_d + vl_sum_s;" in sh.implementation
