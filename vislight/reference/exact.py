"""The exact reference of a measured material: its BRDF (network or MERL table) at every pixel.

For point, directional and spot lights without shadows the reference needs no
Monte Carlo: the image is ``sum_i Id_i a_i pi f(l_i, v) cos(theta_i)`` at every
pixel (vislight's units, ``kd = 1``, no ambient), ``f`` the material's BRDF
(:func:`vislight.models.measured_data.brdf`, the measured model's NumPy twin). The normals
and positions come from the very renderer that renders the models
(:func:`vislight.render.gbuffer.surface_buffers`), so the pixels line up exactly;
the BRDF table for fitting is the same network at the study's direction pairs
(:func:`vislight.reference.brdf_directions`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import time

import numpy as np

from vislight.models.measured import Measured, measured_rgb
from vislight.models.measured_data import Material, material_brdf
from vislight.models.schema import ChoiceParam
from vislight.reference.spec import ReferenceResult, brdf_directions
from vislight.render.gbuffer import SurfaceBuffers, surface_buffers
from vislight.scene.lights import Light
from vislight.shaders.equation import shade

__all__ = [
    "EXACT_KINDS",
    "needs_integration",
    "exact_reference",
    "measured_brdf_table",
    "light_in_view",
    "shade_buffers",
    "shading_model",
]

#: Light kinds the exact reference computes (each a direction and a factor per point).
EXACT_KINDS = ("directional", "point", "spot")


def needs_integration(lights, integrator: str = "direct", shadows: bool = False) -> bool:
    """Whether the scene needs Mitsuba (the path integrator, shadows, another light kind)."""
    return integrator != "direct" or shadows or any(l.kind not in EXACT_KINDS for l in lights)


def measured_brdf_table(m: Material, count: int = 4096, seed: int = 0) -> dict[str, np.ndarray]:
    """``{"wi", "wo", "value"}``: ``f cos(theta_l)`` of ``m`` at ``count`` direction pairs (view
    ``wi``, light ``wo``, local frame), as Mitsuba's ``bsdf.eval`` gives it for a preset."""
    wi, wo = brdf_directions(count, seed)
    f = material_brdf(m, np.array([0.0, 0.0, 1.0]), wo, wi)
    return {"wi": wi, "wo": wo, "value": f * wo[:, 2:3]}


def light_in_view(light: Light, m: np.ndarray) -> Light:
    """A resolved light in view coordinates (world-to-view matrix ``m``)."""
    changes = {}
    if light.position is not None:
        changes["position"] = tuple(float(c) for c in (m @ np.append(light.position, 1.0))[:3])
    if light.direction is not None:
        d = m[:3, :3] @ light.unit_direction()
        changes["direction"] = tuple(float(c) for c in d / np.linalg.norm(d))
    return dataclasses.replace(light, **changes)


def shading_model(m: Material) -> tuple[type[Measured], dict]:
    """The measured model showing ``m`` and its parameter values: the measured model itself
    for one of its materials (shipped or the user's); for a MERL table file named by a
    reference ``merl-binary:PATH`` (not one of its choices) a model of its own, the measured
    model with that table as its only material (``file``)."""
    if m.source != "merl-binary":
        return Measured, {"material": m.name}

    class FileMaterial(Measured):
        name = "measured-file"
        label = f"Measured ({m.path})"
        params = (ChoiceParam("material", "file", ("file",)), *Measured.params[1:])
        # declarations a subclass does not inherit: the colour term, the needs, the texture
        rgb_terms = Measured.rgb_terms
        needs = Measured.needs
        textures = Measured.textures

        def texture_values(self, p):
            raise NotImplementedError("a merl-binary reference is evaluated in NumPy only")

        def diffuse_rgb(self, n, l, v, p):
            return measured_rgb(m, n, l, v, p["tint"], p["scale"])

    return FileMaterial, {"material": "file"}


def shade_buffers(buffers: SurfaceBuffers, m: Material, lights) -> np.ndarray:
    """The measured material's image over ``buffers`` (H, W, 3, float32; 0 off the object)."""
    model, values = shading_model(m)
    img = np.zeros(buffers.normal.shape, dtype=np.float64)
    cov = buffers.coverage
    view_lights = [light_in_view(l, buffers.view_matrix) for l in lights]
    v = buffers.view_vectors()[cov]
    img[cov] = shade(
        model,
        buffers.normal[cov].astype(np.float64),
        buffers.position[cov].astype(np.float64),
        v,
        view_lights,
        values,
        {"ka": 0.0, "kd": 1.0, "ks": 0.0},
        ambient=0.0,
        fallback_normal=np.array([0.0, 0.0, 1.0]),
    )
    return img.astype(np.float32)


def exact_reference(
    renderer, m: Material, brdf_samples: int = 4096, seed: int = 0
) -> tuple[ReferenceResult, SurfaceBuffers]:
    """The exact reference of measured material ``m`` for the scene ``renderer`` has loaded.

    Returns the :class:`~vislight.reference.ReferenceResult` (``spp`` 0, ``estimated_error``
    0, ``variant`` ``"exact"``) and the surface buffers it was computed from.
    """
    t0 = time.perf_counter()
    buffers = surface_buffers(renderer)
    image = shade_buffers(buffers, m, renderer.view.resolved_lights())
    key = hashlib.sha256(image.tobytes() + buffers.coverage.tobytes() + m.name.encode()).hexdigest()
    return (
        ReferenceResult(
            image=image,
            coverage=buffers.coverage.astype(np.float32),
            spp=0,
            estimated_error=0.0,
            history=[],
            seconds=time.perf_counter() - t0,
            variant="exact",
            ended_by="exact",
            integrator="exact: the measured BRDF (network or MERL table) at every pixel (NumPy)",
            brdf=measured_brdf_table(m, brdf_samples, seed) if brdf_samples > 0 else None,
            key=key,
        ),
        buffers,
    )
