"""Ward's anisotropic model: an elliptical Gaussian highlight in the tangent frame."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .ggx_anisotropic import tangent_frame
from .glsl import dot, vl_half
from .lambert import Lambert
from .schema import FloatParam
from .ward import WARD_EPS


class WardAnisotropic(LightingModel):
    """Ward (1992), anisotropic and normalised, Lambert for the diffuse term.

    The published BRDF ``exp(-((t.h / ax)^2 + (b.h / ay)^2) / (n.h)^2) / (4 pi ax ay
    sqrt(cos_i cos_o))`` in vislight's units (``S = pi * BRDF * n.l``)::

        S = H(n.l) H(n.v) exp(-((t.h / ax)^2 + (b.h / ay)^2) / (n.h)^2) sqrt(n.l / n.v)
            / (4 ax ay)

    with ``h = normalize(l + v)``, the tangent frame ``(t, b, n)`` (``vl_t``, ``vl_b``: the
    mesh's texture tangent, or the fallback along the object's y axis), ``alpha_x`` the RMS
    slope along ``t`` and ``alpha_y`` along ``b``, and ``H`` the horizon fade. At ``alpha_x
    = alpha_y = alpha`` it is ``ward`` with ``form = normalized`` (``(t.h)^2 + (b.h)^2 =
    |n x h|^2``; the tests compare them).

    Bounded formulation, as the isotropic ``ward``'s: ``H(n.v) / sqrt(n.v) <= 10``, so ``S
    <= 10 / (4 ax ay)``; ``S = 0`` where ``l + v = 0``; the exponent is evaluated from
    ``t.h`` and ``b.h`` (no cancellation at the peak) and ``S -> 0`` as ``n.h -> 0``. It
    equals the exact formula (:meth:`exact_specular`) wherever both cosines are ``>=
    0.01``. Reciprocal, and blind to the sign of ``b``.

    Energy: claimed as for ``ward``'s normalised form (directional albedo <= 1 at every
    checked setting). Ward's normalisation is approximate (Walter 2005): with the two
    slopes far apart and grazing view the albedo exceeds 1 slightly (1.004 at ``alpha_x =
    0.01``, ``alpha_y = 1``, ``n.v = 0.01``). The slopes start at 0.01: a narrower lobe
    is thinner than the azimuthal quadrature of the energy check resolves
    (:func:`vislight.analysis.physics.directional_albedo` gave 3.3 for ``alpha_x =
    0.001``, against 0.51 with eight times the azimuths).

    References
    ----------
    G. J. Ward, "Measuring and modeling anisotropic reflection", SIGGRAPH 1992 (eq. 5).
    B. Walter, "Notes on the Ward BRDF", Cornell PCG-05-06, 2005.
    """

    name = "ward-anisotropic"
    label = "Ward (anisotropic)"
    order = 72
    claims = {"reciprocal": {}, "energy-conserving": {}}
    terms = ("specular",)
    needs = ("view-vector", "half-vector", "tangent-frame")
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) exp(-((t.h/ax)^2 + (b.h/ay)^2)/(n.h)^2) sqrt(n.l/n.v)/(4 ax ay)"
        "  (H: horizon fade)"
    )
    params = (
        FloatParam("alpha_x", 0.1, 0.01, 1.0, 0.005, description="RMS slope along the tangent"),
        FloatParam("alpha_y", 0.3, 0.01, 1.0, 0.005, description="RMS slope along the bitangent"),
    )
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf f = vl_half(n, l, v);
  if (f.w <= 0.0) return 0.0;
  float c = dot(n, f.h);
  float x = dot(vl_t, f.h) / u_alpha_x, y = dot(vl_b, f.h) / u_alpha_y;
  float s = c > 0.0 ? exp(-(x * x + y * y) / max(c * c, 1e-12)) : 0.0;
  return f.w * s * sqrt(max(f.cl, 0.0) / max(f.cv, 1e-12)) / (4.0 * u_alpha_x * u_alpha_y);
}
"""

    def specular(self, n, l, v, p, t):
        """Ward's anisotropic ``S`` in NumPy, with the fades."""
        t, b = tangent_frame(n, t)
        cl, cv, w, h = vl_half(n, l, v)
        ax, ay = float(p["alpha_x"]), float(p["alpha_y"])
        c = dot(n, h)
        q = (dot(t, h) / ax) ** 2 + (dot(b, h) / ay) ** 2
        with np.errstate(under="ignore"):
            s = np.where(c > 0.0, np.exp(-q / np.maximum(c * c, 1e-12)), 0.0)
        return w * s * np.sqrt(np.maximum(cl, 0.0) / np.maximum(cv, WARD_EPS)) / (4.0 * ax * ay)

    def exact_specular(self, n, l, v, p, t):
        """The published form without the fades, 0 where ``n.l <= 0``."""
        t, b = tangent_frame(n, t)
        cl, cv = dot(n, l), dot(n, v)
        ax, ay = float(p["alpha_x"]), float(p["alpha_y"])
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            c = dot(n, h)
            q = (dot(t, h) / ax) ** 2 + (dot(b, h) / ay) ** 2
            s = np.exp(-q / (c * c)) * np.sqrt(cl / cv) / (4.0 * ax * ay)
        return np.where(cl > 0, s, 0.0)
