"""Schlick's rational BRDF (1994): a second example third-party vislight model.

Install it (``pip install ./examples/vislight-schlick``) and ``vislight models``
lists ``schlick``; nothing in vislight changes. ``pytest examples/vislight-schlick``
runs its tests with vislight's fixtures.
"""

import numpy as np

from vislight.models import FloatParam, LightingModel
from vislight.models.glsl import dot, vl_half, vl_pow
from vislight.models.lambert import Lambert


class Schlick(LightingModel):
    """Schlick's inexpensive rational BRDF: a rational slope distribution, shadowing and Fresnel.

    With ``t = n.h``, ``u = h.v``, ``c_l = n.l``, ``c_v = n.v``, the roughness ``r`` (0: a
    mirror, 1: a flat lobe) and the reflectance at normal incidence ``f0`` (Schlick's ``C``),
    Schlick's rational approximations are

    - ``Z(t) = r / (1 + r t^2 - t^2)^2``, the distribution of the facets' normals
      (``integral Z(t) t dw = pi``; ``Z / pi`` is GGX with ``alpha^2 = r``),
    - ``G(c) = c / (r - r c + c)``, the shadowing of one direction (Smith's, approximated),
    - ``F(u) = f0 + (1 - f0) (1 - u)^5``, the Fresnel factor,

    and the specular BRDF is ``F(u) Z(t) G(c_l) G(c_v) / (4 pi c_l c_v)``. In vislight's
    units (``pi * BRDF * cos(theta_l)``) the specular term is therefore::

        S = H(c_l) H(c_v) F(u) Z(t) G(c_l) / (4 (r + (1 - r) c_v))

    since ``G(c_v) / c_v = 1 / (r + (1 - r) c_v)``: finite for every ``r > 0``, also at a
    grazing view. ``H`` is vislight's horizon fade (``vl_horizon``, through ``vl_half``'s
    weight ``w``): the textbook formula stays non-zero as ``c_v`` goes to 0 and would jump to
    0 at the view horizon; with ``H`` it goes there continuously. The two agree wherever
    both cosines are at least 0.01 (the default ``exact_region``); ``exact_specular`` is the
    textbook formula. The diffuse term is Lambert's (``diffuse_model``); the paper's
    anisotropy factor and its multiple-scattering term are left out.

    Reciprocal (the BRDF is symmetric in ``l`` and ``v``; ``u = h.v = h.l``). Not claimed
    energy-conserving: ``G`` exceeds Smith's exact shadowing at grazing angles for small
    ``r``, and a specular term added to a full Lambert term is not bounded by 1 anyway.

    Reference: C. Schlick, "An Inexpensive BRDF Model for Physically-based Rendering",
    Computer Graphics Forum 13(3), 233-246 (Eurographics 1994).
    """

    name = "schlick"
    label = "Schlick (rational, 1994)"
    terms = ("specular",)
    diffuse_model = Lambert
    formula = (
        "S = F(h.v) Z(n.h) G(n.l) / (4 (r + (1 - r) n.v)); "
        "Z(t) = r / (1 + r t^2 - t^2)^2, G(c) = c / (r - r c + c)"
    )
    needs = ("half-vector",)
    claims = {"reciprocal": {}}
    params = (
        FloatParam(
            "roughness", 0.2, 0.01, 1.0, 0.01, description="Schlick's r: 0 a mirror, 1 a flat lobe"
        ),
        FloatParam("f0", 0.3, 0.0, 1.0, 0.01, description="reflectance at normal incidence"),
    )
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf f = vl_half(n, l, v);
  if (f.w == 0.0) return 0.0;  // either cosine <= 0
  float r = u_roughness;
  float t = max(dot(n, f.h), 0.0);
  float q = 1.0 + (r - 1.0) * t * t;
  float z = r / (q * q);
  float g_l = f.cl / (r - r * f.cl + f.cl);
  float fresnel = u_f0 + (1.0 - u_f0) * vl_pow(1.0 - max(dot(f.h, v), 0.0), 5.0);
  return f.w * fresnel * z * g_l / (4.0 * (r + (1.0 - r) * f.cv));
}
"""

    def specular(self, n, l, v, p):
        f = vl_half(n, l, v)
        r = p["roughness"]
        cl, cv = np.maximum(f.cl, 0.0), np.maximum(f.cv, 0.0)  # w = 0 where they were < 0
        t = np.maximum(dot(n, f.h), 0.0)
        z = r / (1.0 + (r - 1.0) * t * t) ** 2
        g_l = cl / (r - r * cl + cl)
        # vl_pow as in the GLSL: h.v may exceed 1 by rounding, and (1 - h.v)^5 is then 0
        fresnel = p["f0"] + (1.0 - p["f0"]) * vl_pow(1.0 - np.maximum(dot(f.h, v), 0.0), 5.0)
        return f.w * fresnel * z * g_l / (4.0 * (r + (1.0 - r) * cv))

    def exact_specular(self, n, l, v, p):
        """The textbook ``F Z G(c_l) G(c_v) / (4 c_v)``: no horizon fade, 0 below either
        horizon, ``NaN`` where ``l + v = 0``."""
        r = p["roughness"]
        cl, cv = dot(n, l), dot(n, v)
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            t = dot(n, h)
            z = r / (1.0 + (r - 1.0) * t * t) ** 2

            def g(c):
                return c / (r - r * c + c)

            fresnel = p["f0"] + (1.0 - p["f0"]) * (1.0 - dot(h, v)) ** 5
            s = fresnel * z * g(cl) * g(cv) / (4.0 * cv)
        return np.where((cl > 0) & (cv > 0), s, 0.0)
