"""The materials browser's thumbnail is the view's picture of the same material: the same sphere,
lights, camera and display transform (sRGB), whatever the object's kd, ka, ambient light and
textures, pixel for pixel within the display's rounding."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis.thumbnails import lit_sphere, srgb8, thumbnail_scene
from vislight.app.materials import thumbnail
from vislight.models.measured import Measured
from vislight.render.offscreen import OffscreenRenderer

SIZE = 48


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
