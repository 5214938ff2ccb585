"""Inputs keep what was typed, and the wheel changes only the input with keyboard focus
(vislight/ui/inputs.py), in the real window."""

from __future__ import annotations

import pytest
from qtpy import QtCore, QtGui, QtWidgets
from qtpy.QtTest import QTest

from vislight.scene.environment import Environment
from vislight.ui import inputs


def wheel(widget: QtWidgets.QWidget, notches: int = -1) -> None:
    """A wheel turn of ``notches`` (negative: towards the user, scrolling down) over the middle
    of ``widget``."""
    p = QtCore.QPointF(widget.width() / 2, widget.height() / 2)
    ev = QtGui.QWheelEvent(
        p, QtCore.QPointF(widget.mapToGlobal(p.toPoint())), QtCore.QPoint(0, 0),
        QtCore.QPoint(0, 120 * notches), QtCore.Qt.NoButton, QtCore.Qt.NoModifier,
        QtCore.Qt.NoScrollPhase, False,
    )  # fmt: skip
    QtWidgets.QApplication.sendEvent(widget, ev)


def undo_depth(win) -> int:
    """How many changes the app's undo stack holds."""
    return len(win.model.history._undo)


def focus(qtbot, widget: QtWidgets.QWidget) -> None:
    """Give ``widget`` keyboard focus (its window active first, as a click would make it)."""
    win = widget.window()
    win.activateWindow()
    qtbot.waitUntil(win.isActiveWindow)
    widget.setFocus(QtCore.Qt.OtherFocusReason)
    qtbot.waitUntil(widget.hasFocus)


def type_into(qtbot, box: QtWidgets.QAbstractSpinBox, text: str) -> None:
    focus(qtbot, box)
    box.selectAll()
    QTest.keyClicks(box, text)


@pytest.mark.parametrize("text, value", [("0.1", 0.1), ("0.25", 0.25), ("12", 12.0)])
def test_typing_into_the_environment_intensity_gives_what_was_typed(
    make_main_window, qtbot, text, value
):
    win = make_main_window()
    win.model.set_environment(Environment("constant"))
    box = win.scene_panel.environment.intensity
    undo = undo_depth(win)
    type_into(qtbot, box, text)
    qtbot.wait(50)
    # Mid-typing nothing is committed and the box shows what was typed.
    assert box.lineEdit().text() == text
    assert win.model.scene.environment.intensity == 1.0
    assert undo_depth(win) == undo
    QTest.keyClick(box, QtCore.Qt.Key_Return)
    qtbot.wait(50)
    assert win.model.scene.environment.intensity == pytest.approx(value)
    assert undo_depth(win) == undo + 1  # one change, the typed value


def test_leaving_a_number_box_commits_what_was_typed(make_main_window, qtbot):
    win = make_main_window()
    win.model.set_environment(Environment("constant"))
    box = win.scene_panel.environment.intensity
    type_into(qtbot, box, "0.5")
    focus(qtbot, win.scene_panel.environment.source)  # focus out: editing finished
    qtbot.waitUntil(lambda: win.model.scene.environment.intensity == pytest.approx(0.5))


def scene_scroll(win) -> QtWidgets.QScrollBar:
    area = win.scene_dock.widget()
    assert isinstance(area, QtWidgets.QScrollArea)
    return area.verticalScrollBar()


def test_a_wheel_over_an_unfocused_combo_scrolls_the_panel_and_changes_nothing(
    make_main_window, qtbot
):
    win = make_main_window(size=(1100, 560))  # the scene panel is taller than its dock
    bar = scene_scroll(win)
    assert bar.maximum() > 0
    kind = win.scene_panel.lights.kind
    win.left.interactor.setFocus()
    assert not kind.hasFocus()
    before_kind, before_undo = kind.currentText(), undo_depth(win)
    lights = list(win.model.scene.lights)
    scrolled = bar.value()
    wheel(kind, -1)
    qtbot.wait(20)
    assert kind.currentText() == before_kind
    assert list(win.model.scene.lights) == lights
    assert undo_depth(win) == before_undo
    assert bar.value() > scrolled  # the panel scrolled instead


def test_a_wheel_over_unfocused_spin_boxes_and_sliders_scrolls_instead(make_main_window, qtbot):
    win = make_main_window(size=(1100, 560))
    bar = scene_scroll(win)
    win.left.interactor.setFocus()
    panel = win.scene_panel
    undo = undo_depth(win)
    slider = panel.findChild(QtWidgets.QSlider)  # the ambient light's
    for w in (panel.lights.findChild(QtWidgets.QDoubleSpinBox), slider):
        assert w is not None and not w.hasFocus()
        value, scrolled = w.value(), bar.value()
        wheel(w, -1 if bar.value() < bar.maximum() else 1)
        assert w.value() == value
        assert bar.value() != scrolled
    assert undo_depth(win) == undo


def test_the_focused_input_takes_the_wheel(make_main_window, qtbot):
    win = make_main_window(size=(1100, 560))
    kind = win.scene_panel.lights.kind
    focus(qtbot, kind)
    before, scrolled = kind.currentIndex(), scene_scroll(win).value()
    wheel(kind, -1)
    assert kind.currentIndex() == before + 1
    assert win.model.scene.lights[0].kind == kind.currentText()  # an edit like a click's
    assert scene_scroll(win).value() == scrolled


def test_every_input_of_the_window_follows_the_policy(make_main_window, qtbot):
    """Panels built later (the BRDF dock, a model's parameters) too."""
    win = make_main_window()
    win.action_brdf.trigger()
    win.cost_dock.show()
    win.model.set_model("left", "phong")
    qtbot.wait(100)
    spins = win.findChildren(QtWidgets.QAbstractSpinBox)
    assert len(spins) > 15
    assert [s.objectName() or s for s in spins if s.keyboardTracking()] == []
    guarded = [w for t in inputs.WHEEL_GUARDED for w in win.findChildren(t)]
    wheel_focus = [
        w for w in guarded if (w.focusPolicy() & QtCore.Qt.WheelFocus) == QtCore.Qt.WheelFocus
    ]
    assert wheel_focus == []
    win.cost_dock.hide()
    win.action_brdf.trigger()
