"""Difference mode without Qt: ``|left - right|`` of the two views' float renders, and its scale.

Both views' documents are rendered off screen with the same camera and the
same viewport size as the views on screen, from float framebuffers, and
compared per pixel and per channel (:class:`DifferenceRenderer`). A
:class:`DifferenceScale` maps one channel (or the maximum over RGB, or the
luminance) to colours, linearly or logarithmically, with the ticks of its
colour bar; non-finite values are counted and shown in a warning colour.
:func:`difference_metrics` gives the numbers of the two images, over the object's
pixels and over the whole image (:class:`ImageMetrics`: mean absolute error, RMSE,
relative RMSE as the cost study defines it, max, PSNR); ``vislight compare
--difference --json`` writes them. :class:`Comparison` is what the app's right view shows
(its own model, the difference, a wipe or a flicker), set by
:meth:`CompareActions.set_comparison`.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from vislight.analysis.fit import rel_rmse
from vislight.app.events import EventKind
from vislight.files import atomic_write
from vislight.render.camera import camera_state
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import SIDES, Scene

__all__ = [
    "CHANNELS",
    "COMPARE_MODES",
    "SCALES",
    "Comparison",
    "CompareActions",
    "WARNING_RGB",
    "DifferenceRenderer",
    "DifferenceScale",
    "ImageMetrics",
    "METRICS",
    "PSNR_PEAK",
    "difference_metrics",
    "image_metrics",
    "heat_map",
    "channel_of",
    "write_difference_png",
]

#: What the right view shows: its own model (``views``), the heat map of the difference, a
#: wipe (left | right at a divider) or a flicker (left and right in turn).
COMPARE_MODES = ("views", "difference", "wipe", "flicker")
#: A wipe's divider or a flicker's rate beyond these is refused.
FLICKER_HZ = (0.25, 20.0)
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


#: The peak of :func:`image_metrics`' PSNR: linear 1.0, the value an 8-bit PNG and the
#: screen show as full white. A fixed peak keeps one pair's PSNR comparable with another's
#: and the object's with the whole image's; a peak taken from the reference (its maximum over
#: the region) would move with a highlight or the exposure of the left image, and a linear
#: render has no other natural white (an HDR error above 1 gives a PSNR below 0 dB).
PSNR_PEAK = 1.0
#: The metrics of :class:`ImageMetrics`, in the order of its fields.
METRICS = ("mae", "rmse", "rel_rmse", "max", "psnr")


@dataclass(frozen=True)
class ImageMetrics:
    """The error of the right image against the left (the reference) over one region.

    Every metric runs over the R, G and B values of the region's pixels that are finite in
    both images; a pixel with a NaN or infinite channel in either image is counted in
    :attr:`non_finite` and left out. A metric that is undefined is ``None``, never NaN, with
    its reason in :attr:`undefined`: every metric where no pixel is left (an empty object
    mask), the relative RMSE where the left image is 0 over the region, the PSNR where the
    error is 0 (identical images: the PSNR is infinite).

    Attributes
    ----------
    pixels : int
        Pixels in the region.
    compared : int
        Of these, the pixels finite in both images: the metrics' pixels.
    non_finite : int
        ``pixels - compared``: pixels with a non-finite channel in either image.
    mae : float or None
        Mean absolute error, ``mean(|right - left|)`` over the compared values.
    rmse : float or None
        Root mean square error, ``sqrt(mean((right - left)**2))``.
    rel_rmse : float or None
        Relative RMSE, ``rms(right - left) / rms(left)``: the cost study's
        (:func:`vislight.analysis.fit.rel_rmse`), the left image as the reference.
    max : float or None
        The largest ``|right - left|``.
    psnr : float or None
        ``10 log10(PSNR_PEAK**2 / rmse**2)`` in dB, with :data:`PSNR_PEAK` = 1.
    undefined : dict of str to str
        For each metric that is ``None``: why.
    """

    pixels: int
    compared: int
    non_finite: int
    mae: float | None
    rmse: float | None
    rel_rmse: float | None
    max: float | None
    psnr: float | None
    undefined: dict[str, str] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The metrics as a JSON object (``None`` is ``null``; ``undefined`` only where one is)."""
        doc: dict[str, Any] = {
            "pixels": self.pixels,
            "compared": self.compared,
            "non_finite": self.non_finite,
        }
        doc.update({name: getattr(self, name) for name in METRICS})
        if self.undefined:
            doc["undefined"] = dict(self.undefined)
        return doc


def image_metrics(
    left: np.ndarray, right: np.ndarray, mask: np.ndarray | None = None
) -> ImageMetrics:
    """:class:`ImageMetrics` of ``right`` against ``left`` (linear, H x W x 3) over ``mask``.

    Parameters
    ----------
    left, right : ndarray, H x W x 3
        Linear images; ``left`` is the reference of the relative RMSE.
    mask : ndarray of bool, H x W, optional
        The region (e.g. the object's pixels); every pixel where not given.

    Returns
    -------
    ImageMetrics
        Non-finite pixels counted and left out; ``None`` with a reason where a metric is
        undefined, never NaN.
    """
    a = np.asarray(left, np.float64)
    b = np.asarray(right, np.float64)
    if a.shape != b.shape or a.ndim != 3:
        raise ValueError(f"two H x W x C images of one shape needed, got {a.shape} and {b.shape}")
    region = np.ones(a.shape[:2], bool) if mask is None else np.asarray(mask, bool)
    if region.shape != a.shape[:2]:
        raise ValueError(f"the mask is {region.shape}, the images {a.shape[:2]}")
    use = region & np.isfinite(a).all(axis=-1) & np.isfinite(b).all(axis=-1)
    pixels, compared = int(region.sum()), int(use.sum())
    if compared == 0:
        why = "no pixel in the region" if pixels == 0 else "no pixel finite in both images"
        return ImageMetrics(pixels, 0, pixels, *([None] * len(METRICS)),
                            undefined=dict.fromkeys(METRICS, why))  # fmt: skip
    d = b[use] - a[use]
    mse = float(np.mean(d * d))
    values = {
        "mae": float(np.mean(np.abs(d))),
        "rmse": math.sqrt(mse),
        "rel_rmse": rel_rmse(b, a, use),
        "max": float(np.max(np.abs(d))),
        "psnr": 10.0 * math.log10(PSNR_PEAK**2 / mse) if mse > 0 else math.inf,
    }
    undefined = {}
    if math.isnan(values["rel_rmse"]):
        undefined["rel_rmse"] = "the left image is 0 over the region: no scale to be relative to"
    if values["psnr"] == math.inf:
        undefined["psnr"] = "the images are identical over the region: zero error, PSNR infinite"
    for name, v in values.items():
        if name not in undefined and not math.isfinite(v):
            undefined[name] = "too large for a float (overflow)"
    values.update(dict.fromkeys(undefined))
    return ImageMetrics(pixels, compared, pixels - compared, undefined=undefined, **values)


def difference_metrics(
    left: np.ndarray, right: np.ndarray, coverage: np.ndarray
) -> dict[str, ImageMetrics]:
    """:func:`image_metrics` of two renders over the object's pixels (``coverage``, H x W
    bool: the pixels the renderer covered) and over the whole image: ``{"object": ...,
    "image": ...}``."""
    return {"object": image_metrics(left, right, coverage), "image": image_metrics(left, right)}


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
        #: The object's pixels of the last renders: covered in either view (H x W bool).
        self.coverage: np.ndarray | None = None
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
        covered = {}
        for side in SIDES:
            r = self._renderer(side, size)
            if self._shown.get(side) != shown[side]:
                r.view.show(shown[side], markers=False)
                self._shown[side] = shown[side].copy()
            r.renderer.GetActiveCamera().DeepCopy(camera)
            r.renderer.ResetCameraClippingRange()
            result = r.render()
            self.images[side] = result.linear
            covered[side] = result.coverage
        self.coverage = covered["left"] | covered["right"]
        self.diff = np.abs(self.images["left"] - self.images["right"]).astype(np.float32)
        self._key = key
        return self.diff

    def metrics(self) -> dict[str, ImageMetrics]:
        """:func:`difference_metrics` of the last renders (after :meth:`update`)."""
        if self.coverage is None:
            raise RuntimeError("no difference yet: call update() first")
        return difference_metrics(self.images["left"], self.images["right"], self.coverage)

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


@dataclass(frozen=True)
class Comparison:
    """How the right view compares the two models (the running app's, never saved).

    Parameters
    ----------
    mode : str
        One of :data:`COMPARE_MODES`.
    overlay : bool
        Whether the difference view's overlays (colour bar, channel and scale, readout,
        metrics) are shown.
    channel, scale : str
        The difference's channel (:data:`CHANNELS`) and scale (:data:`SCALES`).
    wipe : float
        The wipe's divider, as a fraction of the view's width from its left edge (0 to 1):
        the left view's pixels left of it, the right view's right of it.
    flicker_hz : float
        How often a flicker changes sides, per second (within :data:`FLICKER_HZ`).
    """

    mode: str = "views"
    overlay: bool = True
    channel: str = "max"
    scale: str = "linear"
    wipe: float = 0.5
    flicker_hz: float = 2.0

    def __post_init__(self) -> None:
        for name, allowed in (("mode", COMPARE_MODES), ("channel", CHANNELS),
                              ("scale", SCALES)):  # fmt: skip
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}, got "
                                 f"{getattr(self, name)!r}")  # fmt: skip
        if not (isinstance(self.wipe, (int, float)) and 0.0 <= self.wipe <= 1.0):
            raise ValueError(f"the wipe's divider must be within 0 and 1, got {self.wipe!r}")
        lo, hi = FLICKER_HZ
        if not (isinstance(self.flicker_hz, (int, float)) and lo <= self.flicker_hz <= hi):
            raise ValueError(f"the flicker's rate must be {lo} to {hi} Hz, got "
                             f"{self.flicker_hz!r}")  # fmt: skip

    @property
    def same_camera(self) -> bool:
        """Whether the mode shows both models through one camera (wipe, flicker)."""
        return self.mode in ("wipe", "flicker")


class CompareActions:
    """What the right view shows, as a user action (mixed into
    :class:`vislight.app.state.AppModel`, which has ``emit``, ``scene`` and ``set_linked``).

    The comparison is the running app's, like the camera link's state is: it changes no
    document, is no undo step and is not saved.
    """

    #: The current comparison (immutable; replaced by :meth:`set_comparison`).
    comparison: Comparison = Comparison()

    def set_comparison(self, **changes: Any) -> Comparison:
        """Change the fields of :attr:`comparison` named (see :class:`Comparison`; a bad value
        is a ``ValueError`` and nothing changes); emits ``COMPARE`` where it changed. A wipe or
        a flicker shows both models through one camera: the cameras are linked first."""
        new = replace(self.comparison, **changes)
        if new.same_camera and self.scene is not None and not self.scene.views.linked:
            self.set_linked(True)
        if new != self.comparison:
            self.comparison = new
            self.emit(EventKind.COMPARE)
        return new
