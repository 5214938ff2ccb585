"""The shared material: ambient, diffuse and specular colours (thesis Ka, Kd, Ks).

Declared with the same parameter schema as the models, so the command line
(``--set kd=1,0.5,0``) and the UI treat them alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vislight.models.schema import ColorParam, resolve_values

__all__ = ["MATERIAL_PARAMS", "resolve_material"]

#: The shared material's schema: ``ka``, ``kd``, ``ks`` (colours, default 0.8, 0.8, 0.5).
MATERIAL_PARAMS = (
    ColorParam("ka", (0.8, 0.8, 0.8), "ambient reflectance Ka (multiplies the ambient light Ia)"),
    ColorParam("kd", (0.8, 0.8, 0.8), "diffuse reflectance Kd"),
    ColorParam("ks", (0.5, 0.5, 0.5), "specular reflectance Ks"),
)


def resolve_material(
    values: Mapping[str, Any] | None = None,
) -> dict[str, tuple[float, float, float]]:
    """Material colours: defaults overlaid with ``values``, validated.

    Parameters
    ----------
    values : mapping, optional
        Some of ``ka``, ``kd``, ``ks``: a grey value or ``(r, g, b)`` each.

    Returns
    -------
    dict
        ``{"ka": (r, g, b), "kd": ..., "ks": ...}``.

    Raises
    ------
    ParamValueError
        An unknown name or a bad value.

    Examples
    --------
    >>> resolve_material({"kd": 1})["kd"]
    (1.0, 1.0, 1.0)
    """
    return resolve_values(MATERIAL_PARAMS, values, owner="material")
