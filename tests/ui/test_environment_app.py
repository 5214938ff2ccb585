"""The environment in the app: the scene panel's chooser, intensity and rotation live (undoable),
the background, progressive accumulation (restarting on any change, converging to the command
line's image, shown through the display stage)."""

from __future__ import annotations

import numpy as np
from qt_helpers import choose
from qtpy import QtCore

from vislight.render.accumulate import render_converged
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.environment import Environment
from vislight.shaders.display import display_encode


def wait_samples(win, qtbot, side, n, timeout=300000):
    p = win.progressive.progressive
    qtbot.waitUntil(lambda: p.samples(side) >= n, timeout=timeout)
    win.progressive.timer.stop()  # hold the image still while the test reads it
    return p.samples(side)


def test_choose_environment_live_values_undo(make_main_window, qtbot):
    win = make_main_window((900, 560))
    panel = win.scene_panel.environment
    assert not panel.intensity.isEnabled()
    choose(panel.source, qtbot, "sky")
    assert win.model.scene.environment == Environment("sky")
    for v in win.views.values():
        names = v.effect_names()
        assert "environment" in names
    panel.intensity.setValue(2.5)
    panel.rotate.setValue(40)
    panel.rotate.setValue(45)
    assert win.model.scene.environment == Environment("sky", intensity=2.5, rotate=45.0)
    qtbot.mouseClick(panel.background, QtCore.Qt.LeftButton, pos=QtCore.QPoint(8, 8))
    assert win.model.scene.environment.background
    assert win.left.scene_view.environment_view.background_visible
    # the slider's steps are one change each: background, rotation, intensity
    for _ in range(3):
        win.model.undo()
    assert win.model.scene.environment == Environment("sky")
    win.model.undo()
    assert win.model.scene.environment is None
    assert panel.source.currentText() == "none" and not panel.intensity.isEnabled()
    assert "environment" not in win.left.effect_names()


def test_accumulation_restarts_on_change_and_converges_to_the_cli_image(make_main_window, qtbot):
    win = make_main_window((900, 560))
    m = win.model
    m.set_model("left", "phong")
    m.set_lights([])
    m.set_ambient(0.0)
    m.set_environment(Environment("sky"))
    p = win.progressive.progressive
    # slices of up to half a second (whole passes soon): this test is about what the passes
    # add up to, which the slicing does not change (tests/ui/test_event_loop.py: the event
    # loop between slices); a loaded machine's fixed cost per slice then stays a small part
    p.slice_seconds = 0.5
    assert p.active
    first = wait_samples(win, qtbot, "left", 16)
    assert "spp" in win.progressive.label.text()
    win.progressive.timer.start()
    m.set_environment(Environment("sky", intensity=0.5))  # any change starts again
    qtbot.waitUntil(lambda: 0 < p.samples("left") < first, timeout=120000)
    n = wait_samples(win, qtbot, "left", 32)
    acc = p.sides["left"].acc.image
    view = win.left
    # the command line's estimate of the same scene, camera and size
    w, h = view.window.GetSize()
    with OffscreenRenderer((w, h), m.models) as r:
        r.load(m.scene.for_side("left"))
        r.renderer.GetActiveCamera().DeepCopy(view.renderer.GetActiveCamera())
        cli = render_converged(r, n).linear
    lit = cli.sum(-1) > 0
    assert lit.mean() > 0.05
    assert np.abs(acc - cli)[lit].max() < 2e-3
    # and the view shows it (the display stage at exposure 1, its transform, 8 bits)
    view.render_now()
    shot = view.screenshot().astype(int)
    want = np.round(display_encode(acc, m.display_transform) * 255).astype(int)
    assert (np.abs(shot - want).max(-1)[lit] > 3).mean() < 0.01
    # a model without sampling (Lambert: the irradiance map) needs no accumulation
    win.progressive.timer.start()
    m.set_model("left", "lambert")
    m.set_model("right", "lambert")
    # both views dropped their accumulation (the right one a frame after the left), and the
    # samples label, set at the end of the accumulation's next tick, says nothing any more
    qtbot.waitUntil(
        lambda: p.samples("left") == p.samples("right") == 0 and not p.active, timeout=20000
    )
    qtbot.waitUntil(lambda: win.progressive.label.text() == "", timeout=5000)
