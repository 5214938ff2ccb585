"""The environment drawn behind the objects: VTK's skybox with vislight's own lookup.

A ``vtkSkybox`` in sphere projection draws at infinity behind everything; its lat-long lookup
(``//VTK::Projection::Impl``) is replaced by vislight's (:data:`vislight.shaders.environment.
ENV_DECLARATIONS`: Mitsuba's orientation, bilinear as Mitsuba, the environment's ``rotate`` and
``intensity``), so the background is exactly the radiance the objects are lit by.
"""

from __future__ import annotations

from typing import Any

from vislight.render.envmap import map_rotation
from vislight.shaders.environment import ENV_DECLARATIONS

__all__ = ["EnvironmentBackground"]

_DEC = (
    "const float VL_PI = 3.14159265358979;\n"
    + ENV_DECLARATIONS.replace("sampler2D map", "sampler2D vl_map")
    .replace("textureSize(map, 0)", "textureSize(vl_map, 0)")
    .replace("texture(map,", "texture(vl_map,")
    + "//VTK::Projection::Dec\n"
)
_IMPL = """  vec3 vl_d = normalize(TexCoords - cameraPos);
  vec3 vl_dm = vec3(dot(vl_bg_x, vl_d), dot(vl_bg_y, vl_d), dot(vl_bg_z, vl_d));
  vec4 color = vec4(vl_bg_intensity * vl_env_lookup(actortexture, vl_dm), 1.0);
"""


class EnvironmentBackground:
    """The environment behind the objects of one renderer (see the module docstring)."""

    def __init__(self, renderer) -> None:
        from vtkmodules.vtkRenderingCore import vtkSkybox

        self.renderer = renderer
        self.actor = vtkSkybox()
        self.actor.SetProjectionToSphere()
        sp = self.actor.GetShaderProperty()
        sp.AddFragmentShaderReplacement("//VTK::Projection::Dec", True, _DEC, False)
        sp.AddFragmentShaderReplacement("//VTK::Projection::Impl", True, _IMPL, False)
        self.actor.SetVisibility(False)
        renderer.AddActor(self.actor)
        self._texture = None

    def show(self, environment, textures: dict[str, Any]) -> None:
        """Draw ``environment`` (None: nothing) with its map texture ``textures["vl_env_map"]``."""
        if environment is None or "vl_env_map" not in textures:
            self.actor.SetVisibility(False)
            return
        tex = textures["vl_env_map"]
        if tex is not self._texture:
            self.actor.SetTexture(tex)
            self._texture = tex
        u = self.actor.GetShaderProperty().GetFragmentCustomUniforms()
        world_to_map = map_rotation(environment.rotate).T
        for axis, row in zip("xyz", world_to_map):
            u.SetUniform3f(f"vl_bg_{axis}", [float(c) for c in row])
        u.SetUniformf("vl_bg_intensity", float(environment.intensity))
        self.actor.SetVisibility(True)

    @property
    def visible(self) -> bool:
        return bool(self.actor.GetVisibility())

    def close(self) -> None:
        self.renderer.RemoveActor(self.actor)
