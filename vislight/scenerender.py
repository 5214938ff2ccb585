"""Off-screen rendering of a scene file: several objects in one renderer. No Qt.

Each object is its own actor with its own :class:`~vislight.shading.ModelShader`
(so its own variant, specialised to its effect set, or the all-effects
uber-shader). The object's transform is the actor's user matrix; VTK derives
the normal matrix from it, so normals stay right under rotation and
non-uniform scale. An object with a normal map gets point tangents
(``vtkPolyDataTangents``) and the map as VTK's ``normalTex``. When the scene
calls for shadows, each shadow-casting spot or directional light gets a VTK
light and the float target renders through VTK's shadow-map passes. Lights are shared by all objects; automatic light
positions are placed around the bounding sphere of the whole scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import vtkerrors
from .effects import SHADOW_KINDS, EffectSet
from .meshes import MeshData, get_mesh, with_tangents
from .render import OffscreenRenderer, RenderResult
from .scenefile import SceneFile, SceneObject
from .shading import ModelShader, load_texture
from .view import apply_camera, camera_for, resolve_texture

__all__ = ["SceneRenderer", "ObjectView", "object_matrix"]


def object_matrix(obj: SceneObject) -> np.ndarray:
    """The 4x4 object-to-world matrix: scale, rotate about x, y, z (degrees), translate."""
    rx, ry, rz = (np.radians(a) for a in obj.rotate)

    def rot(axis: int, a: float) -> np.ndarray:
        c, s = np.cos(a), np.sin(a)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m = np.eye(3)
        m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
        return m

    m = np.eye(4)
    m[:3, :3] = rot(2, rz) @ rot(1, ry) @ rot(0, rx) @ np.diag(obj.scale)
    m[:3, 3] = obj.translate
    return m


@dataclass
class ObjectView:
    """One object's actor, mesh and shader."""

    obj: SceneObject
    actor: Any
    mesh: MeshData
    shader: ModelShader

    @property
    def effects(self) -> EffectSet:
        return self.shader.effects


class SceneRenderer(OffscreenRenderer):
    """Renders :class:`~vislight.scenefile.SceneFile` scenes off screen (float read-back).

    Parameters
    ----------
    size : (width, height)
    registry : Registry, optional
    """

    def __init__(self, size: tuple[int, int] = (800, 600), registry=None) -> None:
        super().__init__(size, registry)
        self.objects: list[ObjectView] = []
        self.scene_file: SceneFile | None = None
        self._vtk_lights: list = []
        self._shadow_pass = None

    @property
    def shaders(self) -> list[ModelShader]:
        return [o.shader for o in self.objects]

    @property
    def shader(self) -> ModelShader | None:
        return self.objects[0].shader if self.objects else self.view.shader

    def load_file(self, scene: SceneFile, all_effects: bool = False) -> None:
        """Set up every object, the lights, the camera and the background.

        Meshes, models and textures are all resolved before anything changes.
        """
        from vtkmodules.vtkCommonMath import vtkMatrix4x4
        from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

        prepared = []
        for obj in scene.objects:
            model = self.registry.get(obj.model)
            mesh = get_mesh(obj.mesh)
            textures = {}
            for role in ("diffuse", "specular"):
                path = resolve_texture(obj.textures.get(role), role, mesh)
                textures[role] = load_texture(path) if path else None
            if obj.textures.get("normal"):
                textures["normal"] = load_texture(resolve_texture(obj.textures["normal"], "normal", mesh))
                mesh = MeshData(mesh.name, with_tangents(mesh.poly), mesh.textures)
            prepared.append((obj, model, mesh, textures))
        self._clear_objects()
        # World bounding sphere of all objects (for automatic lights and camera presets).
        corners = []
        for obj, _, mesh, _ in prepared:
            pts = np.asarray(mesh.poly.points)
            m = object_matrix(obj)
            corners.append(pts @ m[:3, :3].T + m[:3, 3])
        allp = np.concatenate(corners)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        centre = (lo + hi) / 2
        radius = float(np.max(np.linalg.norm(allp - centre, axis=1))) or 1.0
        lights = [l.resolved(centre, radius) for l in scene.lights]
        casting = [i for i, on in enumerate(scene.shadows) if on] if scene.casts_shadows else []
        self._set_shadow_lights([lights[i] for i in casting if lights[i].kind in SHADOW_KINDS], centre, radius)
        for obj, model, mesh, textures in prepared:
            mapper = vtkPolyDataMapper()
            mapper.ScalarVisibilityOff()
            mapper.SetInputData(mesh.poly)
            actor = vtkActor()
            actor.SetMapper(mapper)
            actor.GetProperty().SetInterpolationToPhong()
            vm = vtkMatrix4x4()
            for r, row in enumerate(object_matrix(obj)):
                for c, v in enumerate(row):
                    vm.SetElement(r, c, float(v))
            actor.SetUserMatrix(vm)
            self.renderer.AddActor(actor)
            shader = ModelShader(actor, self.renderer, model, obj.params, obj.material, lights, scene.ambient,
                                 textures, all_effects, casting)
            self.objects.append(ObjectView(obj, actor, mesh, shader))
        self.renderer.SetBackground(*scene.background)
        self.scene_file = scene
        self._place_camera(scene.camera, centre, radius)

    def _set_shadow_lights(self, lights, centre: np.ndarray, radius: float) -> None:
        """VTK lights for the shadow-casting lights and the shadow-map passes, or neither.

        VTK's light 0 stays the headlight (so normals reach the shader); the
        shadow lights follow in order, which is what the composed code's
        ``factor<k>`` indices assume (:meth:`vislight.effects.EffectSet.shadow_factor`).
        VTK's own lighting from them is computed and overwritten by vislight's.
        """
        from vtkmodules.vtkRenderingCore import vtkLight
        from vtkmodules.vtkRenderingOpenGL2 import (vtkCameraPass, vtkRenderPassCollection, vtkRenderStepsPass,
                                                    vtkSequencePass, vtkShadowMapPass)

        for vl in self._vtk_lights:
            self.renderer.RemoveLight(vl)
        self._vtk_lights = []
        if self._shadow_pass is not None:
            self._shadow_pass.ReleaseGraphicsResources(self.window)
            self._shadow_pass = None
        if not lights:
            self._float.pass_.SetDelegatePass(vtkRenderStepsPass())
            return
        for light in lights:
            vl = vtkLight()
            vl.SetLightTypeToSceneLight()
            d = light.unit_direction()
            if light.kind == "spot":
                vl.SetPositional(True)
                vl.SetPosition(*light.position)
                vl.SetFocalPoint(*(np.asarray(light.position) - d))
                vl.SetConeAngle(light.cutoff)
            else:  # directional: a light far along its direction, aimed at the scene centre
                vl.SetPositional(False)
                vl.SetPosition(*(centre + d * 3.0 * radius))
                vl.SetFocalPoint(*centre)
            self.renderer.AddLight(vl)
            self._vtk_lights.append(vl)
        shadows = vtkShadowMapPass()
        passes = vtkRenderPassCollection()
        passes.AddItem(shadows.GetShadowMapBakerPass())
        passes.AddItem(shadows)
        seq = vtkSequencePass()
        seq.SetPasses(passes)
        cam = vtkCameraPass()
        cam.SetDelegatePass(seq)
        self._float.pass_.SetDelegatePass(cam)
        self._shadow_pass = shadows

    def _place_camera(self, cam: dict[str, Any], centre: np.ndarray, radius: float) -> None:
        c = self.renderer.GetActiveCamera()
        if "view" in cam:
            w, h = self.size
            cam = camera_for(cam["view"], cam.get("projection", "perspective"), centre, radius, w / h)
        apply_camera(c, cam)
        self.renderer.ResetCameraClippingRange()

    def render(self) -> RenderResult:
        """Render one frame and read it back; raises ShaderCompileError naming the failing model."""
        if not self.objects:
            return super().render()
        with vtkerrors.collect() as messages:
            self.window.Render()
        for o in self.objects:
            try:
                o.shader.check_compile(messages)
            except Exception:
                o.shader.restore_last_good()
                raise
        rgba = self._float.read()
        return RenderResult(np.ascontiguousarray(rgba[..., :3]), rgba[..., 3] > 0)

    def _clear_objects(self) -> None:
        for o in self.objects:
            o.shader.detach()
            self.renderer.RemoveActor(o.actor)
        self.objects = []

    def close(self) -> None:
        self._clear_objects()
        if self._float is not None:
            self._set_shadow_lights([], np.zeros(3), 1.0)
        super().close()
