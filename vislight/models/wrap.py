"""The wrap-around diffuse model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot
from .schema import FloatParam


class WrapAround(LightingModel):
    """Wrap-around lighting: light wraps past the terminator (cheap subsurface look).

    ``D = max(n.l + f, 0) / (1 + f)`` with ``f`` the wrap factor (``wrap``).
    ``f = 0`` is Lambert; the thesis hard-codes ``f = 0.5``.

    Thesis eq. 2.8 prints ``(N, V)``; its listing 4.3 uses ``n.l``, which is
    right and used here.

    References
    ----------
    GPU Gems 1, ch. 16 (Green, "Real-Time Approximations to Subsurface
    Scattering"), 2004.
    """

    name = "wrap"
    label = "Wrap-around"
    order = 20
    terms = ("diffuse",)
    needs = ()
    formula = "D = max(n.l + wrap, 0) / (1 + wrap)"
    params = (
        FloatParam(
            "wrap",
            0.5,
            0.0,
            1.0,
            0.01,
            description="wrap factor f: how far light reaches past the terminator",
        ),
    )
    glsl = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  return max(dot(n, l) + u_wrap, 0.0) / (1.0 + u_wrap);
}
"""

    def diffuse(self, n, l, v, p):
        """``D = max(n.l + wrap, 0) / (1 + wrap)`` in NumPy."""
        f = p["wrap"]
        return np.maximum(dot(n, l) + f, 0.0) / (1.0 + f)
