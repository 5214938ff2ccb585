"""Difference mode: |left - right| of the two views' float images as a heat map, with its scale.

The heat map is computed at the left view's size, through its camera, from
both views' documents (:class:`~vislight.app.difference.DifferenceRenderer`):
pixel for pixel the difference of what the two views show. It is drawn on the
left view's pixels: the whole view, 1:1 in device pixels, at the same place in
the right view as the left view's image in the left view, so the object does not
move or shrink when D is pressed. The colour bar, the channel and scale choices
and the readout overlay its corners, semi-transparent (View \u25b8 Difference
overlay, O, hides them); hovering shows the value under the cursor.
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

__all__ = [
    "METRIC_COLUMNS",
    "QtDifferenceView",
    "attach",
    "current_metrics",
    "metric_text",
    "metrics_html",
    "refresh",
    "show_comparison",
]


#: The overlays' background: black at this opacity (0-255), the map seen through it.
OVERLAY_ALPHA = 170
#: Space between an overlay and the view's edge (logical pixels).
OVERLAY_MARGIN = 4
#: The corners each overlay may take, in the order tried (top/bottom, left/right).
CORNER_ORDER = {
    "controls": ("tl", "tr", "bl", "br"),
    "bar": ("br", "bl", "tr", "tl"),
    "metrics": ("bl", "br", "tl", "tr"),
}
#: The metrics' columns: (field of ImageMetrics, heading, tooltip).
METRIC_COLUMNS = (
    ("mae", "MAE", "mean absolute error, mean |right \u2212 left| over R, G, B"),
    ("rmse", "RMSE", "root mean square error"),
    ("rel_rmse", "rel", "relative RMSE: rms(right \u2212 left) / rms(left), as the cost study"),
    ("max", "max", "the largest |right \u2212 left|"),
    ("psnr", "PSNR", "10 log10(1 / RMSE\u00b2) in dB, peak 1.0 (linear white)"),
)


def metric_text(name: str, value: float | None) -> str:
    """One metric as the overlay and the probe show it (``None``: an en dash)."""
    if value is None:
        return "\u2013"
    return f"{value:.1f} dB" if name == "psnr" else f"{value:.3g}"


def metrics_html(metrics: dict) -> str:
    """The object's and the whole image's metrics (:func:`~vislight.app.difference.
    difference_metrics`) as a small table: a row per region, a column per metric."""
    head = "".join(f"<th align='right'>&nbsp;{h}</th>" for _, h, _ in METRIC_COLUMNS)
    rows = [f"<tr><th></th>{head}</tr>"]
    for region in ("object", "image"):
        m = metrics[region]
        cells = "".join(
            f"<td align='right'>&nbsp;{metric_text(n, getattr(m, n))}</td>"
            for n, _, _ in METRIC_COLUMNS
        )
        rows.append(f"<tr><th align='left'>{region}</th>{cells}</tr>")
    return "<table cellspacing='0' cellpadding='0'>" + "".join(rows) + "</table>"


class _HeatMap(QtWidgets.QWidget):
    """The heat map at 1:1 device pixels from the top left, as the left view draws its image;
    tells which image pixel is under the mouse."""

    hovered = QtCore.Signal(int, int)  # column, row of the image; -1, -1 outside

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.setObjectName("difference_image")
        self.setMouseTracking(True)
        self.image: QtGui.QImage | None = None

    def target(self) -> QtCore.QRectF:
        """Where the image is drawn in this widget (logical pixels): its device pixels 1:1."""
        if self.image is None:
            return QtCore.QRectF()
        r = self.image.devicePixelRatio() or 1.0
        return QtCore.QRectF(0.0, 0.0, self.image.width() / r, self.image.height() / r)

    def paintEvent(self, _event) -> None:  # noqa: N802 - Qt API
        p = QtGui.QPainter(self)
        p.fillRect(self.rect(), QtCore.Qt.black)
        if self.image is not None:
            p.drawImage(QtCore.QPointF(0.0, 0.0), self.image)
        p.end()

    def mouseMoveEvent(self, event) -> None:  # noqa: N802 - Qt API
        r = self.target()
        pos = event.position() if hasattr(event, "position") else event.pos()
        if self.image is None or not r.contains(pos):
            self.hovered.emit(-1, -1)
            return
        ratio = self.image.devicePixelRatio() or 1.0
        col, row = int(pos.x() * ratio), int(pos.y() * ratio)
        self.hovered.emit(min(col, self.image.width() - 1), min(row, self.image.height() - 1))

    def leaveEvent(self, _event) -> None:  # noqa: N802 - Qt API
        self.hovered.emit(-1, -1)


def _overlay_frame(widget: QtWidgets.QWidget) -> None:
    """``widget`` drawn over the map: semi-transparent black, white text."""
    widget.setAttribute(QtCore.Qt.WA_StyledBackground, True)
    widget.setStyleSheet(
        f"#{widget.objectName()} {{ background: rgba(0, 0, 0, {OVERLAY_ALPHA}); "
        "border-radius: 3px; } QLabel { color: white; background: transparent; }"
    )


class _ColourBar(QtWidgets.QWidget):
    """The colour ramp, left = the scale's bottom, right = its top, with labelled ticks under it
    (across, not upright: short, it fits in a corner the object leaves free)."""

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.setObjectName("difference_colour_bar")
        self.setAttribute(QtCore.Qt.WA_TranslucentBackground, True)
        self.setFixedSize(150, 16 + self.fontMetrics().height())
        self.scale = DifferenceScale()
        self._ramp = qimage(heat_map(np.linspace(0.0, 1.0, 256)[None, :].repeat(4, 0)))

    def bar_rect(self) -> QtCore.QRect:
        """Where the ramp is drawn (room at both ends for the end labels)."""
        m = max(14, self.fontMetrics().horizontalAdvance("0.00") // 2 + 2)
        return QtCore.QRect(m, 4, self.width() - 2 * m, 8)

    def paintEvent(self, _event) -> None:  # noqa: N802 - Qt API
        p = QtGui.QPainter(self)
        p.setRenderHint(QtGui.QPainter.Antialiasing, True)
        p.setPen(QtCore.Qt.NoPen)
        p.setBrush(QtGui.QColor(0, 0, 0, OVERLAY_ALPHA))
        p.drawRoundedRect(QtCore.QRectF(self.rect()), 3, 3)
        p.setRenderHint(QtGui.QPainter.Antialiasing, False)
        r = self.bar_rect()
        p.drawImage(r, self._ramp)
        p.setPen(QtCore.Qt.white)
        fm = self.fontMetrics()
        for t, value in self.scale.ticks():
            x = int(r.left() + t * r.width())
            p.drawLine(x, r.bottom() + 1, x, r.bottom() + 3)
            text = tick_label(value)
            p.drawText(x - fm.horizontalAdvance(text) // 2, r.bottom() + 4 + fm.ascent(), text)
        p.end()


class QtDifferenceView(QtWidgets.QWidget):
    """Difference mode's view: the heat map on the left view's pixels; over its corners the
    channel and scale, a readout and the colour bar (:meth:`overlays`).

    Signals
    -------
    comparisonChanged(dict)
        The user chose another channel or scale: the changes of the app's comparison
        (:meth:`vislight.app.difference.CompareActions.set_comparison`); the view shows them
        when the app says so (:meth:`show_comparison`).
    """

    comparisonChanged = QtCore.Signal(dict)

    def __init__(self, registry=None, parent=None) -> None:
        super().__init__(parent)
        self.setObjectName("difference_view")
        self.setMinimumSize(100, 100)
        self.renderer = DifferenceRenderer(registry)
        self.diff: np.ndarray | None = None  # per channel, H x W x 3
        self.values: np.ndarray | None = None  # the channel shown, H x W
        self.ratio = 1.0  # device pixels per logical pixel of the left view
        self._summary_text = ""
        self.scale = DifferenceScale()
        self._corners: dict[str, str] = {}  # the corner of each overlay
        self.heat = _HeatMap(self)
        self.controls = self._controls()
        self.bar = _ColourBar(self)
        self.metrics: dict | None = None  # difference_metrics of the renders shown
        self.metrics_box = QtWidgets.QLabel(self)
        self.metrics_box.setObjectName("difference_metrics")
        _overlay_frame(self.metrics_box)
        self.metrics_box.setContentsMargins(4, 2, 4, 2)
        font = self.metrics_box.font()
        font.setPointSizeF(max(6.0, font.pointSizeF() * 0.85))
        self.metrics_box.setFont(font)
        self.metrics_box.setToolTip(
            "the two views' linear images compared, over the object's pixels and the whole "
            "image (non-finite pixels left out):\n"
            + "\n".join(f"{h}: {tip}" for _, h, tip in METRIC_COLUMNS)
        )
        self.heat.hovered.connect(self._hover)

    def _controls(self) -> QtWidgets.QWidget:
        """The top left overlay: the channel and scale choices and the readout below them."""
        box = QtWidgets.QWidget(self)
        box.setObjectName("difference_controls")
        _overlay_frame(box)
        lay = QtWidgets.QVBoxLayout(box)
        lay.setContentsMargins(4, 2, 4, 2)
        lay.setSpacing(1)
        row = QtWidgets.QHBoxLayout()
        row.setSpacing(3)
        title = QtWidgets.QLabel("<b>|L\u2212R|</b>")
        title.setToolTip("|left \u2212 right| of the two views' linear images, per pixel")
        row.addWidget(title)
        self.channel = QtWidgets.QComboBox()
        self.channel.setObjectName("difference_channel")
        self.channel.addItems(list(CHANNELS))
        self.channel.setToolTip("the largest of R, G, B, one channel, or the luminance")
        self.scale_choice = QtWidgets.QComboBox()
        self.scale_choice.setObjectName("difference_scale")
        self.scale_choice.addItems(list(SCALES))
        for name, w in (("channel", self.channel), ("scale", self.scale_choice)):
            w.currentTextChanged.connect(lambda t, n=name: self.comparisonChanged.emit({n: t}))
            row.addWidget(w)
        row.addStretch(1)
        lay.addLayout(row)
        self.readout = QtWidgets.QLabel("")
        self.readout.setObjectName("difference_readout")
        lay.addWidget(self.readout)
        return box

    def show_comparison(self, comparison) -> None:
        """Show the app's :class:`~vislight.app.difference.Comparison`: the channel, the scale
        and whether the overlays are shown."""
        for combo, value in ((self.channel, comparison.channel),
                             (self.scale_choice, comparison.scale)):  # fmt: skip
            if combo.currentText() != value:
                combo.blockSignals(True)
                combo.setCurrentText(value)
                combo.blockSignals(False)
        self.set_overlays_visible(comparison.overlay)
        if (comparison.channel, comparison.scale) != (self.scale.channel, self.scale.scale):
            self._redraw()

    def overlays(self) -> list[QtWidgets.QWidget]:
        """The widgets drawn over the map (shown or not): the controls and the colour bar."""
        return [self.controls, self.bar, self.metrics_box]

    def set_overlays_visible(self, on: bool) -> None:
        """Show or hide every overlay (the map stays where it is)."""
        for w in self.overlays():
            w.setVisible(bool(on))

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().resizeEvent(event)
        self._place_overlays(choose=True)

    def _place_overlays(self, choose: bool = False) -> None:
        """The map over the whole view; each overlay in a corner, as small as its content.
        ``choose``: the corners again, each the first of its order (the controls from the top
        left, the bar from the bottom right) that leaves the object's pixels (the renders'
        coverage) free, else the one covering the fewest; otherwise they keep their corners
        (a readout changing under the mouse does not move them)."""
        self.heat.setGeometry(self.rect())
        self.controls.adjustSize()
        hint = self.controls.sizeHint()
        self.metrics_box.adjustSize()
        sizes = {
            "controls": QtCore.QSize(min(hint.width(), self.width()), hint.height()),
            "bar": self.bar.size(),
            "metrics": self.metrics_box.sizeHint(),
        }
        taken: list[QtCore.QRect] = []
        for name, widget in (("controls", self.controls), ("bar", self.bar),
                             ("metrics", self.metrics_box)):  # fmt: skip
            if choose or name not in self._corners:
                self._corners[name] = self._free_corner(sizes[name], CORNER_ORDER[name], taken)
            rect = self._corner_rect(self._corners[name], sizes[name])
            widget.setGeometry(rect)
            taken.append(rect)

    def _corner_rect(self, corner: str, size: QtCore.QSize) -> QtCore.QRect:
        """A rectangle of ``size`` in ``corner`` ("tl", "tr", "bl", "br") of this view."""
        m = OVERLAY_MARGIN
        x = m if corner[1] == "l" else self.width() - size.width() - m
        y = m if corner[0] == "t" else self.height() - size.height() - m
        return QtCore.QRect(QtCore.QPoint(x, y), size)

    def _free_corner(self, size: QtCore.QSize, order: tuple[str, ...], taken) -> str:
        """The first corner of ``order`` where ``size`` covers none of the object's pixels and
        no rectangle of ``taken``; else the one covering the fewest object pixels."""
        cover = self.renderer.coverage
        best, least = order[0], None
        for corner in order:
            rect = self._corner_rect(corner, size)
            if any(rect.intersects(t) for t in taken):
                continue
            n = 0
            if cover is not None:
                r = self.ratio
                rows = slice(int(rect.top() * r), int((rect.bottom() + 1) * r))
                cols = slice(int(rect.left() * r), int((rect.right() + 1) * r))
                n = int(cover[rows, cols].sum())
            if n == 0:
                return corner
            if least is None or n < least:
                best, least = corner, n
        return best

    @property
    def max_value(self) -> float:
        """The largest finite difference shown (0 when the views agree)."""
        if self.values is None:
            return 0.0
        finite = self.values[np.isfinite(self.values)]
        return float(finite.max()) if finite.size else 0.0

    def update_difference(self, scene, camera, size: tuple[int, int], ratio: float = 1.0) -> None:
        """Render both views' scenes through ``camera`` at ``size`` (the left view's framebuffer,
        device pixels; ``ratio`` device pixels per logical pixel) and show the difference."""
        diff = self.renderer.update(scene, camera, size)
        if diff is not self.diff or ratio != self.ratio:  # the same: the map stays
            self.diff = diff
            self.metrics = self.renderer.metrics()  # of these renders: never a previous one's
            self.ratio = float(ratio)
            self._redraw()

    def _redraw(self) -> None:
        if self.diff is None:
            return
        self.values = channel_of(self.diff, self.channel.currentText())
        self.scale = DifferenceScale.of(
            self.values, self.channel.currentText(), self.scale_choice.currentText()
        )
        image = qimage(self.scale.colours(self.values))
        image.setDevicePixelRatio(self.ratio)
        self.heat.image = image
        self.bar.scale = self.scale
        bad = int((~np.isfinite(self.values)).sum())
        self._summary_text = f"max {tick_label(self.max_value)}" + (
            f"; {bad} pixels not finite" if bad else ""
        )
        self._summary()
        if self.metrics is not None:
            self.metrics_box.setText(metrics_html(self.metrics))
        self._place_overlays(choose=True)
        self.heat.update()
        self.bar.update()

    def _summary(self) -> None:
        """The readout away from the image: the largest difference, the pixels not finite."""
        self._readout(self._summary_text)

    def _readout(self, text: str) -> None:
        if text != self.readout.text():
            self.readout.setText(text)
            self._place_overlays()  # the controls as wide as their text

    def _hover(self, col: int, row: int) -> None:
        if self.diff is None:
            return
        if col < 0:  # off the image: the summary again (nothing to recompute)
            self._summary()
            return
        r, g, b = (float(x) for x in self.diff[row, col])
        v = float(self.values[row, col])
        self._readout(f"({col}, {row}): {tick_label(v)}  (R {r:.3g}, G {g:.3g}, B {b:.3g})")

    def close_renderers(self) -> None:
        self.renderer.close()


def attach(win) -> QtDifferenceView:
    """The difference view of the main window ``win``: a page of the right view's stack (the
    same area as the left view's render), its choices forwarded to the app."""
    view = QtDifferenceView(win.model.models)
    win.right.stack.addWidget(view)
    view.comparisonChanged.connect(lambda changes: win.guard(win.model.set_comparison, **changes))
    return view


def show_comparison(win) -> None:
    """Show the app's comparison in ``win``: the right view's page, the menu's checks, the
    difference's overlays and choices (and the difference, where it is shown)."""
    c = win.model.comparison
    win.right.stack.setCurrentIndex(1 if c.mode == "difference" else 0)
    checks = [
        (win.action_difference, c.mode == "difference"),
        (win.action_overlay, c.overlay),
        (win.action_wipe, c.mode == "wipe"),
        (win.action_flicker, c.mode == "flicker"),
    ]
    checks += [(a, a.data() == c.flicker_hz) for a in win.flicker_rates.actions()]
    for action, on in checks:
        if action.isChecked() != on:
            action.blockSignals(True)
            action.setChecked(on)
            action.blockSignals(False)
    win.difference.show_comparison(c)
    win.wipe.show_comparison()
    if c.mode == "difference":
        win.refresh_difference()


def refresh(win) -> None:
    """The difference of ``win``'s views as they show it now: through the left view's camera,
    at its size in device pixels, drawn 1:1 on its pixels."""
    left = win.left
    camera = left.renderer.GetActiveCamera()
    size = tuple(left.window.GetSize())
    ratio = left.interactor.devicePixelRatioF()
    win.difference.update_difference(win.model.scene, camera, size, ratio)


def current_metrics(win) -> dict:
    """The metrics of what ``win``'s views show now (:func:`refresh` first: rendered again only
    where the scene, the camera or the size changed), in or out of difference mode."""
    refresh(win)
    return win.difference.metrics
