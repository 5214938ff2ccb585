"""Ward's isotropic specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_half
from .lambert import Lambert
from .sampling import Sampling, smp_beckmann, smp_beckmann_pdf
from .schema import ChoiceParam, FloatParam

#: Lower bound of ``n.v`` under the normalised form's square root (only
#: reached where the horizon fade is already below 1e-19: no effect on values).
WARD_EPS = 1e-12


class Ward(LightingModel):
    """Ward (1992), isotropic: a Gaussian-like highlight of RMS slope ``alpha``.

    ``form = thesis`` (default), the thesis listing 4.8 with ``k = 1/alpha^2``::

        S = H(n.l) H(n.v) exp(-tan^2(theta_h) / alpha^2)

    ``form = normalized``, the published model (BRDF
    ``exp(-tan^2(theta_h)/alpha^2) / (4 pi alpha^2 sqrt(cos_i cos_o))``) in the
    thesis's units (``S = pi * BRDF * n.l``)::

        S = H(n.l) H(n.v) exp(-tan^2(theta_h) / alpha^2) sqrt(n.l / n.v) / (4 alpha^2)

    with ``theta_h`` the angle between ``n`` and ``h = normalize(l + v)`` and
    ``H`` the horizon fade (:func:`vislight.models.glsl.horizon`): 0 for a
    cosine ``<= 0``, 1 from ``0.01`` on, a smoothstep between.

    Bounded formulation. The published form is infinite at grazing view
    (``1/sqrt(n.v)``, "Ward at grazing"), the thesis form jumps at the
    terminator (it has no ``n.l`` factor) and both are undefined where
    ``l + v = 0``. The fades make ``S`` continuous and bounded: ``H(n.v) /
    sqrt(n.v) <= 1 / sqrt(0.01) = 10``, so ``S <= 10 / (4 alpha^2)``; where
    ``l + v = 0`` one of ``n.l``, ``n.v`` is ``<= 0`` and ``S = 0``, which
    is also its limit. ``S`` equals the exact formula (:meth:`exact_specular`:
    either form without the fades, 0 where ``n.l <= 0``) wherever ``n.l >=
    0.01`` and ``n.v >= 0.01`` (the default :meth:`exact_region`);
    :func:`vislight.analysis.hardcases.bounded_error` measures the difference
    elsewhere. The normalised form stays reciprocal (symmetric in
    ``l`` and ``v`` as a BRDF).

    ``tan^2(theta_h)`` is evaluated as ``|n x h|^2 / (n.h)^2`` (no
    cancellation in ``1 - (n.h)^2`` near the peak, which float32 cannot
    resolve for ``alpha`` near 1e-4), and ``S -> 0`` as ``n.h -> 0``.

    References
    ----------
    G. J. Ward, "Measuring and modeling anisotropic reflection",
    SIGGRAPH 1992.
    """

    name = "ward"
    label = "Ward (isotropic)"
    order = 70
    claims = {"reciprocal": {"form": "normalized"}, "energy-conserving": {"form": "normalized"}}
    terms = ("specular",)
    needs = ("view-vector", "half-vector")
    diffuse_model = Lambert
    formula = (
        "thesis: S = H(n.l) H(n.v) exp(-tan^2(theta_h)/alpha^2); "
        "normalized: x sqrt(n.l/n.v)/(4 alpha^2)  (H: horizon fade)"
    )
    params = (
        FloatParam(
            "alpha",
            0.2,
            1e-4,
            1.0,
            0.005,
            description="RMS surface slope (the thesis's k = 1/alpha^2)",
        ),
        ChoiceParam(
            "form",
            "thesis",
            ("thesis", "normalized"),
            description="thesis: listing 4.8; normalized: Ward 1992 with its "
            "1/(4 pi alpha^2 sqrt(cos_i cos_o))",
        ),
    )
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf f = vl_half(n, l, v);
  if (f.w <= 0.0) return 0.0;
  float c = dot(n, f.h);
  vec3 x = cross(n, f.h);
  float a2 = u_alpha * u_alpha;
  float s = c > 0.0 ? exp(-dot(x, x) / (max(c * c, 1e-12) * a2)) : 0.0;
  float w = f.w;
  if (u_form == FORM_NORMALIZED) {
    w *= sqrt(max(f.cl, 0.0) / max(f.cv, 1e-12)) / (4.0 * a2);
  }
  return w * s;
}
"""

    sampling = Sampling(
        "specular",
        """\
vec3 vl_sample(vec3 n, vec3 v, vec2 xi) { return vl_smp_beckmann(n, v, u_alpha, xi); }
float vl_sample_pdf(vec3 n, vec3 v, vec3 l) { return vl_smp_beckmann_pdf(n, v, u_alpha, l); }
""",
    )

    def sample(self, n, v, xi, p):
        """Ward's half vectors (Walter 2005), ``exp(-tan^2 / alpha^2) / (pi alpha^2 cos^3)``,
        reflected."""
        return smp_beckmann(n, v, float(p["alpha"]), xi)

    def sample_pdf(self, n, v, l, p):
        """The density of :meth:`sample` (1/sr)."""
        return smp_beckmann_pdf(n, v, float(p["alpha"]), l)

    def specular(self, n, l, v, p):
        """Ward's ``S`` in NumPy (``form = thesis`` or ``normalized``), with the fades."""
        cl, cv, w, h = vl_half(n, l, v)
        c = dot(n, h)
        x = np.cross(np.broadcast_to(n, h.shape), h)
        a2 = p["alpha"] ** 2
        with np.errstate(under="ignore"):
            s = np.where(c > 0.0, np.exp(-dot(x, x) / (np.maximum(c * c, 1e-12) * a2)), 0.0)
        if p["form"] == "normalized":
            w = w * np.sqrt(np.maximum(cl, 0.0) / np.maximum(cv, WARD_EPS)) / (4.0 * a2)
        return w * s

    def exact_specular(self, n, l, v, p):
        """Either form without the fades, 0 where ``n.l <= 0``."""
        cl, cv = dot(n, l), dot(n, v)
        a2 = p["alpha"] ** 2
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            c = dot(n, h)
            s = np.exp(-(1.0 - c * c) / (c * c) / a2)
            if p["form"] == "normalized":
                s = s * np.sqrt(cl / cv) / (4.0 * a2)
        return np.where(cl > 0, s, 0.0)
