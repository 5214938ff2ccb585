"""The energy-normalised Blinn-Phong specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .blinn_phong import BlinnPhong
from .glsl import dot, vl_half, vl_lobe
from .lambert import Lambert
from .phong import SHININESS
from .sampling import Sampling, smp_blinn, smp_blinn_pdf


class BlinnPhongNormalized(LightingModel):
    """Blinn-Phong with the energy normalisation ``(s + 8) / (8 pi)``.

    BRDF ``(s + 8) / (8 pi) * (n.h)^s`` (the usual approximate normalisation
    of the half-vector lobe, Akenine-Moller et al., *Real-Time Rendering*),
    in vislight's units (``S = pi * BRDF * n.l``)::

        S = H(n.l) H(n.v) * (s + 8) / 8 * max(n.h, 0)^s * n.l

    with ``h = normalize(l + v)``, ``s`` the shininess and ``H`` the horizon
    fade (:func:`vislight.models.glsl.horizon`). Unlike the thesis's
    Blinn-Phong the highlight keeps its energy as it narrows (its peak grows
    as ``s / 8``) and carries the ``n.l`` of a BRDF, so it is reciprocal.
    ``(n.h)^s`` is the lobe power ``vl_lobe``; where ``l + v = 0`` one fade
    is 0 and ``S = 0``, its limit.

    Exact formula (:meth:`exact_specular`): ``(s + 8) / 8 * max(n.h, 0)^s *
    n.l`` where ``n.l > 0``, 0 elsewhere; equal to ``S`` where the
    Blinn-Phong one is (:meth:`exact_region`: ``n.l >= 0.01``, ``n.v >=
    0.01`` and, for ``s < 1``, ``n.h >= 0.01``).

    References
    ----------
    J. F. Blinn, "Models of light reflection for computer synthesized
    pictures", SIGGRAPH 1977. T. Akenine-Moller, E. Haines, N. Hoffman,
    *Real-Time Rendering*, 3rd ed., 2008, sec. 7.6.
    """

    name = "blinn-phong-normalized"
    label = "Blinn-Phong (normalised)"
    order = 90
    claims = {"reciprocal": {}}
    terms = ("specular",)
    needs = ("view-vector", "half-vector")
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) (shininess + 8)/8 max(n.h, 0)^shininess n.l  (BRDF (s+8)/(8 pi) (n.h)^s)"
    )
    params = (SHININESS,)
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf f = vl_half(n, l, v);
  if (f.w <= 0.0) return 0.0;
  return f.w * (u_shininess + 8.0) * 0.125 * vl_lobe(dot(n, f.h), u_shininess) * f.cl;
}
"""

    sampling = Sampling(
        "specular",
        """\
vec3 vl_sample(vec3 n, vec3 v, vec2 xi) { return vl_smp_blinn(n, v, u_shininess, xi); }
float vl_sample_pdf(vec3 n, vec3 v, vec3 l) { return vl_smp_blinn_pdf(n, v, u_shininess, l); }
""",
    )

    def sample(self, n, v, xi, p):
        """Half vectors ``(s + 1) / (2 pi) (n.h)^s`` about ``n``, reflected."""
        return smp_blinn(n, v, p["shininess"], xi)

    def sample_pdf(self, n, v, l, p):
        """The density of :meth:`sample` (1/sr)."""
        return smp_blinn_pdf(n, v, p["shininess"], l)

    def specular(self, n, l, v, p):
        """The normalised Blinn-Phong ``S`` in NumPy, the formula of the class docstring."""
        cl, _, w, h = vl_half(n, l, v)
        s = float(p["shininess"])
        return w * (s + 8.0) * 0.125 * vl_lobe(dot(n, h), s) * cl

    def exact_specular(self, n, l, v, p):
        """The normalised lobe without the fades: ``(s + 8) / 8 max(n.h, 0)^s n.l`` where
        ``n.l > 0`` (0 elsewhere)."""
        cl, s = dot(n, l), float(p["shininess"])
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            spec = (s + 8.0) / 8.0 * np.maximum(dot(n, h), 0.0) ** s * cl
        return np.where(cl > 0, spec, 0.0)

    # The same lobe as Blinn-Phong's: equal to the exact formula where that one is.
    exact_region = BlinnPhong.exact_region
