"""One mesh shaded by one model in one VTK renderer (no Qt).

:class:`SceneView` is the part shared by the off-screen renderer and each of
the app's views: the mesh actor, its :class:`~vislight.shading.ModelShader`,
the light markers and the camera presets. It works on any PyVista plotter
(an off-screen :class:`pyvista.Plotter` or a ``pyvistaqt.QtInteractor``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .lights import Light
from .material import resolve_material
from .meshes import MeshData, with_tangents
from .models.base import LightingModel
from .shading import ModelShader, load_texture

__all__ = ["VIEW_ANGLE", "FIT_MARGIN", "SceneView", "camera_for", "camera_state", "apply_camera", "resolve_texture"]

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


def camera_for(view: str, projection: str, centre: Sequence[float], radius: float,
               aspect: float = 1.0) -> dict[str, Any]:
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
    return {"position": list(camera.GetPosition()), "focal_point": list(camera.GetFocalPoint()),
            "view_up": list(camera.GetViewUp()), "view_angle": camera.GetViewAngle(),
            "parallel": bool(camera.GetParallelProjection()), "parallel_scale": camera.GetParallelScale()}


def apply_camera(camera, state: Mapping[str, Any]) -> None:
    """Set a ``vtkCamera`` from a state (:func:`camera_state`, :func:`camera_for`)."""
    camera.SetFocalPoint(*state["focal_point"])
    camera.SetPosition(*state["position"])
    camera.SetViewUp(*state["view_up"])
    camera.SetViewAngle(state.get("view_angle", VIEW_ANGLE))
    camera.SetParallelProjection(bool(state.get("parallel", False)))
    camera.SetParallelScale(state.get("parallel_scale", 1.0))


def resolve_texture(spec: Any, role: str, mesh: MeshData | None) -> Path | None:
    """The image file for a texture setting: a path, ``"auto"`` (the mesh's own) or None.

    Raises FileNotFoundError naming the role and the path when a file is missing.
    """
    if spec is None or spec == "none":
        return None
    if spec == "auto":
        return mesh.textures.get(role) if mesh is not None else None
    p = Path(spec)
    if not p.is_file():
        raise FileNotFoundError(f"cannot read {role} texture {str(p)!r}: no such file")
    return p


class SceneView:
    """The shaded mesh, light markers and camera of one renderer.

    Parameters
    ----------
    plotter : pyvista.BasePlotter
        Off-screen plotter or ``QtInteractor``. Its lights are replaced by one
        headlight (VTK drops normals from the shader when no light is on;
        vislight's own code does the lighting).
    """

    def __init__(self, plotter) -> None:
        import pyvista as pv
        from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

        self.plotter = plotter
        self.renderer = plotter.renderer
        self.renderer.RemoveAllLights()
        plotter.add_light(pv.Light(light_type="headlight"))
        self.mapper = vtkPolyDataMapper()
        self.mapper.ScalarVisibilityOff()
        self.actor = vtkActor()
        self.actor.SetMapper(self.mapper)
        self.actor.GetProperty().SetInterpolationToPhong()
        self.actor.VisibilityOff()
        self.renderer.AddActor(self.actor)
        self.shader: ModelShader | None = None
        self.mesh: MeshData | None = None
        self.lights: list[Light] = []  # as given (auto positions unresolved)
        self.markers_visible = True
        self._markers: list = []
        self._texture_paths: dict[str, Path | None] = {"diffuse": None, "specular": None, "normal": None}
        self._tangents: tuple[int, Any] | None = None  # (id of the mesh's poly, the poly with tangents)
        self.centre = np.zeros(3)
        self.radius = 1.0

    # ------------------------------------------------------------------
    def setup(self, mesh: MeshData, model: type[LightingModel], params=None, material=None,
              lights: Sequence[Light] = (), ambient: Any = 0.1, diffuse_texture: Any = "auto",
              specular_texture: Any = "auto", markers: bool = True, all_effects: bool = False,
              normal_texture: Any = None) -> None:
        """Set everything at once. Validates all inputs before changing anything.

        ``all_effects`` shades with the all-effects uber-shader instead of the
        shader specialised to the object's effect set. ``normal_texture`` is a
        normal map (tangent space; the mesh gets point tangents for it).
        """
        params = model.resolve(params)
        material = resolve_material(material)
        tex_paths = {"diffuse": resolve_texture(diffuse_texture, "diffuse", mesh),
                     "specular": resolve_texture(specular_texture, "specular", mesh),
                     "normal": resolve_texture(normal_texture, "normal", mesh)}
        textures = {k: load_texture(p) if p else None for k, p in tex_paths.items()}
        self._texture_paths = tex_paths
        self._set_mesh(mesh)
        self.lights = list(lights)
        self.markers_visible = markers
        resolved = self.resolved_lights()
        if self.shader is None:
            self.shader = ModelShader(self.actor, self.renderer, model, params, material, resolved, ambient,
                                      textures, all_effects)
        else:
            self.shader.all_effects = bool(all_effects)
            self.shader.set_model(model, params, keep_values=False)
            self.shader.set_material(**material)
            self.shader.set_ambient(ambient)
            self.shader.set_textures(textures["diffuse"], textures["specular"], textures["normal"])
            self.shader.set_lights(resolved)
        self._update_markers()

    def _set_mesh(self, mesh: MeshData) -> None:
        self.mesh = mesh
        self._update_mapper_input()
        self.actor.VisibilityOn()
        pts = np.asarray(mesh.poly.points)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self.centre = (lo + hi) / 2
        self.radius = float(np.max(np.linalg.norm(pts - self.centre, axis=1))) or 1.0

    def _update_mapper_input(self) -> None:
        """The mesh, with point tangents while a normal map is in use."""
        poly = self.mesh.poly
        if self._texture_paths.get("normal") is not None:
            if self._tangents is None or self._tangents[0] != id(poly):
                self._tangents = (id(poly), with_tangents(poly))
            poly = self._tangents[1]
        self.mapper.SetInputData(poly)

    def set_mesh(self, mesh: MeshData, diffuse_texture: Any = "auto", specular_texture: Any = "auto",
                 normal_texture: Any = None) -> None:
        """Show another mesh (textures re-resolved: ``"auto"`` follows the mesh)."""
        self._require_shader()
        d = resolve_texture(diffuse_texture, "diffuse", mesh)
        s = resolve_texture(specular_texture, "specular", mesh)
        n = resolve_texture(normal_texture, "normal", mesh)
        self._set_mesh(mesh)
        self._apply_textures(d, s, n)
        self.shader.set_lights(self.resolved_lights())  # auto positions follow the mesh
        self._update_markers()

    def set_textures(self, diffuse: Any = "auto", specular: Any = "auto", normal: Any = None) -> None:
        """Diffuse texture, specular map and normal map: paths, ``"auto"`` (the mesh's own) or None."""
        self._require_shader()
        self._apply_textures(resolve_texture(diffuse, "diffuse", self.mesh),
                             resolve_texture(specular, "specular", self.mesh),
                             resolve_texture(normal, "normal", self.mesh))

    def _apply_textures(self, d: Path | None, s: Path | None, n: Path | None = None) -> None:
        paths = {"diffuse": d, "specular": s, "normal": n}
        if paths != self._texture_paths:
            self._texture_paths = paths
            self._update_mapper_input()
            self.shader.set_textures(*(load_texture(p) if p else None for p in (d, s, n)))

    def set_model(self, model: type[LightingModel], params=None, keep_values: bool = True) -> None:
        self._require_shader()
        self.shader.set_model(model, params, keep_values)

    def set_params(self, **values: Any) -> None:
        self._require_shader()
        self.shader.set_params(**values)

    def set_material(self, **values: Any) -> None:
        self._require_shader()
        self.shader.set_material(**values)

    def set_ambient(self, ambient: Any) -> None:
        self._require_shader()
        self.shader.set_ambient(ambient)

    def set_lights(self, lights: Sequence[Light]) -> None:
        self._require_shader()
        self.lights = list(lights)
        self.shader.set_lights(self.resolved_lights())
        self._update_markers()

    def set_markers(self, visible: bool) -> None:
        self.markers_visible = bool(visible)
        self._update_markers()

    def resolved_lights(self) -> list[Light]:
        """The lights with automatic positions and spot directions filled in."""
        return [l.resolved(self.centre, self.radius) for l in self.lights]

    def _require_shader(self) -> None:
        if self.shader is None:
            raise RuntimeError("SceneView.setup() has not been called")

    def _update_markers(self) -> None:
        import pyvista as pv

        for m in self._markers:
            self.renderer.RemoveActor(m)
        self._markers = []
        if not self.markers_visible:
            return
        for light in self.resolved_lights():
            if light.positional:
                colour = np.asarray(light.color, dtype=float)
                colour = colour / colour.max() if colour.max() > 0 else colour
                sphere = pv.Sphere(radius=self.marker_radius, center=light.position)
                self._markers.append(self.plotter.add_mesh(sphere, color=colour, lighting=False,
                                                           pickable=False, reset_camera=False))

    @property
    def marker_radius(self) -> float:
        return 0.04 * self.radius

    # ------------------------------------------------------------------
    def set_view(self, view: str, projection: str | None = None) -> None:
        """Camera preset ``front``/``side``/``top``/``iso``; projection kept unless given."""
        c = self.renderer.GetActiveCamera()
        if projection is None:
            projection = "ortho" if c.GetParallelProjection() else "perspective"
        w, h = self.renderer.GetSize()
        aspect = w / h if w > 0 and h > 0 else 1.0
        apply_camera(c, camera_for(view, projection, self.centre, self.radius, aspect))
        self.renderer.ResetCameraClippingRange()

    def close(self) -> None:
        """Detach the shader (its replacements and camera observer)."""
        if self.shader is not None:
            self.shader.detach()
            self.shader = None
