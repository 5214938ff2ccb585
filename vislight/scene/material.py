"""The shared material: ambient, diffuse and specular colours (thesis Ka, Kd, Ks).

Declared with the same parameter schema as the models, so the command line
(``--set kd=1,0.5,0``) and the UI treat them alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vislight.models.schema import ColorParam, resolve_values

__all__ = ["MATERIAL_PARAMS", "resolve_material"]

MATERIAL_PARAMS = (
    ColorParam("ka", (0.8, 0.8, 0.8), "ambient reflectance Ka (multiplies the ambient light Ia)"),
    ColorParam("kd", (0.8, 0.8, 0.8), "diffuse reflectance Kd"),
    ColorParam("ks", (0.5, 0.5, 0.5), "specular reflectance Ks"),
)


def resolve_material(
    values: Mapping[str, Any] | None = None,
) -> dict[str, tuple[float, float, float]]:
    """Material colours: defaults overlaid with ``values``, validated."""
    return resolve_values(MATERIAL_PARAMS, values, owner="material")
