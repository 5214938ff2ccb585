"""Objects shaded by their models in one VTK renderer (no Qt).

:class:`SceneView` is the part shared by the off-screen renderers and each of
the app's views: the object actors, their shaders (:class:`~vislight.shading.ModelShader`),
the light markers, the shadow-map passes and the camera presets. It works on any PyVista plotter
(an off-screen :class:`pyvista.Plotter` or a ``pyvistaqt.QtInteractor``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.render.meshes import MeshData, with_tangents
from vislight.render.shading import ModelShader, load_texture
from vislight.scene.lights import Light, shadow_flags
from vislight.scene.material import resolve_material
from vislight.shaders.effects import SHADOW_KINDS

__all__ = [
    "VIEW_ANGLE",
    "FIT_MARGIN",
    "SceneView",
    "ObjectView",
    "camera_for",
    "camera_state",
    "apply_camera",
    "resolve_texture",
    "transform_matrix",
    "object_matrix",
    "prepare_object",
    "IDENTITY",
]

#: Vertical field of view of the perspective camera, degrees.
VIEW_ANGLE = 30.0
#: Margin around the mesh's bounding sphere.
FIT_MARGIN = 1.1

#: (translate, rotate in degrees, scale) of an untransformed object.
IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
Transform = tuple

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
    """The shaded objects, light markers, shadows and camera of one renderer.

    One object is the *subject*: its mesh, model, material and textures are
    what :meth:`set_model`, :meth:`set_params`, :meth:`set_material` and
    :meth:`set_textures` change (in the app, the object whose models the two
    views compare). The other objects (:attr:`others`) each keep their own
    model and values. Lights, ambient light and shadows are the whole
    scene's; automatic light positions and camera presets frame the bounding
    sphere of all objects (in world coordinates).

    Parameters
    ----------
    plotter : pyvista.BasePlotter
        Off-screen plotter or ``QtInteractor``. Its lights are replaced by one
        headlight (VTK drops normals from the shader when no light is on;
        vislight's own code does the lighting).
    install_pass : callable, optional
        ``install_pass(render_pass_or_None)`` puts the shadow-map passes in
        place (None: the default passes). Default: ``renderer.SetPass``; the
        off-screen renderer delegates from its float target instead.
    """

    def __init__(self, plotter, install_pass: Callable[[Any], None] | None = None) -> None:
        import pyvista as pv

        self.plotter = plotter
        self.renderer = plotter.renderer
        self.renderer.RemoveAllLights()
        plotter.add_light(pv.Light(light_type="headlight"))
        self.actor, self.mapper = _new_actor()
        self.actor.VisibilityOff()
        self.renderer.AddActor(self.actor)
        self.shader: ModelShader | None = None
        self.mesh: MeshData | None = None
        self.transform: Transform = IDENTITY
        self.others: list[ObjectView] = []
        self.lights: list[Light] = []  # as given (auto positions unresolved)
        self.shadows: list[bool] = []  # per light: casts shadows
        self.markers_visible = True
        self._markers: list = []
        self._texture_paths: dict[str, Path | None] = {
            "diffuse": None,
            "specular": None,
            "normal": None,
        }
        self._tangents: tuple[int, Any] | None = (
            None  # (id of the mesh's poly, the poly with tangents)
        )
        self._install_pass = install_pass if install_pass is not None else self.renderer.SetPass
        self._shadow_vtk_lights: list = []
        self._shadow_pass = None
        self._shadow_kinds: tuple[str, ...] = ()
        self._shadow_lights_now: list[Light] = []
        #: What the shadow maps cannot cover (a point light among the objects), for the user.
        self.shadow_warnings: list[str] = []
        self._baked_aspect: float | None = None
        self._world_points = np.zeros((0, 3))  # a sample of all objects' points (for shadow cones)
        self._start_observer = self.renderer.AddObserver("StartEvent", self._on_start)
        self.centre = np.zeros(3)
        self.radius = 1.0
        #: World bounding box of all objects, (lo, hi).
        self.bounds = (-np.ones(3), np.ones(3))

    # ------------------------------------------------------------------
    def setup(
        self,
        mesh: MeshData,
        model: type[LightingModel],
        params=None,
        material=None,
        lights: Sequence[Light] = (),
        ambient: Any = 0.1,
        diffuse_texture: Any = "auto",
        specular_texture: Any = "auto",
        markers: bool = True,
        all_effects: bool = False,
        normal_texture: Any = None,
        transform: Transform | None = None,
        others: Sequence[Any] = (),
        shadows: Sequence[bool] | None = None,
        background: Sequence[float] | None = None,
        registry=None,
    ) -> None:
        """Set everything at once. Validates all inputs before changing anything.

        ``all_effects`` shades with the all-effects uber-shader instead of the
        shader specialised to each object's effect set. ``normal_texture`` is a
        normal map (tangent space; the mesh gets point tangents for it).
        ``transform`` is the subject's ``(translate, rotate, scale)``
        (:func:`transform_matrix`); ``others`` are the other objects
        (:class:`~vislight.scenefile.SceneObject`, models looked up in
        ``registry``); ``shadows[i]`` says whether light ``i`` casts shadows.
        """
        params = model.resolve(params)
        material = resolve_material(material)
        tex_paths = {
            "diffuse": resolve_texture(diffuse_texture, "diffuse", mesh),
            "specular": resolve_texture(specular_texture, "specular", mesh),
            "normal": resolve_texture(normal_texture, "normal", mesh),
        }
        textures = {k: load_texture(p) if p else None for k, p in tex_paths.items()}
        prepared = [prepare_object(o, registry) for o in others]
        if transform is not None:
            transform = _check_transform(transform)
        # Nothing above changed the view; from here on nothing can fail on the input.
        self._texture_paths = tex_paths
        self.transform = transform if transform is not None else IDENTITY
        self._set_actor_matrix(self.actor, transform_matrix(*self.transform))
        self._set_mesh(mesh)
        self._replace_others(prepared)
        if background is not None:
            self.renderer.SetBackground(*background)
        self.lights = list(lights)
        self.shadows = shadow_flags(
            shadows if shadows is not None else self.shadows, len(self.lights)
        )
        self.markers_visible = markers
        resolved = self.resolved_lights()
        casting = self.casting()
        if self.shader is None:
            self.shader = ModelShader(
                self.actor,
                self.renderer,
                model,
                params,
                material,
                resolved,
                ambient,
                textures,
                all_effects,
                casting,
            )
        else:
            sh = self.shader
            # Lights and shadows first, so that no intermediate variant pairs old lights with new shadows.
            sh.all_effects, sh.shadow_lights, sh.lights = (
                bool(all_effects),
                tuple(casting),
                resolved,
            )
            sh.set_model(model, params, keep_values=False)
            sh.set_material(**material)
            sh.set_ambient(ambient)
            sh.set_textures(textures["diffuse"], textures["specular"], textures["normal"])
        for o, (obj, omodel, _mesh, otex) in zip(self.others, prepared):
            o.shader = ModelShader(
                o.actor,
                self.renderer,
                omodel,
                obj.params,
                obj.material,
                resolved,
                ambient,
                otex,
                all_effects,
                casting,
            )
        self._update_shadow_lights()
        self._update_markers()

    @property
    def shown_mesh(self) -> MeshData | None:
        """The subject's mesh as drawn (with point tangents while a normal map is in use)."""
        if self.mesh is None or self._texture_paths.get("normal") is None or self._tangents is None:
            return self.mesh
        return MeshData(self.mesh.name, self._tangents[1], self.mesh.textures)

    @property
    def shaders(self) -> list[ModelShader]:
        """Every object's shader, the subject's first."""
        return ([self.shader] if self.shader is not None else []) + [o.shader for o in self.others]

    def _set_mesh(self, mesh: MeshData) -> None:
        self.mesh = mesh
        self._update_mapper_input()
        self.actor.VisibilityOn()
        self._update_bounds()

    def _update_bounds(self) -> None:
        """Bounding sphere of all objects, in world coordinates."""
        parts = (
            [_world_points(self.mesh.poly, transform_matrix(*self.transform))]
            if self.mesh is not None
            else []
        )
        parts += [_world_points(o.mesh.poly, object_matrix(o.obj)) for o in self.others]
        if not parts:
            return
        pts = np.concatenate(parts)
        self._world_points = pts[:: max(1, len(pts) // 20000)]  # what shadow cones must hold
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self.bounds = (lo, hi)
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

    @staticmethod
    def _set_actor_matrix(actor, m: np.ndarray) -> None:
        from vtkmodules.vtkCommonMath import vtkMatrix4x4

        vm = vtkMatrix4x4()
        for r, row in enumerate(m):
            for c, v in enumerate(row):
                vm.SetElement(r, c, float(v))
        actor.SetUserMatrix(vm)

    # ------------------------------------------------------------------
    # Other objects
    def set_others(self, objects: Sequence[Any], registry=None) -> None:
        """Replace the other objects (:class:`~vislight.scenefile.SceneObject`); all are
        loaded before any changes, so an error leaves the view as it was."""
        self._require_shader()
        prepared = [prepare_object(o, registry) for o in objects]
        self._replace_others(prepared)
        resolved, casting = self.resolved_lights(), self.casting()
        sh = self.shader
        for o, (obj, model, _mesh, tex) in zip(self.others, prepared):
            o.shader = ModelShader(
                o.actor,
                self.renderer,
                model,
                obj.params,
                obj.material,
                resolved,
                sh.ambient,
                tex,
                sh.all_effects,
                casting,
            )
        self._relight()

    def _replace_others(self, prepared) -> None:
        for o in self.others:
            if o.shader is not None:
                o.shader.detach()
            self.renderer.RemoveActor(o.actor)
        self.others = []
        for obj, _model, mesh, _tex in prepared:
            actor, mapper = _new_actor()
            mapper.SetInputData(mesh.poly)
            self._set_actor_matrix(actor, object_matrix(obj))
            self.renderer.AddActor(actor)
            self.others.append(ObjectView(obj, actor, mesh, None))
        self._update_bounds()

    def new_object(self, mesh: str, name: str, model: str = "lambert"):
        """A :class:`~vislight.scenefile.SceneObject` placed for adding to this scene.

        A ``plane`` becomes a floor: under all objects, 2.5 scene radii across.
        Anything else stands beside the subject, on the same ground (its lowest
        point level with the subject's), 0.6 times the subject's size. Raises
        :class:`~vislight.meshes.MeshError` for a mesh that cannot be read.
        """
        from vislight.render.meshes import get_mesh
        from vislight.scene.file import SceneObject

        new = get_mesh(mesh)
        lo, _hi = self.bounds
        r = self.radius
        if mesh == "plane":
            return SceneObject(
                name,
                mesh="plane",
                model=model,
                translate=(float(self.centre[0]), float(lo[1] - 0.01 * r), float(self.centre[2])),
                rotate=(-90.0, 0.0, 0.0),
                scale=(2.5 * r, 2.5 * r, 1.0),
            )
        pts = _world_points(self.mesh.poly, transform_matrix(*self.transform))
        s_lo, s_hi = pts.min(axis=0), pts.max(axis=0)
        own = float(np.max(np.linalg.norm(pts - (s_lo + s_hi) / 2, axis=1))) or 1.0
        pts = np.asarray(new.poly.points)
        n_lo, n_hi = pts.min(axis=0), pts.max(axis=0)
        s = 0.6 * own / (float(np.max(np.linalg.norm(pts - (n_lo + n_hi) / 2, axis=1))) or 1.0)
        translate = (
            s_hi[0] + 0.3 * own - s * n_lo[0],
            s_lo[1] - s * n_lo[1],
            (s_lo[2] + s_hi[2]) / 2,
        )
        return SceneObject(
            name,
            mesh=str(mesh),
            model=model,
            translate=tuple(float(c) for c in translate),
            scale=(s, s, s),
        )

    def set_transform(
        self,
        translate: Sequence[float] = (0.0, 0.0, 0.0),
        rotate: Sequence[float] = (0.0, 0.0, 0.0),
        scale: Any = 1.0,
    ) -> None:
        """Place the subject: scale, rotate about x, y, z (degrees), translate."""
        self._require_shader()
        self.transform = _check_transform((translate, rotate, scale))
        self._set_actor_matrix(self.actor, transform_matrix(*self.transform))
        self._update_bounds()
        self._relight()

    def set_background(self, rgb: Sequence[float]) -> None:
        self.renderer.SetBackground(*rgb)

    # ------------------------------------------------------------------
    def set_mesh(
        self,
        mesh: MeshData,
        diffuse_texture: Any = "auto",
        specular_texture: Any = "auto",
        normal_texture: Any = None,
    ) -> None:
        """Show another mesh (textures re-resolved: ``"auto"`` follows the mesh)."""
        self._require_shader()
        d = resolve_texture(diffuse_texture, "diffuse", mesh)
        s = resolve_texture(specular_texture, "specular", mesh)
        n = resolve_texture(normal_texture, "normal", mesh)
        self._set_mesh(mesh)
        self._apply_textures(d, s, n)
        self._relight()  # auto positions follow the objects

    def set_textures(
        self, diffuse: Any = "auto", specular: Any = "auto", normal: Any = None
    ) -> None:
        """Diffuse texture, specular map and normal map: paths, ``"auto"`` (the mesh's own) or None."""
        self._require_shader()
        self._apply_textures(
            resolve_texture(diffuse, "diffuse", self.mesh),
            resolve_texture(specular, "specular", self.mesh),
            resolve_texture(normal, "normal", self.mesh),
        )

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
        for sh in self.shaders:
            sh.set_ambient(ambient)

    def set_all_effects(self, on: bool) -> None:
        """Shade every object with the all-effects uber-shader (True) or its specialised shader."""
        for sh in self.shaders:
            sh.set_all_effects(on)

    def set_lights(self, lights: Sequence[Light], shadows: Sequence[bool] | None = None) -> None:
        """New lights (and, if given, which cast shadows; otherwise each light keeps its setting)."""
        self._require_shader()
        self.lights = list(lights)
        self.shadows = shadow_flags(
            shadows if shadows is not None else self.shadows, len(self.lights)
        )
        self._relight()

    def set_shadows(self, shadows: Sequence[bool]) -> None:
        """Which lights cast shadows (one flag per light); only what changes recompiles."""
        self.set_lights(self.lights, shadows)

    def casting(self) -> list[int]:
        """The lights whose shadows the scene calls for: casting ones, if an object can shade another."""
        return [i for i, on in enumerate(self.shadows) if on] if self.others else []

    def _relight(self) -> None:
        resolved, casting = self.resolved_lights(), tuple(self.casting())
        for sh in self.shaders:
            sh.set_lights(resolved, shadow_lights=casting)
        self._update_shadow_lights()
        self._update_markers()

    def _update_shadow_lights(self) -> None:
        """VTK lights for the shadow-casting lights, and the shadow-map passes.

        VTK's light 0 stays the headlight (so normals reach the shader); the
        shadow lights follow in order, which is what the composed code's map
        indices assume (:meth:`vislight.effects.EffectSet.shadow_factor`).
        They only bake maps: in the shadow pass VTK's own light code is
        compiled out (:func:`vislight.shading.install_replacements`).
        The passes are rebuilt only when the kinds of shadow lights change;
        moving a light only moves its VTK light.
        """
        from vtkmodules.vtkRenderingCore import vtkLight

        resolved = self.resolved_lights()
        lights = [resolved[i] for i in self.casting() if resolved[i].kind in SHADOW_KINDS]
        kinds = tuple(l.kind for l in lights)
        if kinds != self._shadow_kinds:
            for vl in self._shadow_vtk_lights:
                self.renderer.RemoveLight(vl)
            self._shadow_vtk_lights = []
            self._release_shadow_pass()
            for _ in lights:
                vl = vtkLight()
                vl.SetLightTypeToSceneLight()
                self.renderer.AddLight(vl)
                self._shadow_vtk_lights.append(vl)
            self._shadow_kinds = kinds
            if lights:
                self._shadow_pass, passes = _shadow_passes()
                self._install_pass(passes)
        for vl, light in zip(self._shadow_vtk_lights, lights):
            d = light.unit_direction()
            if light.kind == "spot":
                vl.SetPositional(True)
                vl.SetPosition(*light.position)
                vl.SetFocalPoint(*(np.asarray(light.position) - d))
            elif (
                light.kind == "point"
            ):  # a spot light aimed at the objects (cone: _fit_shadow_maps)
                vl.SetPositional(True)
                vl.SetPosition(*light.position)
                axis, _half = self._point_cone(light.position)
                vl.SetFocalPoint(*(np.asarray(light.position) + axis))
            else:  # directional: a spot light far along its direction, aimed at the scene centre
                vl.SetPositional(True)
                vl.SetPosition(*(self.centre + d * SUN_DISTANCE * self.radius))
                vl.SetFocalPoint(*self.centre)
        self._shadow_lights_now = lights
        self._baked_aspect = None
        self._fit_shadow_maps()

    def _point_cone(self, position) -> tuple[np.ndarray, float]:
        """Axis (unit) and half-angle (radians, 1 degree of margin) of the cone from ``position``
        that holds the objects' points (a point light's shadow map is a spot map)."""
        pts = self._world_points
        pos = np.asarray(position, dtype=float)
        if not len(pts):
            return np.array([0.0, -1.0, 0.0]), math.pi / 2
        d = pts - pos
        dist = np.linalg.norm(d, axis=1)
        d = d[dist > 1e-9 * self.radius] / dist[dist > 1e-9 * self.radius, None]
        axis = d.mean(axis=0)
        norm = np.linalg.norm(axis)
        if not len(d) or norm < 1e-6:  # the objects surround the light
            return np.array([0.0, -1.0, 0.0]), math.pi
        axis /= norm
        return axis, float(np.arccos(np.clip((d @ axis).min(), -1.0, 1.0))) + math.radians(1.0)

    def _on_start(self, *_: Any) -> None:
        if self._shadow_vtk_lights and self.renderer.GetTiledAspectRatio() != self._baked_aspect:
            self._fit_shadow_maps()

    def _fit_shadow_maps(self) -> None:
        """Make VTK's shadow maps cover the scene in this viewport.

        VTK bakes a shadow map with the viewport's aspect ratio ``a`` (and
        looks it up with 1, which the composed code corrects): in a viewport
        taller than wide the map covers only ``a`` of the light's width. So a
        spot light's VTK cone is widened to ``atan(tan(cutoff) / a)``. A
        directional light is baked as a spot light :data:`SUN_DISTANCE` scene
        radii away whose cone just covers the scene (a parallel map's extent
        cannot be widened; the rays' spread is under 1 / SUN_DISTANCE), and a
        point light as a spot light whose cone holds every object's points
        (VTK's cones stay under 90 degrees: a point light among the objects
        gets :attr:`shadow_warnings`). The maps are re-baked whenever the
        aspect ratio changes.
        """
        a = self.renderer.GetTiledAspectRatio()
        a = a if a > 0 and math.isfinite(a) else 1.0
        narrow = min(1.0, a)
        warnings = []
        for _i, (vl, light) in enumerate(zip(self._shadow_vtk_lights, self._shadow_lights_now)):
            if light.kind == "spot":
                tan_half = math.tan(math.radians(min(light.cutoff, 89.0)))
            elif light.kind == "point":  # the cone from the light that holds every object
                half = self._point_cone(light.position)[1]
                tan_half = math.tan(half) if half < math.radians(89.9) else math.inf
                if not math.isfinite(tan_half) or math.degrees(math.atan(tan_half / narrow)) > 89.0:
                    warnings.append(
                        f"a point light at {tuple(round(c, 3) for c in light.position)} is among "
                        "the objects: its shadow map reaches only 89 degrees around the objects"
                    )
            else:
                tan_half = 1.0 / (SUN_DISTANCE - 1.0)  # the bounding sphere seen from the light
            vl.SetConeAngle(min(89.0, math.degrees(math.atan(tan_half / narrow))))
            vl.Modified()  # re-bake
        self.shadow_warnings = warnings
        self._baked_aspect = self.renderer.GetTiledAspectRatio()

    def _release_shadow_pass(self) -> None:
        if self._shadow_pass is not None:
            self._shadow_pass.ReleaseGraphicsResources(self.renderer.GetRenderWindow())
            self._shadow_pass = None
            self._install_pass(None)

    @property
    def shadows_rendered(self) -> bool:
        """Whether VTK's shadow-map passes are in place."""
        return self._shadow_pass is not None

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
                self._markers.append(
                    self.plotter.add_mesh(
                        sphere,
                        color=colour,
                        lighting=False,
                        pickable=False,
                        reset_camera=False,
                        opacity=MARKER_OPACITY,
                    )
                )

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
        """Detach the shaders (their replacements and camera observers) and the shadow passes."""
        self._replace_others([])
        self.lights, self.shadows = [], []
        self._update_shadow_lights()
        self.renderer.RemoveObserver(self._start_observer)
        if self.shader is not None:
            self.shader.detach()
            self.shader = None


# ----------------------------------------------------------------------
def _new_actor():
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    mapper = vtkPolyDataMapper()
    mapper.ScalarVisibilityOff()
    actor = vtkActor()
    actor.SetMapper(mapper)
    actor.GetProperty().SetInterpolationToPhong()
    return actor, mapper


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


def _world_points(poly, m: np.ndarray) -> np.ndarray:
    return np.asarray(poly.points) @ m[:3, :3].T + m[:3, 3]


def _check_transform(t) -> Transform:
    translate, rotate, scale = t
    if isinstance(scale, (int, float)):
        scale = (scale,) * 3
    out = tuple(tuple(float(c) for c in v) for v in (translate, rotate, scale))
    if any(len(v) != 3 for v in out) or not all(math.isfinite(c) for v in out for c in v):
        raise ValueError(
            f"a transform needs 3 finite numbers each for translate, rotate and scale, got {t!r}"
        )
    if min(out[2]) <= 0:
        raise ValueError(f"scale must be positive, got {list(out[2])}")
    return out  # type: ignore[return-value]


def transform_matrix(
    translate: Sequence[float] = (0.0, 0.0, 0.0),
    rotate: Sequence[float] = (0.0, 0.0, 0.0),
    scale: Any = 1.0,
) -> np.ndarray:
    """The 4x4 object-to-world matrix: scale, rotate about x, y, z (degrees, in that order), translate."""
    if isinstance(scale, (int, float)):
        scale = (scale,) * 3
    rx, ry, rz = (np.radians(a) for a in rotate)

    def rot(axis: int, a: float) -> np.ndarray:
        c, s = np.cos(a), np.sin(a)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m = np.eye(3)
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return m

    m = np.eye(4)
    m[:3, :3] = rot(2, rz) @ rot(1, ry) @ rot(0, rx) @ np.diag(scale)
    m[:3, 3] = translate
    return m


def object_matrix(obj) -> np.ndarray:
    """The object-to-world matrix of a :class:`~vislight.scenefile.SceneObject`."""
    return transform_matrix(obj.translate, obj.rotate, obj.scale)


def prepare_object(obj, registry=None):
    """Everything an object needs, loaded (raises on a bad mesh, model or texture):
    ``(obj, model class, MeshData (with tangents if normal-mapped), textures by role)``."""
    from vislight.models import default_registry
    from vislight.render.meshes import get_mesh

    reg = registry if registry is not None else default_registry()
    model = reg.get(obj.model)
    mesh = get_mesh(obj.mesh)
    paths = {
        role: resolve_texture(obj.textures.get(role), role, mesh)
        for role in ("diffuse", "specular", "normal")
    }
    textures = {role: load_texture(p) if p else None for role, p in paths.items()}
    if paths["normal"] is not None:
        mesh = MeshData(mesh.name, with_tangents(mesh.poly), mesh.textures)
    return obj, model, mesh, textures


@dataclass
class ObjectView:
    """One object's scene entry, actor, mesh and shader."""

    obj: Any
    actor: Any
    mesh: MeshData
    shader: ModelShader | None

    @property
    def effects(self):
        return self.shader.effects
