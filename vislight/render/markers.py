"""Light markers: a sphere at every point and spot light, one actor for all, a constant size on
screen.

The spheres are glyphs of one ``vtkGlyph3D`` (one actor however many lights
there are), scaled before every frame (the renderer's ``StartEvent``) so that
each is :attr:`LightMarkers.pixels` across on screen whatever the zoom. They are
drawn unlit in the light's colour and translucent (:data:`MARKER_OPACITY`): VTK's
shadow-map baker skips translucent props, so a marker never shadows the scene.
:meth:`LightMarkers.hit` finds the marker under a point of the window, which is
how the app lets the user drag a light.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vislight.render.shadows import MARKER_OPACITY
from vislight.scene.lights import Light

__all__ = ["LightMarkers"]


class LightMarkers:
    """The markers of one renderer's lights.

    Parameters
    ----------
    renderer : vtkRenderer
    pixels : float
        Diameter of a marker on screen, in pixels.
    """

    def __init__(self, renderer, pixels: float = 14.0) -> None:
        from vtkmodules.vtkCommonCore import vtkFloatArray, vtkPoints, vtkUnsignedCharArray
        from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkPolyData
        from vtkmodules.vtkFiltersCore import vtkGlyph3D
        from vtkmodules.vtkFiltersSources import vtkSphereSource
        from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

        self.renderer = renderer
        self.pixels = float(pixels)
        self.indices: list[int] = []  # the lights that have a marker, by their index
        self.positions = np.zeros((0, 3))
        source = vtkSphereSource()
        source.SetRadius(0.5)
        source.SetThetaResolution(20)
        source.SetPhiResolution(14)
        self._points = vtkPoints()
        self._poly = vtkPolyData()
        self._poly.SetPoints(self._points)
        self._scale = vtkFloatArray()
        self._scale.SetName("scale")
        self._colours = vtkUnsignedCharArray()
        self._colours.SetName("colours")
        self._colours.SetNumberOfComponents(3)
        self._poly.GetPointData().AddArray(self._scale)
        self._poly.GetPointData().AddArray(self._colours)
        glyph = vtkGlyph3D()
        glyph.SetSourceConnection(source.GetOutputPort())
        glyph.SetInputData(self._poly)
        glyph.SetScaleModeToScaleByScalar()
        glyph.SetColorModeToColorByScalar()
        glyph.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "scale")
        glyph.OrientOff()
        self._glyph = glyph
        mapper = vtkPolyDataMapper()
        mapper.SetInputConnection(glyph.GetOutputPort())
        mapper.SetScalarModeToUsePointFieldData()
        mapper.SelectColorArray("colours")
        mapper.SetColorModeToDirectScalars()
        mapper.ScalarVisibilityOn()
        self.actor = vtkActor()
        self.actor.SetMapper(mapper)
        self.actor.PickableOff()
        prop = self.actor.GetProperty()
        prop.LightingOff()
        prop.SetOpacity(MARKER_OPACITY)
        self.actor.VisibilityOff()
        renderer.AddActor(self.actor)
        self._observer = renderer.AddObserver("StartEvent", lambda *_: self._rescale())

    @property
    def visible(self) -> bool:
        return bool(self.actor.GetVisibility())

    def set_visible(self, on: bool) -> None:
        self.actor.SetVisibility(bool(on) and len(self.indices) > 0)

    def set_lights(self, lights: Sequence[Light], visible: bool = True) -> None:
        """Markers for the point and spot lights among ``lights`` (resolved: positions set)."""
        self.indices = [i for i, light in enumerate(lights) if light.positional]
        self.positions = np.array([lights[i].position for i in self.indices], dtype=float)
        self._points.Reset()
        self._colours.Reset()
        for i in self.indices:
            self._points.InsertNextPoint(*lights[i].position)
            c = np.asarray(lights[i].color, dtype=float)
            c = c / c.max() if c.max() > 0 else np.array([0.3, 0.3, 0.3])
            self._colours.InsertNextTuple3(*(int(round(255 * v)) for v in c))
        self._points.Modified()
        self._colours.Modified()
        self._rescale()
        self.set_visible(visible)

    def move(self, index: int, position: Sequence[float]) -> None:
        """Move light ``index``'s marker (while it is dragged, before the document follows)."""
        if index in self.indices:
            k = self.indices.index(index)
            self.positions[k] = position
            self._points.SetPoint(k, *position)
            self._points.Modified()
            self._rescale()

    def world_per_pixel(self, point: Sequence[float]) -> float:
        """World units per pixel at ``point`` in this renderer's current view."""
        cam = self.renderer.GetActiveCamera()
        h = max(self.renderer.GetSize()[1], 1)
        if cam.GetParallelProjection():
            return 2.0 * cam.GetParallelScale() / h
        d = np.dot(np.asarray(point) - np.asarray(cam.GetPosition()), self._view_axis(cam))
        half = math.radians(cam.GetViewAngle()) / 2.0
        return 2.0 * max(float(d), 1e-12) * math.tan(half) / h

    @staticmethod
    def _view_axis(cam) -> np.ndarray:
        d = np.asarray(cam.GetFocalPoint()) - np.asarray(cam.GetPosition())
        n = np.linalg.norm(d)
        return d / n if n > 0 else np.array([0.0, 0.0, -1.0])

    def _rescale(self) -> None:
        self._scale.Reset()
        for p in self.positions:
            self._scale.InsertNextValue(self.pixels * self.world_per_pixel(p))
        self._scale.Modified()
        self._poly.Modified()

    # ------------------------------------------------------------------
    # Picking and dragging (display coordinates: pixels, origin at the bottom left)
    def display_position(self, k: int) -> tuple[float, float, float]:
        """Display x, y and depth z of the ``k``-th marker."""
        r = self.renderer
        r.SetWorldPoint(*self.positions[k], 1.0)
        r.WorldToDisplay()
        return r.GetDisplayPoint()

    def hit(self, x: float, y: float, slack: float = 4.0) -> int | None:
        """The index of the light whose marker is under display point ``(x, y)``, or None."""
        if not self.visible:
            return None
        best, where = None, self.pixels / 2.0 + slack
        for k, i in enumerate(self.indices):
            dx, dy, dz = self.display_position(k)
            if 0.0 <= dz <= 1.0:
                dist = math.hypot(dx - x, dy - y)
                if dist <= where:
                    best, where = i, dist
        return best

    def world_at(self, x: float, y: float, depth: float) -> tuple[float, float, float]:
        """The world point at display ``(x, y)`` and depth ``depth`` (as from
        :meth:`display_position`): a dragged marker stays at its depth."""
        r = self.renderer
        r.SetDisplayPoint(x, y, depth)
        r.DisplayToWorld()
        wx, wy, wz, w = r.GetWorldPoint()
        return (wx / w, wy / w, wz / w) if w else (wx, wy, wz)

    def depth_of(self, index: int) -> float:
        return self.display_position(self.indices.index(index))[2]

    def close(self) -> None:
        self.renderer.RemoveObserver(self._observer)
        self.renderer.RemoveActor(self.actor)
