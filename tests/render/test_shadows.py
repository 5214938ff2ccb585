"""Shadows: VTK's shadow maps, corrected so that they do not depend on the viewport's shape."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.render.meshes import assets_dir
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene import Light, Scene, SceneObject, load_scene

ROCK_ON_PLANE = assets_dir() / "scenes" / "rock-on-plane.toml"


def render(size, light, view, camera=None):
    scene = load_scene(ROCK_ON_PLANE)
    scene.camera = {"view": view, "projection": "ortho"}
    scene.lights = [light.with_(casts_shadows=True)]
    with OffscreenRenderer(size) as r:
        r.load(scene)
        if camera is not None:
            r.renderer.GetActiveCamera().DeepCopy(camera)
            r.renderer.ResetCameraClippingRange()
        from vtkmodules.vtkRenderingCore import vtkCamera

        cam = vtkCamera()
        cam.DeepCopy(r.renderer.GetActiveCamera())
        assert r.view.shadows_rendered
        return r.render().linear, cam


@pytest.mark.parametrize(
    "light",
    [
        Light(
            "spot",
            position=(1.5, 4.0, 2.0),
            direction=(1.5, 4.0, 2.0),
            cutoff=35.0,
            exponent=4.0,
            intensity=1.6,
        ),
        Light("directional", direction=(1.5, 4.0, 2.0)),
    ],
    ids=["spot", "directional"],
)
@pytest.mark.parametrize("view", ["top", "iso"])
def test_shadows_do_not_depend_on_the_viewport_shape(light, view):
    # Same camera, same pixel size (orthographic, same height): a tall and a wide viewport must show
    # the square one's middle columns. VTK alone bakes the map with the viewport's aspect ratio and
    # looks it up with 1: there 12-26 % of these pixels were off (the shadow stretched sideways).
    square, cam = render((200, 200), light, view)
    tall, _ = render((124, 200), light, view, cam)
    wide, _ = render((320, 200), light, view, cam)
    shadowed = square.max(-1) < 0.5 * np.percentile(square.max(-1)[square.max(-1) > 0.02], 90)
    assert shadowed.mean() > 0.02  # there is a shadow to get wrong
    for img, offset in ((tall, 38), (wide, -60)):
        a = square[:, offset : offset + img.shape[1]] if offset >= 0 else square
        b = img if offset >= 0 else img[:, -offset : -offset + 200]
        off = np.abs(a - b).max(-1) > 0.05
        assert off.mean() < 0.01, f"{off.mean():.3f} of the pixels differ"


def _ball_over_floor(light):
    ball = SceneObject("ball", mesh="sphere", model="lambert", scale=(0.5, 0.5, 0.5))
    floor = SceneObject(
        "floor",
        mesh="plane",
        model="lambert",
        translate=(0.0, -1.0, 0.0),
        rotate=(-90.0, 0.0, 0.0),
        scale=(3.0, 3.0, 1.0),
    )
    return Scene(
        [ball, floor],
        [light.with_(casts_shadows=True)],
        ambient=(0.0, 0.0, 0.0),
        camera={"view": "top", "projection": "ortho"},
    )


@pytest.mark.parametrize(
    "light,inside",
    [
        # A light 3 above a ball of radius 0.5 on a floor 1 below its centre: the shadow is the disk
        # of
        # radius 4 tan(asin(0.5 / 3)) = 0.676 (point and spot light).
        (Light("point", position=(0.0, 3.0, 0.0)), lambda x, z: np.hypot(x, z) / 0.676),
        (
            Light(
                "spot",
                position=(0.0, 3.0, 0.0),
                direction=(0.0, 1.0, 0.0),
                cutoff=60.0,
                exponent=0.0,
            ),
            lambda x, z: np.hypot(x, z) / 0.676,
        ),
        # Parallel light along (1, 2, 0): an ellipse centred at x = -0.5, semi-axes 0.559 (x) and
        # 0.5 (z).
        (
            Light("directional", direction=(1.0, 2.0, 0.0)),
            lambda x, z: np.hypot((x + 0.5) / 0.559, z / 0.5),
        ),
    ],
    ids=["point", "spot", "directional"],
)
def test_shadow_falls_where_geometry_puts_it(light, inside):
    size = 400  # 0.024 scene units a pixel: the point light's shadow ring is 7 pixels wide
    with OffscreenRenderer((size, size)) as r:
        r.load(_ball_over_floor(light))
        assert r.view.shadows_rendered and not r.view.shadow_warnings
        img = r.render().linear.max(-1)
        s = r.renderer.GetActiveCamera().GetParallelScale()
    c = (np.arange(size) + 0.5) / size * 2 * s - s
    x, z = c[None, :], c[:, None]  # top view: right is +x, up is -z (row 0 at z = -s)
    x, z = np.broadcast_arrays(x, z)
    floor = np.hypot(x, z) > 0.53  # not under the ball in this view
    e = inside(x, z)
    lit_level = np.median(img[floor & (e > 1.12) & (np.hypot(x, z) < 1.5)])
    assert lit_level > 0.2
    dark = img[floor & (e < 0.9)]
    assert dark.size > 50 and np.percentile(dark, 95) < 0.2 * lit_level  # in the shadow
    lit = img[floor & (e > 1.12) & (np.hypot(x, z) < 1.5)]
    assert np.percentile(lit, 5) > 0.7 * lit_level  # and out of it


def test_a_point_light_inside_the_scene_is_reported():
    with OffscreenRenderer((64, 64)) as r:
        r.load(_ball_over_floor(Light("point", position=(0.0, -0.7, 0.0))))
        r.render()
        assert any("among the objects" in w for w in r.view.shadow_warnings)


def test_drawing_into_the_window_gives_the_float_targets_picture():
    """What the benchmark times (the window's framebuffer, as the app) is what the float target
    reads."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

    with OffscreenRenderer((160, 120)) as r:
        r.load(load_scene(ROCK_ON_PLANE))
        float_img = r.render().rgb8("linear")  # the window has no display stage
        r.draw_to_window(True)
        with pytest.raises(RuntimeError, match="draw_to_window"):
            r.render()
        r.window.Render()
        grab = vtkWindowToImageFilter()
        grab.SetInput(r.window)
        grab.ReadFrontBufferOff()
        grab.Update()
        shown = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars()).reshape(120, 160, -1)[
            ::-1, :, :3
        ]
        r.draw_to_window(False)
        again = r.render().rgb8("linear")
    assert np.array_equal(again, float_img)
    assert (float_img.sum(-1) > 60).mean() > 0.05  # something lit to compare
    assert np.abs(shown.astype(int) - float_img).max() <= 1  # shadows and all, 8-bit rounding apart
