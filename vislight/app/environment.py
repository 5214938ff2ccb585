"""The app's environment: the user action that sets it, and progressive accumulation (no Qt).

:class:`EnvironmentActions` is part of :class:`vislight.app.state.AppModel`
(``set_environment``: choose, change intensity or rotation live, show as the background, or
remove; undoable, consecutive slider steps merged into one change).

:class:`Progressive` is what the app's views show while a Monte Carlo environment is on screen
and nothing changes: for each view, an off-screen float renderer of the view's size, document
and camera accumulates passes of samples per pixel
(:class:`vislight.render.accumulate.Accumulation`, the command line's very estimate), and the
view shows the running mean through its display stage (exposure and warnings as ever). Any
change (the document, the camera, the view's size) restarts it from no samples; it stops at
:attr:`Progressive.cap`. The Qt side (a timer and the sample count in the status bar) is
:mod:`vislight.ui.progressive`.

In slices: each :meth:`Progressive.tick` renders one slice of one view's pass (a band of rows,
:meth:`vislight.render.accumulate.Accumulation.slice`), sized from the time the view's last
slices took so that one takes about :data:`SLICE_SECONDS`: a costly model (a measured
material takes seconds a frame on llvmpipe) is rendered a few rows at a time at one sample
per pixel a pass, a cheap one whole frames of up to :attr:`Progressive.per_frame` samples.
The event loop runs between slices, so the window keeps up with its user. A slice that
compiles a shader (a new renderer's first frame) cannot be cut: ``on_compile(True)`` comes
before it and ``on_compile(False)`` after, for the window to say so.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from vislight.app.history import Change
from vislight.render.accumulate import Accumulation
from vislight.render.environment import float_texture, update_float_texture
from vislight.render.offscreen import OffscreenRenderer
from vislight.render.sceneview import SceneView
from vislight.scene.environment import Environment

__all__ = ["EnvironmentActions", "Progressive", "PER_FRAME", "CAP", "SLICE_SECONDS"]

#: Samples per pixel each frame of the app's accumulation takes.
PER_FRAME = 4
#: The accumulation stops here (samples per pixel).
CAP = 1024
#: The work one tick does (seconds, what the slices are sized for).
SLICE_SECONDS = 0.04


class EnvironmentActions:
    """The environment's user action (mixed into :class:`vislight.app.state.AppModel`)."""

    def set_environment(self, environment: Environment | None) -> Change:
        """The scene's environment (None: none). A change of intensity or rotation alone is
        merged with the previous one of the same kind (a slider's steps)."""
        if environment is not None and not isinstance(environment, Environment):
            raise ValueError(f"expected an Environment or None, got {environment!r}")
        before = self.scene.environment
        merge = None
        if before is not None and environment is not None:
            changed = [k for k in ("intensity", "rotate", "background")
                       if getattr(before, k) != getattr(environment, k)]  # fmt: skip
            rest = ("intensity", "rotate", "background")
            if (
                len(changed) == 1
                and changed[0] != "background"
                and before.with_(**{k: getattr(environment, k) for k in rest}) == environment
            ):
                merge = f"environment:{changed[0]}"
        text = "environment" if environment is not None else "no environment"
        return self.edit(text, lambda s: setattr(s, "environment", environment), merge=merge)


def _camera_state(renderer) -> tuple:
    c = renderer.GetActiveCamera()
    return (
        c.GetPosition(),
        c.GetFocalPoint(),
        c.GetViewUp(),
        c.GetViewAngle(),
        c.GetParallelProjection(),
        c.GetParallelScale(),
        c.GetClippingRange(),
    )


class _Side:
    """One view's accumulation."""

    def __init__(self, view: SceneView) -> None:
        self.view = view
        self.renderer: OffscreenRenderer | None = None
        self.acc: Accumulation | None = None
        self.state: Any = None
        self.texture = None
        #: Rows of the next slice, samples per pixel of the next pass, seconds per row-sample.
        self.rows = 1
        self.count = 1
        self.rate: float | None = None

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
        self.renderer = self.acc = self.state = None
        if self.texture is not None:
            self.view.set_accumulated(None)
            self.texture = None


class Progressive:
    """Progressive accumulation of the app's views (see the module docstring).

    Parameters
    ----------
    views : mapping of side -> SceneView
        The app's on-screen views (display shaders).
    registry : optional
        Where the off-screen renderers look models up (the views' own by default).
    per_frame, cap : int
        Most samples per pixel of a pass, and where accumulation stops.
    slice_seconds : float
        The work one :meth:`tick` is sized for.
    """

    def __init__(
        self,
        views: Mapping[str, SceneView],
        registry=None,
        per_frame: int = PER_FRAME,
        cap: int = CAP,
        slice_seconds: float = SLICE_SECONDS,
    ) -> None:
        self.sides = {side: _Side(v) for side, v in views.items()}
        self.registry = registry
        self.per_frame = max(1, int(per_frame))
        self.cap = max(self.per_frame, int(cap))
        #: What one slice is sized for (seconds of work).
        self.slice_seconds = float(slice_seconds)
        self._turn = 0

    def samples(self, side: str) -> int:
        """Samples per pixel shown now in ``side`` (0: not accumulating)."""
        acc = self.sides[side].acc
        return acc.samples if acc is not None else 0

    @property
    def active(self) -> bool:
        """Whether some view shows a Monte Carlo environment."""
        return any(s.view.env_sampled for s in self.sides.values())

    def tick(self, on_compile=None) -> list[str]:
        """One more slice of one view that needs one (the views take turns); the sides whose
        image changed (render them). A view whose document, camera or size changed starts
        again. ``on_compile(bool)``: called before and after a slice that compiles a shader."""
        changed = []
        sides = list(self.sides)
        start = self._turn % len(sides)
        for k in range(len(sides)):
            side = sides[(start + k) % len(sides)]
            done = self._tick(self.sides[side], on_compile)
            if done is None:
                continue
            if done:
                changed.append(side)
            self._turn = (start + k + 1) % len(sides)
            break
        return changed

    def _tick(self, s: _Side, on_compile) -> bool | None:
        """One slice of ``s``: True if its image changed, False if not (yet), None if it
        needs no work."""
        view = s.view
        scene = view.scene
        if scene is None or not view.env_sampled:
            if s.texture is not None or s.renderer is not None:
                s.close()
                return True
            return None
        state = self._state(s)
        size = state[2]
        if min(size) < 1:
            return None
        if state != s.state:
            self._restart(s, scene, size)
            s.state = (scene.copy(), state[1], size)
        elif s.acc.samples >= self.cap:
            return None
        compiling = s.renderer.view.will_compile
        if compiling and on_compile is not None:
            on_compile(True)
        try:
            t0 = time.perf_counter()
            rows = s.rows
            count = s.acc.pass_samples or s.count
            whole = s.acc.slice(rows, s.count)
            seconds = time.perf_counter() - t0
        finally:
            if compiling and on_compile is not None:
                on_compile(False)
        if not compiling:
            self._adapt(s, seconds, min(rows, size[1]), count, size[1])
        if not whole:
            return False
        img = np.ascontiguousarray(s.acc.image[::-1])  # row 0 at the bottom
        if s.texture is not None and update_float_texture(s.texture, img):
            return True  # the same texture, new texels: nothing to bind again
        s.texture = float_texture(img)
        view.set_accumulated(s.texture)
        return True

    def _adapt(self, s: _Side, seconds: float, rows: int, count: int, height: int) -> None:
        """Size ``s``'s next slice from the last one's time: its rows x samples scaled by
        :attr:`slice_seconds` over the time it took (at most doubled or halved a slice: a
        frame's fixed cost does not shrink with the band), whole rows, at least one; the
        samples of a pass only where it opens."""
        done = max(1, rows * count)
        s.rate = seconds / done
        units = done * min(2.0, max(0.5, self.slice_seconds / max(seconds, 1e-6)))
        if s.acc is None or s.acc.pass_rows == 0:  # the next slice opens a pass
            s.count = int(min(self.per_frame, max(1, units // height)))
        s.rows = int(min(height, max(1, units // s.count)))

    def _restart(self, s: _Side, scene, size) -> None:
        if s.renderer is None or s.renderer.size != size:
            if s.renderer is not None:
                s.renderer.close()
            s.renderer = OffscreenRenderer(size, self.registry or s.view.registry)
        r = s.renderer
        r.load(scene, markers=False)
        cam = r.renderer.GetActiveCamera()
        cam.DeepCopy(s.view.renderer.GetActiveCamera())
        s.acc = Accumulation(r, self.per_frame)
        if s.rate is None:  # a first slice of a few rows at one sample, then as measured
            s.rows, s.count = max(1, size[1] // 16), 1
        s.rows, s.count = min(s.rows * s.count, size[1]), 1  # a new pass: rows first

    def _state(self, s: _Side) -> tuple:
        view = s.view
        return (
            view.scene,
            _camera_state(view.renderer),
            tuple(view.renderer.GetRenderWindow().GetSize()),
        )

    def stale(self, side: str) -> bool:
        """Whether ``side`` shows an accumulated image of another document, camera or size."""
        s = self.sides[side]
        return s.texture is not None and s.state is not None and self._state(s) != s.state

    def drop(self, side: str) -> None:
        """Show ``side``'s live frame (the next tick starts again)."""
        s = self.sides[side]
        s.state = None
        if s.texture is not None:
            s.view.set_accumulated(None)
            s.texture = None

    def close(self) -> None:
        for s in self.sides.values():
            s.close()
