"""The lights editor: add and remove lights, edit the selected one."""

from __future__ import annotations

from collections.abc import Sequence

from qtpy import QtCore, QtWidgets

from vislight.scene.lights import LIGHT_KINDS, Light, LightError
from vislight.ui.params import QtColorButton

__all__ = ["QtLightsPanel", "Vec3Editor"]


def _spin(
    lo: float, hi: float, step: float, decimals: int = 3, value: float = 0.0
) -> QtWidgets.QDoubleSpinBox:
    s = QtWidgets.QDoubleSpinBox()
    s.setRange(lo, hi)
    s.setSingleStep(step)
    s.setDecimals(decimals)
    s.setValue(value)
    s.setKeyboardTracking(False)
    return s


class Vec3Editor(QtWidgets.QWidget):
    changed = QtCore.Signal()

    def __init__(self, lo=-1e6, hi=1e6, step=0.1) -> None:
        super().__init__()
        lay = QtWidgets.QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.spins = [_spin(lo, hi, step) for _ in range(3)]
        for s, axis in zip(self.spins, "xyz"):
            s.setPrefix(f"{axis} ")
            s.setMinimumWidth(52)
            s.setButtonSymbols(QtWidgets.QAbstractSpinBox.NoButtons)
            s.setToolTip(axis)
            s.valueChanged.connect(lambda _v: self.changed.emit())
            lay.addWidget(s)

    def value(self) -> tuple[float, float, float]:
        return tuple(s.value() for s in self.spins)  # type: ignore[return-value]

    def set_value(self, v: Sequence[float]) -> None:
        for s, c in zip(self.spins, v):
            s.blockSignals(True)
            s.setValue(float(c))
            s.blockSignals(False)


class QtLightsPanel(QtWidgets.QWidget):
    """A list of lights with an editor for the selected one.

    Signals
    -------
    lightsChanged(list)
        The whole (valid) list of :class:`~vislight.scene.lights.Light` after an edit.
    shadowsChanged(list)
        The user switched a light's shadows: one flag per light.
    """

    lightsChanged = QtCore.Signal(list)
    shadowsChanged = QtCore.Signal(list)
    error = QtCore.Signal(str)

    def __init__(self, lights: Sequence[Light] = (), parent=None) -> None:
        super().__init__(parent)
        self._lights: list[Light] = list(lights)
        self._resolved: list[Light] = list(lights)
        outer = QtWidgets.QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 0)
        row = QtWidgets.QHBoxLayout()
        self.list = QtWidgets.QListWidget()
        self.list.setMaximumHeight(90)
        self.list.setObjectName("lights_list")
        row.addWidget(self.list, 1)
        buttons = QtWidgets.QVBoxLayout()
        self.add_button = QtWidgets.QPushButton("Add")
        self.add_button.setObjectName("add_light")
        self.add_button.setToolTip("add a point light")
        self.remove_button = QtWidgets.QPushButton("Remove")
        self.remove_button.setObjectName("remove_light")
        buttons.addWidget(self.add_button)
        buttons.addWidget(self.remove_button)
        buttons.addStretch(1)
        row.addLayout(buttons)
        outer.addLayout(row)

        form = QtWidgets.QFormLayout()
        self.kind = QtWidgets.QComboBox()
        self.kind.addItems(list(LIGHT_KINDS))
        self.kind.setObjectName("light_kind")
        self.auto_position = QtWidgets.QCheckBox("auto")
        self.auto_position.setToolTip(
            "above, left of and in front of the object at three times its radius"
        )
        self.position = Vec3Editor()
        self.direction = Vec3Editor(step=0.05)
        self.aim = QtWidgets.QCheckBox("aim")
        self.aim.setToolTip("aim the spot at the object's centre")
        self.color = QtColorButton()
        self.intensity = _spin(0.0, 1e4, 0.1, 3, 1.0)
        self.cutoff = _spin(0.0, 90.0, 1.0, 1, 30.0)
        self.cutoff.setSuffix(" \u00b0")
        self.exponent = _spin(0.0, 1000.0, 0.5, 2, 1.0)
        self.attenuate = QtWidgets.QCheckBox("attenuation 1/(c + l d + q d\u00b2)")
        self.attenuation = Vec3Editor(0.0, 1e3, 0.05)
        for s, name in zip(self.attenuation.spins, ("c", "l", "q")):
            s.setPrefix(f"{name} ")
        pos_row = QtWidgets.QHBoxLayout()
        pos_row.addWidget(self.auto_position)
        pos_row.addWidget(self.position, 1)
        dir_row = QtWidgets.QHBoxLayout()
        dir_row.addWidget(self.aim)
        dir_row.addWidget(self.direction, 1)
        form.addRow("kind", self.kind)
        form.addRow("position", pos_row)
        form.addRow("direction", dir_row)
        form.addRow("colour", self.color)
        form.addRow("intensity", self.intensity)
        form.addRow("spot cut-off", self.cutoff)
        form.addRow("spot fall-off", self.exponent)
        form.addRow(self.attenuate)
        form.addRow("", self.attenuation)
        self.casts_shadows = QtWidgets.QCheckBox("casts shadows")
        self.casts_shadows.setObjectName("casts_shadows")
        self.casts_shadows.setToolTip(
            "VTK's shadow-map pass, compiled in only when a light casts shadows and "
            "some object can shade another"
        )
        form.addRow(self.casts_shadows)
        self.editor = QtWidgets.QWidget()
        self.editor.setLayout(form)
        outer.addWidget(self.editor)

        self.add_button.clicked.connect(self.add_light)
        self.remove_button.clicked.connect(self.remove_light)
        self.list.currentRowChanged.connect(self._show)
        for w in (self.kind,):
            w.currentTextChanged.connect(lambda _t: self._edited())
        for w in (self.auto_position, self.aim, self.attenuate):
            w.toggled.connect(lambda _b: self._edited())
        for w in (self.position, self.direction, self.attenuation):
            w.changed.connect(self._edited)
        for w in (self.intensity, self.cutoff, self.exponent):
            w.valueChanged.connect(lambda _v: self._edited())
        self.color.colorChanged.connect(lambda _c: self._edited())
        self.casts_shadows.toggled.connect(self._shadow_toggled)
        self._loading = False
        self.set_lights(self._lights)

    # ------------------------------------------------------------------
    def lights(self) -> list[Light]:
        return list(self._lights)

    def shadows(self) -> list[bool]:
        """Per light: whether it casts shadows."""
        return [light.casts_shadows for light in self._lights]

    def _shadow_toggled(self, on: bool) -> None:
        row = self.list.currentRow()
        if self._loading or not (0 <= row < len(self._lights)):
            return
        flags = self.shadows()
        flags[row] = bool(on)
        self.shadowsChanged.emit(flags)

    def _label(self, i: int) -> str:
        light = self._lights[i]
        return f"{i + 1}: {light.kind}" + (", casts shadows" if light.casts_shadows else "")

    def set_lights(self, lights: Sequence[Light], resolved: Sequence[Light] | None = None) -> None:
        """Show ``lights`` (no signal); ``resolved`` gives the automatic positions to display."""
        grew = len(lights) > len(self._lights)
        self._lights = list(lights)
        self._resolved = list(resolved) if resolved is not None else list(lights)
        row = len(self._lights) - 1 if grew else self.list.currentRow()
        row = max(0, min(row, len(self._lights) - 1))
        self.list.blockSignals(True)
        self.list.clear()
        for i in range(len(self._lights)):
            self.list.addItem(self._label(i))
        self.list.blockSignals(False)
        self.remove_button.setEnabled(bool(self._lights))
        self.editor.setEnabled(bool(self._lights))
        if self._lights:
            self.list.setCurrentRow(row)
            self._show(row)

    def set_resolved(self, resolved: Sequence[Light]) -> None:
        """Update the displayed automatic positions (e.g. after a mesh change)."""
        self._resolved = list(resolved)
        self._show(self.list.currentRow())

    def add_light(self) -> None:
        self.lightsChanged.emit(self.lights() + [Light("point")])

    def remove_light(self) -> None:
        row = self.list.currentRow()
        if 0 <= row < len(self._lights):
            self.lightsChanged.emit(self.lights()[:row] + self.lights()[row + 1 :])

    # ------------------------------------------------------------------
    def _show(self, row: int) -> None:
        if not (0 <= row < len(self._lights)):
            return
        light = self._lights[row]
        shown = self._resolved[row] if row < len(self._resolved) else light
        self._loading = True
        try:
            for w in (
                self.kind,
                self.auto_position,
                self.aim,
                self.attenuate,
                self.intensity,
                self.cutoff,
                self.exponent,
                self.casts_shadows,
            ):
                w.blockSignals(True)
            self.casts_shadows.setChecked(light.casts_shadows)
            self.kind.setCurrentText(light.kind)
            self.auto_position.setChecked(light.position is None)
            self.position.set_value(shown.position or (0.0, 0.0, 0.0))
            self.aim.setChecked(light.direction is None)
            self.direction.set_value(shown.direction or light.unit_direction())
            self.color.set_rgb(light.color)
            self.intensity.setValue(light.intensity)
            self.cutoff.setValue(light.cutoff)
            self.exponent.setValue(light.exponent)
            self.attenuate.setChecked(light.attenuation != (1.0, 0.0, 0.0))
            self.attenuation.set_value(light.attenuation)
        finally:
            for w in (
                self.kind,
                self.auto_position,
                self.aim,
                self.attenuate,
                self.intensity,
                self.cutoff,
                self.exponent,
                self.casts_shadows,
            ):
                w.blockSignals(False)
            self._loading = False
        self._enable(light.kind)

    def _enable(self, kind: str) -> None:
        positional = kind != "directional"
        self.auto_position.setEnabled(positional)
        self.position.setEnabled(positional and not self.auto_position.isChecked())
        self.aim.setEnabled(kind == "spot")
        self.direction.setEnabled(
            kind == "directional" or (kind == "spot" and not self.aim.isChecked())
        )
        self.cutoff.setEnabled(kind == "spot")
        self.exponent.setEnabled(kind == "spot")
        self.attenuate.setEnabled(positional)
        self.attenuation.setEnabled(positional and self.attenuate.isChecked())

    def _edited(self) -> None:
        if self._loading:
            return
        row = self.list.currentRow()
        if not (0 <= row < len(self._lights)):
            return
        kind = self.kind.currentText()
        self._enable(kind)
        direction = None if (kind == "spot" and self.aim.isChecked()) else self.direction.value()
        if kind == "directional" and direction is None:
            direction = self.direction.value()
        try:
            light = Light(
                kind=kind,
                position=None if self.auto_position.isChecked() else self.position.value(),
                direction=direction,
                color=self.color.rgb(),
                intensity=self.intensity.value(),
                cutoff=self.cutoff.value(),
                exponent=self.exponent.value(),
                attenuation=self.attenuation.value()
                if self.attenuate.isChecked()
                else (1.0, 0.0, 0.0),
                specular_color=self._lights[row].specular_color,
                casts_shadows=self._lights[row].casts_shadows,
            )
        except LightError as exc:
            self.error.emit(str(exc))
            return
        lights = self.lights()
        lights[row] = light
        self.lightsChanged.emit(lights)
