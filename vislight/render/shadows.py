"""VTK's shadow maps for the shadow-casting lights of one renderer.

VTK's light 0 stays the headlight (so normals reach the shader); one VTK
light per shadow-casting light follows, in order, which is what the composed
code's map indices assume (:meth:`vislight.shaders.effects.EffectSet.shadow_factor`).
They only bake maps: in the shadow pass VTK's own light code is compiled out
(:func:`vislight.render.shading.install_replacements`). The passes are rebuilt
only when the kinds of shadow lights change; moving a light only moves its VTK
light.

VTK bakes a shadow map with the viewport's aspect ratio ``a`` (and looks it up
with 1, which the composed code corrects): in a viewport taller than wide the
map covers only ``a`` of the light's width. So a spot light's VTK cone is
widened to ``atan(tan(cutoff) / a)``. A directional light is baked as a spot
light :data:`SUN_DISTANCE` scene radii away whose cone just covers the scene
(a parallel map's extent cannot be widened; the rays' spread is under
1 / SUN_DISTANCE), and a point light as a spot light whose cone holds every
object's points (VTK's cones stay under 90 degrees: a point light among the
objects gets a warning). The maps are re-baked whenever the aspect ratio
changes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from vislight.scene.lights import Light
from vislight.shaders.effects import SHADOW_KINDS

__all__ = ["SUN_DISTANCE", "MARKER_OPACITY", "ShadowMaps"]

#: How far (in scene radii) the shadow map of a directional light is baked from.
SUN_DISTANCE = 200.0
#: Opacity of light markers: just below 1, so that they are drawn in the translucent pass, which
#: VTK's shadow-map baker skips (an opaque marker around a light would shadow the whole scene).
MARKER_OPACITY = 0.999


def _shadow_passes():
    """VTK's shadow-map baking and shadow passes behind a camera pass: (shadow pass, camera pass).

    Only opaque props cast and receive shadows; translucent ones (the light
    markers, :data:`MARKER_OPACITY`) and overlays are drawn after them."""
    from vtkmodules.vtkRenderingOpenGL2 import (
        vtkCameraPass,
        vtkOverlayPass,
        vtkRenderPassCollection,
        vtkSequencePass,
        vtkShadowMapPass,
        vtkTranslucentPass,
    )

    shadows = vtkShadowMapPass()
    passes = vtkRenderPassCollection()
    passes.AddItem(shadows.GetShadowMapBakerPass())
    passes.AddItem(shadows)
    passes.AddItem(vtkTranslucentPass())
    passes.AddItem(vtkOverlayPass())
    seq = vtkSequencePass()
    seq.SetPasses(passes)
    cam = vtkCameraPass()
    cam.SetDelegatePass(seq)
    return shadows, cam


class ShadowMaps:
    """The VTK lights and passes that bake and apply shadow maps in one renderer.

    Parameters
    ----------
    renderer : vtkRenderer
    install_pass : callable
        ``install_pass(render_pass_or_None)`` puts the shadow-map passes in
        place (None: the default passes).
    """

    def __init__(self, renderer, install_pass: Callable[[Any], None]) -> None:
        self.renderer = renderer
        self._install_pass = install_pass
        self._vtk_lights: list = []
        self._pass = None
        self._kinds: tuple[str, ...] = ()
        self._lights: list[Light] = []
        self._points = np.zeros((0, 3))
        self._centre = np.zeros(3)
        self._radius = 1.0
        self._baked_aspect: float | None = None
        #: What the maps cannot cover (a point light among the objects), for the user.
        self.warnings: list[str] = []
        self._observer = renderer.AddObserver("StartEvent", self._on_start)

    @property
    def rendered(self) -> bool:
        """Whether VTK's shadow-map passes are in place."""
        return self._pass is not None

    def update(
        self,
        lights: Sequence[Light],
        casting: Sequence[int],
        points: np.ndarray,
        centre: np.ndarray,
        radius: float,
    ) -> None:
        """Maps for ``lights[i]`` (resolved) of every ``i`` in ``casting``; ``points`` is a
        sample of every object's world points (what a point light's cone must hold)."""
        from vtkmodules.vtkRenderingCore import vtkLight

        self._points, self._centre, self._radius = points, np.asarray(centre), float(radius)
        shadowed = [lights[i] for i in casting if lights[i].kind in SHADOW_KINDS]
        kinds = tuple(light.kind for light in shadowed)
        if kinds != self._kinds:
            for vl in self._vtk_lights:
                self.renderer.RemoveLight(vl)
            self._vtk_lights = []
            self._release_pass()
            for _ in shadowed:
                vl = vtkLight()
                vl.SetLightTypeToSceneLight()
                self.renderer.AddLight(vl)
                self._vtk_lights.append(vl)
            self._kinds = kinds
            if shadowed:
                self._pass, passes = _shadow_passes()
                self._install_pass(passes)
        for vl, light in zip(self._vtk_lights, shadowed):
            d = light.unit_direction()
            vl.SetPositional(True)
            if light.kind == "spot":
                vl.SetPosition(*light.position)
                vl.SetFocalPoint(*(np.asarray(light.position) - d))
            elif light.kind == "point":  # a spot light aimed at the objects (cone: _fit)
                vl.SetPosition(*light.position)
                axis, _half = self._point_cone(light.position)
                vl.SetFocalPoint(*(np.asarray(light.position) + axis))
            else:  # directional: a spot light far along its direction, aimed at the centre
                vl.SetPosition(*(self._centre + d * SUN_DISTANCE * self._radius))
                vl.SetFocalPoint(*self._centre)
        self._lights = shadowed
        self._baked_aspect = None
        self._fit()

    def _point_cone(self, position) -> tuple[np.ndarray, float]:
        """Axis (unit) and half-angle (radians, 1 degree of margin) of the cone from
        ``position`` that holds the objects' points."""
        pts = self._points
        pos = np.asarray(position, dtype=float)
        if not len(pts):
            return np.array([0.0, -1.0, 0.0]), math.pi / 2
        d = pts - pos
        dist = np.linalg.norm(d, axis=1)
        far = dist > 1e-9 * self._radius
        d = d[far] / dist[far, None]
        axis = d.mean(axis=0)
        norm = np.linalg.norm(axis)
        if not len(d) or norm < 1e-6:  # the objects surround the light
            return np.array([0.0, -1.0, 0.0]), math.pi
        axis /= norm
        half = float(np.arccos(np.clip((d @ axis).min(), -1.0, 1.0)))
        return axis, half + math.radians(1.0)

    def _on_start(self, *_: Any) -> None:
        if self._vtk_lights and self.renderer.GetTiledAspectRatio() != self._baked_aspect:
            self._fit()

    def _fit(self) -> None:
        """Cone angles for this viewport's aspect ratio (see the module docstring)."""
        a = self.renderer.GetTiledAspectRatio()
        a = a if a > 0 and math.isfinite(a) else 1.0
        narrow = min(1.0, a)
        warnings = []
        for vl, light in zip(self._vtk_lights, self._lights):
            if light.kind == "spot":
                tan_half = math.tan(math.radians(min(light.cutoff, 89.0)))
            elif light.kind == "point":  # the cone from the light that holds every object
                half = self._point_cone(light.position)[1]
                tan_half = math.tan(half) if half < math.radians(89.9) else math.inf
                if not math.isfinite(tan_half) or math.degrees(math.atan(tan_half / narrow)) > 89:
                    where = tuple(round(c, 3) for c in light.position)
                    warnings.append(
                        f"a point light at {where} is among the objects: its shadow map reaches "
                        "only 89 degrees around the objects"
                    )
            else:
                tan_half = 1.0 / (SUN_DISTANCE - 1.0)  # the bounding sphere seen from the light
            vl.SetConeAngle(min(89.0, math.degrees(math.atan(tan_half / narrow))))
            vl.Modified()  # re-bake
        self.warnings = warnings
        self._baked_aspect = self.renderer.GetTiledAspectRatio()

    def _release_pass(self) -> None:
        if self._pass is not None:
            self._pass.ReleaseGraphicsResources(self.renderer.GetRenderWindow())
            self._pass = None
            self._install_pass(None)

    def close(self) -> None:
        """Remove the VTK lights, the passes and the observer."""
        self.update([], [], self._points, self._centre, self._radius)
        self.renderer.RemoveObserver(self._observer)
