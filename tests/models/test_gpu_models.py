"""The GPU image equals the NumPy reference, for every built-in model.

Unit sphere, orthographic front view, float framebuffer read back; every
pixel away from the silhouette is compared with the reference evaluated at
the analytic sphere normal.

The GPU shades interpolated vertex normals, which differ from the analytic
ones by ~1e-4. Two narrow bands amplify that difference and are left out:
the silhouette (``n.v`` -> 0) and the terminator (``|n.l| < 0.02``), where
several formulas jump (the ``n.l > 0`` cut-off of the specular models) or have
an unbounded slope (Minnaert's ``(n.l)^k``, k < 1). The hard-case suite tests
those regions with exact inputs.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import rendered_sphere, sphere_uv_tangent

from vislight.models import default_registry
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.shaders.equation import shade

TOL = 0.01
TERMINATOR_BAND = 0.02

# Defaults plus at least two other settings per model (parameters, material, light).
CASES = {
    "lambert": [
        {},
        {"material": {"kd": (0.9, 0.3, 0.1)}, "ambient": 0.25},
        {"light": (-0.7, 0.2, 0.3), "intensity": 1.7},
    ],
    "wrap": [{}, {"params": {"wrap": 0.0}}, {"params": {"wrap": 1.0}, "light": (-0.8, 0.1, 0.2)}],
    "oren-nayar": [
        {},
        {"params": {"sigma": 0.0}},
        {"params": {"sigma": 0.4}, "light": (-0.5, 0.3, 0.6)},
    ],
    "minnaert": [
        {},
        {"params": {"k": 0.5}},
        {"params": {"k": 1.6}},
        {"params": {"k": 0.5, "form": "thesis"}},
    ],
    "phong": [
        {},
        {"params": {"shininess": 5.0}},
        {"params": {"shininess": 200.0}, "material": {"ks": 1.0}},
    ],
    "blinn-phong": [{}, {"params": {"shininess": 1.0}}, {"params": {"shininess": 500.0}}],
    "ward": [{}, {"params": {"alpha": 0.5}}, {"params": {"alpha": 0.3, "form": "normalized"}}],
    "cook-torrance": [
        {},
        {"params": {"alpha": 0.1, "f0": 0.9}, "material": {"ks": 0.2}},
        {"params": {"distribution": "beckmann", "alpha": 0.15}, "light": (-0.4, 0.3, 0.8)},
        {"params": {"distribution": "beckmann", "alpha": 0.6, "f0": 0.5}},
    ],
    "blinn-phong-normalized": [
        {},
        {"params": {"shininess": 1.0}},
        {"params": {"shininess": 300.0}, "material": {"ks": 0.1}},
    ],
    "microfacet": [
        {},
        {"params": {"d": "beckmann", "g": "smith-beckmann", "f": "dielectric", "alpha": 0.15}},
        {
            "params": {"d": "blinn-phong", "g": "kelemen", "f": "none", "alpha": 0.5},
            "light": (-0.4, 0.3, 0.8),
        },
        {"params": {"g": "cook-torrance", "alpha": 0.2, "f0": 0.9}, "material": {"ks": 0.2}},
    ],
    "ggx-anisotropic": [
        {},
        {"params": {"alpha_x": 0.3, "alpha_y": 0.3}},
        {"params": {"alpha_x": 0.05, "alpha_y": 0.6, "f0": 0.8}, "light": (-0.4, 0.3, 0.8)},
    ],
    "ward-anisotropic": [{}, {"params": {"alpha_x": 0.4, "alpha_y": 0.08}}],
    "disney": [
        {},
        {
            "params": {
                "base_color": (0.7, 0.3, 0.2),
                "metallic": 0.3,
                "subsurface": 0.4,
                "specular_tint": 0.5,
                "roughness": 0.45,
                "anisotropic": 0.7,
                "sheen": 0.8,
                "clearcoat": 0.9,
                "clearcoat_gloss": 0.6,
            },
        },  # fmt: skip
        {
            "params": {"metallic": 1.0, "roughness": 0.5, "anisotropic": 0.8},
            "light": (-0.4, 0.3, 0.8),
        },
    ],
    "ward-duer": [
        {},
        {"params": {"alpha": 0.4}},
        {"params": {"alpha": 0.6}, "light": (-0.4, 0.3, 0.8)},
    ],
    "lafortune": [
        {},
        {"params": {"cxy": -0.6, "cz": 1.0, "n": 5.0}},
        {"params": {"cxy": 0.7, "cz": 0.9, "n": 3.0}, "light": (-0.5, 0.2, 0.7)},
    ],
    "ashikhmin-shirley": [
        {},
        {"params": {"nu": 10.0, "nv": 1000.0, "rs": 0.5}},
        {"params": {"nu": 2000.0, "nv": 20.0}, "light": (-0.4, 0.3, 0.8)},
    ],
    "he": [
        {},
        {"params": {"sigma": 0.4, "tau": 2.0, "eta": 3.0}, "material": {"ks": 0.3}},
        {"params": {"sigma": 0.02, "tau": 20.0}, "light": (-0.4, 0.3, 0.8)},
    ],
    "measured": [
        {},
        {"params": {"material": "white-diffuse-bball"}, "material": {"kd": 1.0}},
        {"params": {"material": "paper_red_rgb"}, "light": (-0.4, 0.3, 0.8)},
    ],
}


def test_every_builtin_model_has_cases():
    builtins = [m.name for m in default_registry() if m.__module__.startswith("vislight.")]
    assert sorted(builtins) == sorted(CASES)


def _case_id(val):
    return ",".join(f"{k}={v}" for k, v in val.items()) or "defaults"


@pytest.mark.parametrize(
    "model_name,case",
    [(m, c) for m, cases in CASES.items() for c in cases],
    ids=[f"{m}-{_case_id(c)}" for m, cases in CASES.items() for c in cases],
)
def test_gpu_matches_numpy(renderer, model_name, case):
    model = default_registry().get(model_name)
    light = Light(
        "directional",
        direction=case.get("light", (0.3, 0.4, 0.87)),
        intensity=case.get("intensity", 1.0),
        color=(1.0, 0.95, 0.9),
    )
    scene = Scene.single(
        mesh="sphere",
        model=model_name,
        params=case.get("params", {}),
        material=case.get("material", {}),
        lights=[light],
        ambient=case.get("ambient", 0.1),
        view="front",
        projection="ortho",
    )
    img, rows, cols, n = rendered_sphere(renderer, scene)
    keep = np.abs(n @ light.unit_direction()) >= TERMINATOR_BAND
    assert keep.mean() > 0.9
    rows, cols, n = rows[keep], cols[keep], n[keep]
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    # the sphere's tangents follow dP/du (render.meshes.uv_tangents); away from its poles
    keep = np.abs(n[:, 1]) < 0.95
    rows, cols, n, v = rows[keep], cols[keep], n[keep], v[keep]
    ref = shade(
        model, n, n, v, [light], scene.subject.params, scene.subject.material, scene.ambient,
        tangent_axis=sphere_uv_tangent(n),
    )  # fmt: skip
    got = img[rows, cols].astype(np.float64)
    err = np.abs(got - ref)
    assert np.isfinite(got).all()
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= TOL, (
        f"{model_name} {case}: max |GPU - NumPy| = {err.max():.4g} at pixel "
        f"{rows[worst[0]]},{cols[worst[0]]} (GPU {got[worst[0]]}, NumPy {ref[worst[0]]})"
    )
    # The comparison must not be vacuous: the lit region is large and varied.
    assert len(rows) > 0.6 * img.shape[0] ** 2 * 0.6
    assert ref.max() - ref.min() > 0.1


def test_background_is_zero_and_values_unclamped(renderer):
    """--raw semantics: background exactly 0, highlights above 1 kept."""
    scene = Scene.single(
        mesh="sphere",
        model="phong",
        params={"shininess": 10.0},
        material={"ks": 2.0},
        lights=[Light("directional", direction=(0, 0, 1))],
        view="front",
        projection="ortho",
    )
    renderer.load(scene)
    res = renderer.render()
    assert res.linear[0, 0].tolist() == [0.0, 0.0, 0.0]
    assert not res.coverage[0, 0]
    assert res.linear.max() > 1.5
    h = res.linear.shape[0]
    assert res.coverage[h // 2, h // 2]


@pytest.mark.parametrize("kind", ["point", "spot"])
def test_positional_lights_match_numpy(renderer, kind):
    """Point and spot lights (with attenuation) against the NumPy reference."""
    model = default_registry().get("blinn-phong")
    light = Light(
        kind,
        position=(0.8, 1.2, 2.5),
        direction=(0.3, 0.45, 1.0),
        cutoff=25.0,
        exponent=4.0,
        attenuation=(0.5, 0.1, 0.05),
        intensity=2.0,
    )
    scene = Scene.single(
        mesh="sphere",
        model="blinn-phong",
        params={"shininess": 16.0},
        lights=[light],
        view="front",
        projection="ortho",
    )
    img, rows, cols, n = rendered_sphere(renderer, scene)
    ref = shade(
        model, n, n, np.broadcast_to([0.0, 0.0, 1.0], n.shape), [light], scene.subject.params
    )
    got = img[rows, cols]
    if kind == "spot":
        # Pixels straddling the hard cone edge may fall either way; exclude them.
        cs = np.sum(
            (light.position - n)
            / np.linalg.norm(light.position - n, axis=1, keepdims=True)
            * light.unit_direction(),
            axis=1,
        )
        keep = np.abs(cs - np.cos(np.radians(light.cutoff))) > 2e-3
        got, ref = got[keep], ref[keep]
        assert (ref.max(axis=1) < 0.11).sum() > 100  # part of the sphere lies outside the cone
    assert np.abs(got - ref).max() <= TOL


def test_diffuse_texture_and_specular_map(renderer, tmp_path):
    """tex_d multiplies ambient and diffuse, tex_s the specular term (thesis structure)."""
    from vislight.render.imageio import write_png

    td = np.array([128, 64, 255], dtype=np.uint8)
    ts = np.array([51, 51, 51], dtype=np.uint8)
    write_png(tmp_path / "d.png", np.tile(td, (4, 4, 1)))
    write_png(tmp_path / "s.png", np.tile(ts, (4, 4, 1)))
    model = default_registry().get("phong")
    light = Light("directional", direction=(0.2, 0.3, 0.93))
    scene = Scene.single(
        mesh="sphere",
        model="phong",
        lights=[light],
        view="front",
        projection="ortho",
        diffuse_texture=tmp_path / "d.png",
        specular_texture=tmp_path / "s.png",
    )
    img, rows, cols, n = rendered_sphere(renderer, scene)
    ref = shade(
        model,
        n,
        n,
        np.broadcast_to([0.0, 0.0, 1.0], n.shape),
        [light],
        tex_d=td / 255.0,
        tex_s=ts / 255.0,
    )
    assert np.abs(img[rows, cols] - ref).max() <= TOL
    # And without the textures the image is different (they are really applied).
    renderer.load(
        Scene.single(
            mesh="sphere",
            model="phong",
            lights=[light],
            view="front",
            projection="ortho",
        )
    )
    plain = renderer.render().linear
    assert np.abs(plain[rows, cols] - img[rows, cols]).max() > 0.2


def test_value_changes_do_not_recompile(renderer):
    renderer.load(Scene.single(mesh="sphere", model="oren-nayar", lights=[Light("directional")]))
    shader = renderer.shader
    before = shader.compile_count
    a = renderer.render().linear
    shader.set_params(sigma=0.1)
    shader.set_material(kd=(0.2, 0.9, 0.2))
    shader.set_lights([Light("directional", direction=(-1, 0.2, 0.5), intensity=0.5)])
    b = renderer.render().linear
    assert shader.compile_count == before
    assert np.abs(a - b).max() > 0.1
    shader.set_lights([Light("directional"), Light("point", position=(0, 3, 3))])
    assert shader.compile_count == before + 1


def test_lights_stay_fixed_in_the_world_when_the_camera_moves(renderer):
    """Camera-dependent uniforms are refreshed on every render (renderer StartEvent)."""
    light = Light("directional", direction=(1.0, 0.0, 0.0))
    renderer.load(
        Scene.single(
            mesh="sphere",
            model="lambert",
            lights=[light],
            view="front",
            projection="ortho",
            ambient=0.0,
        )
    )
    front = renderer.render().linear
    c = front.shape[0] // 2
    assert (
        front[c, c + c // 2, 0] > 0.3 and front[c, c - c // 2, 0] == 0.0
    )  # lit from +x: the right half
    renderer.set_view("side", "ortho")  # camera on +x: faces the light
    side = renderer.render().linear
    assert abs(side[c, c, 0] - 0.8) < 0.01
    renderer.renderer.GetActiveCamera().Azimuth(180)  # now on -x: the unlit side
    back = renderer.render().linear
    assert back[c, c, 0] == 0.0


def test_point_light_marker(renderer):
    light = Light("point", position=(0.6, 0.6, 1.5), color=(1.0, 0.5, 0.0))
    renderer.load(
        Scene.single(
            mesh="plane", model="lambert", lights=[light], view="front", projection="ortho"
        ),
        markers=True,
    )
    with_marker = renderer.render()
    renderer.load(
        Scene.single(
            mesh="plane",
            model="lambert",
            lights=[light],
            view="front",
            projection="ortho",
        )
    )
    without = renderer.render()
    diff = np.abs(with_marker.linear - without.linear).max(axis=2) > 0.05
    assert 5 < diff.sum() < 0.05 * diff.size  # a small sphere ...
    ys, xs = np.nonzero(diff)
    marker = with_marker.linear[ys, xs]
    assert np.allclose(marker, [1.0, 0.5, 0.0], atol=0.02)  # ... in the light's colour ...
    h, w = diff.shape
    assert xs.mean() > w / 2 and ys.mean() < h / 2  # ... at the light's position (upper right)
