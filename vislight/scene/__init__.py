"""The scene document: objects, lights, material, camera and the app's views (no VTK, no Qt).

:class:`Scene` is the one document of a scene: what the command line renders,
what a scene file holds and, with its :class:`Views`, the app's session.

Examples
--------
>>> from vislight.scene import Light, Scene, scene_to_toml
>>> scene = Scene.single("sphere", "lambert", lights=[Light("directional", direction=(0, 0, 1))])
>>> print(scene_to_toml(scene).splitlines()[0])
# vislight scene
>>> scene.lights[0].unit_direction()
array([0., 0., 1.])
"""

from vislight.scene.document import (
    PROJECTIONS,
    SIDES,
    VIEWS,
    Scene,
    SceneObject,
    Views,
    ViewState,
)
from vislight.scene.lights import LIGHT_KINDS, Light, LightError
from vislight.scene.material import MATERIAL_PARAMS, resolve_material
from vislight.scene.reading import SessionError, load_scene, scene_from_toml
from vislight.scene.writing import save_scene, scene_to_toml

__all__ = [
    "PROJECTIONS",
    "SIDES",
    "VIEWS",
    "Scene",
    "SceneObject",
    "Views",
    "ViewState",
    "LIGHT_KINDS",
    "Light",
    "LightError",
    "MATERIAL_PARAMS",
    "resolve_material",
    "SessionError",
    "load_scene",
    "scene_from_toml",
    "save_scene",
    "scene_to_toml",
]
