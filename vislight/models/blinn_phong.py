"""The Blinn-Phong specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_pow
from .lambert import Lambert
from .phong import SHININESS


class BlinnPhong(LightingModel):
    """Blinn-Phong (1977): Phong's highlight through the half vector.

    ``S = max(n.h, 0)^shininess`` where ``n.l > 0``, else 0, with
    ``h = normalize(l + v)``. Where ``l + v`` is (nearly) zero the half vector
    is undefined and ``S = 0``.

    References
    ----------
    J. F. Blinn, "Models of light reflection for computer synthesized
    pictures", SIGGRAPH 1977.
    """

    name = "blinn-phong"
    label = "Blinn-Phong"
    order = 60
    terms = ("specular",)
    diffuse_model = Lambert
    formula = "S = max(n.h, 0)^shininess if n.l > 0 else 0"
    params = (SHININESS,)
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  vec3 hv = l + v;
  if (dot(n, l) <= 0.0 || dot(hv, hv) < 1e-12) return 0.0;
  vec3 h = normalize(hv);
  return vl_pow(max(dot(n, h), 0.0), u_shininess);
}
"""

    def specular(self, n, l, v, p):
        hv = l + v
        len2 = dot(hv, hv)
        ok = (dot(n, l) > 0.0) & (len2 >= 1e-12)
        h = hv / np.sqrt(np.where(ok, len2, 1.0))[..., None]
        s = vl_pow(np.maximum(dot(n, h), 0.0), p["shininess"])
        return np.where(ok, s, 0.0)
