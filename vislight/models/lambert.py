"""Lambert's diffuse model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import dot


class Lambert(LightingModel):
    """Lambert (1760): an ideal matte surface.

    ``D = max(n.l, 0)``

    In the thesis's units (no ``1/pi``: intensities are not radiometric). The
    BRDF is ``kd / pi``; ``D = pi * BRDF / kd * cos(theta_l)``.

    References
    ----------
    J. H. Lambert, *Photometria*, 1760. Thesis eq. 2.7, listing 4.2.
    """

    name = "lambert"
    label = "Lambert"
    order = 10
    claims = {"reciprocal": {}, "energy-conserving": {}}
    terms = ("diffuse",)
    needs = ()
    formula = "D = max(n.l, 0)"
    glsl = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  return max(dot(n, l), 0.0);
}
"""

    def diffuse(self, n, l, v, p):
        """Lambert's ``D = max(n.l, 0)`` in NumPy."""
        return np.maximum(dot(n, l), 0.0)
