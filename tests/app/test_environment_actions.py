"""vislight.app.environment: the environment's user action (undoable, slider steps merged) and
the accumulation's bookkeeping."""

from __future__ import annotations

import pytest

from vislight.app.environment import CAP, PER_FRAME, EnvironmentActions, Progressive
from vislight.app.state import AppModel
from vislight.models import Registry
from vislight.scene import Scene
from vislight.scene.environment import Environment


@pytest.fixture
def app():
    """An AppModel on two small off-screen plotters."""
    import pyvista as pv

    from vislight.render.offscreen import configure_vtk
    from vislight.render.sceneview import SceneView

    configure_vtk()
    plotters = [pv.Plotter(off_screen=True, window_size=[48, 48]) for _ in range(2)]
    m = AppModel(
        {"left": SceneView(plotters[0]), "right": SceneView(plotters[1])},
        Registry().load_entry_points(),
    )
    m.open(Scene.single(mesh="sphere", model="lambert"))
    yield m
    m.close()
    for p in plotters:
        p.close()


@pytest.mark.gpu
def test_set_environment_undo_and_merged_slider_steps(app):
    assert isinstance(app, EnvironmentActions)
    app.set_environment(Environment("sky"))
    for intensity in (1.5, 2.0, 2.5):  # one slider drag
        app.set_environment(Environment("sky", intensity=intensity))
    assert app.scene.environment == Environment("sky", intensity=2.5)
    app.undo()  # the whole drag
    assert app.scene.environment == Environment("sky")
    app.set_environment(Environment("sky", rotate=30.0))
    app.set_environment(Environment("sky", rotate=30.0, background=True))  # not merged
    app.undo()
    assert app.scene.environment == Environment("sky", rotate=30.0)
    app.set_environment(None)
    assert app.scene.environment is None
    app.undo()
    assert app.scene.environment == Environment("sky", rotate=30.0)
    with pytest.raises(ValueError, match="expected an Environment or None"):
        app.set_environment("sky")


@pytest.mark.gpu
def test_progressive_accumulates_only_where_a_monte_carlo_environment_shows(app):
    prog = Progressive(app.views, per_frame=8, cap=4)
    assert (prog.per_frame, prog.cap) == (8, 8)  # the cap is at least one frame
    assert Progressive(app.views).per_frame == PER_FRAME and Progressive(app.views).cap == CAP
    assert not prog.active and prog.tick() == []  # no environment: nothing to accumulate
    assert prog.samples("left") == 0
    prog.close()
