"""What a person sees: the difference view aligned with the views, framing on small and large
screens, markers, the display controls, the probe, help, F5 as a plugin author meets it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from qt_helpers import choose, drag_mouse
from qtpy import QtCore, QtGui, QtWidgets

from vislight.render.imageio import to_uint8
from vislight.render.offscreen import OffscreenRenderer
from vislight.shaders.compose import CLIPPED_PIXEL_RGB
from vislight.shaders.display import display_encode
from vislight.ui.menus import versions

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def float_renders(win):
    """The two views' documents rendered off screen from float framebuffers, at the left view's
    size and through its camera: what the views show, unclamped."""
    size = tuple(win.left.window.GetSize())
    out = []
    for side in ("left", "right"):
        with OffscreenRenderer(size) as r:
            r.load(win.model.scene.for_side(side))
            r.renderer.GetActiveCamera().DeepCopy(win.left.renderer.GetActiveCamera())
            r.renderer.ResetCameraClippingRange()
            out.append(r.render().linear)
    return out


def settled_difference(win, qtbot):
    """The difference once the window has settled (layout, frames, the 30 ms refresh)."""

    def current():
        w, h = win.left.window.GetSize()
        d = win.difference.diff
        return d is not None and d.shape[:2] == (h, w) and not win._difference_timer.isActive()

    qtbot.wait(150)
    qtbot.waitUntil(current, timeout=5000)
    return win.difference.diff


def check_aligned(win, qtbot):
    diff = settled_difference(win, qtbot)
    left, right = float_renders(win)
    assert diff.shape == left.shape
    assert np.abs(diff - np.abs(left - right)).max() <= 1e-3  # the views' difference, pixel aligned
    # ... and the left render is what the left view shows on screen, pixel for pixel (through
    # the view's display transform).
    shown = win.left.frame_pixels().astype(int)
    off = np.abs(shown - to_uint8(left, win.model.display_transform).astype(int)).max(-1) > 2
    assert off.mean() < 0.002, f"{off.mean():.4f} of the left view's pixels differ"
    return diff


def test_the_difference_view_is_the_difference_of_what_the_views_show(make_main_window, qtbot):
    win = make_main_window()
    win.action_difference.trigger()
    assert check_aligned(win, qtbot).max() > 0.05
    w, h = win.left.interactor.width(), win.left.interactor.height()
    drag_mouse(win.left.interactor, (w / 2, h / 2), (w / 2 + 70, h / 2 - 20))  # rotate
    check_aligned(win, qtbot)
    win.resize(win.width() - 160, win.height() - 60)  # resize
    check_aligned(win, qtbot)
    win.model.set_mesh("sphere")  # mesh
    check_aligned(win, qtbot)
    choose(win.right.chooser, qtbot, "ward")  # model
    qtbot.waitUntil(lambda: win.right.model.name == "ward")
    diff = check_aligned(win, qtbot)
    assert win.difference.heat.image.width() == diff.shape[1]
    # The scale overlays the map (which fills the view), labelled with ticks; hovering reads a
    # value.
    bar, heat = win.difference.bar, win.difference.heat
    assert heat.geometry() == win.difference.rect() and heat.geometry().contains(bar.geometry())
    assert len(bar.scale.ticks()) >= 3 and bar.scale.top == pytest.approx(diff.max(), rel=1e-6)
    target = heat.target()
    pos = QtCore.QPointF(target.center())
    ev = QtGui.QMouseEvent(QtCore.QEvent.MouseMove, pos, heat.mapToGlobal(pos), QtCore.Qt.NoButton,
                           QtCore.Qt.NoButton, QtCore.Qt.NoModifier)  # fmt: skip
    QtWidgets.QApplication.sendEvent(heat, ev)
    assert "R " in win.difference.readout.text()
    shown = heat.image
    QtWidgets.QApplication.sendEvent(heat, QtCore.QEvent(QtCore.QEvent.Leave))
    assert win.difference.readout.text().startswith("max ")  # the summary again ...
    assert heat.image is shown  # ... without the map recomputed for a mouse move
    win.difference.scale_choice.setCurrentText("log")
    assert win.difference.scale.scale == "log" and win.difference.bar.scale.bottom > 0


SHOTS = textwrap.dedent("""
    import json, sys
    from vislight.ui.launch import make_window, _application, settle
    from vislight.scene.assets import BUILTIN_MESHES, assets_dir
    from vislight.ui.shots import view_as_shown
    import numpy as np

    def lit_edges(img):
        rows = np.array(img.constBits()).reshape(img.height(), img.bytesPerLine())
        a = rows[:, : 3 * img.width()]
        # lit: over 12/255 linear, i.e. 61/255 through the views' default sRGB transform
        a = a.reshape(img.height(), img.width(), 3).max(-1) > 61
        edge = np.zeros_like(a)
        edge[:2], edge[-2:], edge[:, :2], edge[:, -2:] = True, True, True, True
        return int((a & edge).sum()), int(a.sum())

    app = _application()
    win = make_window(user_plugins=False)
    win.show()
    settle(app)
    out = {"window": [win.frameGeometry().width(), win.frameGeometry().height()],
           "screen": [win.screen().availableGeometry().width(),
                      win.screen().availableGeometry().height()], "views": {}}
    cases = [("mesh", m) for m in BUILTIN_MESHES]
    cases += [("scene", str(p)) for p in sorted((assets_dir() / "scenes").glob("*.toml"))]
    for kind, what in [("start", "torus")] + cases:
        if kind == "mesh":
            win.model.set_mesh(what)
        elif kind == "scene":
            win.open_session(what)
        settle(app)
        out["views"][what] = [lit_edges(view_as_shown(win, s)) for s in ("left", "right")]
    win.close()
    print(json.dumps(out))
""")


@pytest.mark.parametrize("screen", ["1366x768", "1920x1080"])
def test_everything_is_framed_and_the_window_fits_the_screen(screen, tmp_path):
    env = dict(os.environ, HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path),
               XDG_STATE_HOME=str(tmp_path))  # fmt: skip
    proc = subprocess.run(
        ["xvfb-run", "-a", "-s", f"-screen 0 {screen}x24", sys.executable, "-c", SHOTS],
        capture_output=True, text=True, timeout=600, env=env, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    (w, h), (sw, sh) = out["window"], out["screen"]
    assert w <= sw and h <= sh, out
    for what, views in out["views"].items():
        for (edge, lit), side in zip(views, ("left", "right")):
            assert lit > 2000, (what, side, lit)  # the object is there
            assert edge == 0, f"{what} touches the {side} view's edge on {screen} ({edge} px)"


def test_a_layout_saved_on_a_large_screen_opens_full_size_on_a_small_one(tmp_path):
    """Qt squeezes a restored 1920x1080 geometry onto 1366x768 down to the minimum size;
    vislight opens at the small screen's own default size instead."""
    env = dict(os.environ, HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path),
               XDG_STATE_HOME=str(tmp_path))  # fmt: skip
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    sizes = []
    for screen in ("1920x1080", "1366x768"):
        shot = tmp_path / f"{screen}.png"
        proc = subprocess.run(
            ["xvfb-run", "-a", "-s", f"-screen 0 {screen}x24", exe, "--screenshot", str(shot)],
            capture_output=True, text=True, timeout=300, env=env,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr[-2000:]
        sizes.append(QtGui.QImage(str(shot)).size())
    assert sizes[0].width() > 1366  # the large screen's window, saved on close
    small = sizes[1]
    assert small.width() <= 1366 and small.height() <= 768
    assert small.width() >= 0.9 * 1366 and small.height() >= 0.9 * 768 - 40, small


def test_views_screenshot_and_difference_from_the_command_line(tmp_path):
    env = dict(os.environ, HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path),
               XDG_STATE_HOME=str(tmp_path))  # fmt: skip
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    prefix = tmp_path / "shot"
    proc = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 1366x768x24", exe, "--difference", "--mesh", "sphere",
         "--screenshot-views", str(prefix), "--screenshot", str(tmp_path / "w.png")],
        capture_output=True, text=True, timeout=300, env=env,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    left = QtGui.QImage(str(tmp_path / "shot-left.png"))
    right = QtGui.QImage(str(tmp_path / "shot-right.png"))
    window = QtGui.QImage(str(tmp_path / "w.png"))
    assert window.width() <= 1366 and window.height() <= 768
    assert not left.isNull() and right.width() > 100
    colours = {QtGui.QColor(right.pixel(x, y)).name() for x in range(0, right.width(), 7)
               for y in range(0, right.height(), 7)}  # fmt: skip
    assert len(colours) > 20  # a heat map, not a grey render


def test_light_markers_stay_the_same_size_on_screen_and_drag_with_the_mouse(
    make_main_window, qtbot
):
    win = make_main_window()
    win.model.set_view(lights=True)  # frame all: objects and lights
    markers = win.left.scene_view.markers
    qtbot.wait(30)

    def marker_pixels():
        img = win.left.frame_pixels().astype(int)
        return int((np.abs(img - [255, 255, 255]).max(-1) < 3).sum())

    win.model.set_lights([win.model.scene.lights[0].with_(color=(1.0, 1.0, 1.0))])
    win.model.render_all()
    near = marker_pixels()
    cam = win.left.renderer.GetActiveCamera()
    cam.Dolly(0.6)  # zoom out
    win.left.renderer.ResetCameraClippingRange()
    win.model.render_all()
    far = marker_pixels()
    assert near > 50 and abs(far - near) <= 0.25 * near  # ~14 px across either way
    # Drag the marker with the mouse: the light moves, the camera does not.
    x, y, _ = markers.display_position(0)
    r = win.left.interactor.devicePixelRatioF()
    start = (x / r, win.left.interactor.height() - y / r)
    before = cam.GetPosition()
    drag_mouse(win.left.interactor, start, (start[0] + 60, start[1] + 40))
    QtWidgets.QApplication.processEvents()
    assert cam.GetPosition() == before
    moved = win.model.scene.lights[0].position
    assert moved is not None and win.right.scene_view.resolved_lights()[0].position == moved
    assert win.scene_panel.lights.position.value() == pytest.approx(moved, abs=1e-3)


def test_new_lights_get_their_own_place_and_the_panel_shows_it(make_main_window, qtbot):
    win = make_main_window()
    panel = win.scene_panel.lights
    qtbot.mouseClick(panel.add_button, QtCore.Qt.LeftButton)
    a, b = win.left.scene_view.resolved_lights()
    assert np.linalg.norm(np.subtract(a.position, b.position)) > 1.0
    assert panel.list.currentRow() == 1
    assert panel.position.value() == pytest.approx(b.position, abs=1e-3)


def test_clipped_pixels_are_counted_marked_and_exposure_brings_them_back(make_main_window, qtbot):
    win = make_main_window()
    win.model.set_mesh("sphere")
    win.model.set_model("right", "ward")
    win.model.set_params("right", alpha=0.35)
    win.model.set_material("ks", (1.0, 1.0, 1.0))
    qtbot.waitUntil(lambda: win.right.clipped > 0.01, timeout=3000)
    assert "clipped" in win.right.status.text() and win.left.clipped < win.right.clipped
    win.action_mark_clipped.trigger()
    qtbot.wait(250)
    img = win.right.frame_pixels()
    assert np.all(img == CLIPPED_PIXEL_RGB, axis=-1).sum() > 100
    win.exposure.setValue(-3.0)  # an eighth
    qtbot.waitUntil(lambda: win.right.clipped == 0.0, timeout=3000)
    assert win.model.scene.subject.material["ks"] == (1.0, 1.0, 1.0)  # display only


def test_the_probe_reads_both_models_where_the_mouse_rests(make_main_window, qtbot):
    win = make_main_window()
    win.model.set_mesh("sphere")
    win.action_probe.trigger()
    w, h = win.left.interactor.width(), win.left.interactor.height()
    pos = QtCore.QPointF(w * 0.45, h * 0.4)
    where = win.left.interactor.mapToGlobal(pos)
    ev = QtGui.QMouseEvent(QtCore.QEvent.MouseMove, pos, where, QtCore.Qt.NoButton,
                           QtCore.Qt.NoButton, QtCore.Qt.NoModifier)  # fmt: skip
    QtWidgets.QApplication.sendEvent(win.left.interactor, ev)
    qtbot.waitUntil(lambda: "left" in win.statusBar().currentMessage(), timeout=3000)
    text = win.statusBar().currentMessage()
    assert text.startswith("object:") and "right" in text and "n\u00b7v" in text
    value = float(text.split("left ")[1].split()[0])
    img = win.left.frame_pixels()
    r = win.left.interactor.devicePixelRatioF()
    pixel = img[int(pos.y() * r), int(pos.x() * r), 0] / 255.0
    # the probe says what the view shows there, before the display transform (linear)
    encoded = float(display_encode(np.float32(value), win.model.display_transform))
    assert abs(encoded - pixel) < 0.03
    assert abs(value - pixel) > 0.05  # ... and not the shown value itself


def test_help_shortcuts_about_and_every_dock_in_the_view_menu(make_main_window, qtbot):
    win = make_main_window()
    panels = next(a.menu() for m in win.menuBar().actions() if m.text() == "&View"
                  for a in m.menu().actions() if a.menu() and a.text() == "&Panels")  # fmt: skip
    names = {a.text().replace("&", "").rstrip("\u2026") for a in panels.actions()}
    assert {"Scene", "Cost and accuracy"} <= names
    win.scene_dock.close()
    next(a for a in panels.actions() if a.text() == "Scene").trigger()
    QtWidgets.QApplication.processEvents()
    assert win.scene_dock.isVisible()
    help_menu = next(m.menu() for m in win.menuBar().actions() if m.text() == "&Help")
    by = {a.text(): a for a in help_menu.actions()}
    assert by["&Keyboard shortcuts"].shortcut() == QtGui.QKeySequence(
        QtGui.QKeySequence.HelpContents
    )
    by["&Keyboard shortcuts"].trigger()
    assert "F5" in win.dialog.text() and "rotate" in win.dialog.text()
    win.dialog.close()
    by["&About vislight"].trigger()
    text = win.dialog.text()
    assert "VTK" in text and "Qt" in text and "OpenGL renderer" in text
    renderer = versions(win)["OpenGL renderer"]
    assert renderer != "unknown" and renderer in text  # the renderer's own name, shown
    win.dialog.close()


def test_undo_redo_and_the_modified_mark(make_main_window, qtbot, tmp_path):
    win = make_main_window()
    assert "*" not in win.windowTitle()
    choose(win.left.chooser, qtbot, "phong")
    qtbot.waitUntil(lambda: win.left.model.name == "phong")
    assert win.windowTitle().startswith("untitled *")
    assert win.action_undo.text() == "&Undo left view: Phong"
    win.action_undo.trigger()
    assert win.left.model.name == "lambert" and win.left.chooser.currentData() == "lambert"
    win.action_redo.trigger()
    assert win.left.model.name == "phong"
    win.save_session(tmp_path / "s.toml")
    assert "*" not in win.windowTitle() and "s.toml" in win.windowTitle()


def test_the_cost_plot_is_readable(make_main_window, qtbot):
    pytest.importorskip("mitsuba")
    win = make_main_window(size=(1300, 740))
    win.action_cost.trigger()
    panel = win.cost_panel
    panel.models.setText("lambert,phong,ward")
    panel.size.setValue(48)
    panel.spp.setValue(4)
    panel.frames.setValue(3)
    panel.start()
    qtbot.waitUntil(lambda: panel.job is None, timeout=300000)
    assert panel.result is not None
    assert win.height() <= 740  # opening the dock did not grow the window
    panel.results.setCurrentWidget(panel.plot)
    QtWidgets.QApplication.processEvents()
    assert panel.plot.height() >= 300
    shown = panel.plot.pixmap().toImage()
    img = shown.convertToFormat(QtGui.QImage.Format_RGB888)
    rgb = np.array(img.constBits()).reshape(img.height(), img.bytesPerLine())
    rgb = rgb[:, : 3 * img.width()].reshape(img.height(), img.width(), 3).astype(int)
    near_blue = np.abs(rgb - (31, 119, 180)).max(axis=-1) <= 16  # tab:blue, antialiased
    assert near_blue.sum() >= 30, near_blue.sum()  # the points drawn, not only the legend's
    for r in range(panel.table.rowCount()):  # every row and every column filled
        for c in range(panel.table.columnCount()):
            assert panel.table.item(r, c).text().strip()
        assert "-" not in panel.table.item(r, 3).text().split("[")[0]  # never negative


RIM = """
import numpy as np
from vislight.models import FloatParam, LightingModel

class Rim(LightingModel):
    name = "rim"
    terms = ("diffuse",)
    params = (PARAMS)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return u_power * max(dot(n, l), 0.0); }"
    def diffuse(self, n, l, v, p):
        return p["power"] * np.maximum(np.sum(n * l, -1), 0)
"""


def test_f5_for_every_change_a_plugin_author_makes(make_main_window, qtbot, tmp_path):
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    rim = plugins / "rim.py"
    both = "FloatParam('power', 0.5, 0.0, 1.0), FloatParam('extra', 0.2, 0.0, 1.0),"
    rim.write_text(RIM.replace("PARAMS", both))
    win = make_main_window(plugin_dirs=[plugins])
    choose(win.right.chooser, qtbot, "rim")
    qtbot.waitUntil(lambda: win.right.model.name == "rim")
    win.model.set_params("right", power=0.7, extra=0.4)
    # A parameter removed: the value that still exists is kept, the other dropped silently.
    rim.write_text(RIM.replace("PARAMS", "FloatParam('power', 0.5, 0.0, 1.0),"))
    win.action_reload.trigger()
    assert win.last_error is None and "models reloaded" in win.statusBar().currentMessage()
    assert set(win.right.params.editors) == {"power"} and win.right.shader.params["power"] == 0.7
    # A syntax error: shown with the file and the line; the status bar says the same.
    rim.write_text(RIM.replace("PARAMS", "FloatParam('power', 0.5, 0.0, 1.0),") + "\ndef (:\n")
    win.action_reload.trigger()
    assert "rim.py" in win.last_error and "line" in win.last_error
    assert "SyntaxError" in win.last_error or "invalid syntax" in win.last_error
    assert win.statusBar().currentMessage() == win.last_error
    assert any("gone" in e and "Lambert" in e for e in win.errors)
    assert win.right.model.name == "lambert"
    # Deleted: the view shows Lambert and says so once.
    rim.unlink()
    win.last_error = None
    win.action_reload.trigger()
    assert win.last_error is None and win.right.model.name == "lambert"
    assert "models reloaded" in win.statusBar().currentMessage()


def test_a_small_window_still_shows_frame_times_and_sliders(make_main_window, qtbot):
    win = make_main_window(size=(500, 350))  # smaller than the window lets itself be
    choose(win.left.chooser, qtbot, "phong")
    qtbot.waitUntil(lambda: win.left.median_frame_ms() is not None, timeout=10000)
    QtWidgets.QApplication.processEvents()
    for view in (win.left, win.right):
        text = f"{view.median_frame_ms() or 0:.1f} ms/frame"
        assert view.status.width() >= view.status.fontMetrics().horizontalAdvance(text), text
    slider = win.left.params.findChildren(QtWidgets.QSlider)[0]
    assert slider.isVisible() and slider.width() >= 60
