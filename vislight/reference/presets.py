"""Named Mitsuba materials: the references the cost study fits the models to."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from vislight.models.measured_data import (
    SOURCES,
    Material,
    UnknownMaterialError,
    file_material,
    material,
)


# ----------------------------------------------------------------------
# Material presets
@dataclass(frozen=True)
class Preset:
    """A named Mitsuba material.

    Attributes
    ----------
    name : str
        What ``--reference`` takes.
    plugin : str
        The Mitsuba BSDF plugin.
    description : str
        One line for ``vislight cost --list-references``.
    props : dict
        Plugin properties; the scene's diffuse colour ``kd`` is filled in as
        ``reflectance``/``diffuse_reflectance``/``base_color``.
    model : tuple of (str, dict), optional
        The vislight model that evaluates the same BRDF, and its parameter values (the
        scene's ``kd`` fills the model's ``base_color``): :meth:`counterpart`. Only where the
        two agree term for term: Mitsuba's ``principled`` is ``disney``, exactly for a metal;
        for a dielectric Mitsuba's specular takes the exact Fresnel of ``eta`` (from
        ``specular``, 1.5 at 0.5) where Burley takes Schlick's, a few per cent apart near
        grazing half-angles (``tests/reference/test_principled_disney.py``).
    """

    name: str
    plugin: str
    description: str
    props: Mapping[str, Any] = field(default_factory=dict)
    model: tuple[str, Mapping[str, Any]] | None = None

    def counterpart(self, kd: Sequence[float]) -> tuple[str, dict[str, Any]] | None:
        """The vislight model and parameter values of the same BRDF with diffuse colour ``kd``.

        Parameters
        ----------
        kd : (r, g, b)
            The scene's diffuse colour (Mitsuba's ``base_color``).

        Returns
        -------
        (str, dict) or None
            ``(model name, parameter values)``; None for a preset without one.

        Examples
        --------
        >>> PRESETS["principled-metal"].counterpart((0.9, 0.6, 0.2))
        ('disney', {'roughness': 0.3, 'metallic': 1.0, 'base_color': (0.9, 0.6, 0.2)})
        """
        if self.model is None:
            return None
        name, values = self.model
        return name, {**dict(values), "base_color": tuple(float(c) for c in kd)}

    def bsdf_dict(self, kd: Sequence[float]) -> dict[str, Any]:
        """The Mitsuba ``load_dict`` description with diffuse colour ``kd``."""
        rgb = {"type": "rgb", "value": [float(c) for c in kd]}
        d: dict[str, Any] = {"type": self.plugin}
        colour_key = {
            "diffuse": "reflectance",
            "roughplastic": "diffuse_reflectance",
            "principled": "base_color",
        }.get(self.plugin)
        if colour_key:
            d[colour_key] = rgb
        d.update(dict(self.props))
        return d


def _presets() -> dict[str, Preset]:
    out = [Preset("diffuse", "diffuse", "Mitsuba 'diffuse': ideal Lambertian, reflectance = kd")]
    for dist, alphas in (("ggx", (0.05, 0.1, 0.2, 0.5)), ("beckmann", (0.1, 0.3))):
        for a in alphas:
            out.append(
                Preset(
                    f"roughplastic-{dist}-{a:g}",
                    "roughplastic",
                    f"Mitsuba 'roughplastic': kd diffuse under a {dist.upper()} coat, alpha {a:g}, "
                    "ior 1.49",
                    {"distribution": dist, "alpha": a},
                )
            )
    out.append(
        Preset(
            "roughconductor-ggx-0.2",
            "roughconductor",
            "Mitsuba 'roughconductor': aluminium, GGX, alpha 0.2",
            {"material": "Al", "distribution": "ggx", "alpha": 0.2},
        )
    )
    out.append(
        Preset(
            "roughconductor-beckmann-0.3",
            "roughconductor",
            "Mitsuba 'roughconductor': gold, Beckmann, alpha 0.3",
            {"material": "Au", "distribution": "beckmann", "alpha": 0.3},
        )
    )
    out.append(
        Preset(
            "principled",
            "principled",
            "Mitsuba 'principled' (Disney): base colour kd, roughness 0.4, specular 0.5",
            {"roughness": 0.4, "metallic": 0.0, "specular": 0.5},
            ("disney", {"roughness": 0.4, "metallic": 0.0, "specular": 0.5}),
        )
    )
    out.append(
        Preset(
            "principled-metal",
            "principled",
            "Mitsuba 'principled': base colour kd, metallic 1, roughness 0.3",
            {"roughness": 0.3, "metallic": 1.0},
            ("disney", {"roughness": 0.3, "metallic": 1.0}),
        )
    )
    return {p.name: p for p in out}


#: Every reference material, by name.
PRESETS: dict[str, Preset] = _presets()


def list_presets() -> list[Preset]:
    """The presets in listing order."""
    return list(PRESETS.values())


# ----------------------------------------------------------------------
# Measured materials as references: ``merl:NAME``, ``rgl:NAME``, ``nielsen:NAME``, ``user:NAME``
# and a MERL table file used directly, ``merl-binary:PATH``
#: The reference prefix of a MERL table file used directly (``merl-binary:PATH``).
MERL_BINARY = "merl-binary"


def is_measured(name: str) -> bool:
    """Whether ``name`` is written as a measured reference: ``SOURCE:NAME`` or
    ``merl-binary:PATH``."""
    return (
        isinstance(name, str) and ":" in name and name.partition(":")[0] in (*SOURCES, MERL_BINARY)
    )


def measured_reference(name: str) -> Material:
    """The measured material of a reference ``SOURCE:NAME`` (``merl:blue-acrylic``, ``user:N``)
    or ``merl-binary:PATH`` (a MERL table file,
    :func:`~vislight.models.measured_data.file_material`).

    Raises :class:`~vislight.models.measured_data.UnknownMaterialError` (a ``ValueError``, one line,
    the closest names listed) for an unknown name or a name of another source, and
    :class:`~vislight.models.merl_table.MerlTableError` (a ``ValueError``, one line) for a file
    that is not a MERL table.
    """
    source, _, material_name = name.partition(":")
    if source == MERL_BINARY:
        return file_material(material_name)
    if source not in SOURCES:
        raise ValueError(
            f"unknown reference {name!r} (a preset, {'|'.join(SOURCES)}:NAME or "
            f"{MERL_BINARY}:PATH; see vislight materials)"
        )
    m = material(material_name)
    if m.source != source:
        raise UnknownMaterialError(
            f"{material_name!r} is a {m.source} material, not {source}: use {m.source}:{m.name}"
        )
    return m


def check_reference(name: str) -> None:
    """Raise ``ValueError`` (one line) unless ``name`` is a preset or a measured material."""
    if name in PRESETS:
        return
    if is_measured(name):
        measured_reference(name)
        return
    raise ValueError(
        f"unknown reference preset {name!r} (presets: {', '.join(PRESETS)}; or "
        f"{'|'.join(SOURCES)}:NAME or {MERL_BINARY}:PATH, see vislight materials)"
    )
