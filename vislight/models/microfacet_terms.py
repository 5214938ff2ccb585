"""The built-in terms of the ``microfacet`` model: D, G and F term plugins.

Each class is one term (:mod:`vislight.models.terms`): its GLSL function, its NumPy twin and
its formula with references. They register through the entry-point group ``vislight.terms``
in ``pyproject.toml``, exactly as a third-party term does.

* ``D``: :class:`GGX`, :class:`Beckmann`, :class:`BlinnPhongD`;
* ``G`` (each returns ``G / (4 n.v)``): :class:`SmithGGX`, :class:`SmithGGXCorrelated`,
  :class:`SmithBeckmann`, :class:`VGroove` (Cook-Torrance), :class:`Kelemen`,
  :class:`Implicit`;
* ``F``: :class:`Schlick`, :class:`Dielectric` (exact, unpolarised), :class:`NoFresnel`.

Examples
--------
>>> import numpy as np
>>> float(GGX().d(np.array(1.0), np.array(0.0), 1.0, {})) == 1 / np.pi
True
>>> float(Implicit().g(0.5, 0.8, 1.0, 1.0, 0.3, {}))  # G / (4 n.v) = n.l / 4
0.125
"""

from __future__ import annotations

import numpy as np

from .cook_torrance import beckmann_d, beckmann_g1_over_cos, ggx_d, ggx_g1_over_cos
from .schema import FloatParam
from .terms import DistributionTerm, FresnelTerm, MaskingTerm

__all__ = [
    "GGX",
    "Beckmann",
    "BlinnPhongD",
    "SmithGGX",
    "SmithGGXCorrelated",
    "SmithBeckmann",
    "VGroove",
    "Kelemen",
    "Implicit",
    "Schlick",
    "Dielectric",
    "NoFresnel",
    "BUILTIN_TERMS",
]

#: Smallest ``v.h`` divided by (reached only where ``l = -v``, where the fades are 0).
VH_EPS = 1e-12


# ----------------------------------------------------------------------
# D: distributions of normals
class GGX(DistributionTerm):
    """GGX / Trowbridge-Reitz: ``D = a^2 / (pi (c^2 (a^2 - 1) + 1)^2)``, ``c = n.h``.

    Long tails; ``a = 1`` is the uniform ``1 / pi``. The same function as Cook-Torrance's
    ``distribution = ggx`` (:func:`vislight.models.cook_torrance.ggx_d`).

    References
    ----------
    T. S. Trowbridge, K. P. Reitz, "Average irregularity representation of a rough surface
    for ray reflection", JOSA 65(5), 1975. B. Walter et al., EGSR 2007, eq. 33.
    """

    name = "ggx"
    label = "GGX (Trowbridge-Reitz)"
    order = 10
    formula = "D = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2)"
    glsl = """\
float mf_d_ggx(float c, float s2, float a) {
  if (c <= 0.0) return 0.0;
  float a2 = a * a;
  float t = c * c * (a2 - 1.0) + 1.0;
  return a2 / (VL_PI * t * t);
}
"""

    def d(self, c, s2, a, p):
        """GGX's ``D``."""
        return ggx_d(np.asarray(c, dtype=np.float64), a)


class Beckmann(DistributionTerm):
    """Beckmann: ``D = exp(-tan^2(theta_h) / a^2) / (pi a^2 (n.h)^4)``.

    ``tan^2 = |n x h|^2 / (n.h)^2`` (no cancellation near the peak); ``a`` is the RMS slope.

    References
    ----------
    P. Beckmann, A. Spizzichino, "The scattering of electromagnetic waves from rough
    surfaces", Pergamon 1963. B. Walter et al., EGSR 2007, eq. 25.
    """

    name = "beckmann"
    label = "Beckmann"
    order = 20
    formula = "D = exp(-tan^2(theta_h) / a^2) / (pi a^2 (n.h)^4)"
    glsl = """\
float mf_d_beckmann(float c, float s2, float a) {
  if (c <= 0.0) return 0.0;
  float a2 = a * a;
  float c2 = max(c * c, 1e-12);
  return exp(-s2 / (c2 * a2)) / (VL_PI * a2 * c2 * c2);
}
"""

    def d(self, c, s2, a, p):
        """Beckmann's ``D``."""
        return beckmann_d(np.asarray(c, dtype=np.float64), np.asarray(s2, dtype=np.float64), a)


class BlinnPhongD(DistributionTerm):
    """Normalised Blinn-Phong: ``D = (e + 2) / (2 pi) (n.h)^e`` with ``e = 2 / a^2 - 2``.

    Walter et al.'s mapping of the exponent to the Beckmann roughness (``a = 1`` is ``e = 0``,
    the uniform ``1 / pi``); ``(e + 2) / (2 pi)`` normalises it (``integral D n.h dh = 1``).

    References
    ----------
    J. F. Blinn, "Models of light reflection for computer synthesized pictures", SIGGRAPH
    1977. B. Walter et al., EGSR 2007, eq. 30 and section 5.2.
    """

    name = "blinn-phong"
    label = "Blinn-Phong (normalised)"
    order = 30
    formula = "D = (e + 2) / (2 pi) (n.h)^e, e = 2 / a^2 - 2"
    glsl = """\
float mf_d_blinn_phong(float c, float s2, float a) {
  if (c <= 0.0) return 0.0;
  float e = 2.0 / (a * a) - 2.0;
  return (e + 2.0) / (2.0 * VL_PI) * vl_pow(c, e);
}
"""

    def d(self, c, s2, a, p):
        """The normalised Blinn-Phong ``D``."""
        c = np.asarray(c, dtype=np.float64)
        e = 2.0 / (a * a) - 2.0
        with np.errstate(under="ignore"):
            lobe = np.where(c > 0.0, np.maximum(c, 0.0) ** e, 0.0)
        return (e + 2.0) / (2.0 * np.pi) * lobe


# ----------------------------------------------------------------------
# G: masking-shadowing, each returned divided by 4 n.v
class SmithGGX(MaskingTerm):
    """Smith's separable masking for GGX: ``G = G1(n.l) G1(n.v)``,
    ``G1(c) = 2 c / (c + sqrt(a^2 + (1 - a^2) c^2))``.

    Returned as ``G / (4 n.v) = G1(n.l) [G1(n.v) / n.v] / 4`` with ``G1(c) / c`` in closed form
    (``2 / a`` at ``c = 0``): the function Cook-Torrance uses for ``distribution = ggx``
    (:func:`vislight.models.cook_torrance.ggx_g1_over_cos`).

    References
    ----------
    B. Smith, "Geometrical shadowing of a random rough surface", IEEE TAP 15(5), 1967.
    B. Walter et al., EGSR 2007, eq. 34.
    """

    name = "smith-ggx"
    label = "Smith GGX (separable)"
    order = 10
    energy_conserving = True
    for_distribution = "ggx"
    formula = "G = G1(n.l) G1(n.v), G1(c) = 2c / (c + sqrt(a^2 + (1 - a^2) c^2))"
    glsl = """\
float mf_g_smith_ggx_g1c(float c, float a) {
  return 2.0 / (c + sqrt(a * a + (1.0 - a * a) * c * c));
}
float mf_g_smith_ggx(float cl, float cv, float c, float vh, float a) {
  return mf_g_smith_ggx_g1c(cl, a) * cl * mf_g_smith_ggx_g1c(cv, a) * 0.25;
}
"""

    def g(self, cl, cv, c, vh, a, p):
        """``G / (4 n.v)`` of Smith's separable GGX masking."""
        cl = np.maximum(cl, 0.0)
        return ggx_g1_over_cos(cl, a) * cl * ggx_g1_over_cos(cv, a) * 0.25


class SmithGGXCorrelated(MaskingTerm):
    """Smith's height-correlated masking for GGX: ``G = 1 / (1 + L(n.l) + L(n.v))``,
    ``L(c) = (sqrt(a^2 + (1 - a^2) c^2) / c - 1) / 2``.

    That is ``G = 2 n.l n.v / (n.v A(n.l) + n.l A(n.v))`` with ``A(c) = sqrt(a^2 + (1 - a^2)
    c^2)``, returned as ``G / (4 n.v) = n.l / (2 (n.v A(n.l) + n.l A(n.v)))``: at most ``1 /
    (2 a)``, 0 where ``n.l = 0`` (the denominator is bounded away from 0 elsewhere).

    References
    ----------
    E. Heitz, "Understanding the masking-shadowing function in microfacet-based BRDFs",
    JCGT 3(2), 2014, eq. 99.
    """

    name = "smith-ggx-correlated"
    label = "Smith GGX (height-correlated)"
    order = 20
    energy_conserving = True
    for_distribution = "ggx"
    formula = "G = 1 / (1 + L(n.l) + L(n.v)), L(c) = (sqrt(a^2 + (1 - a^2) c^2) / c - 1) / 2"
    glsl = """\
float mf_g_smith_ggx_correlated(float cl, float cv, float c, float vh, float a) {
  float a2 = a * a;
  float al = sqrt(a2 + (1.0 - a2) * cl * cl);
  float av = sqrt(a2 + (1.0 - a2) * cv * cv);
  return cl / (2.0 * max(cv * al + cl * av, 1e-30));
}
"""

    def g(self, cl, cv, c, vh, a, p):
        """``G / (4 n.v)`` of the height-correlated Smith GGX masking."""
        cl, cv = np.maximum(cl, 0.0), np.maximum(cv, 0.0)
        a2 = a * a
        al = np.sqrt(a2 + (1.0 - a2) * cl * cl)
        av = np.sqrt(a2 + (1.0 - a2) * cv * cv)
        return cl / (2.0 * np.maximum(cv * al + cl * av, 1e-30))


class SmithBeckmann(MaskingTerm):
    """Smith's separable masking for Beckmann, Walter et al.'s rational fit:
    ``G1 = (3.535 b + 2.181 b^2) / (1 + 2.276 b + 2.577 b^2)`` for ``b = c / (a sqrt(1 -
    c^2)) < 1.6``, else 1.

    Returned as ``G1(n.l) [G1(n.v) / n.v] / 4`` (``G1(c) / c -> 3.535 / a`` at ``c = 0``),
    Cook-Torrance's function for ``distribution = beckmann``
    (:func:`vislight.models.cook_torrance.beckmann_g1_over_cos`). The fit is within 0.35 % of
    Smith's exact Beckmann ``G1`` (Walter et al.).

    References
    ----------
    B. Walter et al., EGSR 2007, eqs. 26 and 27. B. Smith, IEEE TAP 15(5), 1967.
    """

    name = "smith-beckmann"
    label = "Smith Beckmann (Walter's fit)"
    order = 30
    for_distribution = "beckmann"
    formula = "G = G1(n.l) G1(n.v), G1 = (3.535 b + 2.181 b^2) / (1 + 2.276 b + 2.577 b^2)"
    glsl = """\
float mf_g_smith_beckmann_g1c(float c, float a) {
  c = clamp(c, 0.0, 1.0);
  float s = sqrt(max(1.0 - c * c, 0.0));
  if (s <= 0.0) return 1.0 / max(c, 1e-12);
  float b = c / (a * s);
  if (b >= 1.6) return 1.0 / max(c, 1e-12);
  return (3.535 + 2.181 * b) / (a * s * (1.0 + 2.276 * b + 2.577 * b * b));
}
float mf_g_smith_beckmann(float cl, float cv, float c, float vh, float a) {
  return mf_g_smith_beckmann_g1c(cl, a) * cl * mf_g_smith_beckmann_g1c(cv, a) * 0.25;
}
"""

    def g(self, cl, cv, c, vh, a, p):
        """``G / (4 n.v)`` of Smith's Beckmann masking (Walter's fit)."""
        cl = np.maximum(cl, 0.0)
        return beckmann_g1_over_cos(cl, a) * cl * beckmann_g1_over_cos(cv, a) * 0.25


class VGroove(MaskingTerm):
    """Cook and Torrance's V-groove masking: ``G = min(1, 2 n.h n.v / v.h, 2 n.h n.l / v.h)``.

    Independent of the roughness. With ``r = min(n.l, n.v) / n.v`` (1 where ``n.l >= n.v``),
    ``G / (4 n.v) = min(v.h / n.v, 2 n.h r) / (4 v.h)``: at most ``n.h / (2 v.h)``, finite as
    ``n.v -> 0``.

    References
    ----------
    K. E. Torrance, E. M. Sparrow, "Theory for off-specular reflection from roughened
    surfaces", JOSA 57(9), 1967. R. L. Cook, K. E. Torrance, "A reflectance model for
    computer graphics", ACM TOG 1(1), 1982.
    """

    name = "cook-torrance"
    label = "Cook-Torrance V-groove"
    order = 40
    formula = "G = min(1, 2 n.h n.v / v.h, 2 n.h n.l / v.h)"
    glsl = """\
float mf_g_cook_torrance(float cl, float cv, float c, float vh, float a) {
  float r = cl >= cv ? 1.0 : cl / cv;
  float m = 2.0 * c * r;
  if (cv > 0.0) m = min(m, vh / cv);
  return m / (4.0 * max(vh, 1e-12));
}
"""

    def g(self, cl, cv, c, vh, a, p):
        """``G / (4 n.v)`` of the V-groove masking."""
        cl, cv = np.maximum(cl, 0.0), np.maximum(cv, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(cl >= cv, 1.0, cl / np.where(cv > 0.0, cv, 1.0))
            m = 2.0 * np.asarray(c) * r
            m = np.where(cv > 0.0, np.minimum(m, vh / np.where(cv > 0.0, cv, 1.0)), m)
        return m / (4.0 * np.maximum(vh, VH_EPS))


class Kelemen(MaskingTerm):
    """Kelemen and Szirmay-Kalos's approximation: ``G = 2 n.l n.v / (1 + l.v) = n.l n.v /
    (v.h)^2`` (``1 + l.v = 2 (v.h)^2``).

    Returned as ``G / (4 n.v) = n.l / (4 (v.h)^2)``; cheap (no square root), it keeps the
    Cook-Torrance denominator from blowing up at grazing angles.

    References
    ----------
    C. Kelemen, L. Szirmay-Kalos, "A microfacet based coupled specular-matte BRDF model with
    importance sampling", Eurographics 2001 short presentations.
    """

    name = "kelemen"
    label = "Kelemen"
    order = 50
    formula = "G = n.l n.v / (v.h)^2"
    glsl = """\
float mf_g_kelemen(float cl, float cv, float c, float vh, float a) {
  float vh2 = max(vh * vh, 1e-24);
  return cl / (4.0 * vh2);
}
"""

    def g(self, cl, cv, c, vh, a, p):
        """``G / (4 n.v)`` of Kelemen's approximation."""
        vh = np.asarray(vh, dtype=np.float64)
        return np.maximum(cl, 0.0) / (4.0 * np.maximum(vh * vh, VH_EPS * VH_EPS))


class Implicit(MaskingTerm):
    """The implicit masking ``G = n.l n.v``: it cancels the microfacet denominator.

    Returned as ``G / (4 n.v) = n.l / 4``.

    References
    ----------
    N. Hoffman, "Background: physics and math of shading", SIGGRAPH 2013 course notes
    (Physically based shading in theory and practice); Disney's BRDF Explorer (wdas/brdf),
    its implicit G.
    """

    name = "implicit"
    label = "implicit (n.l n.v)"
    order = 60
    formula = "G = n.l n.v"
    glsl = """\
float mf_g_implicit(float cl, float cv, float c, float vh, float a) {
  return 0.25 * cl;
}
"""

    def g(self, cl, cv, c, vh, a, p):
        """``G / (4 n.v)`` of the implicit masking."""
        shape = np.broadcast_shapes(np.shape(cl), np.shape(cv), np.shape(c), np.shape(vh))
        return np.broadcast_to(0.25 * np.maximum(cl, 0.0), shape).astype(np.float64)


# ----------------------------------------------------------------------
# F: Fresnel
class Schlick(FresnelTerm):
    """Schlick's approximation ``F = f0 + (1 - f0) (1 - v.h)^5``.

    ``f0 = 0.04`` is a dielectric of index 1.5 (Cook-Torrance's ``f0``, the same declaration).

    References
    ----------
    C. Schlick, "An inexpensive BRDF model for physically-based rendering", CGF 13(3), 1994.
    """

    name = "schlick"
    label = "Schlick"
    order = 10
    formula = "F = f0 + (1 - f0) (1 - v.h)^5"
    params = (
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
float mf_f_schlick(float vh) {
  return u_f0 + (1.0 - u_f0) * vl_pow(1.0 - vh, 5.0);
}
"""

    def f(self, vh, p):
        """Schlick's ``F``."""
        vh = np.clip(vh, 0.0, 1.0)
        return p["f0"] + (1.0 - p["f0"]) * (1.0 - vh) ** 5


class Dielectric(FresnelTerm):
    """The exact Fresnel reflectance of a dielectric (unpolarised light, from outside):
    ``F = (g - c)^2 / (2 (g + c)^2) (1 + ((c (g + c) - 1) / (c (g - c) + 1))^2)``,
    ``c = v.h``, ``g = sqrt(eta^2 - 1 + c^2)``.

    ``eta >= 1`` (``ior``): no total internal reflection; ``F(1) = ((eta - 1) / (eta +
    1))^2`` (0.04 at 1.5), ``F(0) = 1``; ``eta = 1`` is no interface, ``F = 0``.

    References
    ----------
    B. Walter et al., EGSR 2007, eq. 22. R. L. Cook, K. E. Torrance, ACM TOG 1(1), 1982.
    """

    name = "dielectric"
    label = "dielectric (exact)"
    order = 20
    formula = "F = (g-c)^2/(2(g+c)^2) (1 + ((c(g+c)-1)/(c(g-c)+1))^2), g = sqrt(eta^2-1+c^2)"
    params = (
        FloatParam(
            "ior",
            1.5,
            1.0,
            4.0,
            0.01,
            description="index of refraction eta of the dielectric (exact Fresnel); 1.5 is glass",
        ),
    )
    glsl = """\
float mf_f_dielectric(float vh) {
  float c = clamp(vh, 0.0, 1.0);
  float g = sqrt(max(u_ior * u_ior - 1.0 + c * c, 0.0));
  float q = (g - c) / max(g + c, 1e-12);
  float r = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
  return 0.5 * q * q * (1.0 + r * r);
}
"""

    def f(self, vh, p):
        """The exact dielectric ``F``."""
        c = np.clip(vh, 0.0, 1.0)
        eta = float(p["ior"])
        g = np.sqrt(np.maximum(eta * eta - 1.0 + c * c, 0.0))
        q = (g - c) / np.maximum(g + c, 1e-12)
        r = (c * (g + c) - 1.0) / (c * (g - c) + 1.0)
        return 0.5 * q * q * (1.0 + r * r)


class NoFresnel(FresnelTerm):
    """No Fresnel factor: ``F = 1`` (the specular colour ``ks`` alone).

    References
    ----------
    B. Burley, "Physically-based shading at Disney", SIGGRAPH 2012 course notes (the BRDF
    Explorer's terms one at a time).
    """

    name = "none"
    label = "none (F = 1)"
    order = 30
    formula = "F = 1"
    glsl = """\
float mf_f_none(float vh) {
  return 1.0;
}
"""

    def f(self, vh, p):
        """``F = 1``."""
        return np.ones(np.shape(vh))


#: Every built-in term, as the entry points list them.
BUILTIN_TERMS = (
    GGX,
    Beckmann,
    BlinnPhongD,
    SmithGGX,
    SmithGGXCorrelated,
    SmithBeckmann,
    VGroove,
    Kelemen,
    Implicit,
    Schlick,
    Dielectric,
    NoFresnel,
)
