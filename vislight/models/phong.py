"""Phong's specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, horizon, reflect, vl_pow
from .lambert import Lambert
from .schema import FloatParam

SHININESS = FloatParam(
    "shininess", 32.0, 0.0, 10000.0, 1.0, log=False,
    description="specular exponent: larger is a smaller, sharper highlight",
)


class Phong(LightingModel):
    """Phong (1975): the classic specular highlight, Lambert for the diffuse term.

    ``S = H(n.l) * max(v.r, 0)^shininess`` with ``r = reflect(-l, n)`` and
    ``H`` the horizon fade (:func:`vislight.models.glsl.horizon`): 0 for
    ``n.l <= 0``, 1 for ``n.l >= 0.01``, a smoothstep between.

    The thesis listing 4.6 has no cut-off where ``n.l <= 0``, so the highlight
    leaks onto the unlit side. A hard cut-off (``S = 0`` where ``n.l <= 0``)
    would jump at the terminator by ``(-v.l)^shininess`` (up to 1 where the
    light is behind the object, opposite the viewer); ``H`` makes ``S`` go
    to 0 continuously instead. ``S`` equals the cut-off formula wherever
    ``n.l >= 0.01`` (within 0.57 degrees of the terminator it is smaller).
    ``0^0`` is 1, so ``shininess = 0`` gives ``S = H(n.l)``.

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
    formula = "S = H(n.l) max(v.r, 0)^shininess  (H: horizon fade, 0 at n.l <= 0, 1 from n.l = 0.01)"
    params = (SHININESS,)
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  vec3 r = reflect(-l, n);
  return vl_horizon(dot(n, l)) * vl_pow(max(dot(v, r), 0.0), u_shininess);
}
"""

    def specular(self, n, l, v, p):
        r = reflect(-l, n)
        return horizon(dot(n, l)) * vl_pow(np.maximum(dot(v, r), 0.0), p["shininess"])
