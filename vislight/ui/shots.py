"""Screenshots of the main window and its views, as a person sees them; images to Qt's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from vislight.files import atomic_write
from vislight.render.imageio import write_png

__all__ = [
    "qimage",
    "view_image",
    "view_as_shown",
    "window_image",
    "save_window_image",
    "save_view_image",
    "export_screenshot",
]


def qimage(rgb8: np.ndarray) -> QtGui.QImage:
    """An H x W x 3 (or 4: alpha dropped) uint8 image as a QImage of its own (a copy)."""
    rgb8 = np.ascontiguousarray(rgb8[..., :3])
    h, w, _ = rgb8.shape
    return QtGui.QImage(rgb8.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy()


def view_image(win, which: str) -> np.ndarray:
    """``left``, ``right`` or ``both`` (side by side) as H x W x 3 uint8."""
    if which == "both":
        a, b = win.left.screenshot(), win.right.screenshot()
        h = max(a.shape[0], b.shape[0])

        def pad(x: np.ndarray) -> np.ndarray:
            return np.pad(x, ((0, h - x.shape[0]), (0, 0), (0, 0)))

        return np.concatenate([pad(a), np.full((h, 4, 3), 40, np.uint8), pad(b)], axis=1)
    return win.views[which].screenshot()


def window_image(win) -> QtGui.QImage:
    """The whole window, with both render views painted in from their framebuffers."""
    QtWidgets.QApplication.processEvents()
    img = win.grab().toImage().convertToFormat(QtGui.QImage.Format_RGB888)
    painter = QtGui.QPainter(img)
    ratio = img.devicePixelRatio() or 1.0
    targets = [(win.left.interactor, win.left)]
    if win.difference_mode:
        targets.append((win.difference, None))
    else:
        targets.append((win.right.interactor, win.right))
    for widget, view in targets:
        if view is None:
            sub = widget.grab().toImage()
        else:
            arr = np.ascontiguousarray(view.screenshot())
            h, w, _ = arr.shape
            sub = QtGui.QImage(arr.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy()
        top_left = widget.mapTo(win, QtCore.QPoint(0, 0))
        rect = QtCore.QRectF(top_left.x(), top_left.y(), widget.width(), widget.height())
        painter.drawImage(rect, sub)
    painter.end()
    img.setDevicePixelRatio(ratio)
    return img


def view_as_shown(win, side: str) -> QtGui.QImage:
    """A view exactly as it is on screen at its on-screen size: the render view (in difference
    mode, the right view shows the difference view), in device pixels."""
    QtWidgets.QApplication.processEvents()
    if side == "right" and win.difference_mode:
        return win.difference.grab().toImage().convertToFormat(QtGui.QImage.Format_RGB888)
    arr = np.ascontiguousarray(win.views[side].screenshot())
    h, w, _ = arr.shape
    return QtGui.QImage(arr.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy()


def _save(image: QtGui.QImage, path: str | Path) -> Path:
    """A QImage as PNG, written atomically."""
    buf = QtCore.QBuffer()
    buf.open(QtCore.QIODevice.WriteOnly)
    if not image.save(buf, "PNG"):
        raise OSError(f"cannot encode {path} as PNG")
    return atomic_write(path, bytes(buf.data()))


def save_view_image(win, side: str, path: str | Path) -> Path:
    return _save(view_as_shown(win, side), path)


def save_window_image(win, path: str | Path) -> Path:
    return _save(window_image(win), path)


def export_screenshot(win, which: str, path: str | Path) -> Path:
    if which == "window":
        return save_window_image(win, path)
    return write_png(path, view_image(win, which))
