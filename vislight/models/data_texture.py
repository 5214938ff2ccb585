"""A model's own float tables as textures (``LightingModel.textures``): the declaration.

Uniform arrays (:class:`vislight.models.schema.DataArray`) hold a few hundred numbers (a
network's weights); a measured BRDF table holds millions (a MERL table: 90 x 90 x 180 x 3,
17.5 MB as float32). A model declares such data as a :class:`DataTexture`: vislight binds the
array the model's ``texture_values(p)`` gives as a 32-bit float 2D texture (no filtering, no
mipmaps) and the model's GLSL reads texels with ``vl_texel_<name>(ivec2)``
(:func:`vislight.shaders.compose.texture_code`).
"""

from __future__ import annotations

from dataclasses import dataclass

from .schema import _is_identifier, uniform_name

__all__ = ["DataTexture", "MAX_TEXTURE_SIZE"]


@dataclass(frozen=True)
class DataTexture:
    """A model's own float table, uploaded as a 2D texture ``u_<name>`` (not a parameter).

    For data too large for uniform arrays (a measured BRDF table: 17.5 MB). vislight binds a
    32-bit float texture of the array the model's ``texture_values(p)`` gives (``H x W x C``,
    ``C`` 1 to 4, at most :data:`MAX_TEXTURE_SIZE` texels a side; any size: a 1 x 1 array is
    a model's "no table") and declares for the model's GLSL ``vec4 vl_texel_<name>(ivec2 p)``
    (``texelFetch`` of texel ``p``, column then row, row 0 the array's row 0: no filtering)
    and ``ivec2 vl_texsize_<name>()``. A change of values rebinds the texture, never recompiles.

    Parameters
    ----------
    name : str
        GLSL identifier; the sampler is ``u_<name>`` (no parameter or data array may have it).
    description : str
        One line (``vislight models``).

    Examples
    --------
    >>> t = DataTexture("table")
    >>> t.uniform, t.texel_function, t.problems()
    ('u_table', 'vl_texel_table', [])
    """

    name: str
    description: str = ""

    @property
    def uniform(self) -> str:
        """The name of its GLSL sampler, ``u_<name>``."""
        return uniform_name(self.name)

    @property
    def texel_function(self) -> str:
        """The GLSL function reading one texel, ``vl_texel_<name>``."""
        return f"vl_texel_{self.name}"

    def problems(self) -> list[str]:
        """Everything wrong with this declaration (an invalid name), one line each."""
        if not _is_identifier(self.name):
            return [f"name {self.name!r} is not a valid GLSL identifier"]
        return []

    def to_dict(self) -> dict:
        """The declaration as JSON-ready values: ``name``, ``type`` (``texture``) and
        ``description``."""
        return {"name": self.name, "type": "texture", "description": self.description}


#: The largest side of a :class:`DataTexture` (OpenGL 4.1 guarantees 16384).
MAX_TEXTURE_SIZE = 16384
