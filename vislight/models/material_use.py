"""What of an object's shared material a model's picture uses (``LightingModel.uses_material``).

The shading equation of every model (:mod:`vislight.shaders.equation`, composed in GLSL by
:mod:`vislight.shaders.compose`) is::

    colour = tex_d * (ka * Ia + kd * sum_i att_i Id_i D) + tex_s * ks * sum_i att_i Is_i S

A model declares which of the object's factors apply to it, a tuple of :data:`MATERIAL_INPUTS`:
``"ka"`` (the ambient term ``ka * Ia``), ``"kd"``, ``"ks"``, ``"diffuse-texture"`` (``tex_d``)
and ``"specular-map"`` (``tex_s``). The default, every analytic model's, is all five. A factor
left out is not there, in the GLSL and in NumPy alike: ``kd``, ``ks``, ``tex_d`` or ``tex_s``
is 1 (no uniform, no texture lookup compiled, no variant for ``ks = 0``: "simulate only the
effects a scene calls for"), and without ``"ka"`` there is no ambient term at all (the ambient
light ``Ia`` is a constant for the shared material's ``ka`` to reflect; such a model is lit by
the lights and the environment alone). A model whose terms are a whole measured reflectance
(:class:`vislight.models.measured.Measured`) uses none: its picture is ``D + S`` per light,
as measured, whatever the object's material and textures.
"""

from __future__ import annotations

from typing import Any

from .schema import SchemaError

__all__ = ["MATERIAL_INPUTS", "check_uses_material", "material_factors", "material_note"]

#: The factors of the shading equation a model may use (in the order of the equation).
MATERIAL_INPUTS = ("ka", "kd", "ks", "diffuse-texture", "specular-map")

_SAYS = {
    "kd": "kd",
    "ks": "ks",
    "diffuse-texture": "diffuse texture",
    "specular-map": "specular map",
}


def check_uses_material(name: str, value: Any) -> tuple[str, ...]:
    """``value`` as a tuple of :data:`MATERIAL_INPUTS`, in their order.

    Parameters
    ----------
    name : str
        The model's name (for the error).
    value : sequence of str
        The declaration.

    Returns
    -------
    tuple of str

    Raises
    ------
    SchemaError
        A string, or an entry that is not one of :data:`MATERIAL_INPUTS`.
    """
    if isinstance(value, str) or not all(isinstance(x, str) for x in value):
        raise SchemaError(
            f"model {name!r}: uses_material must be a tuple of {MATERIAL_INPUTS}, got {value!r}"
        )
    unknown = [x for x in value if x not in MATERIAL_INPUTS]
    if unknown:
        raise SchemaError(
            f"model {name!r}: uses_material has {unknown[0]!r}, not one of {MATERIAL_INPUTS}"
        )
    return tuple(x for x in MATERIAL_INPUTS if x in value)


def material_factors(
    uses: tuple[str, ...], material: dict[str, Any], ambient: Any, tex_d: Any, tex_s: Any
) -> tuple[Any, Any, Any, Any, Any, Any]:
    """``(ka, Ia, kd, ks, tex_d, tex_s)`` of the shading equation for a model using ``uses``.

    A factor the model does not use is 1 (``ka``: 0, no ambient term); the others are passed
    through.

    Examples
    --------
    >>> material_factors((), {"ka": 0.8, "kd": 0.8, "ks": 0.5}, 0.1, 0.3, 0.4)
    (0.0, 0.0, 1.0, 1.0, 1.0, 1.0)
    """

    def factor(key: str, value: Any, unused: float) -> Any:
        return value if key in uses else unused

    return (
        factor("ka", material["ka"], 0.0),
        factor("ka", ambient, 0.0),
        factor("kd", material["kd"], 1.0),
        factor("ks", material["ks"], 1.0),
        factor("diffuse-texture", tex_d, 1.0),
        factor("specular-map", tex_s, 1.0),
    )


def material_note(model: Any) -> str:
    """What the parameter panel says of a model that leaves out factors of the material: ``""``
    for one that uses every factor.

    Examples
    --------
    >>> from vislight.models.measured import Measured
    >>> print(material_note(Measured))  # doctest: +NORMALIZE_WHITESPACE
    Renders as its data: the object's kd, ks, diffuse texture and specular map do not scale
    it, and it gets no ambient light (ka x Ia).
    """
    uses = tuple(getattr(model, "uses_material", MATERIAL_INPUTS))
    unused = [_SAYS[x] for x in MATERIAL_INPUTS if x != "ka" and x not in uses]
    if not unused and "ka" in uses:
        return ""
    parts = []
    if unused:
        verb = "does" if len(unused) == 1 else "do"
        parts.append(f"the object's {_join(unused)} {verb} not scale it")
    if "ka" not in uses:
        parts.append("it gets no ambient light (ka x Ia)")
    text = ", and ".join(parts)
    return f"Renders as its data: {text}."


def _join(words: list[str]) -> str:
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]
