"""Disney's principled BRDF (Burley 2012, as revised in 2015)."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .ggx_anisotropic import (
    GGX_ANISO_GLSL,
    ggx_aniso_d,
    ggx_aniso_g1_over_cos,
    tangent_frame,
)
from .glsl import dot, vl_half
from .schema import ColorParam, FloatParam

#: The smallest ``alpha_x``, ``alpha_y`` of the specular lobe (Burley's ``max(.001, ...)``).
DISNEY_MIN_ALPHA = 1e-3


def _mix(a, b, t):
    return a + (b - a) * t


def _schlick(c):
    """Schlick's weight ``(1 - c)^5`` of a cosine clamped to [0, 1]."""
    return (1.0 - np.clip(c, 0.0, 1.0)) ** 5


def disney_alphas(roughness: float, anisotropic: float) -> tuple[float, float]:
    """The specular lobe's ``(alpha_x, alpha_y)``: ``roughness^2`` stretched by the aspect
    ``sqrt(1 - 0.9 anisotropic)``, each at least :data:`DISNEY_MIN_ALPHA`.

    Parameters
    ----------
    roughness, anisotropic : float
        The Disney parameters, in [0, 1].

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> disney_alphas(0.5, 0.0)
    (0.25, 0.25)
    """
    aspect = float(np.sqrt(1.0 - 0.9 * anisotropic))
    r2 = roughness * roughness
    return max(DISNEY_MIN_ALPHA, r2 / aspect), max(DISNEY_MIN_ALPHA, r2 * aspect)


class Disney(LightingModel):
    """Disney's principled BRDF (Burley 2012; the 2015 notes' specular masking), its own
    diffuse and specular terms, in colour.

    With ``C`` the base colour (linear RGB), its luminance ``Y = 0.3 R + 0.6 G + 0.1 B``, the
    tint ``C_tint = C / Y`` (white for ``Y = 0``), ``F_w = (1 - w)^5`` the Schlick weight of a
    cosine, ``c_d = l.h`` and the horizon fades ``H``, in vislight's units (``pi * BRDF *
    n.l``)::

        D = H(n.l) H(n.v) (1 - metallic) n.l [ C mix(F_d, F_ss, subsurface)
                                               + pi sheen mix(1, C_tint, sheen_tint) F(c_d) ]
        F_d  = (1 + (F_D90 - 1) F(n.l)) (1 + (F_D90 - 1) F(n.v)),  F_D90 = 0.5 + 2 r c_d^2
        F_ss = 1.25 (F'(1 / (n.l + n.v) - 0.5) + 0.5),  F' as F_d with F_SS90 = r c_d^2

        S = H(n.l) H(n.v) pi/4 [ D_s F_s G1s(l) n.l G1s(v)/n.v
                                 + clearcoat/4 D_c F_c G1c(l) n.l G1c(v)/n.v ]
        D_s: anisotropic GGX (GTR2) of alpha_x = r^2 / a, alpha_y = r^2 a, a = sqrt(1 - 0.9
             anisotropic), each >= 0.001; G1s Smith GGX of the same alphas;
        F_s = mix(C_s0, 1, F(c_d)),  C_s0 = mix(0.08 specular mix(1, C_tint, specular_tint),
                                                C, metallic)
        D_c = GTR1 (a^2 - 1) / (pi ln(a^2) (1 + (a^2 - 1)(n.h)^2)), a = mix(0.1, 0.001,
              clearcoat_gloss); G1c Smith GGX of alpha 0.25; F_c = mix(0.04, 1, F(c_d))

    (``r`` is ``roughness``). This is the BRDF Explorer's ``disney.brdf`` term for term, with:

    * the 2015 notes' specular masking: ``G1s`` of the lobe's own ``alpha_x``, ``alpha_y``
      (2012 remapped the roughness to ``(0.5 + r / 2)^2`` for ``G``; 2015 dropped that);
    * the 2015 split of the diffuse into Lambert and retro-reflection, ``(1 - F_L / 2) (1
      - F_V / 2) + R_R (F_L + F_V + F_L F_V (R_R - 1))`` with ``R_R = 2 r c_d^2``, which is
      the 2012 ``F_d`` expanded (the same polynomial), so ``F_d`` is written once;
    * ``subsurface`` the 2012 Hanrahan-Krueger-like approximation (the 2015 notes replace it
      by a path-traced volume, which a BRDF cannot be);
    * no ``mon2lin``: ``base_color`` is linear RGB, as every colour in vislight.

    How it maps to vislight's ``kd * D + ks * S``. Every colour of the model derives from
    the base colour: the diffuse's (``C (1 - metallic)``), the specular's reflectance at
    normal incidence (tinted and, for metals, ``C``), the sheen's tint. A scalar shape
    times the material's ``kd`` and ``ks`` cannot hold that, so the base colour is the
    model's own parameter ``base_color`` and both terms are colour terms
    (:attr:`~vislight.models.base.LightingModel.rgb_terms`); the material's ``kd`` and
    ``ks`` do not apply (:attr:`uses_material`, as for the measured model). Its ``ka``
    (the ambient term) does, and so do the textures: the diffuse texture multiplies the
    diffuse term as a base-colour texture of a dielectric would, the specular map the
    specular term. Mitsuba's ``principled`` plugin, whose ``base_color`` vislight's
    references fill with the scene's ``kd`` (:mod:`vislight.reference.presets`), is
    this model with ``base_color = kd``.

    Bounded formulation: the fades and ``0`` where ``n.l <= 0`` or ``n.v <= 0`` (Burley
    returns 0 there); ``G1(v) / n.v`` in closed form (finite at ``n.v = 0``, as
    Cook-Torrance's); ``1 / (n.l + n.v)`` of the subsurface term becomes ``n.l / max(n.l +
    n.v, 1e-6) <= 1`` after the ``n.l`` factor. So every term is finite; ``S <= pi (D_max
    / min(alpha)) + ...``. Reciprocal (every factor is symmetric in ``l`` and ``v``). The
    exact formula (:meth:`exact_diffuse`, :meth:`exact_specular`) is the same without the
    fades, equal wherever both cosines are ``>= 0.01``.

    Energy: not conserving, as Burley says. The retro-reflection (``F_D90`` up to 2.5 at
    grazing for ``roughness = 1``) gives a directional albedo above 1 for rough bases at
    grazing angles, and the sheen and the clearcoat are added on top of the base layers
    without taking their energy away. So the model claims reciprocity only; the albedo at
    the defaults stays below 1 (the tests check the grazing excess at ``roughness = 1``).

    References
    ----------
    B. Burley, "Physically-based shading at Disney", SIGGRAPH 2012 course: Practical
    physically based shading in film and game production; and the BRDF Explorer's
    ``brdfs/disney.brdf`` (github.com/wdas/brdf). B. Burley, "Extending the Disney BRDF to a
    BSDF with integrated subsurface scattering", SIGGRAPH 2015 course notes.
    """

    name = "disney"
    label = "Disney principled"
    order = 90
    claims = {"reciprocal": {}}
    terms = ("diffuse", "specular")
    rgb_terms = ("diffuse", "specular")
    needs = ("view-vector", "half-vector", "tangent-frame")
    uses_material = ("ka", "diffuse-texture", "specular-map")
    formula = (
        "D = (1 - metallic) n.l [C mix(Fd, Fss, subsurface) + pi sheen Csheen F(l.h)]; "
        "S = pi/4 [GTR2 F G + clearcoat/4 GTR1 Fc Gc] (G1(v)/n.v), colour from base_color"
    )
    params = (
        ColorParam(
            "base_color", (0.82, 0.67, 0.16), description="base colour (linear RGB)", max=1.0
        ),
        FloatParam("metallic", 0.0, 0.0, 1.0, 0.01, description="0 dielectric, 1 metal"),
        FloatParam(
            "subsurface", 0.0, 0.0, 1.0, 0.01, description="blend to the subsurface diffuse"
        ),
        FloatParam("specular", 0.5, 0.0, 1.0, 0.01, description="dielectric F0 = 0.08 specular"),
        FloatParam(
            "specular_tint", 0.0, 0.0, 1.0, 0.01, description="tints F0 towards the base colour"
        ),
        FloatParam("roughness", 0.5, 0.0, 1.0, 0.01, description="alpha = roughness^2"),
        FloatParam(
            "anisotropic", 0.0, 0.0, 1.0, 0.01, description="aspect sqrt(1 - 0.9 anisotropic)"
        ),
        FloatParam("sheen", 0.0, 0.0, 1.0, 0.01, description="grazing sheen (cloth)"),
        FloatParam(
            "sheen_tint", 0.5, 0.0, 1.0, 0.01, description="tints the sheen to the base colour"
        ),
        FloatParam("clearcoat", 0.0, 0.0, 1.0, 0.01, description="second specular lobe"),
        FloatParam(
            "clearcoat_gloss", 1.0, 0.0, 1.0, 0.01, description="clearcoat alpha 0.1 to 0.001"
        ),
    )
    glsl = (
        GGX_ANISO_GLSL
        + """\
float disney_schlick(float c) { return vl_pow(1.0 - clamp(c, 0.0, 1.0), 5.0); }
vec3 disney_tint() {
  float y = dot(u_base_color, vec3(0.3, 0.6, 0.1));
  return y > 0.0 ? u_base_color / y : vec3(1.0);
}
vec3 vl_diffuse_rgb(vec3 n, vec3 l, vec3 v) {
  VlHalf hf = vl_half(n, l, v);
  if (hf.w <= 0.0) return vec3(0.0);
  float cl = hf.cl, cv = hf.cv;
  float cd = max(dot(l, hf.h), 0.0);
  float fl = disney_schlick(cl), fv = disney_schlick(cv), fh = disney_schlick(cd);
  float r = u_roughness;
  float fd90 = 0.5 + 2.0 * cd * cd * r;
  float fd = (1.0 + (fd90 - 1.0) * fl) * (1.0 + (fd90 - 1.0) * fv);
  float fss90 = cd * cd * r;
  float fss = (1.0 + (fss90 - 1.0) * fl) * (1.0 + (fss90 - 1.0) * fv);
  // ss * n.l with 1 / (n.l + n.v) * n.l <= 1
  float ss = 1.25 * (fss * (cl / max(cl + cv, 1e-6) - 0.5 * cl) + 0.5 * cl);
  vec3 sheen = VL_PI * u_sheen * mix(vec3(1.0), disney_tint(), u_sheen_tint) * fh * cl;
  vec3 base = u_base_color * mix(fd * cl, ss, u_subsurface);
  return hf.w * (1.0 - u_metallic) * (base + sheen);
}
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  vec3 c = vl_diffuse_rgb(n, l, v);
  return (c.r + c.g + c.b) / 3.0;
}
vec3 vl_specular_rgb(vec3 n, vec3 l, vec3 v) {
  VlHalf hf = vl_half(n, l, v);
  if (hf.w <= 0.0) return vec3(0.0);
  vec3 h = hf.h;
  float cl = hf.cl, cv = hf.cv, c = dot(n, h);
  float fh = disney_schlick(max(dot(l, h), 0.0));
  float aspect = sqrt(1.0 - 0.9 * u_anisotropic);
  float r2 = u_roughness * u_roughness;
  float ax = max(0.001, r2 / aspect), ay = max(0.001, r2 * aspect);
  float ds = ggx_anisotropic_d(c, dot(vl_t, h), dot(vl_b, h), ax, ay);
  float gs = ggx_anisotropic_g1_over_cos(cl, dot(vl_t, l), dot(vl_b, l), ax, ay) * cl
    * ggx_anisotropic_g1_over_cos(cv, dot(vl_t, v), dot(vl_b, v), ax, ay);
  vec3 cs0 = mix(0.08 * u_specular * mix(vec3(1.0), disney_tint(), u_specular_tint),
                 u_base_color, u_metallic);
  vec3 fs = mix(cs0, vec3(1.0), fh);
  float a = mix(0.1, 0.001, u_clearcoat_gloss);
  float a2 = a * a;
  float dr = c > 0.0 ? (a2 - 1.0) / (VL_PI * log(a2) * (1.0 + (a2 - 1.0) * c * c)) : 0.0;
  float gr = ggx_anisotropic_g1_over_cos(cl, 0.0, sqrt(max(1.0 - cl * cl, 0.0)), 0.25, 0.25)
    * cl * ggx_anisotropic_g1_over_cos(cv, 0.0, sqrt(max(1.0 - cv * cv, 0.0)), 0.25, 0.25);
  float fr = mix(0.04, 1.0, fh);
  return hf.w * VL_PI * 0.25 * (ds * gs * fs + vec3(0.25 * u_clearcoat * dr * gr * fr));
}
float vl_specular(vec3 n, vec3 l, vec3 v) {
  vec3 c = vl_specular_rgb(n, l, v);
  return (c.r + c.g + c.b) / 3.0;
}
"""
    )

    # ------------------------------------------------------------------
    @staticmethod
    def _tint(p) -> np.ndarray:
        c = np.asarray(p["base_color"], dtype=np.float64)
        y = float(c @ (0.3, 0.6, 0.1))
        return c / y if y > 0.0 else np.ones(3)

    def _diffuse(self, cl, cv, cd, p, fade=True):
        """``D`` per channel from the cosines (``fade``: the bounded form)."""
        fl, fv, fh = _schlick(cl), _schlick(cv), _schlick(cd)
        r = float(p["roughness"])
        fd90 = 0.5 + 2.0 * cd * cd * r
        fd = (1.0 + (fd90 - 1.0) * fl) * (1.0 + (fd90 - 1.0) * fv)
        fss90 = cd * cd * r
        fss = (1.0 + (fss90 - 1.0) * fl) * (1.0 + (fss90 - 1.0) * fv)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = cl / np.maximum(cl + cv, 1e-6) if fade else cl / (cl + cv)
        ss = 1.25 * (fss * (inv - 0.5 * cl) + 0.5 * cl)
        c = np.asarray(p["base_color"], dtype=np.float64)
        sheen_c = _mix(np.ones(3), self._tint(p), p["sheen_tint"])
        base = c * _mix(fd * cl, ss, p["subsurface"])[..., None]
        sheen = np.pi * p["sheen"] * sheen_c * (fh * cl)[..., None]
        return (1.0 - p["metallic"]) * (base + sheen)

    def _specular(self, n, l, v, h, t, p, exact=False):
        """``S`` per channel at the half vector ``h`` (``exact``: Smith's textbook ``G1``)."""
        t, b = tangent_frame(n, t)
        cl, cv, c = dot(n, l), dot(n, v), dot(n, h)
        fh = _schlick(dot(l, h))
        ax, ay = disney_alphas(float(p["roughness"]), float(p["anisotropic"]))
        ds = ggx_aniso_d(c, dot(t, h), dot(b, h), ax, ay)
        if exact:
            gs = (
                ggx_aniso_g1_over_cos(cl, dot(t, l), dot(b, l), ax, ay)
                * cl
                * ggx_aniso_g1_over_cos(cv, dot(t, v), dot(b, v), ax, ay)
            )
        else:
            gs = (
                ggx_aniso_g1_over_cos(cl, dot(t, l), dot(b, l), ax, ay)
                * np.maximum(cl, 0.0)
                * ggx_aniso_g1_over_cos(cv, dot(t, v), dot(b, v), ax, ay)
            )
        base = np.asarray(p["base_color"], dtype=np.float64)
        cs0 = _mix(0.08 * p["specular"] * _mix(np.ones(3), self._tint(p), p["specular_tint"]),
                   base, p["metallic"])  # fmt: skip
        fs = _mix(cs0, np.ones(3), fh[..., None])
        a = _mix(0.1, 0.001, float(p["clearcoat_gloss"]))
        a2 = a * a
        dr = np.where(c > 0.0, (a2 - 1.0) / (np.pi * np.log(a2) * (1.0 + (a2 - 1.0) * c * c)), 0.0)

        def g1c(x):
            return ggx_aniso_g1_over_cos(x, 0.0, np.sqrt(np.maximum(1.0 - x * x, 0.0)), 0.25, 0.25)

        gr = g1c(cl) * np.maximum(cl, 0.0) * g1c(cv)
        fr = _mix(0.04, 1.0, fh)
        coat = 0.25 * p["clearcoat"] * dr * gr * fr
        return np.pi * 0.25 * ((ds * gs)[..., None] * fs + coat[..., None])

    def diffuse_rgb(self, n, l, v, p, t):
        """Disney's ``D`` per channel ``(..., 3)``, the bounded formula of the class docstring."""
        cl, cv, w, h = vl_half(n, l, v)
        cd = np.maximum(dot(l, h), 0.0)
        d = self._diffuse(cl, cv, cd, p)
        return np.where(((cl > 0) & (cv > 0))[..., None], w[..., None] * d, 0.0)

    def diffuse(self, n, l, v, p, t):
        """The mean of :meth:`diffuse_rgb` over the channels."""
        return self.diffuse_rgb(n, l, v, p, t).mean(axis=-1)

    def specular_rgb(self, n, l, v, p, t):
        """Disney's ``S`` per channel ``(..., 3)``, the bounded formula of the class docstring."""
        cl, cv, w, h = vl_half(n, l, v)
        s = self._specular(n, l, v, h, t, p)
        return np.where(((cl > 0) & (cv > 0))[..., None], w[..., None] * s, 0.0)

    def specular(self, n, l, v, p, t):
        """The mean of :meth:`specular_rgb` over the channels."""
        return self.specular_rgb(n, l, v, p, t).mean(axis=-1)

    def exact_diffuse(self, n, l, v, p, t):
        """``D`` (channel mean) without the fades and with ``1 / (n.l + n.v)`` as written."""
        cl, cv = dot(n, l), dot(n, v)
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            d = self._diffuse(cl, cv, np.clip(dot(l, h), 0.0, 1.0), p, fade=False).mean(-1)
        return np.where((cl > 0) & (cv > 0), d, 0.0)

    def exact_specular(self, n, l, v, p, t):
        """``S`` (channel mean) without the fades, ``G1(v) / n.v`` divided out as written."""
        cl, cv = dot(n, l), dot(n, v)
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            s = self._specular(n, l, v, h, t, p, exact=True).mean(-1)
        return np.where((cl > 0) & (cv > 0) & (dot(n, h) > 0), s, 0.0)
