"""Difference mode: |left - right| of the two views' float images as a heat map."""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from vislight.render.scenerender import SceneRenderer

__all__ = ["QtDifferenceView", "heat_map", "difference_image"]

# A perceptually ordered map (dark blue -> magenta -> orange -> yellow), 5 stops.
_STOPS = np.array(
    [
        [0.0, 0.0, 0.02],
        [0.25, 0.05, 0.45],
        [0.72, 0.18, 0.45],
        [0.98, 0.55, 0.12],
        [0.99, 0.99, 0.65],
    ]
)


def heat_map(t: np.ndarray) -> np.ndarray:
    """Map values in [0, 1] to RGB uint8 (H x W x 3)."""
    t = np.clip(np.nan_to_num(t), 0.0, 1.0) * (len(_STOPS) - 1)
    i = np.minimum(t.astype(int), len(_STOPS) - 2)
    f = (t - i)[..., None]
    rgb = _STOPS[i] * (1 - f) + _STOPS[i + 1] * f
    return np.round(rgb * 255).astype(np.uint8)


def difference_image(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Per-pixel max over channels of ``|left - right|`` (float images H x W x 3)."""
    return np.abs(left.astype(np.float64) - right.astype(np.float64)).max(axis=2)


class QtDifferenceView(QtWidgets.QWidget):
    """Shows |left - right| with a colour bar; renders both models off screen with
    the shared camera, at this widget's size, from float framebuffers."""

    def __init__(self, registry, parent=None) -> None:
        super().__init__(parent)
        self.registry = registry
        self.setObjectName("difference_view")
        self.setMinimumSize(200, 200)
        self._renderers: dict[str, SceneRenderer] = {}
        self._loaded: dict[str, object] = {}
        self.diff: np.ndarray | None = None
        self.max_value = 0.0
        self._image: QtGui.QImage | None = None

    def _renderer(self, side: str, size: tuple[int, int]) -> SceneRenderer:
        r = self._renderers.get(side)
        if r is None or r.size != size:
            if r is not None:
                r.close()
            r = SceneRenderer(size, self.registry)
            self._renderers[side] = r
            self._loaded.pop(side, None)
        return r

    def update_difference(self, session, camera) -> None:
        """Render both views' scenes with ``camera`` and show the difference."""
        ratio = self.devicePixelRatioF()
        size = (max(16, int(self.width() * ratio)), max(16, int(self.height() * ratio)))
        images = []
        for side in ("left", "right"):
            r = self._renderer(side, size)
            scene = session.to_scene_file(
                side, views=False
            )  # every object, as that view shows them
            key = repr(scene)
            if self._loaded.get(side) != key:
                r.load_file(scene)
                self._loaded[side] = key
            r.renderer.GetActiveCamera().DeepCopy(camera)
            r.renderer.ResetCameraClippingRange()
            images.append(r.render().linear)
        self.diff = difference_image(images[0], images[1])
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
        for r in self._renderers.values():
            r.close()
        self._renderers = {}
