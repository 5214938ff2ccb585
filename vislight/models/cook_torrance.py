"""The Cook-Torrance microfacet specular model (GGX or Beckmann, Smith masking, Schlick Fresnel)."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_half
from .lambert import Lambert
from .sampling import Sampling, smp_beckmann, smp_beckmann_pdf, smp_ggx_vndf, smp_ggx_vndf_pdf
from .schema import ChoiceParam, FloatParam


def ggx_d(c: np.ndarray, alpha: float) -> np.ndarray:
    """GGX (Trowbridge-Reitz) normal distribution ``a^2 / (pi (c^2 (a^2 - 1) + 1)^2)``,
    0 for ``c <= 0``.

    Parameters
    ----------
    c : ndarray
        ``n.h``.
    alpha : float
        The roughness ``a`` (Mitsuba 3's ``alpha``).

    Returns
    -------
    ndarray
        ``D(h)``, 1/sr, the shape of ``c``.

    Examples
    --------
    >>> float(ggx_d(np.array(1.0), 1.0)) == 1 / np.pi  # alpha = 1: uniform, 1/pi
    True
    """
    a2 = alpha * alpha
    t = c * c * (a2 - 1.0) + 1.0
    return np.where(c > 0.0, a2 / (np.pi * t * t), 0.0)


def beckmann_d(c: np.ndarray, x2: np.ndarray, alpha: float) -> np.ndarray:
    """Beckmann distribution ``exp(-tan^2 / a^2) / (pi a^2 c^4)`` with ``tan^2 = x2 / c^2``,
    0 for ``c <= 0``.

    Parameters
    ----------
    c : ndarray
        ``n.h``.
    x2 : ndarray
        ``|n x h|^2`` (``sin^2 theta_h`` without the cancellation of ``1 - c^2``).
    alpha : float
        The roughness ``a``.

    Returns
    -------
    ndarray
        ``D(h)``, 1/sr.
    """
    a2 = alpha * alpha
    c2 = np.maximum(c * c, 1e-12)
    with np.errstate(under="ignore"):
        return np.where(c > 0.0, np.exp(-x2 / (c2 * a2)) / (np.pi * a2 * c2 * c2), 0.0)


def ggx_g1_over_cos(c: np.ndarray, alpha: float) -> np.ndarray:
    """Smith's GGX masking divided by the cosine:
    ``G1(c) / c = 2 / (c + sqrt(a^2 + (1 - a^2) c^2))``.

    Parameters
    ----------
    c : ndarray
        ``n.l`` or ``n.v`` (clamped at 0).
    alpha : float
        The roughness ``a``.

    Returns
    -------
    ndarray
        ``G1(c) / c``, finite at ``c = 0`` (``2 / a``).
    """
    c = np.maximum(c, 0.0)
    a2 = alpha * alpha
    return 2.0 / (c + np.sqrt(a2 + (1.0 - a2) * c * c))


def beckmann_g1_over_cos(c: np.ndarray, alpha: float) -> np.ndarray:
    """Smith's Beckmann masking (Walter et al.'s rational fit, as Mitsuba 3) divided by the cosine.

    With ``a = c / (alpha sqrt(1 - c^2))``:
    ``G1 = (3.535 a + 2.181 a^2) / (1 + 2.276 a + 2.577 a^2)`` for ``a < 1.6``, else 1.
    ``G1 / c`` is written so that ``c -> 0`` stays finite (``-> 3.535 / alpha``).

    Parameters
    ----------
    c : ndarray
        ``n.l`` or ``n.v`` (clamped to [0, 1]).
    alpha : float
        The roughness.

    Returns
    -------
    ndarray
        ``G1(c) / c``.
    """
    c = np.clip(c, 0.0, 1.0)
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(s > 0.0, c / (alpha * np.where(s > 0.0, s, 1.0)), np.inf)
        fit = (3.535 + 2.181 * a) / (
            alpha * np.where(s > 0, s, 1.0) * (1.0 + 2.276 * a + 2.577 * a * a)
        )
        one = 1.0 / np.maximum(c, 1e-12)
    return np.where(a < 1.6, fit, one)


class CookTorrance(LightingModel):
    """Cook-Torrance (1982) microfacet highlight, Lambert for the diffuse term.

    In vislight's units (``S = pi * BRDF * n.l``) the microfacet BRDF
    ``f = D(h) F(v.h) G1(l) G1(v) / (4 n.l n.v)`` gives::

        S = H(n.l) H(n.v) * pi * D(n.h) * F(v.h) * G1(n.l) * [G1(n.v) / n.v] / 4

    with ``h = normalize(l + v)`` and ``H`` the horizon fade
    (:func:`vislight.models.glsl.horizon`).

    * ``D``: ``distribution = ggx`` (Trowbridge-Reitz / Walter et al. 2007),
      ``alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)``; or ``beckmann``,
      ``exp(-tan^2(theta_h) / alpha^2) / (pi alpha^2 (n.h)^4)``.
      ``alpha`` is the roughness exactly as Mitsuba 3's ``alpha``.
    * ``G1``: Smith's separable masking for the same distribution: GGX
      ``2 c / (c + sqrt(alpha^2 + (1 - alpha^2) c^2))``; Beckmann the rational
      fit ``(3.535 a + 2.181 a^2) / (1 + 2.276 a + 2.577 a^2)`` (``a =
      1 / (alpha tan theta)``, 1 from ``a = 1.6``) used by Mitsuba 3.
    * ``F``: Schlick's ``f0 + (1 - f0) (1 - v.h)^5``; ``f0 = 0.04`` is a
      dielectric of index 1.5.

    Bounded formulation: ``G1(n.v) / n.v`` is evaluated in closed form (finite
    as ``n.v -> 0``: ``2 / alpha`` for GGX, ``3.535 / alpha`` for Beckmann),
    so ``S <= pi D_max / (2 alpha)``; the fades make ``S`` go to 0
    continuously on back faces and where ``l + v = 0`` (there one of ``n.l``,
    ``n.v`` is ``<= 0``). ``tan^2(theta_h) = |n x h|^2 / (n.h)^2`` (no
    cancellation near the peak). Reciprocal (symmetric in ``l`` and ``v``).

    Exact formula (:meth:`exact_specular`): the same product without the
    fades, ``pi D(n.h) F(v.h) G1(n.l) G1(n.v) / (4 n.v)`` with the textbook
    ``G1`` and ``tan^2(theta_h) = (1 - (n.h)^2) / (n.h)^2``, 0 where ``n.l <=
    0`` or ``n.v <= 0``; equal to ``S`` wherever ``n.l >= 0.01`` and ``n.v >=
    0.01`` (the default :meth:`exact_region`).

    References
    ----------
    R. L. Cook, K. E. Torrance, "A reflectance model for computer graphics",
    ACM TOG 1(1), 1982. B. Walter, S. R. Marschner, H. Li, K. E. Torrance,
    "Microfacet models for refraction through rough surfaces", EGSR 2007.
    C. Schlick, "An inexpensive BRDF model for physically-based rendering",
    CGF 13(3), 1994.
    """

    name = "cook-torrance"
    label = "Cook-Torrance"
    order = 80
    claims = {"reciprocal": {}}
    terms = ("specular",)
    needs = ("view-vector", "half-vector")
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) pi D(n.h) F(v.h) G1(n.l) G1(n.v) / (4 n.v); D GGX or Beckmann, "
        "G1 Smith, F Schlick f0 + (1 - f0)(1 - v.h)^5"
    )
    params = (
        ChoiceParam(
            "distribution",
            "ggx",
            ("ggx", "beckmann"),
            description="microfacet normal distribution: GGX (long tails) or Beckmann",
        ),
        FloatParam(
            "alpha",
            0.3,
            0.02,
            1.0,
            0.005,
            description="roughness alpha (Mitsuba's alpha; RMS slope for Beckmann)",
        ),
        FloatParam(
            "f0",
            0.04,
            0.0,
            1.0,
            0.01,
            description="Fresnel reflectance at normal incidence (Schlick); 0.04 is glass/plastic",
        ),
    )
    glsl = """\
float cook_torrance_g1_over_cos(float c, float a) {
  c = clamp(c, 0.0, 1.0);
  if (DISTRIBUTION_GGX == u_distribution) {
    return 2.0 / (c + sqrt(a * a + (1.0 - a * a) * c * c));
  }
  float s = sqrt(max(1.0 - c * c, 0.0));
  if (s <= 0.0) return 1.0 / max(c, 1e-12);
  float b = c / (a * s);
  if (b >= 1.6) return 1.0 / max(c, 1e-12);
  return (3.535 + 2.181 * b) / (a * s * (1.0 + 2.276 * b + 2.577 * b * b));
}
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf hf = vl_half(n, l, v);
  if (hf.w <= 0.0) return 0.0;
  float cl = hf.cl, cv = hf.cv, w = hf.w;
  vec3 h = hf.h;
  float c = dot(n, h);
  if (c <= 0.0) return 0.0;
  float a = u_alpha;
  float a2 = a * a;
  float d;
  if (DISTRIBUTION_GGX == u_distribution) {
    float t = c * c * (a2 - 1.0) + 1.0;
    d = a2 / (VL_PI * t * t);
  } else {
    vec3 x = cross(n, h);
    float c2 = max(c * c, 1e-12);
    d = exp(-dot(x, x) / (c2 * a2)) / (VL_PI * a2 * c2 * c2);
  }
  float vh = max(dot(v, h), 0.0);
  float f = u_f0 + (1.0 - u_f0) * vl_pow(1.0 - vh, 5.0);
  float g = cook_torrance_g1_over_cos(cl, a) * cl * cook_torrance_g1_over_cos(cv, a);
  return w * VL_PI * d * f * g * 0.25;
}
"""

    sampling = Sampling(
        "specular",
        """\
vec3 vl_sample(vec3 n, vec3 v, vec2 xi) {
  if (DISTRIBUTION_GGX == u_distribution) return vl_smp_ggx_vndf(n, v, u_alpha, xi);
  return vl_smp_beckmann(n, v, u_alpha, xi);
}
float vl_sample_pdf(vec3 n, vec3 v, vec3 l) {
  if (DISTRIBUTION_GGX == u_distribution) return vl_smp_ggx_vndf_pdf(n, v, u_alpha, l);
  return vl_smp_beckmann_pdf(n, v, u_alpha, l);
}
""",
    )

    def sample(self, n, v, xi, p):
        """GGX: its visible normals (Heitz 2018), reflected; Beckmann: ``D(h) cos(theta_h)``."""
        if p["distribution"] == "ggx":
            return smp_ggx_vndf(n, v, float(p["alpha"]), xi)
        return smp_beckmann(n, v, float(p["alpha"]), xi)

    def sample_pdf(self, n, v, l, p):
        """The density of :meth:`sample` (1/sr)."""
        if p["distribution"] == "ggx":
            return smp_ggx_vndf_pdf(n, v, float(p["alpha"]), l)
        return smp_beckmann_pdf(n, v, float(p["alpha"]), l)

    def specular(self, n, l, v, p):
        """Cook-Torrance's ``S`` in NumPy, the bounded formula of the class docstring."""
        cl, cv, w, h = vl_half(n, l, v)
        c = dot(n, h)
        a = float(p["alpha"])
        if p["distribution"] == "ggx":
            d = ggx_d(c, a)
            g1 = ggx_g1_over_cos
        else:
            x = np.cross(np.broadcast_to(n, h.shape), h)
            d = beckmann_d(c, dot(x, x), a)
            g1 = beckmann_g1_over_cos
        vh = np.clip(dot(v, h), 0.0, 1.0)
        f = p["f0"] + (1.0 - p["f0"]) * (1.0 - vh) ** 5
        g = g1(cl, a) * np.maximum(cl, 0.0) * g1(cv, a)
        return np.where((cl > 0) & (cv > 0), w * np.pi * d * f * g * 0.25, 0.0)

    def exact_specular(self, n, l, v, p):
        """The microfacet ``S`` without the fades (``G1(n.v) / n.v`` divided out as written),
        0 where ``n.l``, ``n.v`` or ``n.h`` is ``<= 0``."""
        cl, cv = dot(n, l), dot(n, v)
        a = float(p["alpha"])
        a2 = a * a
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            c = dot(n, h)
            if p["distribution"] == "ggx":
                d = a2 / (np.pi * (c * c * (a2 - 1.0) + 1.0) ** 2)

                def g1(x):
                    return 2.0 * x / (x + np.sqrt(a2 + (1.0 - a2) * x * x))
            else:
                d = np.exp(-(1.0 - c * c) / (c * c) / a2) / (np.pi * a2 * c**4)

                def g1(x):
                    b = x / (a * np.sqrt(1.0 - x * x))
                    fit = (3.535 * b + 2.181 * b * b) / (1.0 + 2.276 * b + 2.577 * b * b)
                    return np.where(b < 1.6, fit, 1.0)

            f = p["f0"] + (1.0 - p["f0"]) * (1.0 - dot(v, h)) ** 5
            s = np.pi * d * f * g1(cl) * g1(cv) / (4.0 * cv)
        return np.where((cl > 0) & (cv > 0) & (c > 0), s, 0.0)
