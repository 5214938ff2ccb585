"""Ward's isotropic specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot
from .lambert import Lambert
from .schema import ChoiceParam, FloatParam

#: Lower bound of ``n.v`` in the normalised form's ``sqrt(n.l / n.v)``.
WARD_EPS = 1e-4


class Ward(LightingModel):
    """Ward (1992), isotropic: a Gaussian-like highlight of RMS slope ``alpha``.

    ``form = thesis`` (default), the thesis listing 4.8 with ``k = 1/alpha^2``::

        S = exp(-tan^2(theta_h) / alpha^2)

    ``form = normalized``, the published model (BRDF
    ``exp(-tan^2(theta_h)/alpha^2) / (4 pi alpha^2 sqrt(cos_i cos_o))``) in the
    thesis's units (``S = pi * BRDF * n.l``)::

        S = exp(-tan^2(theta_h) / alpha^2) * sqrt(n.l / n.v) / (4 alpha^2)

    with ``theta_h`` the angle between ``n`` and ``h = normalize(l + v)``.
    ``tan^2(theta_h) = (1 - (n.h)^2) / (n.h)^2`` is evaluated so that it stays
    finite (``S -> 0`` as ``n.h -> 0``). ``S = 0`` where ``n.l <= 0`` (the
    thesis leaks the highlight onto the unlit side) and where ``l + v = 0``.
    In the normalised form ``n.v`` is clamped to at least ``1e-4``.

    References
    ----------
    G. J. Ward, "Measuring and modeling anisotropic reflection",
    SIGGRAPH 1992.
    """

    name = "ward"
    label = "Ward (isotropic)"
    order = 70
    terms = ("specular",)
    diffuse_model = Lambert
    formula = "thesis: S = exp(-tan^2(theta_h)/alpha^2); normalized: x sqrt(n.l/n.v)/(4 alpha^2)"
    params = (
        FloatParam("alpha", 0.2, 1e-4, 1.0, 0.005, description="RMS surface slope (the thesis's k = 1/alpha^2)"),
        ChoiceParam("form", "thesis", ("thesis", "normalized"),
                    description="thesis: listing 4.8; normalized: Ward 1992 with its 1/(4 pi alpha^2 sqrt(cos_i cos_o))"),
    )
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  float cl = dot(n, l);
  vec3 hv = l + v;
  if (cl <= 0.0 || dot(hv, hv) < 1e-12) return 0.0;
  float c = dot(n, normalize(hv));
  if (c <= 0.0) return 0.0;
  float c2 = c * c;
  float a2 = u_alpha * u_alpha;
  float s = exp(-max(1.0 - c2, 0.0) / (max(c2, 1e-12) * a2));
  if (u_form == FORM_NORMALIZED) {
    s *= sqrt(min(cl, 1.0) / max(dot(n, v), 1e-4)) / (4.0 * a2);
  }
  return s;
}
"""

    def specular(self, n, l, v, p):
        cl = dot(n, l)
        hv = l + v
        len2 = dot(hv, hv)
        ok = (cl > 0.0) & (len2 >= 1e-12)
        c = dot(n, hv / np.sqrt(np.where(ok, len2, 1.0))[..., None])
        ok &= c > 0.0
        c2 = c * c
        a2 = p["alpha"] ** 2
        s = np.exp(-np.maximum(1.0 - c2, 0.0) / (np.maximum(c2, 1e-12) * a2))
        if p["form"] == "normalized":
            s = s * np.sqrt(np.minimum(cl, 1.0).clip(0.0) / np.maximum(dot(n, v), WARD_EPS)) / (4.0 * a2)
        return np.where(ok, s, 0.0)
