"""Environment lighting against Mitsuba 3's ``envmap`` emitter of the same radiance, orientation
and rotation: Lambert against ``diffuse`` within 2 % relative RMSE under a non-constant map,
the white furnace, a one-sided map, and vislight's Monte Carlo converging to Mitsuba's image.

Renders are small (32 x 32); Mitsuba's own noise is part of every figure (its estimate is
printed in the assertion messages)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mitsuba")

from test_environment_render import gradient, map_of, write_exr  # noqa: E402

from vislight.models import default_registry  # noqa: E402
from vislight.reference import render_reference, spec_from_scene  # noqa: E402
from vislight.render.accumulate import render_converged  # noqa: E402
from vislight.render.offscreen import OffscreenRenderer  # noqa: E402
from vislight.scene.document import Scene  # noqa: E402
from vislight.scene.environment import Environment  # noqa: E402

pytestmark = pytest.mark.gpu
SIZE = (32, 32)
#: Mitsuba's samples per pixel under the gradient map (its noise ~0.008 relative RMSE): noise in
#: the reference only adds to the error ours is measured with, so fewer samples make the 2 %
#: bound harder to meet, not easier (1024 took four times as long for a noise of ~0.004).
GRADIENT_SPP = 256


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("reference-cache")


@pytest.fixture(scope="module")
def gradient_exr(tmp_path_factory):
    """The gradient map, one file for the module: the two tests of it share one reference."""
    return write_exr(tmp_path_factory.mktemp("maps") / "gradient.exr", map_of(gradient))


@pytest.fixture(scope="module")
def r32():
    r = OffscreenRenderer(SIZE, default_registry())
    yield r
    r.close()


def scene_of(model, env, params=None, kd=0.8):
    s = Scene.single(
        mesh="sphere", model=model, params=params or {}, material={"kd": kd}, lights=[],
        ambient=0.0,
    )  # fmt: skip
    s.environment = env
    return s


def reference(scene, cache, spp):
    spec = spec_from_scene(
        scene, SIZE, "diffuse", min_spp=spp, max_spp=spp, chunk_spp=16, brdf_samples=0,
        target_error=0.0,
    )  # fmt: skip
    return render_reference(spec, cache=cache)


def rel_rmse(a, b, mask):
    return float(np.sqrt(np.mean((a[mask] - b[mask]) ** 2)) / np.sqrt(np.mean(b[mask] ** 2)))


def test_lambert_matches_mitsuba_diffuse_under_a_rotated_gradient(r32, cache, gradient_exr):
    path = gradient_exr
    scene = scene_of("lambert", Environment("file", file=path, rotate=35.0, intensity=0.7))
    ref = reference(scene, cache, GRADIENT_SPP)
    r32.load(scene, markers=False)
    ours = render_converged(r32, 1).linear
    inside = ref.coverage > 0.999
    err = rel_rmse(ours, ref.image, inside)
    assert inside.sum() > 300
    assert err < 0.02, f"relative RMSE {err:.4f} (Mitsuba's own {ref.estimated_error:.4f})"
    # the rotation is Mitsuba's: unturned, the image is another one
    turned = scene_of("lambert", Environment("file", file=path, rotate=-35.0, intensity=0.7))
    r32.load(turned, markers=False)
    assert rel_rmse(render_converged(r32, 1).linear, ref.image, inside) > 3 * err


def test_white_furnace_and_one_sided_light_in_mitsuba(r32, cache, tmp_path):
    furnace = reference(scene_of("lambert", Environment("constant")), cache, 64)
    inside = furnace.coverage > 0.999
    # Mitsuba's estimate is noisy per pixel (64 spp); its mean is kd
    assert abs(furnace.image[inside].mean() / 0.8 - 1) < 0.005
    assert np.abs(furnace.image[inside] / 0.8 - 1).max() < 8 * furnace.estimated_error
    half = write_exr(tmp_path / "half.exr", map_of(lambda d: np.repeat(
        (d[..., :1] > 0).astype(float), 3, axis=-1)))  # fmt: skip
    for rotate in (0.0, 180.0):
        scene = scene_of("lambert", Environment("file", file=half, rotate=rotate))
        ref = reference(scene, cache, 64)
        r32.load(scene, markers=False)
        ours = render_converged(r32, 1).linear
        cols = np.arange(SIZE[0])
        for img in (ref.image, ours):
            right = img[:, cols > 20][..., 0].mean()
            left = img[:, cols < 11][..., 0].mean()
            bright, dark = (right, left) if rotate == 0.0 else (left, right)
            assert dark < 0.35 * bright, (rotate, right, left)


def test_monte_carlo_converges_to_mitsuba_with_samples(r32, cache, gradient_exr):
    """Oren-Nayar with sigma 0 is Lambert, but sampled: its error against Mitsuba's image falls
    with the samples per pixel down to the reference's own noise. (The scene of the test above
    but for the model: Mitsuba's reference is the same diffuse one, from the cache.)"""
    env = Environment("file", file=gradient_exr, rotate=35.0, intensity=0.7)
    scene = scene_of("oren-nayar", env, {"sigma": 0.0})
    ref = reference(scene, cache, GRADIENT_SPP)
    inside = ref.coverage > 0.999
    r32.load(scene, markers=False)
    errors = [rel_rmse(render_converged(r32, n).linear, ref.image, inside) for n in (1, 4, 16, 256)]
    assert errors[0] > errors[1] > errors[2] > errors[3], errors
    assert errors[3] < 0.02, errors
