"""The energy-normalised Blinn-Phong specular model."""

from __future__ import annotations

from .base import LightingModel
from .glsl import dot, half, lobe
from .lambert import Lambert
from .phong import SHININESS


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

    def specular(self, n, l, v, p):
        cl, _, w, h = half(n, l, v)
        s = float(p["shininess"])
        return w * (s + 8.0) * 0.125 * lobe(dot(n, h), s) * cl
