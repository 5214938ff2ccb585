"""The display transform and the header's figures as a person sees them: the main window's
own pixels (``QWidget.grab()``), not the arrays behind them."""

from __future__ import annotations

import numpy as np
import pytest
from qt_helpers import choose
from qtpy import QtGui, QtWidgets

from vislight.scene import Light, Scene
from vislight.scene.environment import Environment
from vislight.shaders.compose import CLIPPED_PIXEL_RGB
from vislight.shaders.display import display_encode

#: The flat plane's linear value: Lambert, kd 0.18, one directional light along the view.
GREY = 0.18


def grey_plane() -> Scene:
    """A plane facing the camera and a directional light behind it: every pixel of it is
    ``kd cos 0 = 0.18`` exactly (no ambient, no specular), the background black."""
    s = Scene.single("plane", "lambert", lights=[Light("directional", direction=(0, 0, 1))])
    s.ambient = (0.0, 0.0, 0.0)
    s.subject.material = {"ka": (0.0,) * 3, "kd": (GREY,) * 3, "ks": (0.0,) * 3}
    return s.with_views()


def grab_view(win, view) -> np.ndarray:
    """The part of the main window's grab where ``view``'s render view is (H x W x 3)."""
    QtWidgets.QApplication.processEvents()
    img = win.grab().toImage().convertToFormat(QtGui.QImage.Format_RGB888)
    w, h = img.width(), img.height()
    # a copy: the array must not outlive the QImage's memory
    rows = np.frombuffer(img.constBits(), np.uint8, img.bytesPerLine() * h).reshape(h, -1)
    a = rows[:, : w * 3].reshape(h, w, 3).copy()
    r = win.devicePixelRatioF()
    top_left = view.interactor.mapTo(win, view.interactor.rect().topLeft())
    x0, y0 = round(top_left.x() * r), round(top_left.y() * r)
    return a[y0 : y0 + round(view.interactor.height() * r),
             x0 : x0 + round(view.interactor.width() * r)]  # fmt: skip


def centre(win) -> int:
    """The grab's red channel at the middle of the left view (on the plane)."""
    g = grab_view(win, win.left)
    h, w, _ = g.shape
    patch = g[h // 2 - 2 : h // 2 + 3, w // 2 - 2 : w // 2 + 3].astype(int)
    assert patch.max() - patch.min() <= 1  # flat: one value
    return int(np.median(patch[..., 0]))


def shown(qtbot, win, view, count: int) -> None:
    """Wait for a frame after ``count`` (``view.render_count`` before the change)."""
    qtbot.waitUntil(lambda: view.render_count > count, timeout=5000)


def test_the_screen_shows_linear_grey_through_srgb_linear_and_filmic(make_main_window, qtbot):
    win = make_main_window()
    win.model.open(grey_plane())
    qtbot.wait(100)
    assert centre(win) in (117, 118, 119)  # sRGB: 0.18 is 118/255 (linear would show 46)
    assert win.left.display_label.text() == "sRGB" and win.left.display_label.isVisible()
    n = win.left.render_count
    choose(win.display_transform, qtbot, "linear")  # the Display toolbar
    shown(qtbot, win, win.left, n)
    assert win.model.display_transform == "linear"
    assert centre(win) in (45, 46, 47)
    assert win.display_actions["linear"].isChecked()  # the menu follows
    n = win.left.render_count
    win.display_actions["filmic"].trigger()  # View > Display
    shown(qtbot, win, win.left, n)
    want = round(255 * float(display_encode(np.float32(GREY), "filmic")))
    assert abs(centre(win) - want) <= 1
    assert win.display_transform.currentData() == "filmic"
    # the header names the transform (each view's at its own next frame's end)
    qtbot.waitUntil(
        lambda: all(v.display_label.text() == "filmic (ACES)" for v in win.views.values()),
        timeout=5000,
    )
    # the probe, what is measured, stays linear
    assert win.model.probe((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0)["left"] == pytest.approx(
        (GREY,) * 3, abs=1e-4
    )


def test_filmic_on_screen_is_monotonic_maps_zero_to_zero_and_is_its_twin(make_main_window, qtbot):
    win = make_main_window()
    win.model.open(grey_plane())
    win.model.set_display(transform="filmic")
    values = []
    for ev in range(-6, 6):
        n = win.left.render_count
        win.model.set_display(exposure=2.0**ev)
        shown(qtbot, win, win.left, n)
        values.append(centre(win))
        want = round(255 * float(display_encode(np.float32(GREY), "filmic", 2.0**ev)))
        assert abs(values[-1] - want) <= 1, (ev, values[-1], want)
    assert values == sorted(values) and values[-1] > values[0] + 200
    assert values[-1] < 255  # 0.18 x 32 rolled off, not clipped
    n = win.left.render_count
    win.model.set_material("kd", (0.0, 0.0, 0.0))
    shown(qtbot, win, win.left, n)
    assert centre(win) == 0


def clipped_on_screen(win, view) -> float:
    """The share of the drawn pixels (not the background) that the grab shows marked."""
    g = grab_view(win, view).astype(int)
    bg = np.round(np.asarray(view.renderer.GetBackground()) * 255).astype(int)
    drawn = np.any(g != bg, axis=-1)
    return float(np.all(g == CLIPPED_PIXEL_RGB, axis=-1).sum()) / max(int(drawn.sum()), 1)


def test_the_clipped_badge_is_of_the_picture_shown_after_every_change(make_main_window, qtbot):
    win = make_main_window()
    win.model.set_mesh("sphere")
    win.action_mark_clipped.trigger()
    win.exposure.setValue(2.0)
    qtbot.wait(300)
    view = win.right
    before = view.clipped
    assert before > 0.05 and abs(before - clipped_on_screen(win, view)) < 0.005
    n = view.render_count
    choose(view.chooser, qtbot, "lambert")  # the model: no waiting for a timer
    assert view.model.name == "lambert" and view.render_count > n
    assert abs(view.clipped - clipped_on_screen(win, view)) < 0.005
    assert abs(view.clipped - before) > 0.01  # it changed with the model
    assert f"{100 * view.clipped:.1f} % clipped" in view.status.text()
    # the frame time is of this model's frames only
    assert len(view.frame_ms) <= view.render_count - n
    n = view.render_count
    win.exposure.setValue(-2.0)  # nothing over 1: no badge, no mark
    shown(qtbot, win, view, n)
    assert view.clipped == 0.0 and clipped_on_screen(win, view) == 0.0
    assert "clipped" not in view.status.text()
    n = view.render_count
    win.model.set_lights([Light("directional", direction=(0, 0, 1), intensity=40.0)])
    shown(qtbot, win, view, n)
    assert view.clipped > 0.5 and abs(view.clipped - clipped_on_screen(win, view)) < 0.005


def corner(win, view) -> np.ndarray:
    """The grab's pixel near the top left corner of ``view`` (the background there)."""
    return grab_view(win, view)[8, 8].astype(int)


def test_the_background_colour_and_the_environment_behind_go_through_the_transform(
    make_main_window, qtbot
):
    win = make_main_window()
    scene = grey_plane()
    scene.background = (GREY, GREY, GREY)
    win.model.open(scene)
    qtbot.wait(100)
    assert np.abs(corner(win, win.left) - 118).max() <= 1  # sRGB, as the PNG has it
    n = win.left.render_count
    win.model.set_display(transform="linear")
    shown(qtbot, win, win.left, n)
    assert np.abs(corner(win, win.left) - 46).max() <= 1
    n = win.left.render_count
    win.model.set_environment(Environment(color=(GREY, GREY, GREY), background=True))
    shown(qtbot, win, win.left, n)
    assert win.left.scene_view.environment_view.background_visible
    assert np.abs(corner(win, win.left) - 46).max() <= 1
    n = win.left.render_count
    win.model.set_display(transform="srgb")
    shown(qtbot, win, win.left, n)
    assert np.abs(corner(win, win.left) - 118).max() <= 1


def test_the_app_takes_display_on_the_command_line(tmp_path):
    """``vislight --display linear --screenshot-views``: the views through that transform,
    the default sRGB; the two pictures' pixels related by the twin across the tones."""
    import os
    import subprocess
    import sys

    def read_png(path) -> np.ndarray:
        img = QtGui.QImage(str(path)).convertToFormat(QtGui.QImage.Format_RGB888)
        w, h = img.width(), img.height()
        rows = np.frombuffer(img.constBits(), np.uint8, img.bytesPerLine() * h).reshape(h, -1)
        return rows[:, : w * 3].reshape(h, w, 3).copy()

    env = dict(os.environ, HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path),
               XDG_STATE_HOME=str(tmp_path))  # fmt: skip
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    shots = {}
    for display in ("srgb", "linear"):
        prefix = tmp_path / display
        extra = [] if display == "srgb" else ["--display", display]
        proc = subprocess.run(
            ["xvfb-run", "-a", "-s", "-screen 0 1366x768x24", exe, "--mesh", "sphere",
             "--screenshot-views", str(prefix), *extra],
            capture_output=True, text=True, timeout=300, env=env,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        shots[display] = read_png(tmp_path / f"{display}-left.png").astype(int)
    srgb, linear = shots["srgb"], shots["linear"]
    assert srgb.shape == linear.shape
    tones = (linear > 20) & (linear < 240)
    assert tones.sum() > 2000
    want = np.round(display_encode(linear[tones] / 255.0, "srgb") * 255)
    assert np.abs(srgb[tones] - want).max() <= 4  # 8-bit linear input: a step is up to ~3
    assert (srgb[tones] - linear[tones]).min() > 0  # mid-tones lifted
