"""Difference mode: |left - right| of the two views' float images as a heat map."""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from vislight.app.difference import DifferenceRenderer, heat_map

__all__ = ["QtDifferenceView"]


class QtDifferenceView(QtWidgets.QWidget):
    """Shows |left - right| with a colour bar; renders both models off screen with
    the shared camera, at this widget's size, from float framebuffers."""

    def __init__(self, registry=None, parent=None) -> None:
        super().__init__(parent)
        self.setObjectName("difference_view")
        self.setMinimumSize(200, 200)
        self.renderer = DifferenceRenderer(registry)
        self.diff: np.ndarray | None = None
        self.max_value = 0.0
        self._image: QtGui.QImage | None = None

    def update_difference(self, scene, camera) -> None:
        """Render both views' scenes with ``camera`` and show the difference."""
        ratio = self.devicePixelRatioF()
        size = (max(16, int(self.width() * ratio)), max(16, int(self.height() * ratio)))
        self.diff = self.renderer.update(scene, camera, size).max(axis=2)
        self.max_value = float(self.diff.max())
        scale = self.max_value if self.max_value > 0 else 1.0
        rgb = np.ascontiguousarray(heat_map(self.diff / scale))
        h, w, _ = rgb.shape
        self._rgb = rgb  # keep the buffer alive for the QImage
        self._image = QtGui.QImage(rgb.data, w, h, 3 * w, QtGui.QImage.Format_RGB888)
        self.update()

    def paintEvent(self, _event) -> None:  # noqa: N802 - Qt API
        p = QtGui.QPainter(self)
        p.fillRect(self.rect(), QtCore.Qt.black)
        if self._image is not None:
            p.drawImage(self.rect(), self._image)
        # Colour bar on the right, 0 at the bottom, the maximum at the top.
        bar_w, margin = 14, 10
        h = self.height() - 2 * margin
        x = self.width() - bar_w - margin - 40
        ramp = heat_map(np.linspace(1, 0, max(h, 2))[:, None].repeat(bar_w, 1))
        ramp = np.ascontiguousarray(ramp)
        img = QtGui.QImage(ramp.data, bar_w, ramp.shape[0], 3 * bar_w, QtGui.QImage.Format_RGB888)
        p.drawImage(QtCore.QRect(x, margin, bar_w, h), img)
        p.setPen(QtCore.Qt.white)
        p.drawText(x + bar_w + 4, margin + 10, f"{self.max_value:.3g}")
        p.drawText(x + bar_w + 4, margin + h, "0")
        p.drawText(margin, margin + 12, "|left \u2212 right| (max over RGB, linear)")
        p.end()

    def close_renderers(self) -> None:
        self.renderer.close()
