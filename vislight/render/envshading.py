"""The environment's part of :class:`vislight.render.shading.ModelShader`: which variant is
compiled, the Monte Carlo samples of a frame, and a progressive render's image shown instead
of the frame (:mod:`vislight.shaders.environment` holds the GLSL)."""

from __future__ import annotations

from typing import Any

import numpy as np

from vislight.render.envmap import float_texture
from vislight.shaders import environment as envglsl
from vislight.shaders.compose import ComposedShader

__all__ = ["EnvironmentShading", "ENV_TEXTURE_SAMPLERS", "env_dummy"]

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
    """Mixed into :class:`~vislight.render.shading.ModelShader` (which sets ``environment``,
    ``env_textures``, ``env_first``, ``env_count``, ``accumulated`` and ``shader``)."""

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

    def set_env_samples(self, first: int, count: int) -> None:
        """The Monte Carlo samples of the next frame (values only)."""
        self.env_first, self.env_count = int(first), max(1, int(count))
        if self.shader is not None and self.env_mode is not None:
            u = self.actor.GetShaderProperty().GetFragmentCustomUniforms()
            u.SetUniformi("vl_env_first", self.env_first)
            u.SetUniformi("vl_env_count", self.env_count)

    def set_accumulated(self, texture) -> None:
        """Show ``texture`` (one texel per pixel: a progressive render's image) instead of this
        shader's own frame (display shaders with an environment), or stop (None)."""
        self.accumulated = texture
        if self.shader is not None:
            self._bind_textures(self.shader)
            self.push_values()
