"""Shadows: VTK's shadow maps, corrected so that they do not depend on the viewport's shape."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.lights import Light
from vislight.meshes import assets_dir
from vislight.scenefile import SceneFile
from vislight.scenerender import SceneRenderer

ROCK_ON_PLANE = assets_dir() / "scenes" / "rock-on-plane.toml"


def render(size, light, view, camera=None):
    scene = SceneFile.load(ROCK_ON_PLANE)
    scene.camera = {"view": view, "projection": "ortho"}
    scene.lights = [light]
    with SceneRenderer(size) as r:
        r.load_file(scene)
        if camera is not None:
            r.renderer.GetActiveCamera().DeepCopy(camera)
            r.renderer.ResetCameraClippingRange()
        from vtkmodules.vtkRenderingCore import vtkCamera

        cam = vtkCamera()
        cam.DeepCopy(r.renderer.GetActiveCamera())
        assert r.view.shadows_rendered
        return r.render().linear, cam


@pytest.mark.parametrize("light", [
    Light("spot", position=(1.5, 4.0, 2.0), direction=(1.5, 4.0, 2.0), cutoff=35.0, exponent=4.0, intensity=1.6),
    Light("directional", direction=(1.5, 4.0, 2.0)),
], ids=["spot", "directional"])
@pytest.mark.parametrize("view", ["top", "iso"])
def test_shadows_do_not_depend_on_the_viewport_shape(light, view):
    # Same camera, same pixel size (orthographic, same height): a tall and a wide viewport must show
    # the square one's middle columns. VTK alone bakes the map with the viewport's aspect ratio and
    # looks it up with 1: there a quarter of these pixels were off (the shadow stretched sideways).
    square, cam = render((200, 200), light, view)
    tall, _ = render((124, 200), light, view, cam)
    wide, _ = render((320, 200), light, view, cam)
    shadowed = square.max(-1) < 0.5 * np.percentile(square.max(-1)[square.max(-1) > 0.02], 90)
    assert shadowed.mean() > 0.02  # there is a shadow to get wrong
    for img, offset in ((tall, 38), (wide, -60)):
        a = square[:, offset:offset + img.shape[1]] if offset >= 0 else square
        b = img if offset >= 0 else img[:, -offset:-offset + 200]
        off = np.abs(a - b).max(-1) > 0.05
        assert off.mean() < 0.01, f"{off.mean():.3f} of the pixels differ"
