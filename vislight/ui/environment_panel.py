"""The scene panel's environment: which (none, the built-in sky, a constant, an image file), its
intensity and rotation (live), and whether it is shown as the background."""

from __future__ import annotations

from pathlib import Path

from qtpy import QtCore, QtWidgets

from vislight.scene.environment import Environment, parse_environment

__all__ = ["QtEnvironmentPanel", "ENV_FILTER"]

ENV_FILTER = "Environment images (*.hdr *.pic *.exr);;All files (*)"
_NONE, _SKY, _CONSTANT, _OPEN = "none", "sky", "constant (white)", "Open image..."


class QtEnvironmentPanel(QtWidgets.QWidget):
    """Edits the scene's environment; emits ``environmentChanged(Environment or None)``."""

    environmentChanged = QtCore.Signal(object)

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self._env: Environment | None = None
        form = QtWidgets.QFormLayout(self)
        form.setContentsMargins(0, 0, 0, 0)
        self.source = QtWidgets.QComboBox()
        self.source.setObjectName("environment_chooser")
        self.source.addItems([_NONE, _SKY, _CONSTANT])
        self.source.addItem(_OPEN)
        self.source.setToolTip(
            "light from every direction: the built-in sky, a constant radiance or a lat-long "
            ".hdr/.exr image (Mitsuba's orientation, see docs/environment.md)"
        )
        self.intensity = QtWidgets.QDoubleSpinBox()
        self.intensity.setObjectName("environment_intensity")
        self.intensity.setRange(0.0, 1e6)
        self.intensity.setDecimals(3)
        self.intensity.setSingleStep(0.1)
        self.intensity.setValue(1.0)
        self.rotate = QtWidgets.QSlider(QtCore.Qt.Horizontal)
        self.rotate.setObjectName("environment_rotate")
        self.rotate.setRange(-180, 180)
        self.rotate.setToolTip("degrees about the up axis (+y)")
        self.rotate_label = QtWidgets.QLabel("0\N{DEGREE SIGN}")
        row = QtWidgets.QHBoxLayout()
        row.addWidget(self.rotate, 1)
        row.addWidget(self.rotate_label)
        self.background = QtWidgets.QCheckBox("show as the background")
        self.background.setObjectName("environment_background")
        form.addRow("environment", self.source)
        form.addRow("intensity", self.intensity)
        form.addRow("rotate", row)
        form.addRow("", self.background)
        self.source.activated.connect(self._source_activated)
        self.intensity.valueChanged.connect(lambda _v: self._edited())
        self.rotate.valueChanged.connect(lambda _v: self._edited())
        self.background.toggled.connect(lambda _v: self._edited())
        self._enable()

    def _enable(self) -> None:
        on = self._env is not None
        for w in (self.intensity, self.rotate, self.background):
            w.setEnabled(on)

    def _source_activated(self, index: int) -> None:
        text = self.source.itemText(index)
        base = {"intensity": self.intensity.value(), "rotate": float(self.rotate.value()),
                "background": self.background.isChecked()}  # fmt: skip
        if text == _NONE:
            env = None
        elif text == _SKY:
            env = Environment("sky", **base)
        elif text == _CONSTANT:
            env = Environment("constant", **base)
        elif text == _OPEN:
            path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Environment", "", ENV_FILTER)
            self.set_environment(self._env)  # until the main window accepts it
            if not path:
                return
            env = Environment("file", file=path, **base)
        else:  # a file (or a coloured constant) shown before
            env = parse_environment(self.source.itemData(index), **base)
        self.environmentChanged.emit(env)

    def _edited(self) -> None:
        self.rotate_label.setText(f"{self.rotate.value()}\N{DEGREE SIGN}")
        if self._env is None:
            return
        env = self._env.with_(
            intensity=self.intensity.value(),
            rotate=float(self.rotate.value()),
            background=self.background.isChecked(),
        )
        if env != self._env:
            self.environmentChanged.emit(env)

    def set_environment(self, env: Environment | None) -> None:
        """Show ``env`` (no signal)."""
        self._env = env
        widgets = (self.source, self.intensity, self.rotate, self.background)
        for w in widgets:
            w.blockSignals(True)
        if env is None:
            self.source.setCurrentText(_NONE)
        elif env.source == "sky":
            self.source.setCurrentText(_SKY)
        elif env.source == "constant" and env.color == (1.0, 1.0, 1.0):
            self.source.setCurrentText(_CONSTANT)
        else:
            key = env.file if env.source == "file" else env.spec()
            i = self.source.findData(key)
            if i < 0:
                label = Path(env.file).name if env.source == "file" else env.label()
                self.source.insertItem(self.source.count() - 1, label, key)
                i = self.source.findData(key)
            self.source.setCurrentIndex(i)
        if env is not None:
            self.intensity.setValue(env.intensity)
            self.rotate.setValue(int(round((env.rotate + 180.0) % 360.0 - 180.0)))
            self.background.setChecked(env.background)
        self.rotate_label.setText(f"{self.rotate.value()}\N{DEGREE SIGN}")
        for w in widgets:
            w.blockSignals(False)
        self._enable()
