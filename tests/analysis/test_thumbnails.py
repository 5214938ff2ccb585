"""vislight.analysis.thumbnails: lit-sphere pictures of a model; the materials browser's
thumbnail is the view's picture of the same material (the same sphere, lights, camera and display
transform, sRGB), whatever the object's kd, ka, ambient light and textures, pixel for pixel within
the display's rounding."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis.thumbnails import LIGHTS, lit_sphere, srgb8, thumbnail_scene
from vislight.app.materials import thumbnail
from vislight.models import default_registry
from vislight.models.lambert import Lambert
from vislight.models.measured import Measured
from vislight.render.offscreen import OffscreenRenderer

SIZE = 48


def test_srgb8_encodes_clips_and_zeroes_nan():
    got = srgb8(np.array([0.0, 0.0031308, 0.5, 1.0, 2.0, -1.0, np.nan]))
    assert got.dtype == np.uint8
    assert got.tolist() == [0, 10, 188, 255, 255, 0, 0]  # 12.92 x 0.0031308 = 0.0404


def test_lit_sphere_is_the_model_on_a_sphere():
    img = lit_sphere(Lambert, size=32, background=(10, 20, 30))
    assert img.shape == (32, 32, 4) and img.dtype == np.uint8
    assert img[0, 0].tolist() == [10, 20, 30, 0]  # outside the sphere
    assert img[16, 16, 3] == 255
    # the key light comes from the upper left: that quarter is brighter than the lower right
    assert img[8, 8, 0] > img[24, 24, 0]
    phong = default_registry().get("phong")
    shiny = lit_sphere(phong, {"shininess": 200.0}, size=32, background=(10, 20, 30))
    # Phong is Lambert's picture plus a highlight (ks = 0.5): nowhere darker, somewhere brighter
    assert (shiny[..., :3] >= img[..., :3]).all() and (shiny != img).any()
    assert len(LIGHTS) == 2
    with pytest.raises(ValueError, match="at least 2 pixels"):
        lit_sphere(Lambert, size=1)


@pytest.fixture(scope="module")
def square():
    r = OffscreenRenderer((SIZE, SIZE))
    yield r
    r.close()


@pytest.mark.parametrize("name", ["gold-metallic-paint", "white-diffuse-bball", "paper_red_rgb"])
def test_the_thumbnail_is_the_views_picture_of_the_material(square, name):
    scene = thumbnail_scene(Measured.name, {"material": name})
    # the object's material as a view has it by default: kd 0.8, ka 0.8, ambient 0.1
    scene.objects[0].material = {}
    scene.ambient = (0.1, 0.1, 0.1)
    square.load(scene)
    shown = srgb8(square.render().linear)
    thumb = thumbnail(name, SIZE)
    inside = thumb[..., 3] == 255
    assert inside.mean() > 0.7 and thumb[inside, :3].max() > 60
    diff = np.abs(shown[inside].astype(int) - thumb[inside, :3].astype(int))
    assert diff.max() <= 1, f"{name}: {diff.max()} levels apart at {np.argwhere(diff > 1)[:3]}"
    # ... and outside it the view's background, as the thumbnail's
    assert not shown[~inside].any()


def test_an_analytic_models_thumbnail_is_its_view_too(square):
    square.load(thumbnail_scene("blinn-phong", {"shininess": 20}))
    shown = srgb8(square.render().linear)
    thumb = lit_sphere(square.registry.get("blinn-phong"), {"shininess": 20}, size=SIZE)
    inside = thumb[..., 3] == 255
    diff = np.abs(shown[inside].astype(int) - thumb[inside, :3].astype(int))
    assert diff.max() <= 1, diff.max()


@pytest.mark.parametrize("display", ["linear", "filmic"])
def test_the_thumbnail_follows_the_views_display_transform(square, display):
    """Through another transform the thumbnail is the view's picture through it too (the view's
    PNG through the same NumPy twin of the display stage), and not the sRGB one."""
    from vislight.render.imageio import to_uint8

    name = "gold-metallic-paint"
    square.load(thumbnail_scene(Measured.name, {"material": name}))
    linear = square.render().linear
    shown = to_uint8(linear, display)[..., :3]
    thumb = thumbnail(name, SIZE, display)
    inside = thumb[..., 3] == 255
    diff = np.abs(shown[inside].astype(int) - thumb[inside, :3].astype(int))
    assert diff.max() <= 1, f"{display}: {diff.max()} levels apart"
    srgb = thumbnail(name, SIZE)
    assert np.abs(srgb[inside, :3].astype(int) - thumb[inside, :3].astype(int)).max() > 20
