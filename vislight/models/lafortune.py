"""Lafortune's generalised cosine lobe, one isotropic lobe (as Ngan et al. 2005 fitted it)."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_horizon, vl_lobe
from .lambert import Lambert
from .schema import FloatParam


class Lafortune(LightingModel):
    """Lafortune et al. (1997): one generalised cosine lobe, isotropic (``Cx = Cy``).

    In the local frame (``z = n``) the lobe of Lafortune et al. is ``(Cx lx vx + Cy ly vy + Cz
    lz vz)^n``; Ngan, Durand and Matusik (2005) fitted one isotropic lobe, ``Cx = Cy``. Without
    a frame::

        x = cxy (l.v - (n.l)(n.v)) + cz (n.l)(n.v)
        S = H(n.l) H(n.v) n.l (max(x, 0) / c)^n,    c = max(|cxy|, |cz|)

    ``cxy = -cz`` puts the lobe around the mirror direction (``x = cz r.v``, Phong's lobe),
    ``|cxy| < cz`` tilts it towards the normal (off-specular peaks), ``cxy > 0`` makes it
    retro-reflective. ``H`` is the horizon fade (:func:`vislight.models.glsl.horizon`).

    The division by ``c^n`` keeps the lobe's shape and moves its magnitude into ``ks``
    (Lafortune's ``C`` carries both: ``ks`` of vislight is ``ks C^n`` of Lafortune's), so that a
    lobe of a large ``n`` neither underflows nor overflows. As ``|l.v - (n.l)(n.v)| <= sin_l
    sin_v``, ``|x| <= c (sin_l sin_v + cos_l cos_v) <= c``: the lobe is at most 1, the BRDF
    (``ks lobe / pi``) at most ``ks / pi``, so the model conserves energy for ``ks <= 1``; and
    ``S / n.l`` is symmetric in ``l`` and ``v`` (reciprocal).

    Bounded formulation: ``n >= 1`` (no infinite slope of the power at ``x = 0``; the power is
    :func:`vislight.models.glsl.vl_lobe`, which is ``max(x, 0)^n`` there) and the fades make
    ``S`` go to 0 continuously at the horizons. :meth:`exact_specular`, the formula without
    them, equals ``S`` wherever ``n.l >= 0.01`` and ``n.v >= 0.01`` (the default
    :meth:`exact_region`).

    References
    ----------
    E. P. F. Lafortune, S.-C. Foo, K. E. Torrance, D. P. Greenberg, "Non-linear approximation
    of reflectance functions", SIGGRAPH 1997.
    A. Ngan, F. Durand, W. Matusik, "Experimental analysis of BRDF models", EGSR 2005.
    """

    name = "lafortune"
    label = "Lafortune (one isotropic lobe)"
    order = 75
    claims = {"reciprocal": {}, "energy-conserving": {}}
    terms = ("specular",)
    needs = ("view-vector",)
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) n.l (max(x, 0)/c)^n, x = cxy (l.v - n.l n.v) + cz n.l n.v, "
        "c = max(|cxy|, |cz|)"
    )
    params = (
        FloatParam(
            "cxy",
            -1.0,
            -1.0,
            1.0,
            0.01,
            description="Cx = Cy: the lobe's tangential weight (-cz: mirror lobe)",
        ),
        FloatParam("cz", 1.0, 0.01, 1.0, 0.01, description="Cz: the lobe's normal weight"),
        FloatParam("n", 20.0, 1.0, 10000.0, 1.0, description="the lobe's exponent"),
    )
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  float cl = dot(n, l);
  float cv = dot(n, v);
  if (cl <= 0.0 || cv <= 0.0) return 0.0;
  float c = max(max(abs(u_cxy), abs(u_cz)), 1e-6);
  float x = (u_cxy * (dot(l, v) - cl * cv) + u_cz * cl * cv) / c;
  return vl_horizon(cl) * vl_horizon(cv) * cl * vl_lobe(min(x, 1.0), u_n);
}
"""

    def specular(self, n, l, v, p):
        """Lafortune's ``S`` in NumPy, with the fades."""
        cl, cv = dot(n, l), dot(n, v)
        c = max(abs(p["cxy"]), abs(p["cz"]), 1e-6)
        x = (p["cxy"] * (dot(l, v) - cl * cv) + p["cz"] * cl * cv) / c
        s = vl_horizon(cl) * vl_horizon(cv) * cl * vl_lobe(np.minimum(x, 1.0), p["n"])
        return np.where((cl > 0) & (cv > 0), s, 0.0)

    def exact_specular(self, n, l, v, p):
        """The formula without the fades, 0 where ``n.l <= 0`` or ``n.v <= 0``."""
        cl, cv = dot(n, l), dot(n, v)
        c = max(abs(p["cxy"]), abs(p["cz"]))
        x = (p["cxy"] * (dot(l, v) - cl * cv) + p["cz"] * cl * cv) / c
        with np.errstate(all="ignore"):
            s = cl * np.maximum(x, 0.0) ** p["n"]
        return np.where((cl > 0) & (cv > 0), s, 0.0)
