"""The Minnaert limb-darkening model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import HORIZON, dot, vl_horizon, vl_lobe, vl_pow
from .schema import ChoiceParam, FloatParam

#: Lower bound of a base raised to a negative exponent (``n.v``, ``n.l``, ``1 - n.v``).
MINNAERT_EPS = 1e-4


class Minnaert(LightingModel):
    """Minnaert (1941): darkened or brightened limbs (planets, the Moon, velvet).

    ``form = law`` (default), Minnaert's law::

        D = (n.l)^k * (n.v)^(k - 1)                       (exact)
        D = n.l * b(n.l) * b(n.v),  b(c) = H(c) * max(c, 1e-4)^(k - 1)   (computed,
            as n.l H(n.l) H(n.v) (max(n.l, 1e-4) max(n.v, 1e-4))^(k - 1): one power)

    ``k = 1`` is Lambert, ``k < 1`` brightens the limb, ``k > 1`` darkens it.
    ``H`` is the horizon fade (:func:`vislight.models.glsl.horizon`): 0 for a
    cosine ``<= 0``, 1 from ``0.01`` on, a smoothstep between.

    Bounded formulation of the law. The exact law is infinite at the limb
    (``(n.v)^(k-1)``, ``n.v -> 0``, for ``k < 1``), has an infinite slope at
    the terminator for ``k < 1`` (``(n.l)^0.01`` rises from 0 to 0.95 within
    ``n.l < 0.01``) and is a step there at ``k = 0``. With ``b`` both factors
    go to 0 continuously at ``n.l = 0`` and ``n.v = 0`` and stay bounded
    (``D <= 0.01^(k-1)``, 100 at ``k = 0``); the computed form is still
    reciprocal (``D / n.l = b(n.l) b(n.v)``). It equals the exact law
    wherever ``n.l >= 0.01`` and ``n.v >= 0.01`` (so ``k = 1`` is Lambert
    there, the default :meth:`exact_region`);
    :func:`vislight.analysis.hardcases.bounded_error` measures the difference
    elsewhere. ``0^0`` is 1.

    ``form = thesis``, the thesis listing 4.5::

        D = max(n.l, 0)^(1 + k) * (1 - n.v)^(1 - k)

    (``1 - n.v`` differs from the thesis's own text and is 0 where the surface
    faces the viewer). ``1 - n.v`` is computed as ``min(|n - v|^2 / 2, 1)``
    (equal for unit vectors, and for back faces ``n.v`` clamped to 0): ``1 -
    n.v`` itself cancels to 0 within 3e-4 rad of ``v = n`` in float32, where
    ``(1 - n.v)^0.2`` would drop from 0.04 to 0, a jump. For ``k <= 1`` the
    power is the lobe power ``vl_lobe`` (:func:`vislight.models.glsl.lobe`:
    linear below ``1 - n.v = 0.01``, so ``k -> 1`` does not become a step
    at ``v = n``). For ``k > 1`` the
    exponent is negative and the form is
    infinite where ``n.v = 1``; ``1 - n.v`` is then clamped to at least
    ``1e-4`` (``D <= 1e4^(k - 1)``). ``n.v`` is clamped to ``[0, 1]``
    (``1 - n.v`` of a back face would exceed 1). The thesis hard-codes
    ``k = 0.8``, the default here.

    Exact formulas (:meth:`exact_diffuse`): the law and the thesis form as
    printed above (with ``max(n.l, 0)``, 0 where ``n.l <= 0``). The computed
    thesis form equals its exact one where ``n.l > 0`` and ``1 - n.v >=
    0.01`` (:meth:`exact_region`); it is infinite at ``v = n`` for ``k > 1``.

    References
    ----------
    M. Minnaert, "The reciprocity principle in lunar photometry",
    ApJ 93, 1941.
    """

    name = "minnaert"
    label = "Minnaert"
    order = 40
    claims = {"reciprocal": {"form": "law"}}
    terms = ("diffuse",)
    needs = ("view-vector",)
    formula = (
        "law: D = (n.l)^k (n.v)^(k-1), bounded: n.l b(n.l) b(n.v), "
        "b(c) = H(c) max(c,1e-4)^(k-1); "
        "thesis: max(n.l,0)^(1+k) (1-n.v)^(1-k)"
    )
    params = (
        FloatParam("k", 0.8, 0.0, 2.0, 0.01, description="Minnaert exponent (1 = Lambert)"),
        ChoiceParam(
            "form",
            "law",
            ("law", "thesis"),
            description="law: Minnaert 1941; thesis: the listing's (1 - n.v) form",
        ),
    )
    glsl = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  float cl = clamp(dot(n, l), 0.0, 1.0);
  if (cl <= 0.0) return 0.0;  // both forms are 0 there: the same value, sooner
  float cv = clamp(dot(n, v), 0.0, 1.0);
  if (u_form == FORM_THESIS) {
    vec3 d = n - v;
    float b = min(0.5 * dot(d, d), 1.0);  // 1 - n.v without cancellation near v = n
    // (k > 1: max(b, 1e-4)^(1 - k); k <= 1: vl_lobe(b, 1 - k)) with one power
    float e = 1.0 - u_k;
    float base = u_k > 1.0 ? max(b, 1e-4) : (e >= 1.0 ? b : max(b, VL_HORIZON));
    return vl_pow(cl, 1.0 + u_k) * (u_k > 1.0 ? 1.0 : b) * vl_pow(base, u_k > 1.0 ? e : e - 1.0);
  }
  // cl * b(cl) * b(cv) with the two powers folded into one: pow(a, e) pow(b, e) = pow(a b, e)
  return cl * vl_horizon(cl) * vl_horizon(cv) * pow(max(cl, 1e-4) * max(cv, 1e-4), u_k - 1.0);
}
"""

    def diffuse(self, n, l, v, p):
        """Minnaert's ``D`` in NumPy (``form = law`` or ``thesis``), the bounded formulation."""
        k = p["k"]
        cl = np.clip(dot(n, l), 0.0, 1.0)
        cv = np.clip(dot(n, v), 0.0, 1.0)
        if p["form"] == "thesis":
            b = np.minimum(0.5 * dot(n - v, n - v), 1.0)
            return vl_pow(cl, 1.0 + k) * (
                vl_pow(np.maximum(b, MINNAERT_EPS), 1.0 - k) if k > 1.0 else vl_lobe(b, 1.0 - k)
            )
        # b(cl) b(cv) with the two powers folded into one, as in the GLSL
        return (
            cl
            * vl_horizon(cl)
            * vl_horizon(cv)
            * np.power(np.maximum(cl, MINNAERT_EPS) * np.maximum(cv, MINNAERT_EPS), k - 1.0)
        )

    def exact_diffuse(self, n, l, v, p):
        """The exact law (or the thesis's formula) without the bounds, 0 where ``n.l <= 0``."""
        k = p["k"]
        cl, cv = dot(n, l), dot(n, v)
        with np.errstate(all="ignore"):
            if p["form"] == "thesis":
                d = np.maximum(cl, 0.0) ** (1 + k) * (1.0 - cv) ** (1 - k)
            else:
                d = np.maximum(cl, 0.0) ** k * cv ** (k - 1)
        return np.where(cl > 0, d, 0.0)

    def exact_region(self, n, l, v, p):
        """Where ``D`` is the exact formula: the default region for the law; for the thesis's
        form, ``n.l > 0`` and ``1 - n.v >= HORIZON``."""
        if p["form"] == "thesis":
            return (dot(n, l) > 0) & (1.0 - dot(n, v) >= HORIZON)
        return super().exact_region(n, l, v, p)
