"""Off-screen rendering of a scene file: several objects in one renderer. No Qt.

The scene's first object is the :class:`~vislight.view.SceneView`'s subject,
the rest its other objects: each is its own actor with its own
:class:`~vislight.shading.ModelShader` (so its own variant, specialised to its
effect set, or the all-effects uber-shader). The object's transform is the
actor's user matrix; VTK derives the normal matrix from it, so normals stay
right under rotation and non-uniform scale. An object with a normal map gets
point tangents (``vtkPolyDataTangents``) and the map as VTK's ``normalTex``.
When the scene calls for shadows, each shadow-casting spot or directional
light gets a VTK light and the float target renders through VTK's shadow-map
passes. Lights are shared by all objects; automatic light positions are placed
around the bounding sphere of the whole scene. The app's views are the same
:class:`~vislight.view.SceneView`, so they show what this renders.
"""

from __future__ import annotations

from typing import Any

from vislight.render.meshes import get_mesh
from vislight.render.offscreen import OffscreenRenderer
from vislight.render.sceneview import IDENTITY, ObjectView, apply_camera, camera_for, object_matrix
from vislight.render.shading import ModelShader
from vislight.scene.file import SceneFile

__all__ = ["SceneRenderer", "ObjectView", "object_matrix"]


class SceneRenderer(OffscreenRenderer):
    """Renders :class:`~vislight.scenefile.SceneFile` scenes off screen (float read-back).

    Parameters
    ----------
    size : (width, height)
    registry : Registry, optional
    """

    def __init__(self, size: tuple[int, int] = (800, 600), registry=None) -> None:
        super().__init__(size, registry)
        self.scene_file: SceneFile | None = None

    @property
    def objects(self) -> list[ObjectView]:
        """Every object's actor, mesh and shader, in the scene file's order."""
        v = self.view
        if v.shader is None or self.scene_file is None:
            return []
        return [ObjectView(self.scene_file.objects[0], v.actor, v.shown_mesh, v.shader)] + list(
            v.others
        )

    @property
    def shaders(self) -> list[ModelShader]:
        return self.view.shaders

    def load_file(self, scene: SceneFile, all_effects: bool = False) -> None:
        """Set up every object, the lights, the camera and the background.

        Meshes, models and textures are all resolved before anything changes.
        """
        first, others = scene.objects[0], scene.objects[1:]
        model = self.registry.get(first.model)
        mesh = get_mesh(first.mesh)
        transform = (first.translate, first.rotate, first.scale)
        self.view.setup(
            mesh,
            model,
            first.params,
            first.material,
            scene.lights,
            scene.ambient,
            first.textures.get("diffuse"),
            first.textures.get("specular"),
            markers=False,
            all_effects=all_effects,
            normal_texture=first.textures.get("normal"),
            transform=transform if transform != IDENTITY else None,
            others=others,
            shadows=scene.shadows,
            background=scene.background,
            registry=self.registry,
        )
        self.scene_file = scene
        self._mesh_key = None
        self._place_camera(scene.camera)

    def _place_camera(self, cam: dict[str, Any]) -> None:
        c = self.renderer.GetActiveCamera()
        if "view" in cam:
            w, h = self.size
            cam = camera_for(
                cam["view"],
                cam.get("projection", "perspective"),
                self.view.centre,
                self.view.radius,
                w / h,
            )
        apply_camera(c, cam)
        self.renderer.ResetCameraClippingRange()
