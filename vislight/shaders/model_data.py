"""The shading glue's part for two model extensions: data arrays and colour terms.

A model's own uniform arrays ``u_<name>`` (:attr:`LightingModel.data`) are declared for
the compiled snippets and set from ``data_arrays(params)``; a colour term
(:attr:`LightingModel.rgb_terms`) is called as ``vl_<term>_rgb``, a ``vec3``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vislight.models.base import LightingModel

__all__ = ["data_uniforms", "data_values", "term_calls", "term_names"]


def _compiled_owners(model: type[LightingModel], specular: bool) -> tuple[type, ...]:
    """The model classes whose snippets are compiled: a reused diffuse model alone when the
    specular term is off."""
    if model.diffuse_model is not None and not specular:
        return (model.diffuse_model,)
    return tuple(m for m in (model.diffuse_model, model) if m is not None)


def data_uniforms(model: type[LightingModel], specular: bool) -> list[tuple[str, str]]:
    """``(uniform, GLSL type)`` of the compiled models' data arrays."""
    owners = _compiled_owners(model, specular)
    return [(a.uniform, f"{a.type}[{a.length}]") for o, a in model.all_data() if o in owners]


def data_values(
    model: type[LightingModel], params: Mapping[str, Any], names: set[str]
) -> dict[str, Any]:
    """The data arrays' values for ``params``, of the uniforms in ``names`` only."""
    if not model.all_data():
        return {}
    return {n: v for n, v in model.data_arrays(params).items() if n in names}


def term_names(model: type[LightingModel]) -> tuple[str, str]:
    """The GLSL functions of the diffuse and specular terms (``vl_<term>_rgb`` for colour
    terms)."""
    d_owner = model.diffuse_model or model
    d = "_rgb" if "diffuse" in d_owner.rgb_terms else ""
    s = "_rgb" if "specular" in model.rgb_terms else ""
    return f"vl_diffuse{d}", f"vl_specular{s}"


def term_calls(model: type[LightingModel]) -> tuple[str, str]:
    """The GLSL calls of the diffuse and specular terms (:func:`term_names`)."""
    d, s = term_names(model)
    return f"{d}(vl_n, l, vl_v)", f"{s}(vl_n, l, vl_v)"
