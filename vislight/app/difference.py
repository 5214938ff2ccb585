"""Difference mode without Qt: ``|left - right|`` of the two views' float renders, and its scale.

Both views' documents are rendered off screen with the same camera and the
same viewport size as the views on screen, from float framebuffers, and
compared per pixel and per channel (:class:`DifferenceRenderer`). A
:class:`DifferenceScale` maps one channel (or the maximum over RGB, or the
luminance) to colours, linearly or logarithmically, with the ticks of its
colour bar; non-finite values are counted and shown in a warning colour.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vislight.files import atomic_write
from vislight.render.camera import camera_state
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import SIDES, Scene

__all__ = [
    "CHANNELS",
    "SCALES",
    "WARNING_RGB",
    "DifferenceRenderer",
    "DifferenceScale",
    "heat_map",
    "channel_of",
    "write_difference_png",
]

#: What a pixel's value is: the largest of R, G, B, one channel, or the luminance (Rec. 709).
CHANNELS = ("max", "r", "g", "b", "luminance")
SCALES = ("linear", "log")
#: Colour of non-finite values in a heat map.
WARNING_RGB = (0, 255, 0)
#: A log scale spans this many decades below its maximum.
LOG_DECADES = 3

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
_LUMA = np.array([0.2126, 0.7152, 0.0722])


def heat_map(t: np.ndarray) -> np.ndarray:
    """Map values in [0, 1] to RGB uint8 (H x W x 3); non-finite values in :data:`WARNING_RGB`."""
    bad = ~np.isfinite(t)
    t = np.clip(np.where(bad, 0.0, t), 0.0, 1.0) * (len(_STOPS) - 1)
    i = np.minimum(t.astype(int), len(_STOPS) - 2)
    f = (t - i)[..., None]
    rgb = np.round((_STOPS[i] * (1 - f) + _STOPS[i + 1] * f) * 255).astype(np.uint8)
    rgb[bad] = WARNING_RGB
    return rgb


def channel_of(diff: np.ndarray, channel: str = "max") -> np.ndarray:
    """One value per pixel of a per-channel difference (H x W x 3): see :data:`CHANNELS`."""
    if channel == "max":
        with np.errstate(invalid="ignore"):
            return np.where(np.isfinite(diff).all(axis=-1), diff.max(axis=-1), np.nan)
    if channel == "luminance":
        return diff @ _LUMA
    return diff[..., "rgb".index(channel)]


@dataclass(frozen=True)
class DifferenceScale:
    """How differences map to colours.

    Parameters
    ----------
    channel : str
        See :data:`CHANNELS`.
    scale : {"linear", "log"}
        Linear from 0 to ``top``, or logarithmic over :data:`LOG_DECADES` decades below it.
    top : float
        The value at the top of the colour bar (the largest finite difference, > 0).
    """

    channel: str = "max"
    scale: str = "linear"
    top: float = 1.0

    @classmethod
    def of(cls, values: np.ndarray, channel: str = "max", scale: str = "linear"):
        finite = values[np.isfinite(values)]
        top = float(finite.max()) if finite.size else 0.0
        return cls(channel, scale, top if top > 0 else 1.0)

    @property
    def bottom(self) -> float:
        return 0.0 if self.scale == "linear" else self.top * 10.0**-LOG_DECADES

    def normalise(self, values: np.ndarray) -> np.ndarray:
        """Values in [0, 1] along the bar (non-finite stay non-finite)."""
        if self.scale == "linear":
            return values / self.top
        with np.errstate(divide="ignore", invalid="ignore"):
            lo, hi = math.log10(self.bottom), math.log10(self.top)
            t = (np.log10(np.maximum(values, self.bottom)) - lo) / (hi - lo)
        return np.where(np.isfinite(values), t, values)

    def colours(self, values: np.ndarray) -> np.ndarray:
        return heat_map(self.normalise(values))

    def ticks(self, n: int = 5) -> list[tuple[float, float]]:
        """``(position along the bar 0..1, value)`` of the bar's labelled ticks."""
        if self.scale == "log":
            lo = math.log10(self.bottom)
            return [(k / LOG_DECADES, 10.0 ** (lo + k)) for k in range(LOG_DECADES + 1)]
        step = _nice_step(self.top / max(n - 1, 1))
        out = [(v / self.top, v) for v in np.arange(0.0, self.top * (1 + 1e-9), step)]
        return out if len(out) >= 2 else [(0.0, 0.0), (1.0, self.top)]


def _nice_step(x: float) -> float:
    """1, 2 or 5 times a power of ten, at least ``x``."""
    e = 10.0 ** math.floor(math.log10(x)) if x > 0 else 1.0
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * e >= x * (1 - 1e-9):
            return m * e
    return 10.0 * e


def tick_label(value: float) -> str:
    return "0" if value == 0 else f"{value:.3g}"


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
        self._key: tuple | None = None  # (size, camera) of the last difference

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
        ``size``; returns the per-channel ``|left - right|`` (float32 H x W x 3): the same array
        as last time where neither the scene, the camera nor the size changed (a view's
        repaint renders nothing new here)."""
        key = (tuple(size), camera_state(camera))
        shown = {side: scene.for_side(side) for side in SIDES}
        if self.diff is not None and key == self._key and shown == self._shown:
            return self.diff
        for side in SIDES:
            r = self._renderer(side, size)
            if self._shown.get(side) != shown[side]:
                r.view.show(shown[side], markers=False)
                self._shown[side] = shown[side].copy()
            r.renderer.GetActiveCamera().DeepCopy(camera)
            r.renderer.ResetCameraClippingRange()
            self.images[side] = r.render().linear
        self.diff = np.abs(self.images["left"] - self.images["right"]).astype(np.float32)
        self._key = key
        return self.diff

    def close(self) -> None:
        for r in self.renderers.values():
            r.close()
        self.renderers = {}
        self._shown = {}
        self._key = None


def write_difference_png(
    diff: np.ndarray, path: str | Path, channel: str = "max", scale: str = "linear",
    title: str = "|left \u2212 right|",
) -> Path:  # fmt: skip
    """The heat map of ``diff`` (H x W x 3) at its own pixel size, beside a labelled colour bar,
    as a PNG (written atomically)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    values = channel_of(diff, channel)
    s = DifferenceScale.of(values, channel, scale)
    h, w = values.shape
    dpi = 100
    bar = 120  # pixels for the bar and its labels
    fig = Figure(figsize=((w + bar) / dpi, (h + 40) / dpi), dpi=dpi, facecolor="black")
    ax = fig.add_axes([0, 0, w / (w + bar), h / (h + 40)])
    ax.imshow(s.colours(values), interpolation="nearest")
    ax.set_axis_off()
    cax = fig.add_axes([(w + 14) / (w + bar), 0.08, 18 / (w + bar), 0.8 * h / (h + 40)])
    ramp = heat_map(np.linspace(1.0, 0.0, 256)[:, None].repeat(2, 1))
    cax.imshow(ramp, aspect="auto", extent=(0, 1, 0, 1))
    cax.set_xticks([])
    cax.yaxis.tick_right()
    cax.set_yticks([p for p, _ in s.ticks()], [tick_label(v) for _, v in s.ticks()])
    cax.tick_params(colors="white", labelsize=8)
    fig.text(0.01, 1 - 30 / (h + 40), f"{title} ({channel}, {scale})", color="white", fontsize=9)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, facecolor="black")
    return atomic_write(path, buf.getvalue())
