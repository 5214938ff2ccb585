"""Ashikhmin and Shirley's anisotropic Phong model (2000)."""

from __future__ import annotations

import math

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_half, vl_pow
from .lambert import Lambert
from .schema import FloatParam

#: Below this ``|n x h|^2`` the half vector is the normal (to float32 precision): the
#: exponent's direction weights are left at ``nu`` (``(n.h)^e`` is 1 there for every ``e``).
AS_FLAT = 1e-12


def as_exponent(nu, nv, ht, hb):
    """The anisotropic exponent ``(nu (h.t)^2 + nv (h.b)^2) / ((h.t)^2 + (h.b)^2)``.

    ``(h.t)^2 + (h.b)^2`` is ``1 - (n.h)^2`` without its cancellation; where it is below
    :data:`AS_FLAT` the exponent is ``nu``.

    Parameters
    ----------
    nu, nv : float
        The exponents along the tangent ``t`` and the bitangent ``b``.
    ht, hb : ndarray
        ``h.t`` and ``h.b``.

    Returns
    -------
    ndarray
        The exponent, between ``nu`` and ``nv``.

    Examples
    --------
    >>> float(as_exponent(10.0, 100.0, np.array(0.0), np.array(0.3)))
    100.0
    """
    x2 = ht * ht + hb * hb
    return np.where(x2 > AS_FLAT, (nu * ht * ht + nv * hb * hb) / np.maximum(x2, AS_FLAT), nu)


class AshikhminShirley(LightingModel):
    """Ashikhmin and Shirley (2000): an anisotropic Phong lobe about the half vector with
    Schlick's Fresnel term, normalised.

    The specular BRDF::

        f = sqrt((nu + 1)(nv + 1)) / (8 pi) (n.h)^e F(v.h) / ((v.h) max(n.l, n.v))
        e = (nu (h.t)^2 + nv (h.b)^2) / (1 - (n.h)^2),   F = rs + (1 - rs)(1 - v.h)^5

    with ``t``, ``b`` the tangent frame (``"tangent-frame"``: vislight's tangent along the
    object's y axis, :func:`vislight.models.glsl.vl_tangent`, ``b = n x t``), in vislight's units
    (``S = pi f n.l``)::

        S = H(n.l) H(n.v) sqrt((nu + 1)(nv + 1)) / 8 (n.h)^e F(v.h) n.l / ((v.h) max(n.l, n.v))

    ``nu = nv`` is the isotropic model (``e = nu``, no frame dependence). The diffuse term is
    Lambert's (the paper's coupled diffuse term is not implemented; Ngan et al. 2005 fit a
    Lambertian term beside every lobe).

    Bounded formulation: where ``n.l, n.v > 0``, ``v.h = |l + v| / 2 >= (n.l + n.v) / 2``, so
    ``n.l / ((v.h) max(n.l, n.v)) <= 2 / max(n.l, n.v)``, and the horizon fade ``H``
    (:func:`vislight.models.glsl.horizon`) bounds ``H(c) / c`` by 112.5: ``S <= 225 sqrt((nu +
    1)(nv + 1)) / 8``; where ``l + v = 0`` a cosine is ``<= 0`` and ``S = 0``, its limit. The
    exponent's ratio is evaluated with ``(h.t)^2 + (h.b)^2`` for ``1 - (n.h)^2``
    (:func:`as_exponent`). :meth:`exact_specular` (no fades) equals ``S`` wherever ``n.l >=
    0.01`` and ``n.v >= 0.01``. Reciprocal: ``v.h = l.h`` and ``S / n.l`` is symmetric. Not
    claimed energy-conserving (the normalisation is approximate: Ashikhmin and Shirley's own
    words).

    References
    ----------
    M. Ashikhmin, P. Shirley, "An anisotropic Phong BRDF model", Journal of Graphics Tools 5(2),
    2000. A. Ngan, F. Durand, W. Matusik, "Experimental analysis of BRDF models", EGSR 2005.
    """

    name = "ashikhmin-shirley"
    label = "Ashikhmin-Shirley"
    order = 85
    claims = {"reciprocal": {}}
    terms = ("specular",)
    needs = ("view-vector", "half-vector", "tangent-frame")
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) sqrt((nu+1)(nv+1))/8 (n.h)^e F(v.h) n.l / ((v.h) max(n.l, n.v)), "
        "e = (nu (h.t)^2 + nv (h.b)^2)/(1 - (n.h)^2), F Schlick of rs"
    )
    params = (
        FloatParam("nu", 100.0, 1.0, 20000.0, 1.0, description="Phong exponent along the tangent"),
        FloatParam(
            "nv", 100.0, 1.0, 20000.0, 1.0, description="Phong exponent along the bitangent"
        ),
        FloatParam(
            "rs",
            0.05,
            0.0,
            1.0,
            0.01,
            description="specular reflectance at normal incidence (Schlick's Fresnel)",
        ),
    )
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf f = vl_half(n, l, v);
  if (f.w <= 0.0) return 0.0;
  vec3 h = f.h;
  float c = dot(n, h);
  if (c <= 0.0) return 0.0;
  float ht = dot(h, vl_t);
  float hb = dot(h, vl_b);
  float x2 = ht * ht + hb * hb;
  float e = x2 > 1e-12 ? (u_nu * ht * ht + u_nv * hb * hb) / x2 : u_nu;
  float vh = max(dot(v, h), 1e-12);
  float fr = u_rs + (1.0 - u_rs) * vl_pow(1.0 - vh, 5.0);
  float k = sqrt((u_nu + 1.0) * (u_nv + 1.0)) * 0.125;
  return f.w * k * vl_pow(c, e) * fr * f.cl / (vh * max(f.cl, f.cv));
}
"""

    def specular(self, n, l, v, p, t):
        """Ashikhmin-Shirley's ``S`` in NumPy, with the fades."""
        cl, cv, w, h = vl_half(n, l, v)
        b = np.cross(np.broadcast_to(n, t.shape), t)
        c = dot(n, h)
        e = as_exponent(p["nu"], p["nv"], dot(h, t), dot(h, b))
        vh = np.maximum(dot(v, h), 1e-12)
        fr = p["rs"] + (1.0 - p["rs"]) * vl_pow(1.0 - vh, 5.0)
        k = math.sqrt((p["nu"] + 1.0) * (p["nv"] + 1.0)) * 0.125
        with np.errstate(under="ignore"):
            s = w * k * vl_pow(c, e) * fr * cl / (vh * np.maximum(np.maximum(cl, cv), 1e-12))
        return np.where((w > 0) & (c > 0), s, 0.0)

    def exact_specular(self, n, l, v, p, t):
        """The formula without the fades (``1 - (n.h)^2`` as written), 0 where ``n.l <= 0`` or
        ``n.v <= 0``."""
        cl, cv = dot(n, l), dot(n, v)
        b = np.cross(np.broadcast_to(n, np.shape(t)), t)
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            c = dot(n, h)
            e = (p["nu"] * dot(h, t) ** 2 + p["nv"] * dot(h, b) ** 2) / (1.0 - c * c)
            vh = dot(v, h)
            fr = p["rs"] + (1.0 - p["rs"]) * (1.0 - vh) ** 5
            k = math.sqrt((p["nu"] + 1.0) * (p["nv"] + 1.0)) / 8.0
            s = k * c**e * fr * cl / (vh * np.maximum(cl, cv))
        return np.where((cl > 0) & (cv > 0), s, 0.0)
