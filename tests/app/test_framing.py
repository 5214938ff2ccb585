"""vislight.app.framing: camera presets that stay framed through resizes, explicit cameras."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.app.framing import CameraActions
from vislight.app.state import AppModel
from vislight.models import Registry
from vislight.scene import Scene


@pytest.fixture
def app():
    """An AppModel on two off-screen plotters (80 x 60)."""
    import pyvista as pv

    from vislight.render.offscreen import configure_vtk
    from vislight.render.sceneview import SceneView

    configure_vtk()
    plotters = [pv.Plotter(off_screen=True, window_size=[80, 60]) for _ in range(2)]
    m = AppModel(
        {"left": SceneView(plotters[0]), "right": SceneView(plotters[1])},
        Registry().load_entry_points(),
    )
    m.open(Scene.single(mesh="cube", model="lambert"))
    yield m
    m.close()
    for p in plotters:
        p.close()


def _camera(app, side="left"):
    return app.views[side].renderer.GetActiveCamera()


@pytest.mark.gpu
def test_a_framed_view_is_framed_again_when_it_changes_shape(app):
    assert isinstance(app, CameraActions)
    events = []
    app.subscribe(events.append)
    app.set_view("front", "ortho")
    assert app.framed and events[-1].kind == "camera"
    wide = _camera(app).GetParallelScale()
    for side in ("left", "right"):
        app.window(side).SetSize(60, 120)  # taller than wide: the cube needs a larger scale
    app.viewports_resized()
    assert app.framed and _camera(app).GetParallelScale() > 1.2 * wide
    drawn = []
    app.render_all = lambda: drawn.append(1)
    app.viewports_resized()  # the same sizes again: nothing to do
    assert not drawn


@pytest.mark.gpu
def test_an_explicit_camera_is_kept_through_a_resize(app):
    state = {
        "position": [3.0, 2.0, 5.0],
        "focal_point": [0.0, 0.0, 0.0],
        "view_up": [0.0, 1.0, 0.0],
        "view_angle": 30.0,
    }
    app.set_camera(state)
    assert not app.framed and app.projection == "perspective"
    np.testing.assert_allclose(app.camera_state()["position"], state["position"])
    for side in ("left", "right"):
        app.window(side).SetSize(100, 50)
    app.viewports_resized()
    np.testing.assert_allclose(_camera(app).GetPosition(), state["position"])
    app.set_view("iso")  # a preset frames again
    assert app.framed
