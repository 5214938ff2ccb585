"""How the app's inputs take the keyboard and the wheel: one policy for every widget.

:func:`install` puts :class:`InputPolicy` on the application (``vislight`` does, where it makes
the application: :mod:`vislight.ui.launch`; a program that builds the main window itself calls
it), so every spin box, combo box and slider follows it, those of panels built later (a model's
parameters, the BRDF dock) included:

* **A number box keeps what is typed.** Every spin box commits when editing finishes
  (Enter, leaving the box, an arrow or step), never on each key: its ``valueChanged`` is not
  emitted mid-typing, so the app cannot commit ``0`` of ``0.1`` and rewrite the box to
  ``0.000`` under the cursor (Qt's ``keyboardTracking`` off). Sliders stay live.
* **The wheel changes only the input that has keyboard focus.** Spin boxes, combo boxes and
  sliders take focus by a click or Tab, never by the wheel (``Qt.StrongFocus``); a wheel over
  one without focus goes to the scroll area it is in, so scrolling a panel only scrolls it
  (the behaviour of Qt Creator's and Blender's property panels).
"""

from __future__ import annotations

from qtpy import QtCore, QtGui, QtWidgets

__all__ = ["InputPolicy", "install", "apply", "WHEEL_GUARDED"]

#: Inputs the wheel changes only when they have keyboard focus (scroll bars are not inputs).
WHEEL_GUARDED = (QtWidgets.QAbstractSpinBox, QtWidgets.QComboBox, QtWidgets.QSlider)


def apply(widget: QtWidgets.QWidget) -> None:
    """Give one widget the policy: spin boxes commit on editing finished, wheel-guarded
    inputs take focus only by click or Tab (no other widget is changed)."""
    if isinstance(widget, QtWidgets.QAbstractSpinBox):
        widget.setKeyboardTracking(False)
    if isinstance(widget, WHEEL_GUARDED):
        policy = widget.focusPolicy()
        if (policy & QtCore.Qt.WheelFocus) == QtCore.Qt.WheelFocus:
            widget.setFocusPolicy(QtCore.Qt.StrongFocus)


def _scroll_area(widget: QtWidgets.QWidget) -> QtWidgets.QAbstractScrollArea | None:
    """The nearest scroll area ``widget`` is in, or None."""
    w = widget.parentWidget()
    while w is not None and not isinstance(w, QtWidgets.QAbstractScrollArea):
        w = w.parentWidget()
    return w


def _pass_on(widget: QtWidgets.QWidget, event: QtGui.QWheelEvent) -> None:
    """Send the wheel ``event`` over ``widget`` to the viewport of its scroll area instead."""
    area = _scroll_area(widget)
    if area is None:
        return
    viewport = area.viewport()
    where = QtCore.QPointF(viewport.mapFromGlobal(event.globalPosition().toPoint()))
    moved = QtGui.QWheelEvent(
        where, event.globalPosition(), event.pixelDelta(), event.angleDelta(),
        event.buttons(), event.modifiers(), event.phase(), event.inverted(), event.source(),
    )  # fmt: skip
    QtWidgets.QApplication.sendEvent(viewport, moved)


class InputPolicy(QtCore.QObject):
    """The application's event filter of the policy (see the module): each widget gets it when
    Qt first polishes it; a wheel over an unfocused input is passed to its scroll area."""

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        kind = event.type()
        if kind == QtCore.QEvent.Polish and isinstance(obj, QtWidgets.QWidget):
            apply(obj)
        elif kind == QtCore.QEvent.Wheel and isinstance(obj, WHEEL_GUARDED) and not obj.hasFocus():
            _pass_on(obj, event)
            event.accept()
            return True  # handled: neither the input nor (Qt's propagation) its parents see it
        return False


NAME = "vislight_input_policy"


def install(app: QtWidgets.QApplication | None = None) -> InputPolicy:
    """Put the policy on ``app`` (default: the running application) once, and give it to the
    widgets that already exist; returns the filter."""
    app = app if app is not None else QtWidgets.QApplication.instance()
    policy = app.findChild(QtCore.QObject, NAME)
    if policy is None:
        policy = InputPolicy(app)
        policy.setObjectName(NAME)
        app.installEventFilter(policy)
        for widget in app.allWidgets():
            apply(widget)
    return policy
