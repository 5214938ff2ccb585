"""Linked views: several renderers, one camera, always the same frame (no Qt).

Sharing one ``vtkCamera`` does not re-render the other windows. The link
renders every other window from each window's ``EndEvent`` when the camera
changed since the last propagation, with one shared re-entrancy flag: one
render of view A gives exactly one render of view B, for mouse, keyboard or
programmatic camera moves, with no ping-pong and no idle timer.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["CameraLink"]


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

    def render_all(self) -> None:
        self._busy = True
        try:
            for w in self.windows:
                w.Render()
        finally:
            self._busy = False
        self._camera_mtime = self.camera.GetMTime()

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
