"""The environment drawn behind the objects: VTK's skybox with a texture laid out for it.

A ``vtkSkybox`` in sphere projection draws at infinity behind everything. Its fragment code is
VTK's own (built inside the skybox, out of reach of shader replacements): for a world direction
``d`` VTK 9.x reads texture coordinates ``s = atan(d.z, d.x) / 2 pi + 1/2`` and
``t = elevation / pi + 1/2`` (``t = 1`` straight up). So vislight gives it a texture resampled
for that lookup rather than the map itself: texel ``(c, r)`` holds the environment's radiance
in the world direction of its centre, turned into the map's frame by ``rotate`` and looked up as
Mitsuba does (:meth:`~vislight.render.envmap.EnvironmentMap.eval`), times ``intensity``. Between
texel centres VTK interpolates bilinearly, so the background is the radiance the objects are lit
by up to that resampling (at most :data:`BACKGROUND_WIDTH` columns); a test pins the
orientation (``tests/render/test_environment_render.py``).
"""

from __future__ import annotations

import math

import numpy as np

from vislight.render.envmap import EnvironmentMap, float_texture, map_rotation

__all__ = ["BACKGROUND_WIDTH", "EnvironmentBackground", "background_radiance"]

#: Columns of the background texture (at most; half as many rows).
BACKGROUND_WIDTH = 1024


def background_radiance(env_map: EnvironmentMap, rotate: float = 0.0) -> np.ndarray:
    """The skybox texture of a map turned by ``rotate`` degrees about +y (``H x W x 3`` float32,
    row 0 straight down, before ``intensity``): the radiance in the world direction of each
    texel centre of VTK's lookup (see the module docstring)."""
    h, w = env_map.shape
    w = min(max(w, 16), BACKGROUND_WIDTH)
    h = max(w // 2, 8)
    phi = ((np.arange(w) + 0.5) / w - 0.5) * 2 * math.pi  # atan(d.z, d.x)
    el = ((np.arange(h) + 0.5) / h - 0.5) * math.pi
    ce = np.cos(el)[:, None]
    d = np.stack(
        np.broadcast_arrays(
            ce * np.cos(phi)[None, :], np.sin(el)[:, None], ce * np.sin(phi)[None, :]
        ),
        axis=-1,
    )
    return env_map.eval(d @ map_rotation(rotate)).astype(np.float32)  # rows: R^T d


class EnvironmentBackground:
    """The environment behind the objects of one renderer (see the module docstring)."""

    def __init__(self, renderer) -> None:
        from vtkmodules.vtkRenderingCore import vtkSkybox

        self.renderer = renderer
        self.actor = vtkSkybox()
        self.actor.SetProjectionToSphere()
        self.actor.SetVisibility(False)
        self.actor.SetPickable(False)
        renderer.AddActor(self.actor)
        self._map: EnvironmentMap | None = None
        self._key: tuple | None = None
        self._radiance: np.ndarray | None = None
        self._intensity: float | None = None

    def show(self, environment, env_map: EnvironmentMap | None) -> None:
        """Draw ``environment`` (None: nothing) from its loaded map."""
        if environment is None or env_map is None:
            self.actor.SetVisibility(False)
            return
        key = (id(env_map), float(environment.rotate))
        if env_map is not self._map or key != self._key:
            self._map, self._key, self._intensity = env_map, key, None
            self._radiance = background_radiance(env_map, environment.rotate)
        intensity = float(environment.intensity)
        if intensity != self._intensity:
            self.actor.SetTexture(float_texture(self._radiance * intensity, interpolate=True))
            self._intensity = intensity
        self.actor.SetVisibility(True)

    @property
    def visible(self) -> bool:
        return bool(self.actor.GetVisibility())

    def close(self) -> None:
        self.renderer.RemoveActor(self.actor)
