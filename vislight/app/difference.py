"""Difference mode without Qt: ``|left - right|`` of the two views' float renders.

Both views' documents are rendered off screen with the same camera and the
same viewport size, from float framebuffers, and compared per pixel.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import SIDES, Scene

__all__ = ["DifferenceRenderer", "heat_map", "difference_image"]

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


class DifferenceRenderer:
    """Renders both views' scenes off screen at one size and camera and compares them.

    Parameters
    ----------
    registry : Registry or model lookup, optional
    """

    def __init__(self, registry=None) -> None:
        self.registry = registry
        self.renderers: dict[str, OffscreenRenderer] = {}
        self._shown: dict[str, Scene] = {}
        #: The last renders (float H x W x 3) by side, and their per-channel difference.
        self.images: dict[str, np.ndarray] = {}
        self.diff: np.ndarray | None = None

    def _renderer(self, side: str, size: tuple[int, int]) -> OffscreenRenderer:
        r = self.renderers.get(side)
        if r is None or r.size != size:
            if r is not None:
                r.close()
            r = OffscreenRenderer(size)
            if self.registry is not None:
                r.view.registry = self.registry
            self.renderers[side] = r
            self._shown.pop(side, None)
        return r

    def update(self, scene: Scene, camera: Any, size: tuple[int, int]) -> np.ndarray:
        """Render ``scene`` as each view shows it, through ``camera`` (a ``vtkCamera``), at
        ``size``; returns the per-channel ``|left - right|`` (float32 H x W x 3)."""
        for side in SIDES:
            r = self._renderer(side, size)
            shown = scene.for_side(side)
            if self._shown.get(side) != shown:
                r.view.show(shown, markers=False)
                self._shown[side] = shown.copy()
            r.renderer.GetActiveCamera().DeepCopy(camera)
            r.renderer.ResetCameraClippingRange()
            self.images[side] = r.render().linear
        self.diff = np.abs(self.images["left"] - self.images["right"]).astype(np.float32)
        return self.diff

    def close(self) -> None:
        for r in self.renderers.values():
            r.close()
        self.renderers = {}
        self._shown = {}
