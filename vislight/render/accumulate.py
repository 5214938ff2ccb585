"""Progressive Monte Carlo accumulation of environment lighting (no Qt).

A Monte Carlo frame (:mod:`vislight.shaders.environment`) estimates the environment's light
with ``count`` samples per pixel, the sample indices ``first .. first + count - 1`` of each
pixel's own low-discrepancy sequence. :class:`Accumulation` renders frame after frame, each
with the next indices, and keeps their running mean in a float64 buffer: after ``k`` frames the
buffer is exactly the estimate of ``k * count`` samples per pixel (the same image whatever the
samples per frame, up to float rounding). :func:`render_converged` is what the command line
renders (``--samples``); the app (:class:`vislight.app.environment.Progressive`) runs the same
accumulation while nothing changes and restarts it on any change.
"""

from __future__ import annotations

import math

import numpy as np

from vislight.render.offscreen import OffscreenRenderer, RenderResult

__all__ = ["DEFAULT_SAMPLES", "SAMPLES_PER_FRAME", "Accumulation", "render_converged"]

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
