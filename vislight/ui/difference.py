"""Difference mode: |left - right| of the two views' float images as a heat map, with its scale.

The heat map is computed at the left view's size, through its camera, from
both views' documents (:class:`~vislight.app.difference.DifferenceRenderer`):
pixel for pixel the difference of what the two views show. It is drawn in its
own area, scaled to fit; the colour bar with labelled ticks stands beside it;
hovering shows the value under the cursor.
"""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from vislight.app.difference import (
    CHANNELS,
    SCALES,
    DifferenceRenderer,
    DifferenceScale,
    channel_of,
    heat_map,
    tick_label,
)
from vislight.ui.shots import qimage

__all__ = ["QtDifferenceView"]


class _HeatMap(QtWidgets.QWidget):
    """The heat map, scaled to fit (aspect kept); tells which image pixel is under the mouse."""

    hovered = QtCore.Signal(int, int)  # column, row of the image; -1, -1 outside

    def __init__(self) -> None:
        super().__init__()
        self.setObjectName("difference_image")
        self.setMouseTracking(True)
        self.setMinimumSize(100, 100)
        self.image: QtGui.QImage | None = None

    def target(self) -> QtCore.QRectF:
        """Where the image is drawn in this widget."""
        if self.image is None:
            return QtCore.QRectF()
        w, h = self.image.width(), self.image.height()
        s = min(self.width() / w, self.height() / h)
        return QtCore.QRectF((self.width() - w * s) / 2, (self.height() - h * s) / 2, w * s, h * s)

    def paintEvent(self, _event) -> None:  # noqa: N802 - Qt API
        p = QtGui.QPainter(self)
        p.fillRect(self.rect(), QtCore.Qt.black)
        if self.image is not None:
            p.drawImage(self.target(), self.image)
        p.end()

    def mouseMoveEvent(self, event) -> None:  # noqa: N802 - Qt API
        r = self.target()
        pos = event.position() if hasattr(event, "position") else event.pos()
        if self.image is None or not r.contains(pos):
            self.hovered.emit(-1, -1)
            return
        col = int((pos.x() - r.x()) / r.width() * self.image.width())
        row = int((pos.y() - r.y()) / r.height() * self.image.height())
        self.hovered.emit(min(col, self.image.width() - 1), min(row, self.image.height() - 1))

    def leaveEvent(self, _event) -> None:  # noqa: N802 - Qt API
        self.hovered.emit(-1, -1)


class _ColourBar(QtWidgets.QWidget):
    """The colour ramp with labelled ticks, bottom = the scale's bottom, top = its top."""

    def __init__(self) -> None:
        super().__init__()
        self.setObjectName("difference_colour_bar")
        self.setFixedWidth(86)
        self.scale = DifferenceScale()
        self._ramp = qimage(heat_map(np.linspace(1.0, 0.0, 256)[:, None].repeat(4, 1)))

    def bar_rect(self) -> QtCore.QRect:
        m = max(12, self.fontMetrics().height())
        return QtCore.QRect(8, m, 16, self.height() - 2 * m)

    def paintEvent(self, _event) -> None:  # noqa: N802 - Qt API
        p = QtGui.QPainter(self)
        p.fillRect(self.rect(), QtCore.Qt.black)
        r = self.bar_rect()
        p.drawImage(r, self._ramp)
        p.setPen(QtCore.Qt.white)
        fm = self.fontMetrics()
        for t, value in self.scale.ticks():
            y = int(r.bottom() - t * r.height())
            p.drawLine(r.right() + 1, y, r.right() + 5, y)
            p.drawText(r.right() + 8, y + fm.ascent() // 2 - 1, tick_label(value))
        p.end()


class QtDifferenceView(QtWidgets.QWidget):
    """Difference mode's view: the heat map, its colour bar, channel and scale, a readout."""

    def __init__(self, registry=None, parent=None) -> None:
        super().__init__(parent)
        self.setObjectName("difference_view")
        self.renderer = DifferenceRenderer(registry)
        self.diff: np.ndarray | None = None  # per channel, H x W x 3
        self.values: np.ndarray | None = None  # the channel shown, H x W
        self._summary_text = ""
        self.scale = DifferenceScale()
        lay = QtWidgets.QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.setSpacing(2)
        row = QtWidgets.QHBoxLayout()
        row.addWidget(QtWidgets.QLabel("<b>|left \u2212 right|</b>"))
        self.channel = QtWidgets.QComboBox()
        self.channel.setObjectName("difference_channel")
        self.channel.addItems(list(CHANNELS))
        self.channel.setToolTip("the largest of R, G, B, one channel, or the luminance")
        self.scale_choice = QtWidgets.QComboBox()
        self.scale_choice.setObjectName("difference_scale")
        self.scale_choice.addItems(list(SCALES))
        for w in (self.channel, self.scale_choice):
            w.currentTextChanged.connect(lambda _t: self._redraw())
            row.addWidget(w)
        self.readout = QtWidgets.QLabel("")
        self.readout.setObjectName("difference_readout")
        self.readout.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Preferred)
        row.addWidget(self.readout, 1)
        lay.addLayout(row)
        body = QtWidgets.QHBoxLayout()
        body.setSpacing(0)
        self.heat = _HeatMap()
        self.bar = _ColourBar()
        body.addWidget(self.heat, 1)
        body.addWidget(self.bar)
        lay.addLayout(body, 1)
        self.heat.hovered.connect(self._hover)

    @property
    def max_value(self) -> float:
        """The largest finite difference shown (0 when the views agree)."""
        if self.values is None:
            return 0.0
        finite = self.values[np.isfinite(self.values)]
        return float(finite.max()) if finite.size else 0.0

    def update_difference(self, scene, camera, size: tuple[int, int]) -> None:
        """Render both views' scenes through ``camera`` at ``size`` (the left view's framebuffer)
        and show the difference."""
        diff = self.renderer.update(scene, camera, size)
        if diff is not self.diff:  # the same array: nothing changed, the map stays
            self.diff = diff
            self._redraw()

    def _redraw(self) -> None:
        if self.diff is None:
            return
        self.values = channel_of(self.diff, self.channel.currentText())
        self.scale = DifferenceScale.of(
            self.values, self.channel.currentText(), self.scale_choice.currentText()
        )
        self.heat.image = qimage(self.scale.colours(self.values))
        self.bar.scale = self.scale
        bad = int((~np.isfinite(self.values)).sum())
        self._summary_text = f"max {tick_label(self.max_value)}" + (
            f"; {bad} pixels not finite" if bad else ""
        )
        self._summary()
        self.heat.update()
        self.bar.update()

    def _summary(self) -> None:
        """The readout away from the image: the largest difference, the pixels not finite."""
        self.readout.setText(self._summary_text)

    def _hover(self, col: int, row: int) -> None:
        if self.diff is None:
            return
        if col < 0:  # off the image: the summary again (nothing to recompute)
            self._summary()
            return
        r, g, b = (float(x) for x in self.diff[row, col])
        v = float(self.values[row, col])
        self.readout.setText(f"({col}, {row}): {tick_label(v)}  (R {r:.3g}, G {g:.3g}, B {b:.3g})")

    def close_renderers(self) -> None:
        self.renderer.close()
