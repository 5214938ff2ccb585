"""Instruction counts of each model's composed fragment shader, per variant rendered.

A variant is what changes the program VTK compiles: the model, its lights, textures and the
environment. :func:`renderer_ops` counts the program a loaded renderer draws its object with
(the cost study calls it for every model in its own scene); :func:`model_ops` counts a model at
its default values in the scene of ``vislight models --json`` (:func:`ops_scene`: a sphere under
one directional light, no texture). The counting is :mod:`vislight.shaders.spirv`.
"""

from __future__ import annotations

import warnings
from typing import Any

from vislight.models import default_registry
from vislight.render.offscreen import OffscreenRenderer
from vislight.render.program import fragment_source
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.shaders.spirv import OpsError, count_ops, missing_tools_message

__all__ = ["ops_scene", "renderer_ops", "model_ops", "all_model_ops", "missing_tools_message"]

#: Image size of the frame the program is taken from (any size gives the same program).
OPS_SIZE = (16, 16)


def ops_scene(model: str, textured: bool = False) -> Scene:
    """The scene a model's counts are taken in: a sphere (``planet``, with its textures, where
    ``textured``) under one directional light, the model at its default values."""
    return Scene.single(
        mesh="planet" if textured else "sphere",
        model=model,
        lights=[Light("directional", direction=(0, 0, 1))],
        diffuse_texture="auto" if textured else None,
        specular_texture="auto" if textured else None,
    )


def renderer_ops(renderer: Any, index: int = 0) -> dict[str, float] | None:
    """The counts of the program object ``index`` of ``renderer`` is drawn with now
    (renders one frame); None where the tools are missing or fail on it (a warning says why)."""
    if missing_tools_message() is not None:
        return None
    try:
        return count_ops(fragment_source(renderer, index))
    except OpsError as exc:
        warnings.warn(f"instruction counts left out: {exc}", RuntimeWarning, stacklevel=2)
        return None


def model_ops(model: str, registry=None, textured: bool = False) -> dict[str, float] | None:
    """The counts of ``model`` at its default values in :func:`ops_scene`."""
    return all_model_ops([model], registry, textured)[model]


def all_model_ops(
    names=None, registry=None, textured: bool = False
) -> dict[str, dict[str, float] | None]:
    """``{name: counts}`` of every model of ``names`` (default: every registered one) at its
    default values in :func:`ops_scene`, in one off-screen window; each None where the tools
    are missing."""
    reg = registry if registry is not None else default_registry()
    names = list(names) if names is not None else [m.name for m in reg]
    if missing_tools_message() is not None:
        return dict.fromkeys(names)
    out: dict[str, dict[str, float] | None] = {}
    with OffscreenRenderer(OPS_SIZE, reg) as r:
        for n in names:
            r.load(ops_scene(n, textured))
            out[n] = renderer_ops(r)
    return out
