"""A measured material looks like its measurement on screen: on the textured planet it is the
same picture as on the untextured planet (the window's grab, pixel for pixel), and the
parameter panel says what of the material it ignores."""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtGui

from vislight.app.materials import show_measured


def _grab(win, qtbot, side: str = "left") -> np.ndarray:
    """The window's grab (``QWidget.grab()``) where ``side``'s view is, RGB uint8, once the
    window's layout has settled (a parameter panel grows to its new model's rows a few event
    loop turns after the model changes, and the views give it the room)."""
    view = win.views[side].interactor
    for _ in range(30):
        size = view.size()
        qtbot.wait(150)
        if view.size() == size:
            break
    win.views[side].render_now()
    img = win.grab().toImage().convertToFormat(QtGui.QImage.Format_RGB888)
    w, h = img.width(), img.height()
    rows = np.frombuffer(img.constBits(), np.uint8, count=img.bytesPerLine() * h)
    g = rows.reshape(h, img.bytesPerLine())[:, : 3 * w].reshape(h, w, 3)
    top_left = view.mapTo(win, QtCore.QPoint(0, 0))
    x, y = top_left.x(), top_left.y()
    return g[y : y + view.height(), x : x + view.width()].astype(int)


def test_a_measured_material_on_the_textured_planet_is_the_untextured_planets(
    make_main_window, qtbot
):
    win = make_main_window()
    win.model.set_mesh("planet")
    win.model.set_material("kd", (0.3, 0.6, 0.9))
    win.model.set_display(exposure=4.0)
    assert win.model.scene.subject.has_texture("diffuse")
    # a model that uses the textures: the grab sees them
    lambert = _grab(win, qtbot)
    win.model.set_textures(None, None)
    assert np.abs(_grab(win, qtbot) - lambert).max() > 40
    win.model.set_textures("auto", "auto")
    show_measured(win.model, "left", "gold-metallic-paint")
    textured = _grab(win, qtbot)
    win.model.set_textures(None, None)
    win.model.set_material("kd", (1.0, 1.0, 1.0))
    plain = _grab(win, qtbot)
    lit = plain.max(-1) > 20
    assert lit.mean() > 0.1, lit.mean()
    # gold: red above green above blue where it is lit, and not clipped everywhere
    mean = plain[lit].mean(0)
    assert mean[0] > mean[1] > mean[2] and (plain[lit] < 250).all(-1).mean() > 0.5
    off = np.abs(textured - plain).max(-1)
    assert off.max() <= 1, f"{(off > 1).mean():.4f} of the view's pixels differ, by {off.max()}"
    note = win.views["left"].params.note
    assert note is not None and note.isVisible()
    assert "kd, ks, diffuse texture and specular map do not scale it" in note.text()
    win.model.set_model("left", "lambert")
    assert win.views["left"].params.note is None
