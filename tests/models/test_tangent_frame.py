"""The tangent frame: an effect a plugin model declares it needs, compiled only for it."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import sphere_pixels, sphere_uv_tangent

from vislight.models import FloatParam, LightingModel, Registry, default_registry
from vislight.models.glsl import dot, tangent
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.shaders.compose import compose_effects
from vislight.shaders.effects import derive
from vislight.shaders.equation import shade


class Brushed(LightingModel):
    """Kajiya-Kay-like highlight along the tangent (a brushed metal), for the tests."""

    name = "brushed-test"
    terms = ("diffuse", "specular")
    needs = ("view-vector", "half-vector", "tangent-frame")
    params = (FloatParam("p", 20.0, 1.0, 200.0),)
    glsl = """
float vl_diffuse(vec3 n, vec3 l, vec3 v) { return max(dot(n, l), 0.0); }
float vl_specular(vec3 n, vec3 l, vec3 v) {
  vec3 h = vl_safe_normalize(l + v, n);
  float th = dot(vl_t, h);
  return max(dot(n, l), 0.0) * vl_pow(sqrt(max(1.0 - th * th, 0.0)), u_p);
}
"""

    def diffuse(self, n, l, v, p, t=None):
        return np.maximum(dot(n, l), 0.0)

    def specular(self, n, l, v, p, t):
        h = l + v
        h = h / np.linalg.norm(h, axis=-1, keepdims=True)
        th = dot(t, h)
        return np.maximum(dot(n, l), 0.0) * np.sqrt(np.maximum(1.0 - th * th, 0.0)) ** p["p"]


LIGHT = Light("directional", direction=(0.3, 0.4, 0.87))


@pytest.fixture(scope="module")
def registry():
    reg = Registry()
    for m in default_registry():
        reg.register(m)
    reg.register(Brushed)
    return reg


def test_compiled_only_for_a_model_that_needs_it():
    fx = derive(Brushed, [LIGHT])
    assert "tangent-frame" in fx.compiled and "y axis" in fx.reason("tangent-frame")
    sh = compose_effects(fx)
    assert ("vl_tangent_axis", "vec3") in sh.uniforms and "vl_t = vl_tangent(" in sh.implementation
    lam = compose_effects(derive(default_registry().get("lambert"), [LIGHT]))
    assert (
        "vl_tangent_axis" not in {n for n, _ in lam.uniforms}
        and "vl_tangent(" not in lam.implementation
    )
    assert compose_effects(fx, all_effects=True).implementation.count("vl_t = vl_tangent(") == 1


def test_numpy_twin_of_the_tangent():
    rng = np.random.default_rng(3)
    n = rng.normal(size=(500, 3))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    n[0] = (0.0, 1.0, 0.0)  # along the axis: the fallback
    t = tangent(n, (0.0, 1.0, 0.0))
    assert np.allclose(np.linalg.norm(t, axis=-1), 1.0) and np.abs(dot(t, n)).max() < 1e-12
    assert np.allclose(t[0], (1.0, 0.0, 0.0))
    assert (t[1:, 1] >= 0).all()  # along +y where it can be


def test_gpu_matches_numpy_on_exact_inputs(registry):
    from vislight.render.gpu_eval import GPUEvaluator

    rng = np.random.default_rng(7)
    n, l, v = (rng.normal(size=(400, 3)) for _ in range(3))
    n, l, v = (a / np.linalg.norm(a, axis=-1, keepdims=True) for a in (n, l, v))
    n, l, v = (a.astype(np.float32).astype(np.float64) for a in (n, l, v))
    with GPUEvaluator(registry=registry) as ev:
        d, s = ev.evaluate("brushed-test", n, l, v)
    rd, rs = Brushed.evaluate(n, l, v)
    assert np.abs(d - rd).max() < 1e-5 and np.abs(s - rs).max() < 2e-4
    assert rs.std() > 0.05  # the highlight varies: the test compares something


def _render_brushed(registry, mesh, rotate):
    from vislight.render.offscreen import OffscreenRenderer

    with OffscreenRenderer((160, 160), registry) as r:
        scene = Scene.single(
            mesh=mesh,
            model="brushed-test",
            material={"ks": 0.8},
            lights=[LIGHT],
            view="front",
            projection="ortho",
        )
        scene.objects[0].rotate = rotate  # turn the sphere (and its frame)
        r.load(scene)
        img = r.render().linear
        scale = r.renderer.GetActiveCamera().GetParallelScale()
    rows, cols, n = sphere_pixels(160, scale)
    # away from the terminator and the poles (where dP/du turns round within a pixel)
    pole = scene.objects[0].matrix()[:3, 1]
    keep = (np.abs(n @ LIGHT.unit_direction()) >= 0.02) & (np.abs(n @ pole) < 0.95)
    return scene, img, rows[keep], cols[keep], n[keep], pole


@pytest.mark.parametrize("rotate", [(0.0, 0.0, 0.0), (0.0, 0.0, 90.0), (30.0, 0.0, 50.0)])
def test_rendered_frame_follows_the_texture_tangent(registry, rotate):
    """The built-in sphere has per-vertex tangents along dP/du (render.meshes.uv_tangents): the
    highlight follows them, and turns with the object."""
    scene, img, rows, cols, n, _ = _render_brushed(registry, "sphere", rotate)
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    t = sphere_uv_tangent(n, scene.objects[0].matrix()[:3, :3])
    ref = shade(
        Brushed, n, n, v, [LIGHT], {}, scene.subject.material, scene.ambient, tangent_axis=t
    )
    err = np.abs(img[rows, cols] - ref)
    assert np.percentile(err, 99) < 0.01 and err.max() < 0.05
    y_axis = shade(Brushed, n, n, v, [LIGHT], {}, scene.subject.material, scene.ambient)
    assert np.abs(img[rows, cols] - y_axis).max() > 0.1  # not the fallback's frame
    if any(rotate):
        unturned = shade(
            Brushed, n, n, v, [LIGHT], {}, scene.subject.material, scene.ambient,
            tangent_axis=sphere_uv_tangent(n),
        )  # fmt: skip
        assert np.abs(img[rows, cols] - unturned).max() > 0.1  # the highlight turned


@pytest.mark.parametrize("rotate", [(0.0, 0.0, 0.0), (0.0, 0.0, 90.0)])
def test_fallback_without_texture_coordinates(registry, tmp_path, rotate):
    """A mesh file without texture coordinates has no tangents: the frame is the fallback, the
    tangent along the object's y axis, turning with the object."""
    import pyvista as pv

    from vislight.render.meshes import TANGENT_ARRAY, builtin_mesh, get_mesh

    sphere = builtin_mesh("sphere").poly
    path = tmp_path / "bare.ply"
    pv.PolyData(np.asarray(sphere.points), sphere.faces).save(path)  # positions only
    assert TANGENT_ARRAY not in get_mesh(str(path)).poly.point_data
    scene, img, rows, cols, n, axis = _render_brushed(registry, str(path), rotate)
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    ref = shade(
        Brushed, n, n, v, [LIGHT], {}, scene.subject.material, scene.ambient, tangent_axis=axis
    )
    err = np.abs(img[rows, cols] - ref)
    assert np.percentile(err, 99) < 0.01 and err.max() < 0.05
