"""The Minnaert limb-darkening model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot, vl_pow
from .schema import ChoiceParam, FloatParam

#: Lower bound of ``n.v`` (and ``1 - n.v``) where a negative exponent applies.
MINNAERT_EPS = 1e-4


class Minnaert(LightingModel):
    """Minnaert (1941): darkened or brightened limbs (planets, the Moon, velvet).

    ``form = law`` (default), Minnaert's law::

        D = max(n.l, 0)^k * (n.v)^(k - 1)

    ``k = 1`` is Lambert, ``k < 1`` brightens the limb, ``k > 1`` darkens it.

    ``form = thesis``, the thesis listing 4.5::

        D = max(n.l, 0)^(1 + k) * (1 - n.v)^(1 - k)

    (``1 - n.v`` differs from the thesis's own text and is 0 where the surface
    faces the viewer). The thesis hard-codes ``k = 0.8``, the default here.

    Where an exponent is negative its base is clamped to at least
    ``1e-4`` (the exact law is infinite at ``n.v = 0``); ``0^0`` is 1.

    References
    ----------
    M. Minnaert, "The reciprocity principle in lunar photometry",
    ApJ 93, 1941.
    """

    name = "minnaert"
    label = "Minnaert"
    order = 40
    terms = ("diffuse",)
    formula = "law: D = max(n.l,0)^k (n.v)^(k-1); thesis: max(n.l,0)^(1+k) (1-n.v)^(1-k)"
    params = (
        FloatParam("k", 0.8, 0.0, 2.0, 0.01, description="Minnaert exponent (1 = Lambert)"),
        ChoiceParam("form", "law", ("law", "thesis"),
                    description="law: Minnaert 1941; thesis: the listing's (1 - n.v) form"),
    )
    glsl = """\
float minnaert_base(float x, float e) {
  return e < 0.0 ? max(x, 1e-4) : max(x, 0.0);
}
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  float cl = max(dot(n, l), 0.0);
  if (cl <= 0.0) return 0.0;
  float cv = clamp(dot(n, v), 0.0, 1.0);
  if (u_form == FORM_THESIS) {
    return vl_pow(cl, 1.0 + u_k) * vl_pow(minnaert_base(1.0 - cv, 1.0 - u_k), 1.0 - u_k);
  }
  return vl_pow(cl, u_k) * vl_pow(minnaert_base(cv, u_k - 1.0), u_k - 1.0);
}
"""

    @staticmethod
    def _base(x, e):
        return np.maximum(x, MINNAERT_EPS) if e < 0 else np.maximum(x, 0.0)

    def diffuse(self, n, l, v, p):
        k = p["k"]
        cl = np.maximum(dot(n, l), 0.0)
        cv = np.clip(dot(n, v), 0.0, 1.0)
        if p["form"] == "thesis":
            d = vl_pow(cl, 1.0 + k) * vl_pow(self._base(1.0 - cv, 1.0 - k), 1.0 - k)
        else:
            d = vl_pow(cl, k) * vl_pow(self._base(cv, k - 1.0), k - 1.0)
        return np.where(cl > 0, d, 0.0)
