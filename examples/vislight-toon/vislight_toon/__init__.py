"""Toon (cel) shading: an example third-party vislight model.

Install it (``pip install ./examples/vislight-toon``) and ``vislight models``
lists ``toon``; nothing in vislight changes.
"""

import numpy as np

from vislight.models import FloatParam, IntParam, LightingModel


class Toon(LightingModel):
    """Cel shading: Lambert quantised into ``bands`` flat tones, plus a hard highlight.

    ``D = floor(max(n.l, 0) * bands + 0.5) / bands`` (rounded to the nearest band)
    ``S = 1 where n.h > 1 - spot_size and n.l > 0, else 0`` (no highlight at
    ``spot_size = 0``, where only rounding could make ``n.h > 1``)

    Discontinuous by design: check it with
    ``vislight.testing.check_model(Toon, discontinuous=True)``
    (``tests/test_toon.py``).
    """

    name = "toon"
    label = "Toon (cel)"
    terms = ("diffuse", "specular")
    formula = "D = round(max(n.l,0) * bands) / bands; S = [n.h > 1 - spot_size]"
    params = (
        IntParam("bands", 3, 1, 16, description="number of flat diffuse tones"),
        FloatParam(
            "spot_size",
            0.02,
            0.0,
            0.5,
            0.005,
            description="size of the highlight (1 - cos of its radius)",
        ),
    )
    glsl = """\
float vl_diffuse(vec3 n, vec3 l, vec3 v) {
  float b = float(u_bands);
  return floor(max(dot(n, l), 0.0) * b + 0.5) / b;
}
float vl_specular(vec3 n, vec3 l, vec3 v) {
  vec3 hv = l + v;
  if (u_spot_size <= 0.0 || dot(n, l) <= 0.0 || dot(hv, hv) < 1e-12) return 0.0;
  return dot(n, normalize(hv)) > 1.0 - u_spot_size ? 1.0 : 0.0;
}
"""

    def diffuse(self, n, l, v, p):
        b = float(p["bands"])
        return np.floor(np.maximum(np.sum(n * l, -1), 0.0) * b + 0.5) / b

    def specular(self, n, l, v, p):
        hv = l + v
        len2 = np.sum(hv * hv, -1)
        ok = (p["spot_size"] > 0) & (np.sum(n * l, -1) > 0) & (len2 >= 1e-12)
        h = hv / np.sqrt(np.where(ok, len2, 1.0))[..., None]
        return np.where(ok & (np.sum(n * h, -1) > 1.0 - p["spot_size"]), 1.0, 0.0)
