"""A scene document shaded in one VTK renderer (no Qt).

:class:`SceneView` is shared by the off-screen renderers and each of the app's views: it shows
a :class:`~vislight.scene.document.Scene` -- one actor and one
:class:`~vislight.render.shading.ModelShader` per object, the light markers, the shadow maps,
the environment (:class:`~vislight.render.environment.EnvironmentView`) -- and
:meth:`SceneView.show` changes only what differs from what it shows: values update uniforms, a
new model, light kind, texture or shadow recompiles the affected objects' variants only (VTK's
shader cache keeps the programs it compiled), a new mesh is read only when its name changes. It
works on any PyVista plotter (an off-screen :class:`pyvista.Plotter` or a
``pyvistaqt.QtInteractor``).

Each object's transform is its actor's user matrix; VTK derives the normal
matrix from it, so normals stay right under rotation and non-uniform scale.
An object with a normal map has it applied in the composed code (its tangent
frame from the texture coordinates' screen-space derivatives, no tangents needed).
Lights are shared by all objects; automatic light positions and camera presets
frame the bounding sphere of every object, in world coordinates.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vislight.models import default_registry
from vislight.models.base import LightingModel
from vislight.render.camera import apply_camera, camera_for
from vislight.render.environment import EnvironmentView
from vislight.render.environment_map import EnvironmentMap
from vislight.render.markers import LightMarkers
from vislight.render.meshes import (
    TANGENT_ARRAY,
    MeshData,
    get_mesh,
    interactive_lod,
    tangents_at,
)
from vislight.render.shading import ModelShader, load_texture
from vislight.render.shadows import ShadowMaps
from vislight.scene.document import TEXTURE_ROLES, Scene, SceneObject
from vislight.scene.lights import Light
from vislight.scene.limits import (
    SceneValueError,
    check_scene_values,
    extent_problem,
)
from vislight.scene.material import resolve_material
from vislight.scene.transform import check_transform
from vislight.shaders.compose import TANGENT_ATTRIBUTE
from vislight.shaders.display import DEFAULT_DISPLAY, display_code, display_encode

__all__ = ["SceneView", "ObjectView", "resolve_texture", "world_points"]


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


def world_points(poly, m: np.ndarray) -> np.ndarray:
    """The points of ``poly`` under the 4x4 matrix ``m``."""
    return np.asarray(poly.points) @ m[:3, :3].T + m[:3, 3]


def _mesh_name(mesh: Any) -> str:
    return mesh if isinstance(mesh, str) else getattr(mesh, "name", "built in code")


def _mesh_key(obj: SceneObject) -> Any:
    """What an object's mesh is read from: the file (and its normals' crease angle) or the
    mesh built in code."""
    mesh = obj.mesh
    return (mesh, obj.crease_angle) if isinstance(mesh, str) else id(mesh)


def _new_actor():
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    mapper = vtkPolyDataMapper()
    mapper.ScalarVisibilityOff()
    # The mesh's per-vertex tangents as the attribute the tangent-frame models' vertex code reads
    # (TANGENT_VS_DEC; a mesh without the array leaves it unbound: the y-axis fallback).
    mapper.MapDataArrayToVertexAttribute(TANGENT_ATTRIBUTE, TANGENT_ARRAY, 0, -1)  # 0: points
    actor = vtkActor()
    actor.SetMapper(mapper)
    actor.GetProperty().SetInterpolationToPhong()
    return actor, mapper


def _set_matrix(actor, m: np.ndarray) -> None:
    from vtkmodules.vtkCommonMath import vtkMatrix4x4

    vm = vtkMatrix4x4()
    for r, row in enumerate(m):
        for c, v in enumerate(row):
            vm.SetElement(r, c, float(v))
    actor.SetUserMatrix(vm)


@dataclass
class _Loaded:
    """What one object needs, read and validated before anything is shown."""

    obj: SceneObject
    model: type[LightingModel]
    params: dict[str, Any]
    material: dict[str, Any]
    mesh: MeshData
    paths: dict[str, Path | None]
    textures: dict[str, Any]


@dataclass
class ObjectView:
    """One object as shown: its document entry, actor, mesh and shader."""

    obj: SceneObject
    actor: Any
    mapper: Any
    source: MeshData
    paths: dict[str, Path | None] = field(default_factory=dict)
    textures: dict[str, Any] = field(default_factory=dict)
    shader: ModelShader | None = None

    @property
    def mesh(self) -> MeshData:
        """The mesh as drawn."""
        return self.source

    def tangent_axis(self, point) -> np.ndarray:
        """The tangent-frame models' tangent direction at the world ``point`` of the surface,
        for the NumPy shading of a picked point (``tangent_axis`` of
        :func:`vislight.shaders.equation.shade`): :meth:`tangent_axes` of one point."""
        return self.tangent_axes(np.asarray(point, dtype=np.float64)[None])[0]

    def tangent_axes(self, points) -> np.ndarray:
        """The tangent directions at world surface points ``(N, 3)``: the mesh's texture
        tangents interpolated there (:func:`vislight.render.meshes.tangents_at`) in world
        coordinates, or the object's y axis where the mesh has none (the shader's fallback).
        ``(N, 3)``, not normalised (``shade`` projects them on the tangent plane)."""
        m = np.asarray(self.obj.matrix(), dtype=np.float64)
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        local = (pts - m[:3, 3]) @ np.linalg.inv(m[:3, :3]).T
        t = tangents_at(self.source.poly, local) @ m[:3, :3].T
        none = np.einsum("ij,ij->i", t, t) <= 1e-12
        return np.where(none[:, None], m[:3, 1], t)

    #: ``(poly, mapper or None)``: the decimated stand-in of ``poly`` (:func:`interactive_lod`)
    lod: Any = None

    def update_input(self) -> None:
        if self.mapper.GetInput() is not self.source.poly:
            self.mapper.SetInputData(self.source.poly)
            if self.actor.GetMapper() is not self.mapper:  # a stand-in of the old mesh
                self.actor.SetMapper(self.mapper)

    def set_interactive(self, on: bool) -> bool:
        """Draw the mesh's decimated stand-in (``on``, meshes over
        :data:`~vislight.render.meshes.LOD_ABOVE` triangles) or the mesh; True where that
        changed what is drawn. The stand-in has its own mapper (its own vertex buffers) and
        the actor's shader property: switching costs neither an upload nor a compile."""
        target = self.mapper
        if on:
            poly = self.source.poly
            if self.lod is None or self.lod[0] is not poly:
                lod = interactive_lod(poly)
                mapper = None
                if lod is not None:
                    _actor, mapper = _new_actor()
                    mapper.SetInputData(lod)
                self.lod = (poly, mapper)
            target = self.lod[1] or self.mapper
        if self.actor.GetMapper() is target:
            return False
        self.actor.SetMapper(target)
        return True

    @property
    def effects(self):
        return self.shader.effects


class SceneView:
    """The shaded objects, light markers, shadows and camera of one renderer.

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
    registry : Registry, optional
        Where model names are looked up (default: the process-wide registry).
    display : bool
        Shade for a person to look at: the shaders end in the display stage
        (:data:`vislight.shaders.compose.DISPLAY_STAGE`: exposure, the display transform, and
        NaN, infinite or negative pixels in a warning colour; the background colour through the
        same transform). Off for renders that are measured or saved.

    Attributes
    ----------
    scene : Scene or None
        What is shown (a copy of the last :meth:`show`).
    objects : list of ObjectView
        In the document's order.
    centre, radius, bounds
        Bounding sphere and box of every object, world coordinates.
    """

    def __init__(
        self,
        plotter,
        install_pass: Callable[[Any], None] | None = None,
        registry=None,
        display: bool = False,
    ) -> None:
        import pyvista as pv

        self.plotter = plotter
        self.renderer = plotter.renderer
        self.registry = registry if registry is not None else default_registry()
        self.renderer.RemoveAllLights()
        plotter.add_light(pv.Light(light_type="headlight"))
        self.scene: Scene | None = None
        self.objects: list[ObjectView] = []
        self.all_effects = False
        self.display = bool(display)
        self.exposure = 1.0
        self.mark_clipped = False
        self.transform = DEFAULT_DISPLAY
        self.markers_visible = True
        self.markers = LightMarkers(self.renderer)
        self._shadows = ShadowMaps(
            self.renderer, install_pass if install_pass is not None else self.renderer.SetPass
        )
        self._world_points = np.zeros((0, 3))  # a sample of all objects' points (shadow cones)
        self._lights: list[Light] = []  # the scene's lights, resolved
        #: The environment's map, textures and background, as shown.
        self.environment_view = EnvironmentView(self.renderer)
        self.centre = np.zeros(3)
        self.radius = 1.0
        self.bounds = (-np.ones(3), np.ones(3))

    # ------------------------------------------------------------------
    # Showing a document
    def _load(self, scene: Scene) -> list[_Loaded]:
        """Read and validate everything ``scene`` needs that is not shown yet (raises the
        user's error: unknown model, bad value, unreadable mesh or texture)."""
        check_scene_values(scene)  # every number bound for the GPU, float32-safe
        loaded = []
        for i, obj in enumerate(scene.objects):
            old = self.objects[i] if i < len(self.objects) else None
            model = obj.model if isinstance(obj.model, type) else self.registry.get(obj.model)
            params = model.resolve(obj.params)
            material = resolve_material(obj.material)
            check_transform(obj.transform)
            if old is not None and _mesh_key(old.obj) == _mesh_key(obj):
                mesh = old.source
            else:
                mesh = get_mesh(obj.mesh, crease_angle=obj.crease_angle)
            # Far-away geometry is refused (an object shown before as it is was checked then).
            placed = old is not None and old.source is mesh and old.obj.transform == obj.transform
            pts = np.zeros((0, 3)) if placed else world_points(mesh.poly, obj.matrix())
            if len(pts):
                where = f"objects.{i} (mesh {_mesh_name(obj.mesh)!r})"
                problem = extent_problem(where, pts.min(axis=0), pts.max(axis=0))
                if problem is not None:
                    raise SceneValueError([problem])
            paths, textures = {}, {}
            for role in TEXTURE_ROLES:
                path = resolve_texture(obj.textures.get(role), role, mesh)
                paths[role] = path
                same = old is not None and old.paths.get(role) == path and path is not None
                textures[role] = (
                    old.textures.get(role) if same else load_texture(path, role) if path else None
                )
            loaded.append(_Loaded(obj, model, params, material, mesh, paths, textures))
        return loaded

    def show(
        self, scene: Scene, all_effects: bool | None = None, markers: bool | None = None
    ) -> None:
        """Show ``scene``, changing only what differs from what is shown.

        Everything is read and validated before anything changes: on an error
        (unknown model, value out of range, unreadable mesh or texture) the
        view shows what it showed. A GLSL compile error shows only when the
        frame is rendered (:meth:`vislight.render.shading.ModelShader.check_compile`);
        showing the previous document again then binds its cached programs.
        ``all_effects`` shades with the all-effects uber-shader instead of the
        shaders specialised to each object's effect set; ``markers`` draws a
        small sphere at each point and spot light (None: as before).
        """
        if all_effects is not None:
            self.all_effects = bool(all_effects)
        if markers is not None:
            self.markers_visible = bool(markers)
        loaded = self._load(scene)
        env = scene.environment
        env_map = self.environment_view.load(env)  # a bad file or too bright a map fails here
        # From here on nothing can fail on the input.
        self.environment_view.use(env_map)
        env_textures = self.environment_view.textures
        prev = self.scene
        moved = prev is None or len(prev.objects) != len(loaded)
        for ov in self.objects[len(loaded) :]:
            if ov.shader is not None:
                ov.shader.detach()
            self.renderer.RemoveActor(ov.actor)
        del self.objects[len(loaded) :]
        for i, ld in enumerate(loaded):
            if i == len(self.objects):
                actor, mapper = _new_actor()
                self.renderer.AddActor(actor)
                self.objects.append(ObjectView(ld.obj, actor, mapper, ld.mesh))
                placed = True
            else:
                old = self.objects[i]
                placed = old.source is not ld.mesh or old.obj.transform != ld.obj.transform
            ov = self.objects[i]
            ov.obj, ov.source, ov.paths, ov.textures = ld.obj.copy(), ld.mesh, ld.paths, ld.textures
            ov.update_input()
            if placed:
                _set_matrix(ov.actor, ld.obj.matrix())
                moved = True
        if prev is None or prev.background != scene.background:
            self._show_background(scene.background)
        if moved:
            self._update_bounds()
        if moved or prev.lights != scene.lights:
            self._lights = [
                light.resolved(self.centre, self.radius, i) for i, light in enumerate(scene.lights)
            ]
            relit = True
        else:
            relit = False
        lights = self._lights
        casting = self._casting(scene.lights, len(loaded))
        for ov, ld in zip(self.objects, loaded):
            if ov.shader is None:
                ov.shader = ModelShader(
                    ov.actor, self.renderer, ld.model, ld.params, ld.material, lights,
                    scene.ambient, ld.textures, self.all_effects, casting, self.display,
                    env, env_textures,
                )  # fmt: skip
                if self.display:
                    ov.shader.set_display(self.exposure, self.mark_clipped, self.transform)
            else:
                ov.shader.update(
                    ld.model, ld.params, ld.material, lights, scene.ambient, ld.textures,
                    self.all_effects, casting, env, env_textures,
                )  # fmt: skip
        self.scene = scene.copy()
        self.environment_view.show_background(env, self.transform if self.display else None)
        if relit or markers is not None:
            self._shadows.update(lights, casting, self._world_points, self.centre, self.radius)
            self._update_markers(lights)

    @property
    def env_map(self) -> EnvironmentMap | None:
        """The environment's map, as shown (None: no environment)."""
        return self.environment_view.map

    @property
    def env_sampled(self) -> bool:
        """Whether some object's frames are Monte Carlo estimates of the environment."""
        return any(sh.env_sampled for sh in self.shaders)

    def set_env_samples(
        self, first: int, count: int, origin: tuple[float, float] = (0.0, 0.0)
    ) -> None:
        """The environment samples every object's next frame takes (values only); ``origin``:
        where the framebuffer's pixel (0, 0) is in the whole image."""
        for sh in self.shaders:
            sh.set_env_samples(first, count, origin)

    @property
    def will_compile(self) -> bool:
        """Whether the next frame compiles a shader (a variant this view has not drawn)."""
        return any(sh.will_compile for sh in self.shaders)

    def set_accumulated(self, texture) -> None:
        """Show a progressive render's image (display views), or the live frame (None)."""
        for sh in self.shaders:
            sh.set_accumulated(texture)

    @staticmethod
    def _casting(lights: Sequence[Light], n_objects: int) -> list[int]:
        """The lights whose shadows are called for: casting ones, if an object can shade
        another."""
        if n_objects < 2:
            return []
        return [i for i, light in enumerate(lights) if light.casts_shadows]

    def _update_bounds(self) -> None:
        """Bounding sphere and box of all objects, in world coordinates."""
        parts = [world_points(ov.source.poly, ov.obj.matrix()) for ov in self.objects]
        if not parts:
            return
        pts = np.concatenate(parts)
        self._world_points = pts[:: max(1, len(pts) // 20000)]
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self.bounds = (lo, hi)
        self.centre = (lo + hi) / 2
        self.radius = float(np.max(np.linalg.norm(pts - self.centre, axis=1))) or 1.0

    # ------------------------------------------------------------------
    # What is shown
    @property
    def subject(self) -> ObjectView | None:
        """The object the app's views compare (the first without views)."""
        if self.scene is None or not self.objects:
            return None
        return self.objects[self.scene.subject_index()]

    @property
    def shader(self) -> ModelShader | None:
        """The compared object's shader."""
        s = self.subject
        return s.shader if s is not None else None

    @property
    def mesh(self) -> MeshData | None:
        """The compared object's mesh (as read)."""
        s = self.subject
        return s.source if s is not None else None

    @property
    def shaders(self) -> list[ModelShader]:
        """Every object's shader, in the document's order."""
        return [ov.shader for ov in self.objects if ov.shader is not None]

    def resolved_lights(self) -> list[Light]:
        """The lights with automatic positions and spot directions filled in."""
        return list(self._lights)

    @property
    def shadows_rendered(self) -> bool:
        """Whether VTK's shadow-map passes are in place."""
        return self._shadows.rendered

    @property
    def shadow_warnings(self) -> list[str]:
        """What the shadow maps cannot cover (a point light among the objects)."""
        return list(self._shadows.warnings)

    # ------------------------------------------------------------------
    def set_all_effects(self, on: bool) -> None:
        """Shade every object with the all-effects uber-shader (True) or its own shader."""
        self.all_effects = bool(on)
        for sh in self.shaders:
            sh.set_all_effects(on)

    def set_display(
        self,
        exposure: float | None = None,
        mark_clipped: bool | None = None,
        transform: str | None = None,
    ) -> None:
        """Exposure, clipped-pixel marks and the display transform (one of
        :data:`vislight.shaders.display.DISPLAY_TRANSFORMS`) of every object and of the
        background colour (``display`` views; values only)."""
        if transform is not None:
            display_code(transform)  # a ValueError for an unknown name
            self.transform = transform
        if exposure is not None:
            self.exposure = float(exposure)
        if mark_clipped is not None:
            self.mark_clipped = bool(mark_clipped)
        for sh in self.shaders:
            sh.set_display(self.exposure, self.mark_clipped, self.transform)
        if self.scene is not None:
            self._show_background(self.scene.background)
            self.environment_view.show_background(
                self.scene.environment, self.transform if self.display else None
            )

    def _show_background(self, colour) -> None:
        """The background colour, through the display transform in ``display`` views (without
        the exposure, which is the objects': a PNG file's background is the colour encoded)."""
        shown = display_encode(np.asarray(colour), self.transform) if self.display else colour
        self.renderer.SetBackground(*(float(c) for c in shown))

    def set_interactive(self, on: bool) -> bool:
        """Draw big meshes' decimated stand-ins while the camera moves (``on``), or the meshes
        (:meth:`ObjectView.set_interactive`); True where anything drawn changed."""
        changed = False
        for ov in self.objects:
            changed |= ov.set_interactive(on)
        return changed

    def set_markers(self, visible: bool) -> None:
        self.markers_visible = bool(visible)
        self.markers.set_visible(self.markers_visible)

    @property
    def marker_radius(self) -> float:
        """About the world radius of a marker at the scene centre (its on-screen size is fixed)."""
        return 0.5 * self.markers.pixels * self.markers.world_per_pixel(self.centre)

    def _update_markers(self, lights: Sequence[Light]) -> None:
        self.markers.set_lights(lights, self.markers_visible)

    # ------------------------------------------------------------------
    def new_object(self, mesh: str, name: str, model: str = "lambert") -> SceneObject:
        """A :class:`~vislight.scene.document.SceneObject` placed for adding to this scene.

        A ``plane`` becomes a floor: under all objects, 2.5 scene radii across.
        Anything else stands beside the compared object, on the same ground (its
        lowest point level with the compared object's), 0.6 times its size.
        Raises :class:`~vislight.render.meshes.MeshError` for a mesh that cannot be read.
        """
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
        subject = self.subject
        pts = world_points(subject.source.poly, subject.obj.matrix())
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

    # ------------------------------------------------------------------
    def set_view(self, view: str, projection: str | None = None, lights: bool = False) -> None:
        """Camera preset ``front``/``side``/``top``/``iso`` framing every object (and, with
        ``lights``, every point and spot light) for this viewport's shape; the projection is
        kept unless given."""
        c = self.renderer.GetActiveCamera()
        if projection is None:
            projection = "ortho" if c.GetParallelProjection() else "perspective"
        w, h = self.renderer.GetSize()
        aspect = w / h if w > 0 and h > 0 else 1.0
        centre, radius = self.centre, self.radius
        if lights:
            centre, radius = self.frame_all()
        apply_camera(c, camera_for(view, projection, centre, radius, aspect))
        self.renderer.ResetCameraClippingRange()

    def frame_all(self) -> tuple[np.ndarray, float]:
        """Centre and radius of a sphere holding every object and every point and spot light."""
        pts = [p for p in (light.position for light in self._lights if light.positional) if p]
        if not pts:
            return self.centre, self.radius
        lo, hi = self.bounds
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])  # fmt: skip
        every = np.concatenate([corners, np.asarray(pts, dtype=float)])
        a, b = every.min(axis=0), every.max(axis=0)
        centre = (a + b) / 2
        # the objects' own sphere, and the markers' spheres around the lights
        radius = max(
            float(np.linalg.norm(self.centre - centre)) + self.radius,
            float(np.max(np.linalg.norm(np.asarray(pts) - centre, axis=1))) + self.marker_radius,
        )
        return centre, radius

    def place_camera(self, camera: Mapping[str, Any]) -> None:
        """A scene's camera: a preset (``view``, ``projection``) framed for this viewport, or an
        explicit one."""
        if "view" in camera or not camera:
            self.set_view(camera.get("view", "front"), camera.get("projection", "perspective"))
            return
        apply_camera(self.renderer.GetActiveCamera(), camera)
        self.renderer.ResetCameraClippingRange()

    def close(self) -> None:
        """Detach the shaders (their replacements and camera observers) and the shadow passes."""
        for ov in self.objects:
            if ov.shader is not None:
                ov.shader.detach()
            self.renderer.RemoveActor(ov.actor)
        self.objects = []
        self.markers.close()
        self._shadows.close()
        self.environment_view.close()
        self.scene = None
