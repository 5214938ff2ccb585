"""pytest-qt helpers for the app's tests (run under Xvfb by pytest-xvfb): the make_main_window
fixture (registered by the conftest.py of tests/ui and tests/reliability) and what the tests
do with widgets."""

from __future__ import annotations

import numpy as np
import pytest
from qtpy import QtCore, QtGui, QtWidgets

pytest.importorskip("pytestqt")


@pytest.fixture
def make_main_window(qtbot, tmp_path):
    """Build main windows (like napari's ``make_napari_viewer``) and close them cleanly.

    Each window gets its own settings file and autosave path. The test fails
    if VTK reported errors nobody collected, or if a window was left open.
    """
    from qtpy import QtCore, QtWidgets

    from vislight.render import vtkerrors
    from vislight.ui import inputs
    from vislight.ui.main_window import QtMainWindow

    inputs.install()  # as vislight's own start does (vislight.ui.launch)
    vtkerrors.install()
    vtkerrors.drain()
    windows = []

    def make(size=(1100, 640), **kwargs):
        n = len(windows)
        kwargs.setdefault(
            "settings",
            QtCore.QSettings(str(tmp_path / f"settings{n}.ini"), QtCore.QSettings.IniFormat),
        )
        kwargs.setdefault("autosave_dir", tmp_path / "autosave")
        kwargs.setdefault("user_plugins", False)
        win = QtMainWindow(**kwargs)
        qtbot.addWidget(win)
        win.resize(*size)
        win.show()
        qtbot.waitExposed(win)
        qtbot.wait(50)  # let the layout settle before the first read-back
        win.model.set_view("front")
        windows.append(win)
        return win

    yield make
    for w in windows:
        w.close()
    QtWidgets.QApplication.processEvents()
    errors = [m for m in vtkerrors.drain() if "ERROR" in m or "error" in m]
    assert not errors, "VTK reported errors:\n" + "\n".join(e[:500] for e in errors)
    leaked = [w for w in QtWidgets.QApplication.topLevelWidgets() if w.isVisible()]
    assert not leaked, f"windows left open: {leaked}"


def image(view) -> np.ndarray:
    """The view's pixels read back from its render window (float, 0..1)."""
    return view.screenshot().astype(np.float64) / 255.0


def choose(combo, qtbot, data):
    """Pick an item of a combo box as a user does: open the list, click the item."""
    from qtpy import QtCore

    target = combo.findData(data)
    if target < 0:
        target = combo.findText(data)
    assert target >= 0, f"{data!r} not offered"
    combo.showPopup()
    view = combo.view()
    qtbot.waitUntil(view.isVisible)
    index = view.model().index(target, combo.modelColumn(), view.rootIndex())
    view.scrollTo(index)
    rect = view.visualRect(index)
    qtbot.mouseClick(view.viewport(), QtCore.Qt.LeftButton, pos=rect.center())
    qtbot.waitUntil(lambda: not view.isVisible())


def others(win):
    """The document's objects other than the compared one."""
    s = win.model.scene
    return [o for o in s.objects if o is not s.subject]


def others_shown(view):
    """A view's objects other than the compared one."""
    sv = view.scene_view
    return [o for o in sv.objects if o is not sv.subject]


def send_mouse(widget, kind, pos, button=QtCore.Qt.LeftButton):
    types = {
        "press": QtCore.QEvent.MouseButtonPress,
        "move": QtCore.QEvent.MouseMove,
        "release": QtCore.QEvent.MouseButtonRelease,
    }
    buttons = QtCore.Qt.NoButton if kind == "release" else button
    p = QtCore.QPointF(*pos)
    ev = QtGui.QMouseEvent(
        types[kind],
        p,
        widget.mapToGlobal(p),
        button if kind != "move" else QtCore.Qt.NoButton,
        buttons,
        QtCore.Qt.NoModifier,
    )
    QtWidgets.QApplication.sendEvent(widget, ev)


def drag_mouse(widget, start, end, steps=5, button=QtCore.Qt.LeftButton):
    send_mouse(widget, "press", start, button)
    for i in range(1, steps + 1):
        t = i / steps
        send_mouse(
            widget,
            "move",
            (start[0] + (end[0] - start[0]) * t, start[1] + (end[1] - start[1]) * t),
            button,
        )
    send_mouse(widget, "release", end, button)
