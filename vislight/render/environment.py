"""The environment in a VTK renderer: its maps as float textures, its part of every object's
shader, and the environment drawn behind the objects.

The map itself (reading, the sky, sampling tables, irradiance, the NumPy twin) is
:mod:`vislight.render.environment_map`'s, the GLSL :mod:`vislight.shaders.environment`'s and the
document's part :mod:`vislight.scene.environment`'s; progressive accumulation of Monte Carlo
frames is :mod:`vislight.render.accumulate`'s.

Textures
    :func:`environment_textures`: ``vl_env_map`` (radiance and, in alpha, the sampling pdf),
    ``vl_env_cdf`` (both CDFs) and ``vl_env_irr`` (the irradiance map), each a
    :func:`float_texture` (32-bit float, uploaded as is).
The objects' shaders
    :class:`EnvironmentShading`, :class:`~vislight.render.shading.ModelShader`'s part: which
    variant is compiled, the Monte Carlo samples of a frame, and a progressive render's image
    shown instead of the frame.
The background
    :class:`EnvironmentBackground`: VTK's skybox with a texture laid out for it. A ``vtkSkybox``
    in sphere projection draws at infinity behind everything. Its fragment code is VTK's own
    (built inside the skybox, out of reach of shader replacements): for a world direction ``d``
    VTK 9.x reads texture coordinates ``s = atan(d.z, d.x) / 2 pi + 1/2`` and
    ``t = elevation / pi + 1/2`` (``t = 1`` straight up). So vislight gives it a texture
    resampled for that lookup rather than the map itself (:func:`background_radiance`): texel
    ``(c, r)`` holds the environment's radiance in the world direction of its centre, turned
    into the map's frame by ``rotate`` and looked up as Mitsuba does
    (:meth:`~vislight.render.environment_map.EnvironmentMap.eval`), times ``intensity``. Between
    texel centres VTK interpolates bilinearly, so the background is the radiance the objects are
    lit by up to that resampling (at most :data:`BACKGROUND_WIDTH` columns); a test pins the
    orientation (``tests/render/test_environment_render.py``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from vislight.render.environment_map import EnvironmentMap, environment_map, map_rotation
from vislight.scene.limits import SceneValueError, radiance_problem
from vislight.shaders import environment as envglsl
from vislight.shaders.compose import DISPLAY_STAGE, ComposedShader
from vislight.shaders.display import display_encode

__all__ = [
    "float_texture",
    "ModelTextures",
    "update_float_texture",
    "environment_textures",
    "ENV_TEXTURE_SAMPLERS",
    "env_dummy",
    "EnvironmentShading",
    "BACKGROUND_WIDTH",
    "background_radiance",
    "EnvironmentBackground",
    "EnvironmentView",
]


# ----------------------------------------------------------------------
# Textures
def _float_image(array: np.ndarray) -> Any:
    """A ``vtkImageData`` of a float array (H x W x C), 32-bit float scalars."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    a = np.asarray(array, dtype=np.float32)
    if a.ndim == 2:
        a = a[..., None]
    h, w, c = a.shape
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    img.GetPointData().SetScalars(numpy_to_vtk(np.ascontiguousarray(a.reshape(-1, c)), deep=True))
    return img


def float_texture(array: np.ndarray, interpolate: bool = False) -> Any:
    """A ``vtkTexture`` of a float array (H x W x C, row 0 first: texel row 0 is array row 0),
    uploaded as is (32-bit float, no colour mapping, no mipmaps), repeat-wrapped."""
    from vtkmodules.vtkRenderingCore import vtkTexture

    tex = vtkTexture()
    tex.SetInputData(_float_image(array))
    tex.SetColorModeToDirectScalars()
    tex.SetInterpolate(bool(interpolate))
    tex.SetRepeat(True)
    tex.SetMipmap(False)
    return tex


class ModelTextures:
    """A model's own textures (:meth:`~vislight.models.base.LightingModel.texture_arrays`) as
    bound on one actor: one :func:`float_texture` per sampler, kept; when the model gives
    another array (another material) its image is replaced in that texture, so that the
    actor's textures stay the same objects and VTK does not rebuild the program."""

    def __init__(self) -> None:
        self._textures: dict[str, Any] = {}
        self._arrays: dict[str, np.ndarray] = {}

    def textures(self, model, params) -> dict[str, Any]:
        """``{sampler: vtkTexture}`` holding the model's arrays for ``params``.

        Raises
        ------
        ValueError
            The model gave a bad array (:meth:`~vislight.models.base.LightingModel.texture_arrays`).
        """
        out = {}
        for name, arr in model.texture_arrays(params).items():
            tex = self._textures.get(name)
            if tex is None:
                tex = self._textures[name] = float_texture(arr)
            elif self._arrays[name] is not arr:
                tex.SetInputData(_float_image(arr))
            self._arrays[name] = arr
            out[name] = tex
        return out


def update_float_texture(texture, array: np.ndarray) -> bool:
    """Put ``array`` (H x W x C float, row 0 first) into a :func:`float_texture`'s own image
    if it has that shape (whoever binds the texture keeps it; VTK uploads the new texels at
    the next render); whether it did."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    a = np.asarray(array, dtype=np.float32)
    data = texture.GetInput()
    if a.ndim != 3 or data is None or tuple(data.GetDimensions()[:2]) != (a.shape[1], a.shape[0]):
        return False
    scalars = data.GetPointData().GetScalars()
    texels = vtk_to_numpy(scalars)
    if texels.shape != (a.shape[0] * a.shape[1], a.shape[2]):
        return False
    texels[:] = a.reshape(texels.shape)
    scalars.Modified()
    data.Modified()
    texture.Modified()
    return True


def environment_textures(m: EnvironmentMap) -> dict[str, Any]:
    """The shader's textures of a map: ``vl_env_map`` (radiance and, in alpha, the sampling pdf),
    ``vl_env_cdf`` (both CDFs) and ``vl_env_irr`` (the irradiance map)."""
    t = m.tables
    rgba = np.concatenate([m.radiance, t.pdf_uv[..., None]], axis=-1)
    return {
        "vl_env_map": float_texture(rgba, interpolate=True),
        "vl_env_cdf": float_texture(t.packed_cdf()),
        "vl_env_irr": float_texture(m.irradiance(), interpolate=True),
    }


# ----------------------------------------------------------------------
# The objects' shaders
_DUMMY: dict[str, Any] = {}


def env_dummy(sampler: str) -> Any:
    """Black float textures bound where the uber-shader's environment samplers have no map."""
    if not _DUMMY:
        _DUMMY["vl_env_map"] = float_texture(np.zeros((2, 2, 4), np.float32))
        _DUMMY["vl_env_cdf"] = float_texture(np.tile(np.linspace(0, 1, 3), (3, 1)))
        _DUMMY["vl_env_irr"] = float_texture(np.zeros((2, 2, 3), np.float32))
        _DUMMY["vl_env_accum"] = float_texture(np.zeros((1, 1, 4), np.float32))
    return _DUMMY[sampler]


ENV_TEXTURE_SAMPLERS = (*envglsl.ENV_SAMPLERS, envglsl.IRRADIANCE_SAMPLER, envglsl.ACCUM_SAMPLER)


class EnvironmentShading:
    """The environment's part of :class:`~vislight.render.shading.ModelShader`, mixed into it:
    the environment's state, its stage, textures and uniform values (``ModelShader`` sets
    ``shader``, ``display`` and ``actor`` and calls these where it builds and uploads its own)."""

    def _init_environment(self, environment, env_textures: Mapping[str, Any] | None) -> None:
        #: The scene's environment (:class:`~vislight.scene.environment.Environment`) and its
        #: textures (:func:`environment_textures`).
        self.environment = environment
        self.env_textures: dict[str, Any] = dict(env_textures or {})
        #: The Monte Carlo samples of the next frame: first index and count per pixel.
        self.env_first = 0
        self.env_count = 1
        #: Where the framebuffer's pixel (0, 0) is in the whole image (a band rendered alone).
        self.env_origin = (0.0, 0.0)
        #: A display shader's accumulated image (a float texture), shown instead of its frame.
        self.accumulated = None

    def _environment_changed(self, environment, env_textures: Mapping[str, Any] | None) -> bool:
        """Take the scene's environment and its textures; whether that is a new variant."""
        new_env = dict(env_textures or {})
        changed_tex = new_env.keys() != self.env_textures.keys() or any(
            new_env[k] is not self.env_textures[k] for k in new_env
        )
        structural = environment != self.environment or changed_tex
        self.environment, self.env_textures = environment, new_env
        return structural

    def _accumulated_stage(self, shader: ComposedShader, implementation: str) -> str:
        """``implementation`` of a display shader with an environment made to show the
        accumulated image when there is one
        (:func:`vislight.shaders.environment.accumulated_stage`); any other unchanged."""
        if self.display and self._env_mode(shader) is not None:
            return envglsl.accumulated_stage(implementation, DISPLAY_STAGE)
        return implementation

    def _environment_bound(self, shader: ComposedShader) -> dict[str, Any]:
        """``{sampler: texture}`` of the environment's samplers ``shader`` reads: the maps (a
        black dummy where the uber-shader has none), a display shader's accumulated image."""
        bound = {}
        for sampler in ENV_TEXTURE_SAMPLERS:
            wanted = sampler in shader.samplers or (
                sampler == envglsl.ACCUM_SAMPLER and self.display and self._env_mode(shader)
            )
            if wanted:
                own = self.accumulated if sampler == envglsl.ACCUM_SAMPLER else None
                bound[sampler] = own or self.env_textures.get(sampler) or env_dummy(sampler)
        return bound

    def _environment_values(self) -> dict[str, Any]:
        """The environment's uniform values that do not depend on the camera (none without
        environment code): its variant's switch, intensity, the frame's samples and, in a display
        shader, whether the accumulated image is shown."""
        if self.env_mode is None:
            return {}
        env_on = None
        if self.environment is not None:
            fx = self.shader.effects.compiled if self.shader.effects is not None else ()
            env_on = envglsl.mode_of(fx)
        intensity = self.environment.intensity if self.environment is not None else 0.0
        values = envglsl.environment_values(
            env_on, intensity, self.env_first, self._env_count_now(), self.env_origin
        )
        names = {n for n, _ in self.shader.uniforms}
        out = {name: value for name, value in values.items() if name in names}
        if self.display:
            out["vl_env_show"] = int(self.accumulated is not None)
        return out

    def _environment_camera_values(self, view_rotation: np.ndarray) -> dict[str, Any]:
        """The view-to-map rotation's rows (the camera's and the environment's ``rotate``;
        none without environment code)."""
        if self.env_mode is None:
            return {}
        rotate = self.environment.rotate if self.environment is not None else 0.0
        return envglsl.view_to_map_rows(view_rotation, rotate)

    @staticmethod
    def _env_mode(shader: ComposedShader | None) -> str | None:
        """The environment variant compiled in ``shader`` ("all" in an uber-shader)."""
        if shader is None:
            return None
        if shader.key.all_effects:
            return "all" if "environment" in shader.key.effects else None
        return envglsl.mode_of(shader.key.effects)

    @property
    def env_mode(self) -> str | None:
        """The compiled environment variant: "monte-carlo", "irradiance", "all" or None."""
        return self._env_mode(self.shader)

    @property
    def env_sampled(self) -> bool:
        """Whether frames are Monte Carlo estimates of the environment (they then differ with
        :attr:`env_first`, and averaging frames converges)."""
        if self.environment is None:
            return False
        mode = self.env_mode
        if mode == "all":
            fx = self.shader.effects.compiled if self.shader.effects is not None else ()
            return envglsl.mode_of(fx) == "monte-carlo"
        return mode == "monte-carlo"

    def set_env_samples(
        self, first: int, count: int, origin: tuple[float, float] = (0.0, 0.0)
    ) -> None:
        """The Monte Carlo samples of the next frame (values only); ``origin``: where the
        framebuffer's pixel (0, 0) is in the whole image (a band of it rendered alone)."""
        self.env_first, self.env_count = int(first), max(1, int(count))
        self.env_origin = (float(origin[0]), float(origin[1]))
        if self.shader is not None and self.env_mode is not None:
            u = self.actor.GetShaderProperty().GetFragmentCustomUniforms()
            u.SetUniformi("vl_env_first", self.env_first)
            u.SetUniformi("vl_env_count", self._env_count_now())
            u.SetUniform2f("vl_env_origin", list(self.env_origin))

    def _env_count_now(self) -> int:
        """The frame's samples per pixel as uploaded: none while a display shader shows the
        accumulated image instead of its frame (the sampling loop is skipped; a software
        rasteriser runs the code after an early return anyway, masked)."""
        return 0 if self.display and self.accumulated is not None else self.env_count

    def set_accumulated(self, texture) -> None:
        """Show ``texture`` (one texel per pixel: a progressive render's image) instead of this
        shader's own frame (display shaders with an environment), or stop (None)."""
        self.accumulated = texture
        if self.shader is not None:
            self._bind_textures(self.shader)
            self.push_values()


# ----------------------------------------------------------------------
# The background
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
        self._intensity: tuple | None = None

    def show(self, environment, env_map: EnvironmentMap | None, display: str | None = None) -> None:
        """Draw ``environment`` (None: nothing) from its loaded map; ``display``: through that
        display transform (:func:`vislight.shaders.display.display_encode`, the app's views),
        None: the radiance as it is."""
        if environment is None or env_map is None:
            self.actor.SetVisibility(False)
            return
        key = (id(env_map), float(environment.rotate))
        if env_map is not self._map or key != self._key:
            self._map, self._key, self._intensity = env_map, key, None
            self._radiance = background_radiance(env_map, environment.rotate)
        intensity = (float(environment.intensity), display)
        if intensity != self._intensity:
            texels = self._radiance * intensity[0]
            if display is not None:
                texels = display_encode(texels, display)
            self.actor.SetTexture(float_texture(texels, interpolate=True))
            self._intensity = intensity
        self.actor.SetVisibility(True)

    @property
    def visible(self) -> bool:
        return bool(self.actor.GetVisibility())

    def close(self) -> None:
        self.renderer.RemoveActor(self.actor)


# ----------------------------------------------------------------------
# One renderer's environment
class EnvironmentView:
    """The environment of the scene one renderer shows
    (:class:`~vislight.render.sceneview.SceneView`): its map as loaded, the maps' textures
    every object's shader binds, and the background.

    Attributes
    ----------
    map : EnvironmentMap or None
        The map shown (None: no environment).
    textures : dict
        Its textures (:func:`environment_textures`; empty without a map).
    """

    def __init__(self, renderer) -> None:
        self.renderer = renderer
        self.map: EnvironmentMap | None = None
        self.textures: dict[str, Any] = {}
        self._background: EnvironmentBackground | None = None  # made when first wanted

    @staticmethod
    def load(environment) -> EnvironmentMap | None:
        """The map of ``environment`` (None: none), changing nothing: raises
        :class:`~vislight.render.environment_map.EnvironmentReadError` for a file that cannot
        be read and :class:`~vislight.scene.limits.SceneValueError` for a map too bright for
        the GPU at its intensity."""
        if environment is None:
            return None
        env_map = environment_map(environment)
        problem = radiance_problem("environment.intensity", env_map.peak * environment.intensity,
                                   "the image's peak radiance x intensity")  # fmt: skip
        if problem is not None:
            raise SceneValueError([problem])
        return env_map

    def use(self, env_map: EnvironmentMap | None) -> None:
        """Show ``env_map`` (from :meth:`load`): its textures, made again only for a new map."""
        if env_map is not self.map:
            self.map = env_map
            self.textures = environment_textures(env_map) if env_map is not None else {}

    def show_background(self, environment, display: str | None = None) -> None:
        """The environment behind the objects (``background = true``), or the plain colour;
        ``display``: through that display transform (None: as it is)."""
        want = environment is not None and environment.background
        if want and self._background is None:
            self._background = EnvironmentBackground(self.renderer)
        if self._background is not None:
            self._background.show(environment if want else None, self.map, display)

    @property
    def background_visible(self) -> bool:
        """Whether the environment is drawn behind the objects."""
        return self._background is not None and self._background.visible

    def close(self) -> None:
        """Remove the background from the renderer."""
        if self._background is not None:
            self._background.close()
            self._background = None
