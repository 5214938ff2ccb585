"""Cameras: presets that frame a scene, camera state as saved in scene files, linked views.

:class:`CameraLink` links several renderers to one camera. Sharing one
``vtkCamera`` does not re-render the other windows: the link renders every
other window from each window's ``EndEvent`` when the camera changed since the
last propagation, with one shared re-entrancy flag, so one render of view A
gives exactly one render of view B, for mouse, keyboard or programmatic
camera moves, with no ping-pong and no idle timer.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["VIEW_ANGLE", "FIT_MARGIN", "camera_for", "camera_state", "apply_camera", "CameraLink"]

#: Vertical field of view of the perspective camera, degrees.
VIEW_ANGLE = 30.0
#: Margin around the mesh's bounding sphere.
FIT_MARGIN = 1.1

_VIEW_DIRS = {
    "front": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "side": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "top": ((0.0, 1.0, 0.0), (0.0, 0.0, -1.0)),
    "iso": ((1.0, 1.0, 1.0), (0.0, 1.0, 0.0)),
}


def camera_for(
    view: str, projection: str, centre: Sequence[float], radius: float, aspect: float = 1.0
) -> dict[str, Any]:
    """Camera position, focal point, up vector and zoom that frame a bounding sphere.

    ``aspect`` is the viewport's width / height: a tall viewport moves the
    camera back so that the sphere fits horizontally too.
    """
    d, up = _VIEW_DIRS[view]
    d = np.asarray(d) / np.linalg.norm(d)
    r = max(float(radius), 1e-12) * FIT_MARGIN
    narrow = min(1.0, max(float(aspect), 1e-3))
    half = math.atan(math.tan(math.radians(VIEW_ANGLE / 2)) * narrow)
    dist = r / math.sin(half)
    return {
        "position": tuple(float(c) for c in np.asarray(centre) + d * dist),
        "focal_point": tuple(float(c) for c in centre),
        "view_up": up,
        "view_angle": VIEW_ANGLE,
        "parallel": projection == "ortho",
        "parallel_scale": r / narrow,
        "distance": dist,
    }


def camera_state(camera) -> dict[str, Any]:
    """A ``vtkCamera``'s state as saved in sessions and scene files."""
    return {
        "position": list(camera.GetPosition()),
        "focal_point": list(camera.GetFocalPoint()),
        "view_up": list(camera.GetViewUp()),
        "view_angle": camera.GetViewAngle(),
        "parallel": bool(camera.GetParallelProjection()),
        "parallel_scale": camera.GetParallelScale(),
    }


def apply_camera(camera, state: Mapping[str, Any]) -> None:
    """Set a ``vtkCamera`` from a state (:func:`camera_state`, :func:`camera_for`)."""
    camera.SetFocalPoint(*state["focal_point"])
    camera.SetPosition(*state["position"])
    camera.SetViewUp(*state["view_up"])
    camera.SetViewAngle(state.get("view_angle", VIEW_ANGLE))
    camera.SetParallelProjection(bool(state.get("parallel", False)))
    camera.SetParallelScale(state.get("parallel_scale", 1.0))


class CameraLink:
    """Link the cameras of ``renderers`` (each in its own render window)."""

    def __init__(self, renderers: Sequence, linked: bool = True) -> None:
        self.renderers = list(renderers)
        self.windows = [r.GetRenderWindow() for r in self.renderers]
        self._busy = False
        self._camera_mtime = -1
        self.linked = False
        self.propagations = 0
        self._observers = [(w, w.AddObserver("EndEvent", self._on_end)) for w in self.windows]
        self.set_linked(linked)

    @property
    def camera(self):
        return self.renderers[0].GetActiveCamera()

    def set_linked(self, linked: bool) -> None:
        """Link (all views take the first view's camera) or unlink (each gets a copy)."""
        from vtkmodules.vtkRenderingCore import vtkCamera

        linked = bool(linked)
        if linked == self.linked:
            return
        self.linked = linked
        shared = self.renderers[0].GetActiveCamera()
        for r in self.renderers[1:]:
            if linked:
                r.SetActiveCamera(shared)
            else:
                own = vtkCamera()
                own.DeepCopy(shared)
                r.SetActiveCamera(own)
        if linked:
            self._camera_mtime = -1
            self.render_all()

    def link_to(self, index: int) -> None:
        """Link, adopting the camera of view ``index``."""
        if not self.linked:
            self.renderers[0].GetActiveCamera().DeepCopy(self.renderers[index].GetActiveCamera())
        self.set_linked(True)

    @contextlib.contextmanager
    def held(self) -> Iterator[None]:
        """Frames drawn inside the block are not passed on to the other views: the caller draws
        each view itself."""
        self._busy = True
        try:
            yield
        finally:
            self._busy = False
            self._camera_mtime = self.camera.GetMTime()

    def render_all(self) -> None:
        with self.held():
            for w in self.windows:
                w.Render()

    def _on_end(self, window, _event) -> None:
        if self._busy or not self.linked:
            return
        mtime = self.camera.GetMTime()
        if mtime == self._camera_mtime:
            return  # not a camera move: only that view changed
        self._busy = True
        try:
            for w in self.windows:
                if w is not window:
                    w.Render()
                    self.propagations += 1
        finally:
            self._busy = False
            self._camera_mtime = self.camera.GetMTime()

    def close(self) -> None:
        for w, obs in self._observers:
            w.RemoveObserver(obs)
        self._observers = []
