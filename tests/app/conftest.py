"""The app's fixture: AppModels on off-screen views."""

from __future__ import annotations

import pytest

from vislight.app.state import AppModel
from vislight.models import Registry
from vislight.models.plugins import load_plugins
from vislight.scene import Scene


@pytest.fixture
def make_app(tmp_path):
    """AppModels on off-screen plotters (each view its own window), closed afterwards."""
    import pyvista as pv

    from vislight.render.offscreen import configure_vtk
    from vislight.render.sceneview import SceneView

    configure_vtk()
    made = []

    def make(scene=None, registry=None, plugins=()):
        plotters = [pv.Plotter(off_screen=True, window_size=[96, 96]) for _ in range(2)]
        for p in plotters:
            p.render_window.SetMultiSamples(0)
        reg = registry if registry is not None else Registry().load_entry_points()
        folders = load_plugins(reg, plugins, user=False)
        app = AppModel(
            {"left": SceneView(plotters[0]), "right": SceneView(plotters[1])}, reg, folders
        )
        app.open(scene or Scene())
        made.append((app, plotters))
        return app

    yield make
    for app, plotters in made:
        app.close()
        for p in plotters:
            p.close()
