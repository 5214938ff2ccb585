"""The environment in a VTK renderer (vislight.render.environment): float textures, the maps'
textures, the background's resampled radiance and the background actor, without rendering (the
GPU's side is tests/render/test_environment_render.py's)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import VTK_COLOR_MODE_DIRECT_SCALARS
from vtkmodules.vtkRenderingCore import vtkRenderer

from vislight.render.environment import (
    BACKGROUND_WIDTH,
    ENV_TEXTURE_SAMPLERS,
    EnvironmentBackground,
    EnvironmentView,
    background_radiance,
    env_dummy,
    environment_textures,
    float_texture,
)
from vislight.render.environment_map import EnvironmentMap, directions, map_rotation
from vislight.scene.environment import Environment
from vislight.scene.limits import SceneValueError


def texels(tex) -> np.ndarray:
    """A texture's image as ``H x W x C`` (row 0 first)."""
    img = tex.GetInput()
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetScalars())
    return a.reshape(h, w, -1)


def direction_map(h: int = 64) -> EnvironmentMap:
    """A map whose radiance is its direction + 1 at each texel centre (map frame)."""
    u = (np.arange(2 * h) + 0.5) / (2 * h)
    v = np.arange(h) / (h - 1)
    return EnvironmentMap(directions(u[None, :], v[:, None]) + 1.0, "directions")


def test_a_float_texture_is_the_array_as_is():
    a = np.arange(24, dtype=np.float64).reshape(2, 3, 4) * 1e6 - 3.5  # no clamping, no mapping
    tex = float_texture(a)
    got = texels(tex)
    assert got.dtype == np.float32 and got.shape == (2, 3, 4)
    np.testing.assert_array_equal(got, a.astype(np.float32))
    assert not tex.GetInterpolate() and tex.GetRepeat() and not tex.GetMipmap()
    assert tex.GetColorMode() == VTK_COLOR_MODE_DIRECT_SCALARS
    grey = float_texture(np.ones((4, 5)), interpolate=True)  # 2-D: one component
    assert texels(grey).shape == (4, 5, 1) and grey.GetInterpolate()


def test_the_maps_textures_hold_radiance_and_pdf_cdfs_and_irradiance():
    m = EnvironmentMap(np.full((8, 16, 3), 2.0, np.float32), "constant")
    tex = environment_textures(m)
    assert set(tex) == {"vl_env_map", "vl_env_cdf", "vl_env_irr"}
    rgba = texels(tex["vl_env_map"])
    np.testing.assert_array_equal(rgba[..., :3], m.radiance)
    np.testing.assert_array_equal(rgba[..., 3], m.tables.pdf_uv.astype(np.float32))
    np.testing.assert_array_equal(texels(tex["vl_env_cdf"])[..., 0], m.tables.packed_cdf())
    irr = texels(tex["vl_env_irr"])
    np.testing.assert_allclose(irr, 2.0, rtol=1e-3)  # a constant L: irradiance / pi is L
    assert tex["vl_env_map"].GetInterpolate() and not tex["vl_env_cdf"].GetInterpolate()


def test_every_environment_sampler_has_a_black_dummy_made_once():
    assert ENV_TEXTURE_SAMPLERS == ("vl_env_map", "vl_env_cdf", "vl_env_irr", "vl_env_accum")
    for sampler in ENV_TEXTURE_SAMPLERS:
        tex = env_dummy(sampler)
        assert env_dummy(sampler) is tex
        if sampler != "vl_env_cdf":
            assert not texels(tex).any(), sampler
    cdf = texels(env_dummy("vl_env_cdf"))[..., 0]
    np.testing.assert_allclose(cdf, np.tile([0.0, 0.5, 1.0], (3, 1)))  # a valid, uniform CDF
    with pytest.raises(KeyError):
        env_dummy("vl_env_nope")


@pytest.mark.parametrize(
    "shape, want",
    [((64, 128), (64, 128)), ((4, 8), (8, 16)), ((1024, 4096), (512, BACKGROUND_WIDTH))],
)
def test_the_background_texture_is_at_most_its_width_and_half_as_high(shape, want):
    m = EnvironmentMap(np.ones((*shape, 3), np.float32))
    got = background_radiance(m)
    assert got.shape == (*want, 3) and got.dtype == np.float32


@pytest.mark.parametrize("rotate", [0.0, 90.0, -30.0])
def test_each_background_texel_is_the_radiance_of_its_world_direction(rotate):
    m = direction_map()
    img = background_radiance(m, rotate) - 1.0
    h, w, _ = img.shape
    for r, c in ((0, 0), (h - 1, w // 3), (h // 2, w // 2), (h // 4, w - 1)):
        phi = ((c + 0.5) / w - 0.5) * 2 * math.pi  # VTK's s = atan(d.z, d.x) / 2 pi + 1/2
        el = ((r + 0.5) / h - 0.5) * math.pi  # t = elevation / pi + 1/2: row 0 straight down
        d = np.array([math.cos(el) * math.cos(phi), math.sin(el), math.cos(el) * math.sin(phi)])
        np.testing.assert_allclose(img[r, c], map_rotation(rotate).T @ d, atol=0.02)
    assert img[0, :, 1].max() < -0.9 and img[-1, :, 1].min() > 0.9
    np.testing.assert_allclose(background_radiance(m, rotate + 360.0) - 1.0, img, atol=1e-5)


def test_the_background_shows_the_environment_times_its_intensity():
    renderer = vtkRenderer()
    m = direction_map(16)
    bg = EnvironmentBackground(renderer)
    assert renderer.GetViewProps().IsItemPresent(bg.actor) and not bg.visible
    env = Environment("constant", background=True, intensity=2.0)
    bg.show(env, m)
    first = bg.actor.GetTexture()
    assert bg.visible
    np.testing.assert_allclose(texels(first), background_radiance(m) * 2.0, rtol=1e-6)
    bg.show(env, m)
    assert bg.actor.GetTexture() is first  # nothing new: the same texture
    bg.show(env.with_(intensity=0.5), m)
    np.testing.assert_allclose(texels(bg.actor.GetTexture()), background_radiance(m) * 0.5,
                               rtol=1e-6)  # fmt: skip
    bg.show(env.with_(intensity=0.5, rotate=90.0), m)
    np.testing.assert_allclose(texels(bg.actor.GetTexture()), background_radiance(m, 90.0) * 0.5,
                               rtol=1e-6)  # fmt: skip
    bg.show(None, m)
    assert not bg.visible
    bg.show(env, None)
    assert not bg.visible
    bg.close()
    assert not renderer.GetViewProps().IsItemPresent(bg.actor)


def test_a_view_loads_checks_and_uses_a_map():
    assert EnvironmentView.load(None) is None
    env = Environment("constant", color=(1e6, 1e6, 1e6), intensity=10.0)
    m = EnvironmentView.load(env)
    assert m.peak == pytest.approx(1e6)
    with pytest.raises(SceneValueError) as exc:
        EnvironmentView.load(env.with_(intensity=1e4))  # each under the limit, the product over
    (problem,) = exc.value.problems
    assert problem.path == "environment.intensity" and "1e+10" in problem.message
    view = EnvironmentView(vtkRenderer())
    view.use(m)
    textures = view.textures
    assert view.map is m and set(textures) == {"vl_env_map", "vl_env_cdf", "vl_env_irr"}
    view.use(m)
    assert view.textures is textures  # the same map: not made again
    view.use(None)
    assert view.map is None and view.textures == {}


def test_the_background_is_made_when_first_wanted_and_follows_the_document():
    renderer = vtkRenderer()
    view = EnvironmentView(renderer)
    env = Environment("constant", color=(0.5, 0.5, 0.5))
    view.use(EnvironmentView.load(env))
    view.show_background(env)  # background = false: no actor at all
    assert not view.background_visible and renderer.GetViewProps().GetNumberOfItems() == 0
    view.show_background(env.with_(background=True))
    assert view.background_visible and renderer.GetViewProps().GetNumberOfItems() == 1
    view.show_background(None)
    assert not view.background_visible
    view.show_background(env.with_(background=True))
    assert view.background_visible
    view.close()
    assert not view.background_visible and renderer.GetViewProps().GetNumberOfItems() == 0
