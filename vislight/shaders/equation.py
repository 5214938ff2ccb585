"""The whole shading equation in NumPy: the reference the GPU path is tested against.

Mirrors the composed GLSL of :mod:`vislight.shaders.compose` term by term::

    colour = tex_d * (ka * Ia + kd * sum_i att_i Id_i D) + tex_s * ks * sum_i att_i Is_i S

with only the factors the model uses (:attr:`LightingModel.uses_material
<vislight.models.base.LightingModel.uses_material>`): one it leaves out is 1 (``ka``: no ambient
term), as in the GLSL.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.models.glsl import dot, safe_normalize, tangent, vl_pow
from vislight.models.material_use import material_factors
from vislight.scene.lights import Light
from vislight.scene.material import resolve_material

__all__ = ["light_vectors", "shade"]


def light_vectors(light: Light, p: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors towards ``light`` and its attenuation x spot factor at points ``p``."""
    shape = p.shape[:-1]
    if light.kind == "directional":
        l = np.broadcast_to(light.unit_direction(), p.shape)
        return l, np.ones(shape)
    to_l = np.asarray(light.position, dtype=float) - p
    l = safe_normalize(to_l, n)
    att = np.ones(shape)
    if light.attenuated:
        d = np.linalg.norm(to_l, axis=-1)
        c, lin, q = light.attenuation
        att = 1.0 / np.maximum(c + lin * d + q * d * d, 1e-12)
    if light.kind == "spot":
        cs = dot(l, light.unit_direction())
        att = att * np.where(
            cs >= light.cos_cutoff, vl_pow(np.maximum(cs, 0.0), light.exponent), 0.0
        )
    return l, att


def shade(
    model: type[LightingModel],
    n,
    p,
    v,
    lights: Sequence[Light],
    params: Mapping[str, Any] | None = None,
    material: Mapping[str, Any] | None = None,
    ambient: Any = 0.1,
    tex_d=1.0,
    tex_s=1.0,
    fallback_normal=None,
    tangent_axis=(0.0, 1.0, 0.0),
) -> np.ndarray:
    """Linear RGB of ``model`` at surface points.

    Parameters
    ----------
    n, p, v : ndarray (..., 3)
        Normals, positions and unit directions towards the viewer, in one
        coordinate frame (world, say); ``lights`` must be resolved in it.
        Normals are normalised; a zero-length or NaN one is replaced by
        ``fallback_normal``.
    tex_d, tex_s : float or ndarray (..., 3)
        Diffuse texture and specular map values. ``material``'s factors, ``ambient`` and
        these apply only where the model uses them (:attr:`LightingModel.uses_material
        <vislight.models.base.LightingModel.uses_material>`; the measured model: none).
    tangent_axis : (3,)
        The object's y axis in this frame: the tangent frame's axis (models
        that need ``"tangent-frame"``).
    fallback_normal : ndarray (..., 3), optional
        What a zero-length or NaN normal becomes; default ``v``. The GPU
        glue uses the camera axis (view-space +z), which is ``v`` in
        orthographic views and within the field of view's half-angle of it in
        perspective ones.

    Returns
    -------
    ndarray (..., 3), float64
    """
    n, p, v = (np.asarray(a, dtype=np.float64) for a in (n, p, v))
    fb = v if fallback_normal is None else np.asarray(fallback_normal, dtype=np.float64)
    shape = np.broadcast_shapes(n.shape, v.shape, fb.shape)
    n = safe_normalize(np.broadcast_to(n, shape), np.broadcast_to(fb, shape))
    mat = resolve_material(material)
    values = model.resolve(params)
    ka, ia, kd, ks, tex_d, tex_s = material_factors(model.uses_material, mat, ambient, tex_d, tex_s)
    ka, kd, ks = (np.asarray(x, dtype=float) for x in (ka, kd, ks))
    ia = np.broadcast_to(np.asarray(ia, dtype=float), (3,))
    sum_d = np.zeros(n.shape)
    sum_s = np.zeros(n.shape)
    t = None
    if any(
        "tangent-frame" in (m.needs or ()) for m in (model, model.diffuse_model) if m is not None
    ):
        t = tangent(n, tangent_axis)
    for light in lights:
        l, att = light_vectors(light, p, n)
        d, s = model.evaluate_rgb(n, l, v, values, t=t)  # per channel (colour terms)
        sum_d += att[..., None] * d * light.diffuse_rgb
        sum_s += att[..., None] * s * light.specular_rgb
    return np.asarray(tex_d) * (ka * ia + kd * sum_d) + np.asarray(tex_s) * ks * sum_s
