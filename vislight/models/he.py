"""He, Torrance, Sillion and Greenberg's physical model (1991), its directional-diffuse term."""

from __future__ import annotations

import math

import numpy as np

from .base import LightingModel
from .glsl import HORIZON, dot, vl_half
from .lambert import Lambert
from .schema import FloatParam

#: Terms of the series ``D`` summed at most (the GLSL loop's bound): ``he_terms(g)`` for the
#: largest ``g`` the schema allows, ``(4 pi sigma_max)^2``.
HE_MAX_TERMS = 96
#: Newton-Halley steps of the Lambert W function in the effective roughness.
HE_W_STEPS = 6
SQRT_PI = math.sqrt(math.pi)
#: ``4 sqrt(pi / 2)``: the constant of the equation of ``z0``.
HE_Z0 = 4.0 * math.sqrt(math.pi / 2.0)


def he_terms(g):
    """How many terms of the series ``D`` are summed: ``ceil(g + 6 sqrt(g) + 6)``.

    The terms are at most ``P(m; g) / m`` (``P`` the Poisson weights ``g^m e^-g / m!``, times an
    ``exp`` factor <= 1); past ``g + 6 sqrt(g) + 6`` the weights sum to less than ``2^-24``
    (float32's precision) of the series' value at the lobe's peak for every ``g <=
    (4 pi sigma_max)^2 = 39.5`` (the tests check it against the series summed to 400 terms).

    Parameters
    ----------
    g : float or ndarray
        ``(2 pi sigma (cos_i + cos_r))^2``.

    Returns
    -------
    ndarray
        The number of terms, float (an integer value).

    Examples
    --------
    >>> int(he_terms(0.0)), int(he_terms(4.0))
    (6, 22)
    """
    g = np.asarray(g, dtype=np.float64)
    return np.ceil(g + 6.0 * np.sqrt(g) + 6.0)


def he_erfc(x):
    """``erfc(x)`` for ``x >= 0``, Numerical Recipes' Chebyshev fit (fractional error below
    ``1.2e-7`` everywhere): the same expression as the GLSL (which has no ``erfc``).

    Parameters
    ----------
    x : ndarray
        ``>= 0``.

    Returns
    -------
    ndarray
        ``erfc(x)``.

    Examples
    --------
    >>> abs(float(he_erfc(np.array(1.0))) - math.erfc(1.0)) < 1.2e-7 * math.erfc(1.0)
    True
    """
    z = np.asarray(x, dtype=np.float64)
    t = 1.0 / (1.0 + 0.5 * z)
    poly = -1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 + t * (
        -0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (
        -0.82215223 + t * 0.17087277))))))))  # fmt: skip
    with np.errstate(under="ignore"):
        return t * np.exp(-z * z + poly)


def he_shadow(c, ratio):
    """He et al.'s shadowing ``S(theta) = (1 - erfc(a) / 2) / (Lambda(a) + 1)`` with ``a = tau
    cot(theta) / (2 sigma0)`` and ``Lambda = (exp(-a^2) / (a sqrt(pi)) - erfc(a)) / 2``, written
    as ``a sqrt(pi) (2 - erfc a) / (2 a sqrt(pi) + exp(-a^2) - a sqrt(pi) erfc a)`` (finite at
    ``a = 0``, where it is 0).

    Parameters
    ----------
    c : ndarray
        ``cos(theta)`` in ``(0, 1]``.
    ratio : float
        ``tau / (2 sigma0)``.

    Returns
    -------
    ndarray
        ``S`` in ``[0, 1]``.
    """
    c = np.clip(c, 0.0, 1.0)
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    a = np.minimum(ratio * c / np.maximum(s, 1e-12), 1e4)
    e = he_erfc(a)
    sa = SQRT_PI * a
    with np.errstate(under="ignore"):
        return sa * (2.0 - e) / (2.0 * sa + np.exp(-a * a) - sa * e)


def lambert_w(x):
    """The principal branch of Lambert's ``W`` for ``x >= 0``: ``w e^w = x``, by
    :data:`HE_W_STEPS` Halley steps from ``log(1 + x)`` (to double precision for ``x <=
    2000``, what the effective roughness needs).

    Examples
    --------
    >>> w = float(lambert_w(np.array(1.0)))
    >>> round(w, 9), abs(w * math.exp(w) - 1.0) < 1e-12
    (0.56714329, True)
    """
    x = np.asarray(x, dtype=np.float64)
    w = np.log1p(x)
    for _ in range(HE_W_STEPS):
        ew = np.exp(w)
        f = w * ew - x
        w = w - f / (ew * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0))
    return w


def he_sigma(cl, cv, sigma0, ratio):
    """He et al.'s effective roughness ``sigma = sigma0 / sqrt(1 + (z0 / sigma0)^2)``.

    ``z0`` solves ``sqrt(pi / 2) z0 = sigma0 / 4 (K_i + K_r) exp(-z0^2 / (2 sigma0^2))`` with
    ``K = tan(theta) erfc(tau cot(theta) / (2 sigma0))``; with ``u = z0 / sigma0`` that is ``u
    e^(u^2 / 2) = k``, ``k = (K_i + K_r) / (4 sqrt(pi / 2))``, so ``u^2 = W(k^2)``
    (:func:`lambert_w`). The cosines are taken ``>= 0.01`` here (bounded formulation: ``tan
    <= 100``; below 0.01 the horizon fade is already below 1).
    """
    k = 0.0
    for c in (cl, cv):
        c = np.clip(c, HORIZON, 1.0)
        s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
        k = k + s / c * he_erfc(ratio * c / np.maximum(s, 1e-12))
    k = k / HE_Z0
    return sigma0 / np.sqrt(1.0 + lambert_w(k * k))


def he_series(g, q):
    """``sum_{m=1}^{M} g^m e^-g / (m! m) exp(-q / m)``, ``M = he_terms(g)`` (per sample).

    Parameters
    ----------
    g : ndarray
        ``(2 pi sigma v_z)^2``.
    q : ndarray
        ``pi^2 tau^2 v_xy^2`` (``v_xy`` in units of the wave number).

    Returns
    -------
    ndarray
        The series' value.
    """
    g, q = np.broadcast_arrays(np.asarray(g, np.float64), np.asarray(q, np.float64))
    shape = g.shape
    terms = np.minimum(he_terms(g), HE_MAX_TERMS).ravel()
    # The samples in the order of their number of terms: term m is summed over a tail of them
    # (those of terms >= m), the same operations per sample as the GLSL's loop.
    order = np.argsort(terms, kind="stable")
    terms, g, q = terms[order], g.ravel()[order], q.ravel()[order]
    first = np.searchsorted(terms, np.arange(1, HE_MAX_TERMS + 1), side="left")
    with np.errstate(under="ignore"):
        w = np.exp(-g)
        total = np.zeros(g.shape)
        for m in range(1, int(terms[-1]) + 1 if terms.size else 1):
            i = first[m - 1]
            w[i:] = w[i:] * g[i:] / m
            total[i:] += w[i:] / m * np.exp(-q[i:] / m)
    out = np.empty_like(total)
    out[order] = total
    return out.reshape(shape)


def fresnel_dielectric(c, eta):
    """Fresnel reflectance of unpolarised light on a dielectric of index ``eta`` at incidence
    cosine ``c``: ``(g - c)^2 / (2 (g + c)^2) (1 + ((c (g + c) - 1) / (c (g - c) + 1))^2)``,
    ``g = sqrt(eta^2 - 1 + c^2)`` (Cook and Torrance's form)."""
    c = np.clip(c, 0.0, 1.0)
    g = np.sqrt(eta * eta - 1.0 + c * c)
    a = (g - c) / (g + c)
    b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0)
    return 0.5 * a * a * (1.0 + b * b)


class He(LightingModel):
    """He, Torrance, Sillion and Greenberg (1991), the directional-diffuse term, as Ngan et al.
    (2005) fitted it: roughness ``sigma``, autocorrelation length ``tau``, refractive index
    ``eta`` (lengths in wavelengths: ``lambda = 1``).

    The model's BRDF is specular (a delta in the mirror direction: no value to fit or shade
    with point lights, left out), directional diffuse and uniform diffuse (vislight's Lambert
    term). The directional-diffuse BRDF::

        f = F(h.l) G S(theta_i) S(theta_r) D / (pi cos_i cos_r)

    with ``k = l + v`` (``h = k / |k|``; ``v_z = n.k = n.l + n.v``, ``v_xy = |n x k|``):

    * ``F`` the Fresnel reflectance of unpolarised light at the microfacet, incidence cosine
      ``h.l`` (:func:`fresnel_dielectric`);
    * ``G = (|k|^2 / v_z)^2`` (the paper's geometric factor with unit wave vectors: for
      unpolarised light its polarisation projections ``[(s_r.k_i)^2 + (p_r.k_i)^2] [(s_i.k_r)^2
      + (p_i.k_r)^2]`` are ``|k_r x k_i|^4`` and cancel its ``1 / |k_r x k_i|^4``; with it the
      model tends to Cook-Torrance's with Beckmann's distribution of RMS slope ``2 sigma /
      tau`` as ``g`` grows);
    * ``S`` the shadowing (:func:`he_shadow`) of RMS height ``sigma`` and ``tau``;
    * ``D = pi^2 tau^2 / 4 sum_{m>=1} g^m e^-g / (m! m) exp(-pi^2 tau^2 v_xy^2 / m)``, ``g = (2 pi
      sigma_eff v_z)^2``, with the effective roughness ``sigma_eff`` (:func:`he_sigma`).

    In vislight's units (``S = pi f n.l``)::

        S = H(n.l) H(n.v) F G S_i S_r D / n.v

    The series is truncated after ``ceil(g + 6 sqrt(g) + 6)`` terms (:func:`he_terms`): past
    that its terms sum to less than float32's precision of its value at the peak. ``sigma <=
    0.5`` keeps ``g <= 39.5`` and the terms below :data:`HE_MAX_TERMS`; a larger ``sigma``
    changes nothing but the (fitted) scale: for ``g`` past ~10, ``D`` is the geometric-optics
    lobe of slope ``2 sigma / tau``, which ``tau`` reaches.

    Bounded formulation. ``G`` and ``1 / n.v`` are infinite where both cosines go to 0; the
    horizon fades ``H`` (:func:`vislight.models.glsl.horizon`) make ``H(n.l) H(n.v) G / n.v``
    finite (``H(c) <= 3 (c / 0.01)^2`` gives ``H(n.l) H(n.v) / ((n.l + n.v)^2 n.v) <= 9e6``,
    and ``|k|^2 <= 4``; the shadowing goes to 0 there too), and the effective roughness takes
    its cosines ``>= 0.01``. :meth:`exact_specular` (no fades, ``erfc`` from :mod:`math`, the
    series to 400 terms, ``z0`` from the unclamped cosines) equals ``S`` to float precision
    wherever ``n.l >= 0.01`` and ``n.v >= 0.01``. Reciprocal (every factor of ``f`` is symmetric
    in ``l`` and ``v``); not claimed energy-conserving.

    References
    ----------
    X. D. He, K. E. Torrance, F. X. Sillion, D. P. Greenberg, "A comprehensive physical model
    for light reflection", SIGGRAPH 1991. A. Ngan, F. Durand, W. Matusik, "Experimental
    analysis of BRDF models", EGSR 2005. W. H. Press et al., Numerical Recipes, ``erfcc``.
    """

    name = "he"
    label = "He-Torrance-Sillion-Greenberg"
    order = 88
    claims = {"reciprocal": {}}
    terms = ("specular",)
    needs = ("view-vector", "half-vector")
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) F(h.l) G S(n.l) S(n.v) D / n.v; G = (|l+v|^2/v_z)^2, "
        "D = pi^2 tau^2/4 sum g^m e^-g/(m! m) exp(-pi^2 tau^2 v_xy^2/m)"
    )
    params = (
        FloatParam(
            "sigma",
            0.1,
            0.002,
            0.5,
            0.001,
            description="RMS roughness height, in wavelengths",
        ),
        FloatParam(
            "tau",
            4.0,
            0.1,
            100.0,
            0.1,
            description="autocorrelation length of the heights, in wavelengths",
        ),
        FloatParam("eta", 1.5, 1.05, 20.0, 0.01, description="refractive index (real)"),
    )
    glsl = f"""\
float he_erfc(float z) {{
  float t = 1.0 / (1.0 + 0.5 * z);
  float p = -1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 + t * (
    -0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (
    -0.82215223 + t * 0.17087277))))))));
  return t * exp(-z * z + p);
}}
float he_shadow(float c, float r) {{
  c = clamp(c, 0.0, 1.0);
  float s = sqrt(max(1.0 - c * c, 0.0));
  float a = min(r * c / max(s, 1e-12), 1e4);
  float e = he_erfc(a);
  float sa = {SQRT_PI!r} * a;
  return sa * (2.0 - e) / (2.0 * sa + exp(-a * a) - sa * e);
}}
float he_k(float c, float r) {{
  c = clamp(c, VL_HORIZON, 1.0);
  float s = sqrt(max(1.0 - c * c, 0.0));
  return s / c * he_erfc(r * c / max(s, 1e-12));
}}
float he_lambert_w(float x) {{
  float w = log(1.0 + x);
  for (int i = 0; i < {HE_W_STEPS}; i++) {{
    float ew = exp(w);
    float f = w * ew - x;
    w = w - f / (ew * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
  }}
  return w;
}}
float he_fresnel(float c, float eta) {{
  c = clamp(c, 0.0, 1.0);
  float g = sqrt(eta * eta - 1.0 + c * c);
  float a = (g - c) / (g + c);
  float b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
  return 0.5 * a * a * (1.0 + b * b);
}}
float vl_specular(vec3 n, vec3 l, vec3 v) {{
  VlHalf f = vl_half(n, l, v);
  if (f.w <= 0.0) return 0.0;
  vec3 k = l + v;
  vec3 kx = cross(n, k);
  float vz = f.cl + f.cv;
  float k2 = dot(k, k);
  float gm = k2 / vz;
  float r = u_tau / (2.0 * u_sigma);
  float kk = (he_k(f.cl, r) + he_k(f.cv, r)) / {HE_Z0!r};
  float sigma = u_sigma / sqrt(1.0 + he_lambert_w(kk * kk));
  float ps = 2.0 * VL_PI * sigma * vz;
  float g = ps * ps;
  float q = VL_PI * VL_PI * u_tau * u_tau * dot(kx, kx);
  float top = ceil(g + 6.0 * sqrt(g) + 6.0);
  float w = exp(-g);
  float sum = 0.0;
  for (int m = 1; m <= {HE_MAX_TERMS}; m++) {{
    float fm = float(m);
    if (fm > top) break;
    w *= g / fm;
    sum += w / fm * exp(-q / fm);
  }}
  float d = 0.25 * VL_PI * VL_PI * u_tau * u_tau * sum;
  float fr = he_fresnel(dot(f.h, l), u_eta);
  float sh = he_shadow(f.cl, r) * he_shadow(f.cv, r);
  return f.w * fr * gm * gm * sh * d / f.cv;
}}
"""

    def specular(self, n, l, v, p):
        """He et al.'s directional-diffuse ``S`` in NumPy, with the fades."""
        cl, cv, w, h = vl_half(n, l, v)
        up = w > 0.0
        k = l + v
        kx = np.cross(np.broadcast_to(n, k.shape), k)
        vz = np.where(up, cl + cv, 1.0)
        gm = dot(k, k) / vz
        sigma0, tau = float(p["sigma"]), float(p["tau"])
        r = tau / (2.0 * sigma0)
        sigma = he_sigma(cl, cv, sigma0, r)
        g = np.where(up, (2.0 * math.pi * sigma * vz) ** 2, 0.0)
        q = math.pi**2 * tau * tau * dot(kx, kx)
        d = 0.25 * math.pi**2 * tau * tau * he_series(g, q)
        fr = fresnel_dielectric(dot(h, l), float(p["eta"]))
        sh = he_shadow(cl, r) * he_shadow(cv, r)
        s = w * fr * gm * gm * sh * d / np.where(up, cv, 1.0)
        return np.where(up, s, 0.0)

    def exact_specular(self, n, l, v, p):
        """The formula without the fades, ``erfc`` from :mod:`math`, ``z0`` from the cosines as
        they are and the series to 400 terms; 0 where ``n.l <= 0`` or ``n.v <= 0``."""
        cl, cv = dot(n, l), dot(n, v)
        sigma0, tau = float(p["sigma"]), float(p["tau"])
        r = tau / (2.0 * sigma0)
        erfc = np.vectorize(math.erfc, otypes=[float])
        with np.errstate(all="ignore"):
            k = l + v
            kx = np.cross(np.broadcast_to(n, k.shape), k)
            vz = cl + cv
            gm = (dot(k, k) / vz) ** 2
            tan = [np.sqrt(1.0 - c * c) / c for c in (cl, cv)]
            a = [r / t for t in tan]
            kk = (tan[0] * erfc(a[0]) + tan[1] * erfc(a[1])) / HE_Z0
            sigma = sigma0 / np.sqrt(1.0 + lambert_w(np.nan_to_num(kk * kk, posinf=1e300)))
            g = (2.0 * math.pi * sigma * vz) ** 2
            q = math.pi**2 * tau * tau * dot(kx, kx)
            total, w = np.zeros(np.shape(g)), np.exp(-g)
            for m in range(1, 401):
                w = w * g / m
                total = total + w / m * np.exp(-q / m)
            d = 0.25 * math.pi**2 * tau * tau * total
            lam = [(np.exp(-x * x) / (x * SQRT_PI) - erfc(x)) / 2.0 for x in a]
            sh = [(1.0 - erfc(x) / 2.0) / (1.0 + y) for x, y in zip(a, lam)]
            fr = fresnel_dielectric(dot(k / np.linalg.norm(k, axis=-1, keepdims=True), l),
                                    float(p["eta"]))  # fmt: skip
            s = fr * gm * sh[0] * sh[1] * d / cv
        return np.where((cl > 0) & (cv > 0), s, 0.0)
