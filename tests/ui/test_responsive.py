"""The app responsive (issue 16): a camera drag on a big mesh draws its decimated stand-in in
both views while the mouse moves and the mesh itself from the frame after the release; framing
the views renders each of them once."""

from __future__ import annotations

import time

import numpy as np
from qt_helpers import send_mouse

from vislight.render import meshes


def _drawn(win):
    """``[(side, triangles drawn)]`` of every frame from now on."""
    frames = []
    for side, v in win.views.items():
        actor = v.scene_view.subject.actor

        def start(*_, a=actor, s=side):
            frames.append((s, a.GetMapper().GetInput().GetNumberOfCells()))

        v.window.AddObserver("StartEvent", start)
    return frames


def test_a_camera_drag_draws_the_stand_in_then_the_mesh(make_main_window, qtbot, monkeypatch):
    monkeypatch.setattr(meshes, "LOD_ABOVE", 10_000)  # the built-in sphere (65,536) is "big"
    monkeypatch.setattr(meshes, "LOD_TRIANGLES", 4_000)
    win = make_main_window()
    win.model.set_mesh("sphere")
    qtbot.wait(50)
    full = win.left.scene_view.subject.mesh.n_triangles
    assert full > 10_000
    before = win.left.frame_pixels()
    frames = _drawn(win)
    widget = win.left.interactor
    w, h = widget.width(), widget.height()
    start = (w * 0.5, h * 0.5)
    send_mouse(widget, "press", start)
    for i in range(1, 4):
        send_mouse(widget, "move", (start[0] + 15 * i, start[1] + 5 * i))
        qtbot.wait(1)
    during = list(frames)
    assert {s for s, _ in during} == {"left", "right"}  # both views followed the camera
    assert all(n < full / 4 for _, n in during), during  # ... drawing the stand-in
    send_mouse(widget, "release", (start[0] + 45, start[1] + 15))
    qtbot.waitUntil(lambda: {s for s, n in frames[len(during) :] if n == full} == {"left", "right"})
    for v in win.views.values():  # the meshes again, not a stand-in
        assert v.scene_view.subject.actor.GetMapper().GetInput().GetNumberOfCells() == full
    assert np.any(win.left.frame_pixels() != before)  # the camera did move


def test_a_click_or_a_small_mesh_keeps_the_mesh(make_main_window, qtbot):
    win = make_main_window()  # the torus, under the default threshold: never a stand-in
    frames = _drawn(win)
    full = win.left.scene_view.subject.mesh.n_triangles
    widget = win.left.interactor
    w, h = widget.width(), widget.height()
    send_mouse(widget, "press", (w * 0.5, h * 0.5))
    send_mouse(widget, "move", (w * 0.5 + 30, h * 0.5))
    send_mouse(widget, "release", (w * 0.5 + 30, h * 0.5))
    qtbot.wait(20)
    assert frames and all(n == full for _, n in frames)


def test_framing_the_views_renders_each_view_once(make_main_window, qtbot):
    win = make_main_window()
    qtbot.wait(50)
    frames = _drawn(win)
    win.model.set_view("side")  # the first view renders, the camera link renders the second
    assert sorted(s for s, _ in frames) == ["left", "right"]
    frames.clear()
    win.model.set_linked(False)
    frames.clear()
    win.model.set_view("front")  # unlinked: each view renders itself, once
    assert sorted(s for s, _ in frames) == ["left", "right"]


def test_the_frame_time_in_the_header_follows_a_drag_without_a_repaint_per_frame(
    make_main_window, qtbot, monkeypatch
):
    from qtpy import QtCore

    from vislight.ui import model_view

    period = 2000  # long, so that the count below does not depend on this machine's speed
    monkeypatch.setattr(model_view, "STATUS_EVERY_MS", period)
    win = make_main_window()
    qtbot.wait(model_view.STATUS_EVERY_MS + 50)
    label = win.left.status
    texts = []

    class Painted(QtCore.QObject):
        def eventFilter(self, obj, event):  # noqa: N802 - Qt API
            if obj is label and event.type() == QtCore.QEvent.Paint:
                texts.append(label.text())
            return False

    spy = Painted()
    label.installEventFilter(spy)
    widget = win.left.interactor
    w, h = widget.width(), widget.height()
    send_mouse(widget, "press", (w * 0.3, h * 0.5))
    frames0, t0 = win.left.render_count, time.perf_counter()
    for i in range(1, 9):  # a drag longer than the 150 ms after which its pixels are counted
        send_mouse(widget, "move", (w * 0.3 + 6 * i, h * 0.5))
        qtbot.wait(25)
    elapsed_ms = (time.perf_counter() - t0) * 1000.0
    send_mouse(widget, "release", (w * 0.3 + 48, h * 0.5))
    assert win.left.render_count - frames0 >= 8
    # at most one repaint per update period (and the first): not once per frame as before
    assert len(texts) <= 2 + elapsed_ms / period, (texts, elapsed_ms)
    # ... and the header ends on the median of the last frames, the drag's included
    qtbot.waitUntil(
        lambda: label.text() == f"{win.left.median_frame_ms():.1f} ms/frame",
        timeout=2 * period + 1000,
    )
    label.removeEventFilter(spy)


def test_opening_the_window_draws_each_view_at_its_final_size_twice_at_most(qtbot, tmp_path):
    """The views' first paint comes after the layout is final (the window's layouts activated
    before it is shown), and the first frames' GLSL check and the resize of the showing are one
    frame per view: a paint and a checked frame, each at the size the view keeps."""
    from qtpy import QtCore

    from vislight.ui.main_window import QtMainWindow

    settings = QtCore.QSettings(str(tmp_path / "s.ini"), QtCore.QSettings.IniFormat)
    win = QtMainWindow(settings=settings, autosave_dir=tmp_path / "autosave", user_plugins=False)
    qtbot.addWidget(win)
    sizes = []
    for side, v in win.views.items():
        v.window.AddObserver("StartEvent", lambda w, _e, s=side: sizes.append((s, w.GetSize())))
    try:
        win.resize(1100, 640)
        win.show()
        qtbot.waitUntil(lambda: all(v.render_count > 0 for v in win.views.values()))
        qtbot.wait(300)  # the zero timers after the show (first frames' check, resize)
        final = {side: tuple(v.window.GetSize()) for side, v in win.views.items()}
        for side in final:
            mine = [tuple(size) for s, size in sizes if s == side]
            assert 1 <= len(mine) <= 2, f"{side}: {len(mine)} frames to open ({mine})"
            assert set(mine) == {final[side]}, f"{side}: frames at {mine}, shown at {final[side]}"
    finally:
        win.close()
