"""The app's camera: presets that frame the scene, explicit cameras, and framing kept through
resizes (no Qt).

:class:`CameraActions` is part of :class:`vislight.app.state.AppModel`: the presets
(``set_view``), a camera from a scene file (``set_camera``), and the rule that keeps a framed
view framed when the window changes shape (``viewports_resized``; ``first_frames`` for the
first frames of what was opened, each view drawn once).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vislight.app.events import EventKind
from vislight.render.camera import apply_camera, camera_state
from vislight.scene.document import SIDES

__all__ = ["CameraActions"]


class CameraActions:
    """The camera's user actions (mixed into :class:`vislight.app.state.AppModel`, which has
    the views, the camera link and ``render_all``)."""

    #: The cameras as the last preset framed them (None: moved or set since).
    _framed: dict[str, dict] | None = None
    #: The views' sizes when last framed for them or drawn after a resize.
    _shapes: list[tuple[int, ...]] | None = None

    def _cameras(self):
        sides = SIDES if not self.link.linked else ("left",)
        return [self.views[s] for s in sides]

    def set_view(
        self,
        preset: str | None = None,
        projection: str | None = None,
        lights: bool = False,
        render: bool = True,
    ) -> None:
        """Frame every object (and, with ``lights``, every point and spot light) from a preset
        (``front``, ``side``, ``top``, ``iso``), by the rule ``vislight render`` frames with.

        The views stay framed: while the camera is not moved, a view that changes shape
        (:meth:`viewports_resized`) is framed again for its new shape. ``render`` False: the
        views are drawn by the caller."""
        self.preset = preset or self.preset
        self.projection = projection or self.projection
        self._frame_lights = bool(lights)
        for sv in self.views.values():
            sv.set_view(self.preset, self.projection, lights=self._frame_lights)
        self._framed = {side: self._camera_of(side) for side in SIDES}
        if render:
            self.render_all()
        self.emit(EventKind.CAMERA)

    def _camera_of(self, side: str) -> dict[str, Any]:
        return camera_state(self.views[side].renderer.GetActiveCamera())

    @property
    def framed(self) -> bool:
        """Whether the cameras are as the last preset framed them (not moved since)."""
        if self._framed is None:
            return False
        for side in SIDES:
            now, then = self._camera_of(side), self._framed[side]
            if any(
                not np.allclose(np.ravel(now[k]), np.ravel(then[k]), rtol=1e-9, atol=1e-12)
                for k in ("position", "focal_point", "view_up", "view_angle", "parallel_scale")
            ):
                return False
        return True

    def viewports_resized(self) -> None:
        """The views changed shape: frame them again if the camera was not moved since the
        last preset (what is framed stays whole on any screen and after any resize) and draw
        them; nothing where neither view's size changed since the last call (the views drew
        themselves)."""
        sizes = self._sizes()
        if sizes == self._shapes:
            return
        self._shapes = sizes
        if self.framed:
            self.set_view(lights=self._frame_lights)
        else:
            self.render_all()

    def first_frames(self) -> None:
        """The first frames of what was opened, once the window has its shape: framed for the
        views' shape (as :meth:`viewports_resized`), each view drawn once and checked
        (:class:`~vislight.render.shading.ShaderCompileError` where an object's GLSL does not
        compile)."""
        self._shapes = self._sizes()
        if self.framed:
            self.set_view(lights=self._frame_lights, render=False)
        with self.link.held():
            for side in SIDES:
                self.render_checked(side)

    def _sizes(self) -> list[tuple[int, ...]]:
        return [tuple(self.window(side).GetSize()) for side in SIDES]

    def set_camera(self, state: Mapping[str, Any]) -> None:
        """An explicit camera (as saved in scene files)."""
        for sv in self._cameras():
            apply_camera(sv.renderer.GetActiveCamera(), state)
            sv.renderer.ResetCameraClippingRange()
        self._framed = None
        self.projection = "ortho" if state.get("parallel") else "perspective"
        self.render_all()
        self.emit(EventKind.CAMERA)

    def camera_state(self) -> dict[str, Any]:
        return camera_state(self.views["left"].renderer.GetActiveCamera())

    def apply_document_camera(self) -> None:
        """The document's camera: explicit, or its preset framing every object."""
        cam = self.scene.camera
        if "position" in cam:
            self.set_camera(cam)
        else:
            self.set_view(cam.get("view", "front"), cam.get("projection", "perspective"))
