"""The Blinn-Phong specular model."""

from __future__ import annotations

import numpy as np

from .base import LightingModel
from .glsl import HORIZON, dot, vl_half, vl_lobe
from .lambert import Lambert
from .phong import SHININESS
from .sampling import Sampling, smp_blinn, smp_blinn_pdf


class BlinnPhong(LightingModel):
    """Blinn-Phong (1977): Phong's highlight through the half vector.

    ``S = H(n.l) * H(n.v) * max(n.h, 0)^shininess`` with
    ``h = normalize(l + v)`` and ``H`` the horizon fade
    (:func:`vislight.models.glsl.horizon`): 0 for a cosine ``<= 0``, 1 from
    ``0.01`` on, a smoothstep between.

    ``H(n.l)`` takes the highlight to 0 continuously at the terminator (a hard
    ``n.l > 0`` cut-off jumps there by ``(n.h)^shininess``). ``H(n.v)`` defines
    ``S`` where ``l + v = 0`` (the half vector is undefined): there
    ``n.l = -n.v``, so one of the two fades is 0, and near it
    ``S <= H(|l + v| / 2)``, so ``S = 0`` is the limit, from every direction.
    ``S`` equals the classic formula wherever ``n.l >= 0.01`` and
    ``n.v >= 0.01`` (and, for ``shininess < 1``, ``n.h >= 0.01``: the power
    is the lobe power ``vl_lobe`` of :func:`vislight.models.glsl.lobe`, as
    in :class:`~vislight.models.phong.Phong`).

    Exact formula (:meth:`exact_specular`): ``max(n.h, 0)^shininess`` where
    ``n.l > 0``, 0 elsewhere (``h`` undefined where ``l + v = 0``); equal to
    ``S`` where ``n.l >= 0.01``, ``n.v >= 0.01`` and, for ``shininess < 1``,
    ``n.h >= 0.01`` (:meth:`exact_region`).

    References
    ----------
    J. F. Blinn, "Models of light reflection for computer synthesized
    pictures", SIGGRAPH 1977.
    """

    name = "blinn-phong"
    label = "Blinn-Phong"
    order = 60
    terms = ("specular",)
    needs = ("view-vector", "half-vector")
    diffuse_model = Lambert
    formula = (
        "S = H(n.l) H(n.v) max(n.h, 0)^shininess  (H: horizon fade; S = 0 where l + v = 0, "
        "its limit)"
    )
    params = (SHININESS,)
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  VlHalf f = vl_half(n, l, v);
  if (f.w <= 0.0) return 0.0;
  return f.w * vl_lobe(dot(n, f.h), u_shininess);
}
"""

    sampling = Sampling(
        "specular",
        """\
vec3 vl_sample(vec3 n, vec3 v, vec2 xi) { return vl_smp_blinn(n, v, u_shininess, xi); }
float vl_sample_pdf(vec3 n, vec3 v, vec3 l) { return vl_smp_blinn_pdf(n, v, u_shininess, l); }
""",
    )

    def sample(self, n, v, xi, p):
        """Half vectors ``(s + 1) / (2 pi) (n.h)^s`` about ``n``, reflected."""
        return smp_blinn(n, v, p["shininess"], xi)

    def sample_pdf(self, n, v, l, p):
        """The density of :meth:`sample` (1/sr)."""
        return smp_blinn_pdf(n, v, p["shininess"], l)

    def specular(self, n, l, v, p):
        """Blinn-Phong's ``S`` in NumPy, the formula of the class docstring."""
        _, _, w, h = vl_half(n, l, v)
        return w * vl_lobe(dot(n, h), p["shininess"])

    def exact_specular(self, n, l, v, p):
        """The classic ``S``, ``max(n.h, 0)^shininess`` where ``n.l > 0`` (0 elsewhere)."""
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
            s = np.maximum(dot(n, h), 0.0) ** p["shininess"]
        return np.where(dot(n, l) > 0, s, 0.0)

    def exact_region(self, n, l, v, p):
        """Where ``S`` is the classic formula: ``n.l``, ``n.v`` (and, for
        ``shininess < 1``, ``n.h``) at least :data:`~vislight.models.glsl.HORIZON`."""
        with np.errstate(all="ignore"):
            h = (l + v) / np.linalg.norm(l + v, axis=-1, keepdims=True)
        lobe_ok = (dot(n, h) >= HORIZON) | (p["shininess"] >= 1)
        # LightingModel's default, named (not super()): BlinnPhongNormalized reuses this method.
        return LightingModel.exact_region(self, n, l, v, p) & lobe_ok
