"""A parameter panel generated from a schema (model parameters, material colours).

Numbers get a slider and a spin box (range, step and unit from the schema, the
description as tooltip; logarithmic sliders for ``log`` parameters), colours a
colour button, bools a check box, choices a combo box (one that filters as you type for
a long list). Double-clicking a parameter's label or pressing its reset button restores
the default.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from qtpy import QtCore, QtGui, QtWidgets

from vislight.models.schema import LONG_CHOICES, Param

__all__ = ["QtParamPanel", "QtColorButton", "QtChoiceBox"]

_SLIDER_STEPS = 1000


def _to_qcolor(rgb: Sequence[float]) -> QtGui.QColor:
    peak = max(1.0, *rgb)
    c = [max(0.0, min(1.0, v / peak)) for v in rgb]
    return QtGui.QColor.fromRgbF(*c)


class QtColorButton(QtWidgets.QPushButton):
    """A button showing a linear RGB colour; click to pick another."""

    colorChanged = QtCore.Signal(tuple)

    def __init__(self, rgb: Sequence[float] = (1.0, 1.0, 1.0), parent=None) -> None:
        super().__init__(parent)
        self.setFixedSize(44, 22)
        self._rgb = tuple(float(c) for c in rgb)
        self.clicked.connect(self._pick)
        self._refresh()

    def rgb(self) -> tuple[float, float, float]:
        return self._rgb  # type: ignore[return-value]

    def set_rgb(self, rgb: Sequence[float], emit: bool = False) -> None:
        rgb = tuple(float(c) for c in rgb)
        changed = rgb != self._rgb
        self._rgb = rgb
        self._refresh()
        if emit and changed:
            self.colorChanged.emit(rgb)

    def _refresh(self) -> None:
        c = _to_qcolor(self._rgb)
        text = ",".join(f"{v:.2f}" for v in self._rgb)
        self.setStyleSheet(f"background-color: {c.name()}; border: 1px solid #666;")
        self.setToolTip(f"linear RGB {text}; click to change")

    def _pick(self) -> None:
        c = QtWidgets.QColorDialog.getColor(_to_qcolor(self._rgb), self, "Pick a colour")
        if c.isValid():
            self.set_rgb((c.redF(), c.greenF(), c.blueF()), emit=True)


class _ResetLabel(QtWidgets.QLabel):
    doubleClicked = QtCore.Signal()

    def mouseDoubleClickEvent(self, event) -> None:  # noqa: N802 - Qt API
        self.doubleClicked.emit()
        super().mouseDoubleClickEvent(event)


class _NumberEditor(QtWidgets.QWidget):
    """Slider + spin box for one float or int parameter."""

    valueChanged = QtCore.Signal(object)

    def __init__(self, p: Param, parent=None) -> None:
        super().__init__(parent)
        self.p = p
        lay = QtWidgets.QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.slider = QtWidgets.QSlider(QtCore.Qt.Horizontal)
        self.slider.setRange(0, _SLIDER_STEPS)
        self.slider.setMinimumWidth(60)  # a slider squeezed to nothing looks like a checkbox
        if p.type == "int":
            self.spin: QtWidgets.QAbstractSpinBox = QtWidgets.QSpinBox()
            self.spin.setRange(int(p.min), int(p.max))
            self.spin.setSingleStep(int(p.step or 1))
            if p.max - p.min <= _SLIDER_STEPS:
                self.slider.setRange(int(p.min), int(p.max))
        else:
            self.spin = QtWidgets.QDoubleSpinBox()
            step = p.step or (p.max - p.min) / 100.0
            decimals = max(2, min(6, int(math.ceil(-math.log10(step))) + 1)) if step > 0 else 4
            if p.min > 0:
                decimals = max(decimals, min(6, int(math.ceil(-math.log10(p.min)))))
            self.spin.setDecimals(decimals)
            self.spin.setRange(p.min, p.max)
            self.spin.setSingleStep(step)
        if p.unit:
            self.spin.setSuffix(f" {p.unit}")
        self.spin.setKeyboardTracking(False)
        self.spin.setMinimumWidth(90)
        lay.addWidget(self.slider, 1)
        lay.addWidget(self.spin)
        self._block = False
        self._value: Any = p.default  # exact; the spin box shows it rounded
        self.slider.valueChanged.connect(self._from_slider)
        self.spin.valueChanged.connect(self._from_spin)

    # slider position <-> value
    def slider_to_value(self, pos: int) -> float:
        p = self.p
        if p.type == "int" and self.slider.maximum() == int(p.max):
            return pos
        t = pos / _SLIDER_STEPS
        if p.log:
            lo, hi = self._log_range()
            v = self._from_log(lo + t * (hi - lo))
        else:
            v = p.min + t * (p.max - p.min)
        if p.type == "int":
            return int(round(v))
        if p.step:
            v = p.min + round((v - p.min) / p.step) * p.step if not p.log else v
        return min(max(v, p.min), p.max)

    def value_to_slider(self, v: float) -> int:
        p = self.p
        if p.type == "int" and self.slider.maximum() == int(p.max):
            return int(v)
        if p.max == p.min:
            return 0
        if p.log:
            lo, hi = self._log_range()
            t = (self._to_log(max(v, p.min)) - lo) / (hi - lo)
        else:
            t = (v - p.min) / (p.max - p.min)
        return int(round(t * _SLIDER_STEPS))

    # log sliders: log(x), or log(1 + x) when the range starts at 0
    def _to_log(self, v: float) -> float:
        return math.log1p(v) if self.p.min == 0 else math.log(v)

    def _from_log(self, t: float) -> float:
        return math.expm1(t) if self.p.min == 0 else math.exp(t)

    def _log_range(self) -> tuple[float, float]:
        return self._to_log(self.p.min), self._to_log(self.p.max)

    def value(self) -> Any:
        return self._value

    def _clamp(self, v: float) -> Any:
        v = min(max(v, self.p.min), self.p.max)
        return int(round(v)) if self.p.type == "int" else float(v)

    def set_value(self, v: Any) -> None:
        self._value = self._clamp(v)
        self._block = True
        try:
            self.spin.setValue(self._value)
            self.slider.setValue(self.value_to_slider(self._value))
        finally:
            self._block = False

    def _from_slider(self, pos: int) -> None:
        if self._block:
            return
        self._value = self._clamp(self.slider_to_value(pos))
        self._block = True
        self.spin.setValue(self._value)
        self._block = False
        self.valueChanged.emit(self._value)

    def _from_spin(self, v: float) -> None:
        if self._block:
            return
        self._value = self._clamp(v)
        self._block = True
        self.slider.setValue(self.value_to_slider(self._value))
        self._block = False
        self.valueChanged.emit(self._value)


class QtChoiceBox(QtWidgets.QComboBox):
    """A combo box for a long choice list (the measured materials): type part of a name to
    filter the list (case-insensitive, anywhere in the name), pick or press Enter to choose.

    ``value()`` is always one of the choices (text typed that names none is put back);
    ``chosen(str)`` is emitted when another choice becomes current.
    """

    chosen = QtCore.Signal(str)

    def __init__(self, choices: Sequence[str], parent=None) -> None:
        super().__init__(parent)
        self.addItems(list(choices))
        self.setEditable(True)
        self.setInsertPolicy(QtWidgets.QComboBox.NoInsert)
        self.setMaxVisibleItems(20)
        completer = self.completer()
        completer.setFilterMode(QtCore.Qt.MatchContains)
        completer.setCaseSensitivity(QtCore.Qt.CaseInsensitive)
        completer.setCompletionMode(QtWidgets.QCompleter.PopupCompletion)
        self.currentIndexChanged.connect(self._changed)
        self.lineEdit().editingFinished.connect(self._restore)
        self.lineEdit().setPlaceholderText("type to filter")

    def value(self) -> str:
        return self.itemText(self.currentIndex())

    def set_value(self, value: str) -> None:
        i = self.findText(value, QtCore.Qt.MatchExactly)
        if i >= 0:
            self.setCurrentIndex(i)
        self._restore()

    def _changed(self, index: int) -> None:
        if index >= 0:
            self.chosen.emit(self.itemText(index))

    def _restore(self) -> None:
        i = self.findText(self.lineEdit().text(), QtCore.Qt.MatchExactly)
        if i >= 0 and i != self.currentIndex():
            self.setCurrentIndex(i)
        elif self.lineEdit().text() != self.value():
            self.lineEdit().setText(self.value())


class QtParamPanel(QtWidgets.QWidget):
    """Editors for a list of :class:`~vislight.models.schema.Param`.

    Signals
    -------
    valueChanged(str, object)
        A parameter's name and its new (valid) value.
    """

    valueChanged = QtCore.Signal(str, object)

    def __init__(
        self, params: Sequence[Param] = (), values: dict | None = None, parent=None
    ) -> None:
        super().__init__(parent)
        self._form = QtWidgets.QFormLayout(self)
        self._form.setContentsMargins(4, 4, 4, 4)
        self._form.setFieldGrowthPolicy(QtWidgets.QFormLayout.AllNonFixedFieldsGrow)
        self.editors: dict[str, QtWidgets.QWidget] = {}
        self.params: tuple[Param, ...] = ()
        self.note: QtWidgets.QLabel | None = None
        self.set_params(params, values)

    def set_params(
        self, params: Sequence[Param], values: dict | None = None, note: str = ""
    ) -> None:
        """Rebuild the editors for another schema; ``note`` (if any) is a line above them (what
        of the material the model ignores, :func:`vislight.models.material_use.material_note`)."""
        while self._form.rowCount():
            self._form.removeRow(0)
        self.editors = {}
        self.params = tuple(params)
        values = values or {}
        self.note = None
        if note:
            self.note = QtWidgets.QLabel(note)
            self.note.setObjectName("params_note")
            self.note.setWordWrap(True)
            self._form.addRow(self.note)
        if not self.params:
            self._form.addRow(QtWidgets.QLabel("<i>no parameters</i>"))
        for p in self.params:
            self._add_row(p, values.get(p.name, p.default))

    def _add_row(self, p: Param, value: Any) -> None:
        label = _ResetLabel(p.name)
        tip = p.description or p.name
        if p.type in ("float", "int"):
            tip += f"\nrange [{p.min:g}, {p.max:g}]" + (f" {p.unit}" if p.unit else "")
        tip += f"\ndefault {p.default}\ndouble-click to reset"
        label.setToolTip(tip)
        if p.type in ("float", "int"):
            ed: QtWidgets.QWidget = _NumberEditor(p)
            ed.set_value(value)
            ed.valueChanged.connect(lambda v, n=p.name: self.valueChanged.emit(n, v))
        elif p.type == "bool":
            ed = QtWidgets.QCheckBox()
            ed.setChecked(bool(value))
            ed.toggled.connect(lambda v, n=p.name: self.valueChanged.emit(n, bool(v)))
        elif p.type == "color":
            ed = QtColorButton(value)
            ed.colorChanged.connect(lambda v, n=p.name: self.valueChanged.emit(n, tuple(v)))
        elif p.type == "choice" and len(p.choices) > LONG_CHOICES:
            ed = QtChoiceBox(p.choices)
            ed.set_value(value)
            ed.chosen.connect(lambda v, n=p.name: self.valueChanged.emit(n, v))
        elif p.type == "choice":
            ed = QtWidgets.QComboBox()
            ed.addItems(list(p.choices))
            ed.setCurrentText(value)
            ed.currentTextChanged.connect(lambda v, n=p.name: self.valueChanged.emit(n, v))
        else:  # pragma: no cover - the schema rejects unknown types
            raise TypeError(p.type)
        ed.setToolTip(tip)
        ed.setObjectName(f"param_{p.name}")
        reset = QtWidgets.QToolButton()
        reset.setText("\u21ba")
        reset.setToolTip(f"reset {p.name} to {p.default}")
        reset.setObjectName(f"reset_{p.name}")
        reset.clicked.connect(lambda _=False, n=p.name: self.reset(n))
        label.doubleClicked.connect(lambda n=p.name: self.reset(n))
        row = QtWidgets.QWidget()
        lay = QtWidgets.QHBoxLayout(row)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(ed, 1)
        lay.addWidget(reset)
        self._form.addRow(label, row)
        self.editors[p.name] = ed

    def value(self, name: str) -> Any:
        ed = self.editors[name]
        if isinstance(ed, _NumberEditor):
            return ed.value()
        if isinstance(ed, QtWidgets.QCheckBox):
            return ed.isChecked()
        if isinstance(ed, QtColorButton):
            return ed.rgb()
        if isinstance(ed, QtChoiceBox):
            return ed.value()
        return ed.currentText()

    def values(self) -> dict[str, Any]:
        return {n: self.value(n) for n in self.editors}

    def set_value(self, name: str, value: Any, emit: bool = True) -> None:
        """Set an editor's value (emits ``valueChanged`` if it changed and ``emit``)."""
        ed = self.editors[name]
        old = self.value(name)
        ed.blockSignals(True)
        try:
            if isinstance(ed, _NumberEditor):
                ed.set_value(value)
            elif isinstance(ed, QtWidgets.QCheckBox):
                ed.setChecked(bool(value))
            elif isinstance(ed, QtColorButton):
                ed.set_rgb(value)
            elif isinstance(ed, QtChoiceBox):
                ed.set_value(value)
            else:
                ed.setCurrentText(value)
        finally:
            ed.blockSignals(False)
        if emit and self.value(name) != old:
            self.valueChanged.emit(name, self.value(name))

    def reset(self, name: str) -> None:
        p = next(p for p in self.params if p.name == name)
        self.set_value(name, p.default)
