"""Phong's specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, reflect, vl_pow
from .lambert import Lambert
from .schema import FloatParam

SHININESS = FloatParam(
    "shininess", 32.0, 0.0, 10000.0, 1.0, log=False,
    description="specular exponent: larger is a smaller, sharper highlight",
)


class Phong(LightingModel):
    """Phong (1975): the classic specular highlight, Lambert for the diffuse term.

    ``S = max(v.r, 0)^shininess`` where ``n.l > 0``, else 0, with
    ``r = reflect(-l, n)``.

    The thesis listing 4.6 has no cut-off where ``n.l <= 0``, so the highlight
    leaks onto the unlit side; here there is none. ``0^0`` is 1.

    References
    ----------
    B. T. Phong, "Illumination for computer generated pictures", CACM 18(6),
    1975.
    """

    name = "phong"
    label = "Phong"
    order = 50
    terms = ("specular",)
    diffuse_model = Lambert
    formula = "S = max(v.r, 0)^shininess if n.l > 0 else 0"
    params = (SHININESS,)
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  if (dot(n, l) <= 0.0) return 0.0;
  vec3 r = reflect(-l, n);
  return vl_pow(max(dot(v, r), 0.0), u_shininess);
}
"""

    def specular(self, n, l, v, p):
        r = reflect(-l, n)
        s = vl_pow(np.maximum(dot(v, r), 0.0), p["shininess"])
        return np.where(dot(n, l) > 0.0, s, 0.0)
