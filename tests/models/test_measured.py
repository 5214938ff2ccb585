"""The measured model: registered like the built-ins, its GLSL equals its NumPy twin (on exact
inputs and on a lit sphere), in the units of every model."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import rendered_sphere

from vislight.analysis import hardcases as hc
from vislight.models import default_registry, measured_data, merl_table, user_materials
from vislight.models.glsl import vl_horizon
from vislight.models.measured import Measured
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.shaders.compose import compose, uniform_values
from vislight.shaders.effects import shader_key
from vislight.shaders.equation import shade
from vislight.testing import KINDS

MATERIALS = ("gold-metallic-paint", "white-diffuse-bball", "chrome", "paper_red_rgb", "notebook")
RGB = tuple(f"vl_diffuse_rgb(n, l, v).{c}" for c in "rgb")


def _hemisphere(rng, k):
    x = rng.normal(size=(k, 3))
    x[:, 2] = np.abs(x[:, 2])
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def test_registered_through_the_entry_point_with_every_material():
    reg = default_registry()
    assert reg.get("measured") is Measured
    assert reg.source("measured").startswith("entry point measured = vislight.models.measured")
    p, tint, scale = Measured.all_params()
    assert p.name == "material" and p.type == "choice"
    assert (tint.name, tint.type, tint.default) == ("tint", "color", (1.0, 1.0, 1.0))
    assert (scale.name, scale.type, scale.default) == ("scale", "float", 1.0)
    assert p.choices == tuple(m.name for m in measured_data.materials())
    assert len(p.choices) == 159
    assert Measured.rgb_terms == ("diffuse",)
    assert Measured.describe()["terms"] == ["diffuse"]


def test_units_are_pi_f_cos_theta_l():
    """ka = 0, kd = 1, a directional light of Id = 1: the pixel is pi f(l, v) cos(theta_l)."""
    rng = np.random.default_rng(1)
    n = np.array([0.0, 0.0, 1.0])
    l, v = _hemisphere(rng, 300), _hemisphere(rng, 300)
    for name in MATERIALS[:3]:
        f = measured_data.brdf(measured_data.load().weights_of(name), n, l, v)
        light = Light("directional", direction=tuple(l[0]))
        px = shade(
            Measured,
            n,
            np.zeros(3),
            v[:1],
            [light],
            {"material": name},
            {"ka": 0.0, "kd": 1.0, "ks": 0.5},
            ambient=0.3,
        )
        np.testing.assert_allclose(px[0], np.pi * f[0] * l[0, 2], rtol=1e-12)
        d, s = Measured.evaluate_rgb(n, l, v, {"material": name})
        np.testing.assert_allclose(d, np.pi * f * l[:, 2:], rtol=1e-12)
        assert not s.any()
        np.testing.assert_allclose(Measured.evaluate(n, l, v, {"material": name})[0], d.mean(-1))


def test_the_material_renders_as_measured_and_tint_and_scale_scale_it():
    """kd, ks, ka x Ia and the textures do not scale a measured material (uses_material is
    empty); the model's own tint and scale do, channel by channel."""
    rng = np.random.default_rng(3)
    n = _hemisphere(rng, 50)
    v = (n + _hemisphere(rng, 50)) / 2
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    lights = [Light("directional", direction=(0.2, 0.1, 0.97)), Light("point", position=(1, 2, 3))]
    p = np.zeros((50, 3))
    plain = shade(Measured, n, p, v, lights, {}, {"ka": 0.0, "kd": 1.0, "ks": 0.0}, ambient=0.0)
    assert plain.max() > 0.05
    tex = rng.uniform(0.0, 1.0, (50, 3))
    material = {"ka": 0.8, "kd": (0.5, 0.3, 0.2), "ks": 0.9}
    other = shade(Measured, n, p, v, lights, {}, material, ambient=0.3, tex_d=tex, tex_s=tex)
    np.testing.assert_array_equal(other, plain)
    tinted = shade(Measured, n, p, v, lights, {"tint": (0.5, 1, 2), "scale": 0.5}, material, 0.3)
    np.testing.assert_allclose(tinted, plain * [0.25, 0.5, 1.0], rtol=1e-12)
    assert Measured.uses_material == ()


def test_a_remembered_brdf_is_the_one_computed_again():
    """measured_rgb remembers a neural material's f for the next call at equal directions (a
    fit's every value of scale): equal arrays hit (not only the same objects) and give the
    numbers computed afresh; another material or other directions are computed."""
    from vislight.models import measured

    rng = np.random.default_rng(4)
    n = np.array([0.0, 0.0, 1.0])
    l, v = _hemisphere(rng, 64), _hemisphere(rng, 64)
    measured._memo.clear()
    fresh = {m: measured_data.material_brdf(m, n, l, v) for m in MATERIALS[:3]}
    for m in MATERIALS[:3]:  # computed, then remembered (copies of the arrays: equal, new)
        for ll, vv in ((l, v), (l.copy(), v.copy())):
            got = measured.measured_rgb(m, n, ll, vv, (1.0, 0.5, 2.0), 0.5)
            want = fresh[m] * (np.pi * l[:, 2:]) * (0.5 * np.array([1.0, 0.5, 2.0]))
            np.testing.assert_array_equal(got, want)
    assert len(measured._memo) == 3
    swapped = measured.measured_rgb(MATERIALS[0], n, v, l)  # l and v exchanged: computed
    want = measured_data.material_brdf(MATERIALS[0], n, v, l) * (np.pi * v[:, 2:])
    np.testing.assert_array_equal(swapped, want)
    assert len(measured._memo) == 4


@pytest.fixture(scope="module")
def direction_samples():
    return hc.direction_samples()


@pytest.mark.parametrize("case", [c.name for c in hc.DIRECTION_CASES])
def test_numpy_finite_non_negative_continuous(direction_samples, case):
    """The hard direction cases (as tests/analysis/test_hardcases.py for the analytic models):
    finite, >= 0 in every channel, no jump on any sweep, float64 and float32 inputs."""
    s = direction_samples[case]
    f32 = [a.astype(np.float32).astype(np.float64) for a in (s.n, s.l, s.v)]
    for name in MATERIALS:
        values = {"material": name}
        for inputs in ((s.n, s.l, s.v), f32):
            d, sp = Measured.evaluate_rgb(*inputs, values)
            assert np.isfinite(d).all() and (d >= 0).all() and not sp.any(), (name, case)
        jd, js = hc.sweep_jumps(Measured, values, s)
        assert jd == 0.0 and js == 0.0, f"{name}: jump D {jd:.3g}, S {js:.3g} in {case}"


def test_material_is_a_value_not_a_variant():
    a, b = ({"material": m} for m in MATERIALS[:2])
    lights = [Light("directional")]
    assert shader_key(Measured, lights) == shader_key(Measured, lights)
    shader = compose(Measured, lights)
    assert shader.reads("u_nbrdf")
    ua = uniform_values(shader, Measured.resolve(a), {"ka": 0, "kd": 1, "ks": 0}, lights, 0.0)
    ub = uniform_values(shader, Measured.resolve(b), {"ka": 0, "kd": 1, "ks": 0}, lights, 0.0)
    assert (
        ua["u_nbrdf"].shape == (measured_data.PACKED_FLOATS,) and ua["u_nbrdf"].dtype == np.float32
    )
    assert not np.array_equal(ua["u_nbrdf"], ub["u_nbrdf"])
    assert "vl_diffuse_rgb(vl_n, l, vl_v)" in shader.implementation


def _sensitivity(n, l, v, p, ref, reps=2, rel=2.0**-21):
    """As :func:`vislight.analysis.hardcases.perturbation_sensitivity`, per colour channel."""
    rng = np.random.default_rng(0)
    out = np.zeros_like(ref)
    for _ in range(reps):
        pert = [a * (1.0 + rel * rng.choice([-1.0, 1.0], size=a.shape)) for a in (n, l, v)]
        out = np.maximum(out, np.abs(Measured.evaluate_rgb(*pert, p)[0] - ref))
    return out


def _bin_steps(name, n, l, v, p):
    """How much a table material's ``D`` changes where float32 rounding of the angles (1e-5
    rad) moves a pair of directions into the neighbouring bin: 0 but on a bin's boundary."""
    table = user_materials.table(measured_data.material(name).path)
    x = measured_data.hd_inputs(n, l, v)
    ang = np.stack(merl_table.angles(x))
    ang[2] = np.where(x[..., 0] < measured_data.MIRROR_BLEND, 0.0, ang[2])
    base = merl_table.lookup(table, *ang)
    step = np.zeros_like(base)
    for axis in range(3):
        for sign in (-1.0, 1.0):
            moved = ang.copy()
            moved[axis] += sign * 1e-5
            step = np.maximum(step, np.abs(merl_table.lookup(table, *moved) - base))
    cl, cv = np.sum(n * l, -1), np.sum(n * v, -1)
    return step * (np.pi * np.maximum(cl, 0) * vl_horizon(cl) * vl_horizon(cv))[..., None]


def test_glsl_equals_numpy_on_exact_inputs(user_merl):
    """The networks and a MERL table (the user's ``analytic-lobe``: the atlas texture, the
    same bins as NumPy's lookup), in one program: a table is a texture, not a variant."""
    from vislight.render.gpu_eval import GPUEvaluator

    rng = np.random.default_rng(2)
    k = 3000
    n = rng.normal(size=(k, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    l, v = rng.normal(size=(k, 3)), rng.normal(size=(k, 3))
    # mostly above the surface, some below, some mirror configurations (h = n)
    l = l + 1.5 * n
    v = v + 1.5 * n
    l /= np.linalg.norm(l, axis=1, keepdims=True)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    mirror = slice(0, 200)
    l[mirror] = 2 * np.sum(n[mirror] * v[mirror], 1, keepdims=True) * n[mirror] - v[mirror]
    n32, l32, v32 = (a.astype(np.float32) for a in (n, l, v))
    with GPUEvaluator((64, 64)) as gpu:
        for name in (*MATERIALS[:3], user_merl, *MATERIALS[3:]):
            p = {"material": name}
            got = gpu.run(Measured, n32, l32, v32, p, RGB)
            ref = Measured.evaluate_rgb(*(a.astype(np.float64) for a in (n32, l32, v32)), p)[0]
            # The hard cases' tolerance: 1e-5 + RTOL |ref| + 4 x the change of a few float32
            # ulps of the inputs (where h = n the frame across h is the rounding's choice).
            allowed = hc.allowed_difference(ref, _sensitivity(n32, l32, v32, p, ref))
            if name == user_merl:  # a table: the GPU's float32 angles may be a bin over
                allowed = allowed + _bin_steps(
                    name, *(a.astype(np.float64) for a in (n32, l32, v32)), p
                )
            assert np.all(np.abs(got - ref) <= allowed), (name, np.max(np.abs(got - ref) / allowed))
            assert ref.max() > 0.2 and (ref == 0).any()
            d, _ = gpu.evaluate(Measured, n32, l32, v32, p)  # the float term: the channels' mean
            # (a table's: the GPU's own channels, which may be a bin over)
            rgb = got if name == user_merl else ref
            np.testing.assert_allclose(d, rgb.mean(-1), rtol=4e-3, atol=1e-5)


@pytest.mark.parametrize("name", MATERIALS[:3])
def test_lit_sphere_gpu_equals_numpy(renderer, name):
    light = Light("directional", direction=(0.3, 0.4, 0.87), color=(1.0, 0.95, 0.9))
    scene = Scene.single(
        mesh="sphere",
        model="measured",
        params={"material": name},
        material={"ka": 0.0, "kd": 1.0},
        lights=[light],
        ambient=0.0,
        view="front",
        projection="ortho",
    )
    img, rows, cols, n = rendered_sphere(renderer, scene)
    keep = np.abs(n @ light.unit_direction()) >= 0.02
    rows, cols, n = rows[keep], cols[keep], n[keep]
    ref = shade(
        Measured,
        n,
        n,
        np.broadcast_to([0.0, 0.0, 1.0], n.shape),
        [light],
        {"material": name},
        {"ka": 0.0, "kd": 1.0},
        0.0,
    )
    got = img[rows, cols].astype(np.float64)
    # interpolated vertex normals are ~1e-4 off the analytic ones: relative tolerance on the
    # peak (chrome's highlight is ~50 times its body)
    tol = 0.01 * max(1.0, float(ref.max())) if name != "chrome" else 0.05 * float(ref.max())
    assert np.isfinite(got).all()
    assert np.abs(got - ref).max() <= tol, np.abs(got - ref).max()
    assert ref.max() - ref.min() > 0.1


def test_a_merl_table_on_a_lit_sphere_is_its_numpy_lookup(renderer, user_merl):
    """The user's MERL table rendered (the atlas texture) is the NumPy lookup at each pixel but
    where an interpolated normal falls in the neighbouring bin: few pixels, a bin's step."""
    light = Light("directional", direction=(0.3, 0.4, 0.87))
    scene = Scene.single(
        mesh="sphere",
        model="measured",
        params={"material": user_merl},
        lights=[light],
        ambient=0.0,
        view="front",
        projection="ortho",
    )
    img, rows, cols, n = rendered_sphere(renderer, scene)
    keep = np.abs(n @ light.unit_direction()) >= 0.02
    rows, cols, n = rows[keep], cols[keep], n[keep]
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    ref = shade(Measured, n, n, v, [light], {"material": user_merl}, {"ka": 0.0}, 0.0)
    got = img[rows, cols].astype(np.float64)
    diff = np.abs(got - ref).max(axis=-1)
    assert np.isfinite(got).all() and ref.max() > 1.0  # the lobe's highlight
    assert np.median(diff) < 1e-3 and np.mean(diff > 0.01 * ref.max()) < 0.03
    assert diff.max() < 0.2 * ref.max()
    red, _, blue = np.median(got, axis=0)
    assert red > 2 * blue  # the table's kd, not a network's colour


def test_passes_check_model_for_some_materials(vislight_check_model):
    """check_model as a plugin author runs it, on a diffuse and a mirror-like material
    (``vislight check --model measured`` runs all 159; 2.5 s each here): NumPy contract, GPU
    hard cases, rendered scenes. Not the claims: those check every one of the 159 materials
    (80 s; test_symmetrised_brdf_is_reciprocal_and_continuous_through_the_normal in
    tests/models/test_measured_data.py measures the reciprocity)."""
    settings = [(f"material={m}", {"material": m}) for m in ("white-diffuse-bball", "chrome")]
    kinds = [k for k in KINDS if k != "claims"]
    rows = vislight_check_model(Measured, settings=settings, kinds=kinds)
    assert [r.case for r in rows if r.kind == "parameter"] == [s for s, _ in settings]
    assert {r.case for r in rows if r.kind == "direction"} == {c.name for c in hc.DIRECTION_CASES}
    assert {r.kind for r in rows} == {"numpy", "direction", "parameter", "geometry", "light"}


def _planet(material=None, ambient=0.0, textures="auto", params=None, mesh="planet"):
    lights = [
        Light("directional", direction=(0.3, 0.4, 0.87), color=(1.0, 0.95, 0.9)),
        Light("point", position=(-1.5, 1.0, 2.5), intensity=0.6),
    ]
    return Scene.single(
        mesh=mesh,
        model="measured",
        params={"material": "gold-metallic-paint", **(params or {})},
        material=material,
        lights=lights,
        ambient=ambient,
        diffuse_texture=textures,
        specular_texture=textures,
        view="front",
        projection="ortho",
    )


def test_on_the_textured_planet_kd_ka_and_textures_do_nothing_and_gpu_equals_numpy(renderer):
    """The planet's textures, kd != 1, ka and the ambient light do not change a measured
    material's pixels (specialised and all-effects shaders): they equal the untextured planet's,
    the untextured sphere's at the same pixel normals, and the NumPy shading equation's at the
    renderer's own normals (the G-buffer)."""
    from vislight.reference.exact import light_in_view
    from vislight.render.gbuffer import surface_buffers

    textured = _planet({"ka": 0.8, "kd": (0.3, 0.6, 0.9), "ks": 0.5}, ambient=0.2)
    assert textured.objects[0].has_texture("diffuse")
    renderer.load(textured)
    shader = renderer.shader.shader
    img = renderer.render().linear.astype(np.float64)
    buffers = surface_buffers(renderer)
    renderer.load(textured, all_effects=True)
    uber = renderer.render().linear.astype(np.float64)
    renderer.load(_planet({"ka": 0.0, "kd": 1.0, "ks": 0.0}, textures=None))
    plain = renderer.render().linear.astype(np.float64)
    # the untextured sphere (the planet's geometry, normals and camera) shows the same pixels
    renderer.load(_planet({"ka": 0.0, "kd": 1.0, "ks": 0.0}, textures=None, mesh="sphere"))
    sphere = renderer.render().linear.astype(np.float64)
    assert np.abs(sphere - img).max() <= 1e-6, np.abs(sphere - img).max()
    cov = buffers.coverage
    assert cov.mean() > 0.2 and plain[cov].max() > 0.3
    assert np.abs(img - plain).max() <= 1e-6, np.abs(img - plain).max()
    assert np.abs(uber - plain).max() <= 1e-5, np.abs(uber - plain).max()
    ref = shade(
        Measured,
        buffers.normal[cov].astype(np.float64),
        buffers.position[cov].astype(np.float64),
        buffers.view_vectors()[cov],
        [light_in_view(light, buffers.view_matrix) for light in textured.lights],
        textured.objects[0].params,
        textured.objects[0].material,
        ambient=0.2,
        tex_d=np.random.default_rng(0).uniform(0.0, 1.0, (int(cov.sum()), 3)),
        fallback_normal=np.array([0.0, 0.0, 1.0]),
    )
    assert np.abs(img[cov] - ref).max() <= 2e-3 * max(1.0, float(ref.max()))
    # ... and nothing of the material is compiled: no texture lookup, no kd
    assert "vl_tex_diffuse" not in shader.samplers and not shader.reads("vl_kd")


def test_tint_and_scale_on_the_gpu_are_the_numpy_twins(renderer):
    renderer.load(_planet(textures=None))
    plain = renderer.render().linear.astype(np.float64)
    renderer.load(_planet(textures=None, params={"tint": (0.5, 1.0, 2.0), "scale": 0.5}))
    tinted = renderer.render().linear.astype(np.float64)
    np.testing.assert_allclose(tinted, plain * [0.25, 0.5, 1.0], rtol=1e-5, atol=1e-6)
