"""The Oren-Nayar rough diffuse model."""

from __future__ import annotations

import math

import numpy as np

from .base import LightingModel
from .glsl import dot
from .schema import FloatParam


class OrenNayar(LightingModel):
    """Oren-Nayar (1994), qualitative model: rough matte surfaces (clay, plaster, the Moon).

    ``D = max(n.l, 0) * (A + B * max(0, cos(phi_v - phi_l)) * sin(alpha) * tan(beta))``

    with ``A = 1 - 0.5 s^2 / (s^2 + 0.33)``, ``B = 0.45 s^2 / (s^2 + 0.09)``,
    ``s = sigma`` (roughness, the standard deviation of facet slope angles in
    radians, 0 to pi/2), ``alpha = max(theta_l, theta_v)``,
    ``beta = min(theta_l, theta_v)``. ``sigma = 0`` is Lambert.

    Evaluated without ``acos``, ``tan`` or normalising tangent vectors: with
    ``cl = n.l``, ``cv = n.v`` (both clamped to [0, 1]),
    ``cos(phi_v - phi_l) sin(alpha) sin(beta) = v.l - cl cv`` and
    ``cos(beta) = max(cl, cv)``, so the bracket is
    ``A + B * max(0, v.l - cl cv) / max(cl, cv)`` -- the same value, defined
    also where the azimuth is not (``v = n`` or ``l = n``).

    Bounded formulation. ``tan(beta)`` is infinite when both directions graze
    (``beta -> 90`` degrees), and there the exact formula has no limit: with
    the viewer at grazing (``n.v = 0``) it tends to ``B cos(phi_v - phi_l)``
    as ``n.l -> 0+`` but is 0 at ``n.l = 0``, a jump at the terminator along
    the silhouette. vislight divides by ``max(cos(beta), 0.01)`` instead of
    ``cos(beta)``, i.e. ``tan(beta)`` becomes ``sin(beta) / max(cos(beta),
    0.01)`` (at most 100, reached at ``beta = 89.4`` degrees), so
    ``D <= n.l (A + 100 B)`` goes to 0 continuously at the terminator. It
    equals the exact formula (:meth:`exact_diffuse`: the bracket with
    ``cos(beta)`` itself) wherever ``max(n.l, n.v) >= 0.01``
    (:meth:`exact_region`); :func:`vislight.analysis.hardcases.bounded_error`
    measures the difference in the corner where both are below 0.01. The
    bracket stays symmetric in ``l`` and ``v``: the model is reciprocal.

    Thesis eqs. 2.10-2.12 print ``s^2 - 0.33``, ``0.99`` and ``alpha = min``;
    all three are typos, the listing (and the paper) are right. The listing's
    roughness ``10.0`` lies outside [0, pi/2]; the default here is the
    nearest valid value, ``pi/2``, which gives almost the same A and B.

    References
    ----------
    M. Oren, S. K. Nayar, "Generalization of Lambert's reflectance model",
    SIGGRAPH 1994.
    """

    #: Lower bound of ``cos(beta) = max(n.l, n.v)`` in the division.
    DELTA = 0.01

    name = "oren-nayar"
    label = "Oren-Nayar"
    order = 30
    claims = {"reciprocal": {}, "energy-conserving": {}}
    terms = ("diffuse",)
    needs = ("view-vector",)
    formula = (
        "D = max(n.l,0) * (A + B max(0, cos(phi_v-phi_l)) sin(alpha) tan(beta)), tan(beta) <= 100"
    )
    params = (
        FloatParam(
            "sigma",
            math.pi / 2,
            0.0,
            math.pi / 2,
            0.01,
            unit="rad",
            description="roughness: standard deviation of the facet slope angle",
        ),
    )
    glsl = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  float s2 = u_sigma * u_sigma;
  float A = 1.0 - 0.5 * s2 / (s2 + 0.33);
  float B = 0.45 * s2 / (s2 + 0.09);
  float cl = clamp(dot(n, l), 0.0, 1.0);
  float cv = clamp(dot(n, v), 0.0, 1.0);
  float g = max(0.0, dot(v, l) - cl * cv) / max(max(cl, cv), 0.01);
  return cl * (A + B * g);
}
"""

    def diffuse(self, n, l, v, p):
        """Oren-Nayar's ``D`` in NumPy, ``cos(beta)`` bounded below by :attr:`DELTA`."""
        s2 = p["sigma"] ** 2
        a = 1.0 - 0.5 * s2 / (s2 + 0.33)
        b = 0.45 * s2 / (s2 + 0.09)
        cl = np.clip(dot(n, l), 0.0, 1.0)
        cv = np.clip(dot(n, v), 0.0, 1.0)
        g = np.maximum(0.0, dot(v, l) - cl * cv) / np.maximum(np.maximum(cl, cv), self.DELTA)
        return cl * (a + b * g)

    def exact_diffuse(self, n, l, v, p):
        """The qualitative model with ``cos(beta)`` itself (unbounded where both graze)."""
        s2 = p["sigma"] ** 2
        a = 1.0 - 0.5 * s2 / (s2 + 0.33)
        b = 0.45 * s2 / (s2 + 0.09)
        cl, cv = dot(n, l), dot(n, v)
        with np.errstate(all="ignore"):
            g = np.maximum(0.0, dot(v, l) - cl * cv) / np.maximum(cl, cv)
        return np.maximum(cl, 0.0) * (a + b * g)

    def exact_region(self, n, l, v, p):
        """Where ``D`` is the exact formula: ``max(n.l, n.v) >= DELTA``."""
        return np.maximum(dot(n, l), dot(n, v)) >= self.DELTA
