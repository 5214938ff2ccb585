"""Progressive Monte Carlo accumulation of environment lighting (no Qt).

A Monte Carlo frame (:mod:`vislight.shaders.environment`) estimates the environment's light
with ``count`` samples per pixel, the sample indices ``first .. first + count - 1`` of each
pixel's own low-discrepancy sequence. :class:`Accumulation` renders frame after frame, each
with the next indices, and keeps their running mean in a float64 buffer: after ``k`` frames the
buffer is exactly the estimate of ``k * count`` samples per pixel (the same image whatever the
samples per frame, up to float rounding). :func:`render_converged` is what the command line
renders (``--samples``); the app (:class:`vislight.app.environment.Progressive`) runs the same
accumulation while nothing changes and restarts it on any change.

In slices
    A frame of a costly model can take seconds on a software rasteriser, and the app must not
    stop for that long. :meth:`Accumulation.slice` renders one band of rows of the next pass
    (:func:`render_rows`: the renderer's viewport cut to the band, the projection cut to
    match, so the band's pixels are exactly the whole frame's, each with its own sample
    sequence through ``vl_env_origin``); once every band of a pass is in, the pass is added
    to the mean as a frame would be. The same samples, the same image: only how much of it
    one call renders changes.
"""

from __future__ import annotations

import math

import numpy as np

from vislight.render.offscreen import OffscreenRenderer, RenderResult

__all__ = [
    "DEFAULT_SAMPLES",
    "SAMPLES_PER_FRAME",
    "Accumulation",
    "render_converged",
    "render_rows",
]

#: Samples per pixel of a converged render (``--samples``'s default).
DEFAULT_SAMPLES = 256
#: Samples per pixel a frame takes (the command line; the app takes fewer per frame).
SAMPLES_PER_FRAME = 16


class Accumulation:
    """The running mean of an off-screen renderer's Monte Carlo frames.

    Parameters
    ----------
    renderer : OffscreenRenderer
        Showing the scene (its camera placed).
    per_frame : int
        Samples per pixel of each frame.
    """

    def __init__(self, renderer: OffscreenRenderer, per_frame: int = SAMPLES_PER_FRAME) -> None:
        self.renderer = renderer
        self.per_frame = max(1, int(per_frame))
        self.reset()

    def reset(self) -> None:
        """Start again from no samples (after any change of the scene, camera or size)."""
        self.frames = 0
        self.samples = 0
        self._sum: np.ndarray | None = None
        self.coverage: np.ndarray | None = None
        self._pass: list | None = None  # [samples, rows done, its image, its coverage]

    @property
    def sampled(self) -> bool:
        """Whether frames are estimates (some object's environment is Monte Carlo); without,
        one frame is the exact image."""
        return self.renderer.view.env_sampled

    @property
    def image(self) -> np.ndarray | None:
        """The mean so far (float32 H x W x 3), None before the first frame."""
        if self._sum is None:
            return None
        return (self._sum / self.samples).astype(np.float32)

    def step(self, count: int | None = None) -> np.ndarray:
        """Render one more frame of ``count`` (default :attr:`per_frame`) samples per pixel and
        return the mean so far."""
        n = max(1, int(count or self.per_frame))
        self.renderer.view.set_env_samples(self.samples, n)
        res = self.renderer.render()
        frame = res.linear.astype(np.float64) * n
        self._sum = frame if self._sum is None else self._sum + frame
        self.samples += n
        self.frames += 1
        self.coverage = res.coverage
        return self.image

    def slice(self, rows: int, count: int | None = None) -> bool:
        """Render the next ``rows`` rows (from the bottom) of the current pass, a pass of
        ``count`` (default :attr:`per_frame`) samples per pixel opened if none is; whether
        that completed the pass (the mean then has its samples: :attr:`image`). ``count``
        only counts where a pass opens."""
        r = self.renderer
        w, h = r.size
        if self._pass is None:
            n = max(1, int(count or self.per_frame))
            self._pass = [n, 0, np.zeros((h, w, 3)), np.zeros((h, w), bool)]
        n, y0, buf, cov = self._pass
        y1 = min(h, y0 + max(1, int(rows)))
        res = render_rows(r, y0, y1, self.samples, n)
        top, bottom = h - y1, h - y0  # the band's rows, counted from the top
        buf[top:bottom] = res.linear
        cov[top:bottom] = res.coverage
        self._pass[1] = y1
        if y1 < h:
            return False
        self._pass = None
        self._sum = buf * n if self._sum is None else self._sum + buf * n
        self.samples += n
        self.frames += 1
        self.coverage = cov
        return True

    @property
    def pass_rows(self) -> int:
        """Rows of the open pass rendered so far (0: none open)."""
        return 0 if self._pass is None else self._pass[1]

    @property
    def pass_samples(self) -> int:
        """Samples per pixel of the open pass (0: none open)."""
        return 0 if self._pass is None else self._pass[0]

    def run(self, samples: int) -> RenderResult:
        """Accumulate up to ``samples`` samples per pixel (one frame if nothing is sampled)."""
        if not self.sampled:
            self.reset()
            self.renderer.view.set_env_samples(0, 1)
            return self.renderer.render()
        while self.samples < samples:
            self.step(min(self.per_frame, samples - self.samples))
        return RenderResult(self.image, self.coverage)


def render_converged(
    renderer: OffscreenRenderer, samples: int = DEFAULT_SAMPLES, per_frame: int = SAMPLES_PER_FRAME
) -> RenderResult:
    """The image of ``samples`` environment samples per pixel (as many frames of ``per_frame``
    as it takes); a scene whose objects need no sampling renders once."""
    if samples < 1 or not math.isfinite(samples):
        raise ValueError(f"samples must be at least 1, got {samples!r}")
    return Accumulation(renderer, per_frame).run(int(samples))


def render_rows(renderer: OffscreenRenderer, y0: int, y1: int, first: int, count: int):
    """Rows ``y0 .. y1 - 1`` (counted from the bottom) of the frame of samples ``first ..
    first + count - 1``, rendered alone: a :class:`~vislight.render.offscreen.RenderResult`
    of ``y1 - y0`` rows (row 0 at the top), pixel for pixel the whole frame's rows.

    The renderer's viewport is cut to the band and the camera's projection to match (the
    band's part of the whole frame's clip space stretched over the viewport); the shaders'
    ``vl_env_origin`` puts each pixel of the band where it is in the whole frame. Both are put
    back afterwards.
    """
    from vtkmodules.vtkCommonMath import vtkMatrix4x4

    w, h = renderer.size
    y0, y1 = max(0, int(y0)), min(h, int(y1))
    if y1 <= y0:
        raise ValueError(f"no rows between {y0} and {y1}")
    view = renderer.view
    if (y0, y1) == (0, h):
        view.set_env_samples(first, count)
        return renderer.render()
    cam = renderer.renderer.GetActiveCamera()
    near, far = cam.GetClippingRange()
    m = cam.GetProjectionTransformMatrix(w / h, -1, 1)
    p = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
    rows = y1 - y0
    centre = (y0 + y1) / h - 1.0  # the band's centre in the whole frame's NDC
    p[1] = (h / rows) * (p[1] - centre * p[3])
    band = vtkMatrix4x4()
    for i in range(4):
        for j in range(4):
            band.SetElement(i, j, float(p[i, j]))
    view.set_env_samples(first, count, (0.0, float(y0)))
    cam.SetExplicitProjectionTransformMatrix(band)
    cam.SetUseExplicitProjectionTransformMatrix(True)
    renderer.renderer.SetViewport(0.0, y0 / h, 1.0, y1 / h)
    try:
        return renderer.render()
    finally:
        renderer.renderer.SetViewport(0.0, 0.0, 1.0, 1.0)
        cam.SetUseExplicitProjectionTransformMatrix(False)
        cam.SetClippingRange(near, far)
        view.set_env_samples(first, count)
