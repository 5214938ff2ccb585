"""Environment lighting on the GPU: white furnace, one-sided light, GPU against the NumPy twin,
progressive accumulation, the background's orientation, compiled only where called for."""

from __future__ import annotations

import numpy as np
import OpenEXR
import pytest
from helpers import sphere_pixels

from vislight.models import default_registry
from vislight.render.accumulate import Accumulation, render_converged
from vislight.render.environment_map import (
    directions,
    environment_map,
    environment_shade,
    map_rotation,
)
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import Scene
from vislight.scene.environment import Environment
from vislight.shaders.effects import object_effects

SIZE = 48


def write_exr(path, radiance) -> str:
    OpenEXR.File(
        {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
        {"RGB": np.ascontiguousarray(radiance, dtype=np.float32)},
    ).write(str(path))
    return str(path)


def map_of(fn, h: int = 64):
    """A lat-long map whose radiance is ``fn(direction)`` at its texel centres (map frame)."""
    u = (np.arange(2 * h) + 0.5) / (2 * h)
    v = np.arange(h) / (h - 1)
    return fn(directions(u[None, :], v[:, None]))


def gradient(d):
    """Smooth and non-constant: bright towards +x and up, never 0."""
    return np.stack([1.2 + d[..., 0], 1.0 + 0.5 * d[..., 1], 0.8 + 0.3 * d[..., 2]], axis=-1)


@pytest.fixture(scope="module")
def small():
    r = OffscreenRenderer((SIZE, SIZE), default_registry())
    yield r
    r.close()


def sphere_scene(model="lambert", env=None, params=None, material=None):
    s = Scene.single(
        mesh="sphere",
        model=model,
        params=params or {},
        material=material or {},
        lights=[],
        ambient=0.0,
        projection="ortho",
    )
    s.environment = env
    return s


def render(r, scene, samples=256):
    r.load(scene, markers=False)
    img = render_converged(r, samples).linear.astype(np.float64)
    scale = r.renderer.GetActiveCamera().GetParallelScale()
    rows, cols, n = sphere_pixels(img.shape[0], scale, inner=0.95)
    return img, rows, cols, n


def test_white_furnace_lambert_is_kd_at_every_pixel(small):
    """A constant environment of 1 and no light: Lambert kd = 0.8 is 0.8 within 1 %, both by the
    irradiance map and by Monte Carlo (Oren-Nayar with sigma 0 is Lambert, sampled: 1024 spp)."""
    env = Environment("constant", color=(1.0, 1.0, 1.0))
    for model, params, spp in (("lambert", {}, 1), ("oren-nayar", {"sigma": 0.0}, 1024)):
        img, rows, cols, _ = render(small, sphere_scene(model, env, params, {"kd": 0.8}), spp)
        got = img[rows, cols]
        assert len(rows) > 0.5 * SIZE * SIZE
        assert np.abs(got / 0.8 - 1).max() <= 0.01, (model, got.min(), got.max())
    assert "environment:irradiance" in object_effects(sphere_scene("lambert", env), 0)
    assert "environment:monte-carlo" in object_effects(sphere_scene("oren-nayar", env), 0)


def test_white_furnace_oren_nayar_is_its_directional_albedo(small):
    """Oren-Nayar (rough) in the furnace gives its directional albedo at each pixel's view
    angle: the NumPy quadrature of its own terms."""
    env = Environment("constant", color=(1.0, 1.0, 1.0))
    scene = sphere_scene("oren-nayar", env, {"sigma": 1.0}, {"kd": 1.0})
    img, rows, cols, n = render(small, scene)
    pick = np.arange(0, len(rows), max(1, len(rows) // 60))
    v = np.broadcast_to([0.0, 0.0, 1.0], n[pick].shape)
    ref = environment_shade(
        default_registry().get("oren-nayar"), n[pick], v, environment_map(env),
        params={"sigma": 1.0}, material={"kd": 1.0, "ks": 0.0},
    )  # fmt: skip
    got = img[rows[pick], cols[pick]]
    assert np.abs(got - ref).max() <= 0.015 * ref.max()
    assert ref[:, 0].max() - ref[:, 0].min() > 0.05  # the albedo varies with the view angle


def test_white_furnace_normalised_ward_stays_at_most_one(small):
    env = Environment("constant", color=(1.0, 1.0, 1.0))
    scene = sphere_scene("ward", env, {"form": "normalized", "alpha": 0.3}, {"kd": 0.0, "ks": 1.0})
    img, rows, cols, _ = render(small, scene)
    got = img[rows, cols]
    assert np.isfinite(got).all() and got.max() <= 1.0 + 0.02
    assert got.mean() > 0.3


def test_one_sided_environment_lights_that_side_only(small, tmp_path):
    """Bright for map +x only: the right of the sphere is lit, the left dark; turned by 180
    degrees about +y (Mitsuba's rotate) the left is lit."""
    path = write_exr(tmp_path / "half.exr", map_of(lambda d: np.repeat(
        (d[..., :1] > 0).astype(float), 3, axis=-1)))  # fmt: skip
    for rotate, lit in ((0.0, "right"), (180.0, "left")):
        img, rows, cols, n = render(small, sphere_scene("lambert", Environment(
            "file", file=path, rotate=rotate)))  # fmt: skip
        got = img[rows, cols, 0]
        right, left = got[n[:, 0] > 0.5].mean(), got[n[:, 0] < -0.5].mean()
        bright, dark = (right, left) if lit == "right" else (left, right)
        assert bright > 0.3 and dark < 0.35 * bright, (rotate, right, left)
        far = got[n[:, 0] < -0.9] if lit == "right" else got[n[:, 0] > 0.9]
        assert far.max() < 0.05


@pytest.mark.parametrize(
    "model, params, material, samples, tol",
    [
        ("lambert", {}, {"kd": (0.8, 0.6, 0.4)}, 1, 0.01),
        ("phong", {"shininess": 8.0}, {"kd": 0.5, "ks": 0.4}, 256, 0.02),
        ("oren-nayar", {"sigma": 0.6}, {"kd": 0.9}, 256, 0.02),
    ],
)
def test_gpu_matches_numpy_twin(small, tmp_path, model, params, material, samples, tol):
    """A smooth non-constant, rotated environment: the GPU image (irradiance map for Lambert,
    Monte Carlo for the others) against the NumPy quadrature of the model's own terms."""
    path = write_exr(tmp_path / "gradient.exr", map_of(gradient))
    env = Environment("file", file=path, rotate=35.0, intensity=0.7)
    img, rows, cols, n = render(small, sphere_scene(model, env, params, material), samples)
    pick = np.arange(0, len(rows), max(1, len(rows) // 80))
    v = np.broadcast_to([0.0, 0.0, 1.0], n[pick].shape)
    ref = environment_shade(
        default_registry().get(model), n[pick], v, environment_map(env), env.intensity,
        env.rotate, params, material,
    )  # fmt: skip
    got = img[rows[pick], cols[pick]]
    err = np.abs(got - ref).max() / ref.max()
    assert err <= tol, f"{model}: max |GPU - NumPy| / max = {err:.4f}"
    assert ref.max() - ref.min() > 0.1


def test_accumulation_is_the_same_estimate_whatever_the_frames(small, tmp_path):
    """k frames of m samples are the estimate of k * m samples (the per-pixel sequence goes on),
    and the error against a converged image falls as samples grow."""
    path = write_exr(tmp_path / "gradient.exr", map_of(gradient))
    scene = sphere_scene("phong", Environment("file", file=path), material={"ks": 0.5})
    small.load(scene, markers=False)
    assert small.view.env_sampled
    one = Accumulation(small, 32).run(32).linear
    many = Accumulation(small, 4).run(32).linear
    assert np.abs(one - many).max() <= 1e-4
    truth = render_converged(small, 256).linear  # its own noise: half the 64-sample error
    mask = truth.sum(-1) > 0
    errors = [
        float(np.sqrt(np.mean((render_converged(small, n).linear - truth)[mask] ** 2)))
        for n in (1, 4, 16, 64)
    ]
    assert errors == sorted(errors, reverse=True) and errors[-1] < 0.25 * errors[0], errors


def test_background_is_the_environment_in_mitsubas_orientation(small, tmp_path):
    """Behind the objects, each pixel shows the radiance of its own direction (a map that
    encodes directions), turned by ``rotate`` as the lighting is."""
    path = write_exr(tmp_path / "dirs.exr", map_of(lambda d: d + 1.0, 128))
    s = Scene.single(mesh="sphere", model="lambert", lights=[], ambient=0.0)
    for rotate in (0.0, 90.0):
        s.environment = Environment("file", file=path, background=True, rotate=rotate)
        small.load(s, markers=False)
        img = render_converged(small, 1).linear - 1.0
        cam = small.renderer.GetActiveCamera()
        assert cam.GetViewUp() == pytest.approx((0, 1, 0)) and cam.GetPosition()[2] > 0
        ta = np.tan(np.radians(cam.GetViewAngle() / 2))
        for y, x in ((1, 1), (1, SIZE - 2), (SIZE // 2, 1), (SIZE - 2, SIZE // 2)):
            px, py = ((x + 0.5) / (SIZE / 2) - 1) * ta, (1 - (y + 0.5) / (SIZE / 2)) * ta
            d = np.array([px, py, -1.0]) / np.linalg.norm([px, py, -1.0])
            want = map_rotation(rotate).T @ d
            assert np.abs(img[y, x] - want).max() < 0.03, (rotate, y, x, img[y, x], want)
    s.environment = None
    small.load(s, markers=False)
    assert np.abs(small.render().linear[1, 1]).max() == 0.0


def test_environment_compiled_only_where_a_scene_has_one(small):
    """No environment: no environment code, in the specialised and in the all-effects shader
    (both as before: benchmarks/effects.py measures the same programs). With one, the
    all-effects shader holds both variants behind its switch and renders what the specialised
    shader renders."""
    plain = sphere_scene("phong")
    plain.lights = Scene.single().lights
    for all_effects in (False, True):
        small.load(plain, all_effects=all_effects, markers=False)
        assert "vl_env" not in small.view.shaders[0].shader.source()
    before = small.render().linear
    assert "environment" not in object_effects(plain, 0)
    lit = sphere_scene("phong", Environment("sky"))
    lit.lights = plain.lights
    images = []
    for all_effects in (False, True):
        small.load(lit, all_effects=all_effects, markers=False)
        src = small.view.shaders[0].shader.source()
        assert "vl_env" in src and (("vl_env_on" in src) == all_effects)
        images.append(render_converged(small, 16).linear)
    assert images[0].sum() > before.sum()
    assert np.abs(images[0] - images[1]).max() <= 2e-3


def test_all_effects_follows_an_environment_added_and_removed():
    """The uber-shader's code depends on whether the scene has an environment (it holds the
    environment only then), so adding or removing one changes the program: the frames equal a
    fresh renderer's. (The two all-effects keys were equal: the environment came on black.)"""
    plain = sphere_scene("phong")
    plain.lights = Scene.single().lights
    lit = sphere_scene("phong", Environment("sky"))
    lit.lights = plain.lights

    def fresh(scene):
        with OffscreenRenderer((SIZE, SIZE), default_registry()) as r:
            r.load(scene, all_effects=True, markers=False)
            return render_converged(r, 16).linear

    with OffscreenRenderer((SIZE, SIZE), default_registry()) as r:
        for scene in (plain, lit, plain):
            r.load(scene, all_effects=True, markers=False)
            img = render_converged(r, 16).linear
            assert np.abs(img - fresh(scene)).max() <= 2e-3, scene.environment


def test_a_map_too_bright_for_float32_is_refused_naming_the_product(small, tmp_path):
    """Each factor under the limit, their product over it: one problem, the scene kept."""
    from vislight.scene.limits import MAX_RADIANCE, SceneValueError

    path = write_exr(tmp_path / "bright.exr", map_of(lambda d: np.full_like(d, 1e6)))
    ok = sphere_scene("lambert", Environment("file", file=path, intensity=10.0))
    small.load(ok, markers=False)
    bad = sphere_scene("lambert", Environment("file", file=path, intensity=1e4))
    assert 1e4 < MAX_RADIANCE and 1e6 < MAX_RADIANCE
    with pytest.raises(SceneValueError) as exc:
        small.load(bad, markers=False)
    (problem,) = exc.value.problems
    assert problem.path == "environment.intensity"
    assert "peak radiance x intensity = 1e+10 is too large" in problem.message
    assert small.scene is ok  # the shown scene kept


def test_an_accumulation_in_bands_is_the_accumulation_in_frames(small):
    """Bands of rows rendered alone (the app's slices) give the whole frames' image: each pixel
    keeps its own sample sequence (``vl_env_origin``), the projection is cut to the band."""
    small.load(sphere_scene("phong", Environment("sky")), markers=False)
    frames = Accumulation(small, 2)
    for _ in range(2):
        frames.step()
    bands = Accumulation(small, 2)
    done = [bands.slice(rows) for rows in (5, 11, 1, 40, 7, 48)]
    assert done == [False, False, False, True, False, True]
    assert bands.samples == frames.samples == 4 and bands.pass_rows == 0
    lit = frames.image.sum(-1) > 0
    assert lit.mean() > 0.2 and (bands.coverage == frames.coverage).all()
    # the same estimate up to the rasteriser's rounding of a band's interpolants
    off = np.abs(bands.image - frames.image).max(-1)
    assert off.max() < 2e-3 and (off > 1e-4).mean() < 0.01
