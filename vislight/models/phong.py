"""Phong's specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import HORIZON, dot, reflect, vl_horizon, vl_lobe
from .lambert import Lambert
from .sampling import Sampling, smp_power, smp_power_pdf
from .schema import FloatParam

SHININESS = FloatParam(
    "shininess",
    32.0,
    0.0,
    10000.0,
    1.0,
    log=True,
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
    ``max(v.r, 0)^shininess`` is the lobe power ``vl_lobe``
    (:func:`vislight.models.glsl.lobe`): for ``shininess < 1`` the power has
    an infinite slope at ``v.r = 0`` (``shininess = 0.001`` is a step there)
    and ``0^0 = 1`` makes ``shininess = 0`` light the whole back of the lobe
    while ``shininess = 1e-39`` does not; below ``v.r = 0.01`` it is replaced
    by the straight line to ``(0.01, 0.01^shininess)``. ``shininess >= 1``
    is unchanged; ``shininess = 0`` gives ``min(v.r / 0.01, 1)``.

    Exact formula (:meth:`exact_specular`): ``max(v.r, 0)^shininess`` where
    ``n.l > 0``, 0 elsewhere (the hard cut-off, ``0^0 = 1``); equal to ``S``
    where ``n.l >= 0.01``, ``n.v >= 0.01`` and, for ``shininess < 1``,
    ``v.r >= 0.01`` (:meth:`exact_region`).

    References
    ----------
    B. T. Phong, "Illumination for computer generated pictures", CACM 18(6),
    1975.
    """

    name = "phong"
    label = "Phong"
    order = 50
    terms = ("specular",)
    needs = ("view-vector",)
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) max(v.r, 0)^shininess  (H: horizon fade, 0 at n.l <= 0, 1 from n.l = 0.01; "
        "power linear below 0.01 if shininess < 1)"
    )
    params = (SHININESS,)
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  float cl = dot(n, l);
  if (cl <= 0.0) return 0.0;  // vl_horizon(cl) = 0: the same value, sooner
  vec3 r = reflect(-l, n);
  return vl_horizon(cl) * vl_lobe(dot(v, r), u_shininess);
}
"""

    sampling = Sampling(
        "specular",
        """\
vec3 vl_sample(vec3 n, vec3 v, vec2 xi) { return vl_smp_power(reflect(-v, n), u_shininess, xi); }
float vl_sample_pdf(vec3 n, vec3 v, vec3 l) {
  return vl_smp_power_pdf(reflect(-v, n), u_shininess, l);
}
""",
    )

    def sample(self, n, v, xi, p):
        """Directions ``(s + 1) / (2 pi) cos^s`` about the mirror direction of ``v``."""
        return smp_power(reflect(-np.asarray(v, float), np.asarray(n, float)), p["shininess"], xi)

    def sample_pdf(self, n, v, l, p):
        """The density of :meth:`sample` (1/sr)."""
        r = reflect(-np.asarray(v, float), np.asarray(n, float))
        return smp_power_pdf(r, p["shininess"], l)

    def specular(self, n, l, v, p):
        """Phong's ``S`` in NumPy, the formula of the class docstring."""
        r = reflect(-l, n)
        return vl_horizon(dot(n, l)) * vl_lobe(dot(v, r), p["shininess"])

    def exact_specular(self, n, l, v, p):
        """The classic ``S``, ``max(v.r, 0)^shininess`` where ``n.l > 0`` (0 elsewhere)."""
        with np.errstate(all="ignore"):
            s = np.maximum(dot(v, reflect(-l, n)), 0.0) ** p["shininess"]
        return np.where(dot(n, l) > 0, s, 0.0)

    def exact_region(self, n, l, v, p):
        """Where ``S`` is the classic formula: the default region and, for
        ``shininess < 1``, ``v.r >= HORIZON``."""
        lobe_ok = (dot(v, reflect(-l, n)) >= HORIZON) | (p["shininess"] >= 1)
        return super().exact_region(n, l, v, p) & lobe_ok
