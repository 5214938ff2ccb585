"""BRDF importance sampling: a model's optional sampling routine and the lobes it builds on.

A model may declare how to draw directions that follow its own lobe, as Mitsuba 3's BSDFs do
with ``sample`` and ``pdf``; the environment's Monte Carlo
(:mod:`vislight.shaders.environment`) then draws one of its two directions per sample from it
and combines it with the environment's own by multiple importance sampling (the power
heuristic). Models that declare nothing are lit as before (cosine-weighted directions, the
balance heuristic).

The declaration
---------------
``sampling = Sampling(term=..., glsl=..., share=...)`` on the model class, and two NumPy
methods, the twins of the GLSL functions:

``glsl``
    Defines ``vec3 vl_sample(vec3 n, vec3 v, vec2 xi)``: a unit direction towards the light
    drawn from the two uniform numbers ``xi`` in ``[0, 1)^2`` (``vec3(0.0)`` where it draws
    none: the sample adds nothing), and ``float vl_sample_pdf(vec3 n, vec3 v, vec3 l)``: the
    probability density over solid angle (1/sr) with which ``vl_sample`` draws ``l``; finite
    and ``>= 0`` everywhere (0 where it never draws ``l``). It may read the model's parameter
    uniforms and the helpers below (:data:`SAMPLING_GLSL`, in scope before it); like the
    model's snippet it declares no uniform.
``sample(self, n, v, xi, p)`` and ``sample_pdf(self, n, v, l, p)``
    The same in NumPy: ``n, v, l`` ``(..., 3)`` float64 unit vectors, ``xi`` ``(..., 2)``,
    ``p`` the parameter values; directions ``(..., 3)`` and densities ``(...)``.
``term``
    The term the sampler follows, ``"specular"`` or ``"diffuse"``: a sampler of the specular
    term is used only where that term is compiled (``ks > 0``).
``share``
    The fraction of the environment's BRDF samples drawn from ``vl_sample``; the others are
    cosine-weighted about the normal (they catch the diffuse term). The density the MIS weights
    use is the mixture ``share * vl_sample_pdf + (1 - share) * cos / pi``. ``share = 1``: the
    sampler covers the whole BRDF itself (the measured model's proxy mixes its own cosine part).

The sampler need not follow the BRDF exactly; its density must be exact: :func:`check_sampler`
(what ``tests/models/test_sampling.py`` runs on every built-in one; a plugin's test calls it
too) checks that it integrates to at most 1 (to 1 where every draw is a direction) and matches
the histogram of its draws (a chi-square test, as Mitsuba 3's test suite does), with no NaN;
the tests also check that the GPU draws what NumPy draws.

The lobes
---------
Helpers shared by the built-in samplers, in GLSL (:data:`SAMPLING_GLSL`) and NumPy (the
functions of the same names without ``vl_``):

- ``vl_smp_cosine(n, xi)``, ``vl_smp_cosine_pdf(n, l)``: ``cos / pi`` about ``n``.
- ``vl_smp_power(a, e, xi)``, ``vl_smp_power_pdf(a, e, l)``: ``(e + 1) / (2 pi) cos^e`` about
  the axis ``a`` (Phong's lobe about the mirror direction; Blinn-Phong's half vector).
- ``vl_smp_blinn(n, v, e, xi)``, ``vl_smp_blinn_pdf(n, v, e, l)``: half vectors of the power
  lobe about ``n``, reflected (Blinn-Phong).
- ``vl_smp_half_pdf(v, h, ph)``: a half-vector density ``ph`` turned into the density of
  ``l = reflect(-v, h)``, ``ph / (4 v.h)`` (0 where ``v.h <= 0``).
- ``vl_smp_ggx_vndf(n, v, a, xi)``, ``vl_smp_ggx_vndf_pdf(n, v, a, l)``: GGX's distribution of
  visible normals (Heitz 2018), ``G1(v) D(h) / (4 n.v)`` over ``l``.
- ``vl_smp_ggx(n, v, a, xi)``, ``vl_smp_ggx_pdf(n, v, a, l)``: GGX's ``D(h) cos(theta_h)``.
- ``vl_smp_beckmann(n, v, a, xi)``, ``vl_smp_beckmann_pdf(n, v, a, l)``: Beckmann's
  ``D(h) cos(theta_h)``, which is also Ward's (1992) half-vector density
  ``exp(-tan^2 / a^2) / (pi a^2 cos^3)``.

References
----------
E. Heitz, "Sampling the GGX Distribution of Visible Normals", JCGT 7(4), 2018. B. Walter et al.,
"Microfacet models for refraction through rough surfaces", EGSR 2007. G. J. Ward, "Measuring and
modeling anisotropic reflection", SIGGRAPH 1992. E. Veach, L. Guibas, "Optimally combining
sampling techniques for Monte Carlo rendering", SIGGRAPH 1995.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .schema import SchemaError

__all__ = [
    "Sampling",
    "SAMPLING_GLSL",
    "SAMPLING_TERMS",
    "check_sampling",
    "smp_cosine",
    "smp_cosine_pdf",
    "smp_power",
    "smp_power_pdf",
    "smp_half_pdf",
    "smp_blinn",
    "smp_blinn_pdf",
    "smp_ggx_vndf",
    "smp_ggx_vndf_pdf",
    "smp_ggx",
    "smp_ggx_pdf",
    "smp_beckmann",
    "smp_beckmann_pdf",
    "mixture_sample",
    "mixture_pdf",
    "check_sampler",
]

#: The terms a sampler may follow.
SAMPLING_TERMS = ("diffuse", "specular")


@dataclass(frozen=True)
class Sampling:
    """A model's sampling routine (see the module docstring).

    Parameters
    ----------
    term : str
        The term it follows (:data:`SAMPLING_TERMS`).
    glsl : str
        Defines ``vl_sample`` and ``vl_sample_pdf``.
    share : float
        The fraction of BRDF samples drawn from it (the rest cosine-weighted), in ``(0, 1]``.
    """

    term: str
    glsl: str
    share: float = 0.5


_SAMPLE = re.compile(r"\bvec3\s+vl_sample\s*\(\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*,\s*vec2\s+\w+\s*\)")
_PDF = re.compile(
    r"\bfloat\s+vl_sample_pdf\s*\(\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*\)"
)


def check_sampling(cls, name: str) -> None:
    """Refuse a bad ``sampling`` declaration of model class ``cls`` (a
    :class:`~vislight.models.schema.SchemaError` naming the model and the problem)."""
    s = cls.__dict__.get("sampling", None)
    if s is None:
        return
    if not isinstance(s, Sampling):
        raise SchemaError(f"model {name!r}: sampling must be a vislight Sampling, got {s!r}")
    if s.term not in SAMPLING_TERMS or s.term not in cls.supplied_terms():
        raise SchemaError(
            f"model {name!r}: sampling.term must be one of its terms {cls.supplied_terms()!r}, "
            f"got {s.term!r}"
        )
    if not (isinstance(s.share, (int, float)) and 0.0 < float(s.share) <= 1.0):
        raise SchemaError(f"model {name!r}: sampling.share must be in (0, 1], got {s.share!r}")
    code = re.sub(r"//[^\n]*|/\*.*?\*/", " ", s.glsl, flags=re.DOTALL)
    if re.search(r"\buniform\b", code):
        raise SchemaError(f"model {name!r}: the sampling GLSL declares a uniform")
    if not _SAMPLE.search(code) or not _PDF.search(code):
        raise SchemaError(
            f"model {name!r}: the sampling GLSL must define 'vec3 vl_sample(vec3 n, vec3 v, "
            "vec2 xi)' and 'float vl_sample_pdf(vec3 n, vec3 v, vec3 l)'"
        )
    for method in ("sample", "sample_pdf"):
        if not callable(getattr(cls, method, None)):
            raise SchemaError(f"model {name!r}: declares sampling but no NumPy method {method!r}")


SAMPLING_GLSL = """\
// vislight sampling helpers (vislight.models.sampling): directions and their densities (1/sr)
void vl_smp_frame(vec3 a, out vec3 t, out vec3 b) {
  vec3 o = abs(a.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  t = normalize(cross(o, a));
  b = cross(a, t);
}
// the unit direction at cosine c and azimuth phi about the unit axis a
vec3 vl_smp_around(vec3 a, float c, float phi) {
  vec3 t, b;
  vl_smp_frame(a, t, b);
  float s = sqrt(max(1.0 - c * c, 0.0));
  return normalize(t * (s * cos(phi)) + b * (s * sin(phi)) + a * c);
}
vec3 vl_smp_cosine(vec3 n, vec2 xi) {
  return vl_smp_around(n, sqrt(max(1.0 - xi.x, 0.0)), 2.0 * VL_PI * xi.y);
}
float vl_smp_cosine_pdf(vec3 n, vec3 l) { return max(dot(n, l), 0.0) * (1.0 / VL_PI); }
vec3 vl_smp_power(vec3 a, float e, vec2 xi) {
  float c = exp(log(max(1.0 - xi.x, 1e-30)) / (e + 1.0));
  return vl_smp_around(a, c, 2.0 * VL_PI * xi.y);
}
float vl_smp_power_pdf(vec3 a, float e, vec3 l) {
  float c = dot(a, l);
  return c > 0.0 ? (e + 1.0) * (0.5 / VL_PI) * exp(e * log(c)) : 0.0;
}
vec3 vl_smp_reflect(vec3 v, vec3 h) { return 2.0 * dot(v, h) * h - v; }
float vl_smp_half_pdf(vec3 v, vec3 h, float ph) {
  float vh = dot(v, h);
  return vh > 0.0 ? ph / (4.0 * vh) : 0.0;
}
// half vectors (e + 1) / (2 pi) (n.h)^e about n, reflected (Blinn-Phong's lobe)
vec3 vl_smp_blinn(vec3 n, vec3 v, float e, vec2 xi) {
  vec3 h = vl_smp_power(n, e, xi);
  return dot(v, h) > 0.0 ? normalize(vl_smp_reflect(v, h)) : vec3(0.0);
}
float vl_smp_blinn_pdf(vec3 n, vec3 v, float e, vec3 l) {
  vec3 hs = l + v;
  if (dot(hs, hs) < 1e-20) return 0.0;
  vec3 h = normalize(hs);
  return vl_smp_half_pdf(v, h, vl_smp_power_pdf(n, e, h));
}
vec3 vl_smp_ggx_vndf(vec3 n, vec3 v, float a, vec2 xi) {
  vec3 t, b;
  vl_smp_frame(n, t, b);
  vec3 ve = vec3(dot(v, t), dot(v, b), dot(v, n));
  if (ve.z <= 0.0) return vec3(0.0);
  vec3 vh = normalize(vec3(a * ve.x, a * ve.y, ve.z));
  float len2 = vh.x * vh.x + vh.y * vh.y;
  vec3 t1 = len2 > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(len2) : vec3(1.0, 0.0, 0.0);
  vec3 t2 = cross(vh, t1);
  float r = sqrt(xi.x), phi = 2.0 * VL_PI * xi.y;
  float p1 = r * cos(phi), p2 = r * sin(phi);
  float s = 0.5 * (1.0 + vh.z);
  p2 = (1.0 - s) * sqrt(max(1.0 - p1 * p1, 0.0)) + s * p2;
  vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(1.0 - p1 * p1 - p2 * p2, 0.0)) * vh;
  vec3 m = normalize(vec3(a * nh.x, a * nh.y, max(nh.z, 0.0)));
  vec3 h = t * m.x + b * m.y + n * m.z;
  return dot(v, h) > 0.0 ? normalize(vl_smp_reflect(v, h)) : vec3(0.0);
}
float vl_smp_ggx_d(float c, float a) {
  float a2 = a * a;
  float k = c * c * (a2 - 1.0) + 1.0;
  return c > 0.0 ? a2 / (VL_PI * k * k) : 0.0;
}
float vl_smp_ggx_vndf_pdf(vec3 n, vec3 v, float a, vec3 l) {
  float cv = dot(n, v);
  vec3 hs = l + v;
  if (cv <= 0.0 || dot(hs, hs) < 1e-20) return 0.0;
  vec3 h = normalize(hs);
  if (dot(v, h) <= 0.0) return 0.0;
  return vl_smp_ggx_d(dot(n, h), a) / (2.0 * (cv + sqrt(a * a + (1.0 - a * a) * cv * cv)));
}
vec3 vl_smp_ggx(vec3 n, vec3 v, float a, vec2 xi) {
  float c = sqrt(max((1.0 - xi.x) / (1.0 + (a * a - 1.0) * xi.x), 0.0));
  vec3 h = vl_smp_around(n, c, 2.0 * VL_PI * xi.y);
  return dot(v, h) > 0.0 ? normalize(vl_smp_reflect(v, h)) : vec3(0.0);
}
float vl_smp_ggx_pdf(vec3 n, vec3 v, float a, vec3 l) {
  vec3 hs = l + v;
  if (dot(hs, hs) < 1e-20) return 0.0;
  vec3 h = normalize(hs);
  float c = dot(n, h);
  return vl_smp_half_pdf(v, h, vl_smp_ggx_d(c, a) * max(c, 0.0));
}
vec3 vl_smp_beckmann(vec3 n, vec3 v, float a, vec2 xi) {
  float t2 = -a * a * log(max(1.0 - xi.x, 1e-30));
  vec3 h = vl_smp_around(n, inversesqrt(1.0 + t2), 2.0 * VL_PI * xi.y);
  return dot(v, h) > 0.0 ? normalize(vl_smp_reflect(v, h)) : vec3(0.0);
}
float vl_smp_beckmann_pdf(vec3 n, vec3 v, float a, vec3 l) {
  vec3 hs = l + v;
  if (dot(hs, hs) < 1e-20) return 0.0;
  vec3 h = normalize(hs);
  float c = dot(n, h);
  if (c <= 0.0) return 0.0;
  vec3 x = cross(n, h);
  float a2 = a * a;
  float ph = exp(-dot(x, x) / (c * c * a2)) / (VL_PI * a2 * c * c * c);
  return vl_smp_half_pdf(v, h, ph);
}
"""


# ----------------------------------------------------------------------
# NumPy twins
def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _normalize(x):
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, x / np.where(n > 0, n, 1.0), 0.0)


def _frame(a):
    o = np.where((np.abs(a[..., 0]) < 0.9)[..., None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    t = _normalize(np.cross(o, a))
    return t, np.cross(a, t)


def _around(a, c, phi):
    t, b = _frame(a)
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    return _normalize(t * (s * np.cos(phi))[..., None] + b * (s * np.sin(phi))[..., None]
                      + a * c[..., None])  # fmt: skip


def _reflect(v, h):
    return 2.0 * _dot(v, h)[..., None] * h - v


def _prep(*arrays):
    out = [np.asarray(a, dtype=np.float64) for a in arrays]
    shape = np.broadcast_shapes(*(a.shape[:-1] for a in out))
    return [np.broadcast_to(a, shape + a.shape[-1:]) for a in out]


def smp_cosine(n, xi):
    """NumPy twin of ``vl_smp_cosine``: directions ``cos / pi`` about ``n``."""
    n, xi = _prep(n, xi)
    return _around(n, np.sqrt(np.maximum(1.0 - xi[..., 0], 0.0)), 2 * math.pi * xi[..., 1])


def smp_cosine_pdf(n, l):
    """NumPy twin of ``vl_smp_cosine_pdf``: ``max(n.l, 0) / pi``."""
    n, l = _prep(n, l)
    return np.maximum(_dot(n, l), 0.0) / math.pi


def smp_power(a, e, xi):
    """NumPy twin of ``vl_smp_power``: directions ``(e + 1) / (2 pi) cos^e`` about ``a``."""
    a, xi = _prep(a, xi)
    c = np.exp(np.log(np.maximum(1.0 - xi[..., 0], 1e-30)) / (e + 1.0))
    return _around(a, c, 2 * math.pi * xi[..., 1])


def smp_power_pdf(a, e, l):
    """NumPy twin of ``vl_smp_power_pdf``."""
    a, l = _prep(a, l)
    c = _dot(a, l)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(
            c > 0, (e + 1.0) / (2 * math.pi) * np.exp(e * np.log(np.maximum(c, 1e-300))), 0.0
        )


def smp_half_pdf(v, h, ph):
    """NumPy twin of ``vl_smp_half_pdf``: ``ph / (4 v.h)``, 0 where ``v.h <= 0``."""
    vh = _dot(v, h)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(vh > 0, ph / (4.0 * np.where(vh > 0, vh, 1.0)), 0.0)


def _valid_reflect(v, h):
    ok = _dot(v, h) > 0
    return np.where(ok[..., None], _normalize(_reflect(v, h)), 0.0)


def smp_blinn(n, v, e, xi):
    """NumPy twin of ``vl_smp_blinn``: half vectors ``(e + 1) / (2 pi) (n.h)^e``, reflected."""
    n, v, xi = _prep(n, v, xi)
    return _valid_reflect(v, smp_power(n, e, xi))


def smp_blinn_pdf(n, v, e, l):
    """NumPy twin of ``vl_smp_blinn_pdf``."""
    n, v, l = _prep(n, v, l)
    h, ok = _half(l, v)
    return np.where(ok, smp_half_pdf(v, h, smp_power_pdf(n, e, h)), 0.0)


def smp_ggx_vndf(n, v, a, xi):
    """NumPy twin of ``vl_smp_ggx_vndf`` (Heitz 2018), zero vectors where ``n.v <= 0``."""
    n, v, xi = _prep(n, v, xi)
    t, b = _frame(n)
    ve = np.stack([_dot(v, t), _dot(v, b), _dot(v, n)], axis=-1)
    vh = _normalize(ve * [a, a, 1.0])
    len2 = vh[..., 0] ** 2 + vh[..., 1] ** 2
    safe = np.where(len2 > 0, len2, 1.0)
    perp = np.stack([-vh[..., 1], vh[..., 0], np.zeros_like(len2)], -1) / np.sqrt(safe)[..., None]
    t1 = np.where((len2 > 0)[..., None], perp, [1.0, 0.0, 0.0])
    t2 = np.cross(vh, t1)
    r, phi = np.sqrt(xi[..., 0]), 2 * math.pi * xi[..., 1]
    p1, p2 = r * np.cos(phi), r * np.sin(phi)
    s = 0.5 * (1.0 + vh[..., 2])
    p2 = (1.0 - s) * np.sqrt(np.maximum(1.0 - p1 * p1, 0.0)) + s * p2
    nh = (p1[..., None] * t1 + p2[..., None] * t2
          + np.sqrt(np.maximum(1.0 - p1 * p1 - p2 * p2, 0.0))[..., None] * vh)  # fmt: skip
    m = _normalize(np.stack([a * nh[..., 0], a * nh[..., 1], np.maximum(nh[..., 2], 0.0)], -1))
    h = t * m[..., :1] + b * m[..., 1:2] + n * m[..., 2:]
    out = _valid_reflect(v, h)
    return np.where((ve[..., 2] > 0)[..., None], out, 0.0)


def _ggx_d(c, a):
    a2 = a * a
    k = c * c * (a2 - 1.0) + 1.0
    return np.where(c > 0, a2 / (math.pi * k * k), 0.0)


def _half(l, v):
    hs = l + v
    ok = _dot(hs, hs) >= 1e-20
    return _normalize(hs), ok


def smp_ggx_vndf_pdf(n, v, a, l):
    """NumPy twin of ``vl_smp_ggx_vndf_pdf``: ``D(h) / (2 (n.v + sqrt(a^2 + (1 - a^2) n.v^2)))``
    (``G1(v) D(h) / (4 n.v)``) where ``n.v > 0`` and ``v.h > 0``, else 0."""
    n, v, l = _prep(n, v, l)
    cv = _dot(n, v)
    h, ok = _half(l, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = _ggx_d(_dot(n, h), a) / (2.0 * (cv + np.sqrt(a * a + (1.0 - a * a) * cv * cv)))
    return np.where(ok & (cv > 0) & (_dot(v, h) > 0), p, 0.0)


def smp_ggx(n, v, a, xi):
    """NumPy twin of ``vl_smp_ggx``: half vectors ``D(h) cos(theta_h)``, reflected."""
    n, v, xi = _prep(n, v, xi)
    u = xi[..., 0]
    c = np.sqrt(np.maximum((1.0 - u) / (1.0 + (a * a - 1.0) * u), 0.0))
    return _valid_reflect(v, _around(n, c, 2 * math.pi * xi[..., 1]))


def smp_ggx_pdf(n, v, a, l):
    """NumPy twin of ``vl_smp_ggx_pdf``."""
    n, v, l = _prep(n, v, l)
    h, ok = _half(l, v)
    c = _dot(n, h)
    return np.where(ok, smp_half_pdf(v, h, _ggx_d(c, a) * np.maximum(c, 0.0)), 0.0)


def smp_beckmann(n, v, a, xi):
    """NumPy twin of ``vl_smp_beckmann``: half vectors ``D(h) cos(theta_h)`` (Beckmann; Ward's
    sampling), reflected."""
    n, v, xi = _prep(n, v, xi)
    t2 = -a * a * np.log(np.maximum(1.0 - xi[..., 0], 1e-30))
    return _valid_reflect(v, _around(n, 1.0 / np.sqrt(1.0 + t2), 2 * math.pi * xi[..., 1]))


def smp_beckmann_pdf(n, v, a, l):
    """NumPy twin of ``vl_smp_beckmann_pdf``: ``exp(-tan^2 / a^2) / (pi a^2 cos^3)`` of the half
    vector, over ``l``."""
    n, v, l = _prep(n, v, l)
    h, ok = _half(l, v)
    c = _dot(n, h)
    x = np.cross(n, h)
    a2 = a * a
    with np.errstate(divide="ignore", invalid="ignore", under="ignore", over="ignore"):
        cs = np.where(c > 0, c, 1.0)
        ph = np.where(c > 0, np.exp(-_dot(x, x) / (cs * cs * a2)) / (math.pi * a2 * cs**3), 0.0)
    return np.where(ok, smp_half_pdf(v, h, ph), 0.0)


# ----------------------------------------------------------------------
# The environment's BRDF strategy (NumPy twin of the shader's)
def mixture_sample(model, n, v, xi, p):
    """The environment's BRDF sample of ``model`` (a class with a ``sampling``): with
    probability ``share`` its own ``sample`` (``xi.x`` stretched to ``[0, 1)``), else
    cosine-weighted about ``n``."""
    n, v, xi = _prep(n, v, xi)
    s = float(model.sampling.share)
    lobe = xi[..., 0] < s
    x0 = np.where(lobe, xi[..., 0] / s, (xi[..., 0] - s) / max(1.0 - s, 1e-30))
    xs = np.stack([np.clip(x0, 0.0, 1.0 - 1e-12), xi[..., 1]], axis=-1)
    a = model().sample(n, v, xs, p)
    b = smp_cosine(n, xs)
    return np.where(lobe[..., None], a, b)


def mixture_pdf(model, n, v, l, p):
    """The density of :func:`mixture_sample`: ``share * sample_pdf + (1 - share) cos / pi``."""
    s = float(model.sampling.share)
    out = s * model().sample_pdf(*_prep(n, v, l), p)
    if s < 1.0:
        out = out + (1.0 - s) * smp_cosine_pdf(n, l)
    return out


# ----------------------------------------------------------------------
# Checks a sampler must pass (what tests/models/test_sampling.py runs on every built-in one)
def _chi2_p(stat: float, dof: int) -> float:
    """Upper tail of the chi-square distribution with ``dof`` degrees (Wilson-Hilferty)."""
    z = ((stat / dof) ** (1 / 3) - (1 - 2 / (9 * dof))) / math.sqrt(2 / (9 * dof))
    return 0.5 * math.erfc(z / math.sqrt(2))


def _view(theta: float) -> np.ndarray:
    return np.array([math.sin(theta), 0.0, math.cos(theta)])


def check_sampler(
    model, params=None, views=(0.0, 0.7, 1.35), draws: int = 200_000, seed: int = 0
) -> list[str]:
    """The problems of a model's sampler, NumPy only (empty: it passes).

    For each view angle in ``views`` (radians from the normal ``+z``): the density is finite
    and ``>= 0`` and integrates (midpoint rule, 800 x 800 over the sphere) to the fraction of
    draws that are directions (1 at normal incidence); the histogram of ``draws`` directions
    over a 16 x 32 grid of the upper hemisphere in ``(cos theta, phi)`` matches the density
    integrated per bin (a chi-square test at significance 1e-3, bins expected below 5 pooled,
    as Mitsuba 3's ``ChiSquareTest``; none drawn where the density has no mass); grazing and
    back-facing views, ``l = -v`` and ``xi`` at its ends give no NaN. Lobes narrower than
    about 2 degrees are below the grids' resolution.

    Parameters
    ----------
    model : LightingModel subclass
        With a ``sampling`` declaration.
    params : dict, optional
        Parameter values (defaults fill the rest).
    views : sequence of float
        View angles.
    draws : int
        Draws per view for the histogram.
    seed : int
        Of the uniform numbers.

    Returns
    -------
    list of str
        One line per problem.
    """
    p = model.resolve(params)
    m = model()
    n = np.array([0.0, 0.0, 1.0])
    rng = np.random.default_rng(seed)
    out: list[str] = []
    rows = 400
    c = 1.0 - (np.arange(2 * rows) + 0.5) / rows
    ph = (np.arange(2 * rows) + 0.5) / (2 * rows) * 2 * math.pi
    cc, pp = np.meshgrid(c, ph, indexing="ij")
    ss = np.sqrt(1 - cc * cc)
    sphere = np.stack([ss * np.cos(pp), ss * np.sin(pp), cc], -1).reshape(-1, 3)
    dw = (1.0 / rows) * (2 * math.pi / (2 * rows))
    for theta in views:
        v = _view(theta)
        pdf = m.sample_pdf(n, v, sphere, p)
        if not (np.isfinite(pdf).all() and (pdf >= 0).all()):
            out.append(f"view {theta:g}: the density is negative or not finite")
            continue
        total = float(pdf.sum() * dw)
        ls = m.sample(n, v, rng.random((draws, 2)), p)
        if not np.isfinite(ls).all():
            out.append(f"view {theta:g}: a drawn direction is not finite")
            continue
        ok = np.linalg.norm(ls, axis=-1) > 0.5
        if abs(total - ok.mean()) > 0.02 or (theta == 0.0 and abs(total - 1.0) > 0.02):
            out.append(f"view {theta:g}: the density integrates to {total:.4f}, "
                       f"{ok.mean():.4f} of the draws are directions")  # fmt: skip
        out += _histogram_problems(m, p, n, v, theta, ls[ok & (ls[:, 2] > 0)], draws)
    out += _nan_problems(model, p, n)
    return out


def _histogram_problems(m, p, n, v, theta, dd, draws) -> list[str]:
    rows, cols, kr, kc = 16, 32, 32, 12
    ci = np.clip(((1 - dd[:, 2]) * rows).astype(int), 0, rows - 1)
    phi = np.arctan2(dd[:, 1], dd[:, 0]) % (2 * math.pi)
    pi = np.clip(phi / (2 * math.pi) * cols, 0, cols - 1).astype(int)
    observed = np.bincount(ci * cols + pi, minlength=rows * cols).astype(float)
    fr, fc = rows * kr, cols * kc
    c = 1 - (np.arange(fr) + 0.5) / fr
    ph = (np.arange(fc) + 0.5) / fc * 2 * math.pi
    cc, pp = np.meshgrid(c, ph, indexing="ij")
    s = np.sqrt(1 - cc * cc)
    d = np.stack([s * np.cos(pp), s * np.sin(pp), cc], -1).reshape(-1, 3)
    dens = m.sample_pdf(n, v, d, p).reshape(fr, fc) * (1 / fr) * (2 * math.pi / fc)
    expected = dens.reshape(rows, kr, cols, kc).sum(axis=(1, 3)).reshape(-1) * draws
    if observed[expected < 1e-9 * draws].sum() > 1e-4 * draws:
        return [f"view {theta:g}: directions drawn where the density has no mass"]
    order = np.argsort(expected)
    small = np.cumsum(expected[order]) < 25
    pool, keep = order[small], order[~small]
    keep = keep[expected[keep] >= 5]
    if len(keep) < 2:
        return []
    stat = float(((observed[keep] - expected[keep]) ** 2 / expected[keep]).sum())
    e_pool, o_pool = expected[pool].sum(), observed[pool].sum()
    if e_pool > 0:
        stat += (o_pool - e_pool) ** 2 / e_pool
    p_value = _chi2_p(stat, len(keep))
    if p_value < 1e-3:
        return [f"view {theta:g}: the draws' histogram does not match the density "
                f"(chi-square {stat:.1f}, {len(keep)} bins, p = {p_value:.2g})"]  # fmt: skip
    return []


def _nan_problems(model, p, n) -> list[str]:
    m = model()
    v = np.array([_view(t) for t in (0.0, 1.5707, 1.5708, 2.0, math.pi)])
    xi = np.array([[0.0, 0.0], [1 - 1e-12, 0.5], [0.5, 1 - 1e-12], [1e-12, 0.25], [0.3, 0.7]])
    for x in xi:
        x2 = np.broadcast_to(x, (len(v), 2))
        d = m.sample(n, v, x2, p)
        if not np.isfinite(d).all():
            return [f"xi {x.tolist()}: a drawn direction is not finite at a grazing view"]
        for l in (d, -v, v, np.broadcast_to(n, v.shape)):
            pdf = m.sample_pdf(n, v, l, p)
            if not (np.isfinite(pdf).all() and (pdf >= 0).all()):
                return [f"xi {x.tolist()}: the density is not finite or negative at a grazing view"]
            if not np.isfinite(mixture_pdf(model, n, v, l, p)).all():
                return ["the environment's mixture density is not finite"]
        if not np.isfinite(mixture_sample(model, n, v, x2, p)).all():
            return ["the environment's mixture draws a direction that is not finite"]
    return []
