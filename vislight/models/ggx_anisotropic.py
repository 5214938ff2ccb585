"""Cook-Torrance's GGX highlight with two roughnesses, along the tangent and the bitangent."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_half
from .lambert import Lambert
from .schema import FloatParam


def tangent_frame(n: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The unit tangent and bitangent of the models that need ``"tangent-frame"``.

    Parameters
    ----------
    n : ndarray (..., 3)
        Unit normals.
    t : ndarray (..., 3)
        Unit tangents orthogonal to ``n`` (the ``t=`` keyword of the NumPy methods).

    Returns
    -------
    t, b : ndarray (..., 3)
        ``t`` broadcast to the shape of ``n``, and ``b = n x t`` (the GLSL's ``vl_b`` up
        to the sign of a mirrored texture mapping, to which these models are blind).

    Examples
    --------
    >>> t, b = tangent_frame(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    >>> b.tolist()
    [0.0, 1.0, 0.0]
    """
    shape = np.broadcast_shapes(np.shape(n), np.shape(t))
    n, t = np.broadcast_to(n, shape), np.broadcast_to(t, shape)
    return t, np.cross(n, t)


def ggx_aniso_d(c, hx, hy, ax: float, ay: float) -> np.ndarray:
    """Anisotropic GGX ``1 / (pi ax ay ((h.t / ax)^2 + (h.b / ay)^2 + (n.h)^2)^2)``, 0 for
    ``n.h <= 0``.

    Parameters
    ----------
    c, hx, hy : ndarray
        ``n.h``, ``t.h`` and ``b.h``.
    ax, ay : float
        The roughnesses along ``t`` and ``b``.

    Returns
    -------
    ndarray
        ``D(h)``, 1/sr; at ``ax = ay = a`` the isotropic
        :func:`~vislight.models.cook_torrance.ggx_d` (``(h.t)^2 + (h.b)^2 = 1 - (n.h)^2``).

    Examples
    --------
    >>> float(ggx_aniso_d(np.array(1.0), 0.0, 0.0, 0.5, 0.2)) == 1 / (np.pi * 0.5 * 0.2)
    True
    """
    q = (hx / ax) ** 2 + (hy / ay) ** 2 + c * c
    return np.where(c > 0.0, 1.0 / (np.pi * ax * ay * q * q), 0.0)


def ggx_aniso_g1_over_cos(c, wx, wy, ax: float, ay: float) -> np.ndarray:
    """Smith's anisotropic GGX masking over the cosine: ``2 / (c + sqrt(c^2 + ax^2 (w.t)^2 +
    ay^2 (w.b)^2))``.

    Parameters
    ----------
    c, wx, wy : ndarray
        ``n.w``, ``t.w``, ``b.w`` of the direction ``w`` (``l`` or ``v``); ``c`` clamped at 0.
    ax, ay : float
        The roughnesses along ``t`` and ``b``.

    Returns
    -------
    ndarray
        ``G1(w) / n.w``: finite at ``n.w = 0`` (``2 / sqrt(ax^2 (w.t)^2 + ay^2 (w.b)^2)``,
        and that is ``>= 2 / max(ax, ay)`` for a unit ``w``); at ``ax = ay`` Cook-Torrance's
        :func:`~vislight.models.cook_torrance.ggx_g1_over_cos`.
    """
    c = np.maximum(c, 0.0)
    # 1e-30: only w = -n (masked by the callers) reaches it, where the GLSL returns early
    return 2.0 / np.maximum(c + np.sqrt(c * c + (ax * wx) ** 2 + (ay * wy) ** 2), 1e-30)


#: GLSL of the two functions above (shared with the Disney model's snippet).
GGX_ANISO_GLSL = """\
float ggx_anisotropic_d(float c, float hx, float hy, float ax, float ay) {
  if (c <= 0.0) return 0.0;
  float q = (hx / ax) * (hx / ax) + (hy / ay) * (hy / ay) + c * c;
  return 1.0 / (VL_PI * ax * ay * q * q);
}
float ggx_anisotropic_g1_over_cos(float c, float wx, float wy, float ax, float ay) {
  c = max(c, 0.0);
  return 2.0 / (c + sqrt(c * c + (ax * wx) * (ax * wx) + (ay * wy) * (ay * wy)));
}
"""


class GGXAnisotropic(LightingModel):
    """Anisotropic GGX microfacet highlight (brushed metal), Lambert for the diffuse term.

    Cook-Torrance's product (:class:`~vislight.models.cook_torrance.CookTorrance`) with
    the anisotropic GGX distribution of Walter et al. (2007) / Heitz (2014) in the tangent
    frame ``(t, b, n)`` (``vl_t``, ``vl_b``: the mesh's texture tangent, or the fallback
    along the object's y axis, :mod:`vislight.render.meshes`), in vislight's units
    (``S = pi * BRDF * n.l``)::

        S = H(n.l) H(n.v) * pi * D(h) * F(v.h) * G1(l) * [G1(v) / n.v] / 4
        D(h) = 1 / (pi ax ay ((t.h / ax)^2 + (b.h / ay)^2 + (n.h)^2)^2)
        G1(w) / n.w = 2 / (n.w + sqrt((n.w)^2 + ax^2 (t.w)^2 + ay^2 (b.w)^2))
        F = f0 + (1 - f0) (1 - v.h)^5

    ``alpha_x`` is the roughness along the tangent ``t``, ``alpha_y`` along the bitangent
    ``b``; the highlight is stretched along the rougher direction. At ``alpha_x = alpha_y
    = alpha`` this is ``cook-torrance`` with ``distribution = ggx`` exactly:
    ``(t.h)^2 + (b.h)^2 = 1 - (n.h)^2`` (the tests compare them).

    Bounded formulation, as Cook-Torrance's: ``G1(v) / n.v`` in closed form is finite at
    ``n.v = 0`` (``<= 2 / min(ax, ay)``), ``D <= 1 / (pi ax ay)``, the horizon fades take
    ``S`` to 0 continuously on back faces and where ``l + v = 0``. ``D`` is evaluated from
    ``t.h`` and ``b.h`` (no cancellation in ``1 - (n.h)^2`` at the peak). Reciprocal
    (symmetric in ``l`` and ``v``); blind to the sign of ``b`` (a mirrored texture mapping).

    Exact formula (:meth:`exact_specular`): the product without the fades, ``pi D F G1(l)
    G1(v) / (4 n.v)``, 0 where ``n.l``, ``n.v`` or ``n.h`` is ``<= 0``; equal to ``S``
    wherever both cosines are ``>= 0.01``.

    References
    ----------
    B. Walter, S. R. Marschner, H. Li, K. E. Torrance, "Microfacet models for refraction
    through rough surfaces", EGSR 2007. E. Heitz, "Understanding the masking-shadowing
    function in microfacet-based BRDFs", JCGT 3(2), 2014 (the anisotropic GGX ``D`` and
    ``Lambda``). B. Burley, "Physically-based shading at Disney", SIGGRAPH 2012 course
    notes (``GTR2_aniso``). C. Schlick, CGF 13(3), 1994.
    """

    name = "ggx-anisotropic"
    label = "GGX (anisotropic)"
    order = 82
    claims = {"reciprocal": {}}
    terms = ("specular",)
    needs = ("view-vector", "half-vector", "tangent-frame")
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) pi D F G1(l) G1(v) / (4 n.v); D anisotropic GGX "
        "1/(pi ax ay ((t.h/ax)^2 + (b.h/ay)^2 + (n.h)^2)^2), G1 Smith, F Schlick"
    )
    params = (
        FloatParam("alpha_x", 0.15, 0.02, 1.0, 0.005, description="roughness along the tangent"),
        FloatParam("alpha_y", 0.45, 0.02, 1.0, 0.005, description="roughness along the bitangent"),
        FloatParam(
            "f0",
            0.04,
            0.0,
            1.0,
            0.01,
            description="Fresnel reflectance at normal incidence (Schlick); 0.04 is glass/plastic",
        ),
    )
    glsl = (
        GGX_ANISO_GLSL
        + """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf hf = vl_half(n, l, v);
  if (hf.w <= 0.0) return 0.0;
  vec3 h = hf.h;
  float ax = u_alpha_x, ay = u_alpha_y;
  float d = ggx_anisotropic_d(dot(n, h), dot(vl_t, h), dot(vl_b, h), ax, ay);
  float vh = max(dot(v, h), 0.0);
  float f = u_f0 + (1.0 - u_f0) * vl_pow(1.0 - vh, 5.0);
  float gl = ggx_anisotropic_g1_over_cos(hf.cl, dot(vl_t, l), dot(vl_b, l), ax, ay) * hf.cl;
  float gv = ggx_anisotropic_g1_over_cos(hf.cv, dot(vl_t, v), dot(vl_b, v), ax, ay);
  return hf.w * VL_PI * d * f * gl * gv * 0.25;
}
"""
    )

    def specular(self, n, l, v, p, t):
        """The anisotropic GGX ``S`` in NumPy, the bounded formula of the class docstring."""
        t, b = tangent_frame(n, t)
        cl, cv, w, h = vl_half(n, l, v)
        ax, ay = float(p["alpha_x"]), float(p["alpha_y"])
        d = ggx_aniso_d(dot(n, h), dot(t, h), dot(b, h), ax, ay)
        vh = np.clip(dot(v, h), 0.0, 1.0)
        f = p["f0"] + (1.0 - p["f0"]) * (1.0 - vh) ** 5
        gl = ggx_aniso_g1_over_cos(cl, dot(t, l), dot(b, l), ax, ay) * np.maximum(cl, 0.0)
        gv = ggx_aniso_g1_over_cos(cv, dot(t, v), dot(b, v), ax, ay)
        return np.where((cl > 0) & (cv > 0), w * np.pi * d * f * gl * gv * 0.25, 0.0)

    def exact_specular(self, n, l, v, p, t):
        """The microfacet ``S`` without the fades, Smith's ``G1 = 2 / (1 + sqrt(1 + tan^2))``
        with the direction's own ``tan^2 = (ax^2 (t.w)^2 + ay^2 (b.w)^2) / (n.w)^2``."""
        t, b = tangent_frame(n, t)
        cl, cv = dot(n, l), dot(n, v)
        ax, ay = float(p["alpha_x"]), float(p["alpha_y"])
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            c = dot(n, h)
            q = (dot(t, h) / ax) ** 2 + (dot(b, h) / ay) ** 2 + c * c
            d = 1.0 / (np.pi * ax * ay * q * q)

            def g1(w, cw):
                a2t2 = ((ax * dot(t, w)) ** 2 + (ay * dot(b, w)) ** 2) / (cw * cw)
                return 2.0 / (1.0 + np.sqrt(1.0 + a2t2))

            f = p["f0"] + (1.0 - p["f0"]) * (1.0 - dot(v, h)) ** 5
            s = np.pi * d * f * g1(l, cl) * g1(v, cv) / (4.0 * cv)
        return np.where((cl > 0) & (cv > 0) & (c > 0), s, 0.0)
