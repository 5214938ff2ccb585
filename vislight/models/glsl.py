"""GLSL helpers in scope for every model snippet, and their NumPy twins.

The NumPy functions mirror the GLSL ones exactly so that a model's GLSL and
NumPy implementations read the same.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "PRELUDE",
    "HORIZON",
    "dot",
    "vl_pow",
    "reflect",
    "safe_normalize",
    "horizon",
    "lobe",
    "half",
    "tangent",
]

#: Width (in cosine) of the horizon fade :func:`horizon` (``VL_HORIZON``): about 0.57 degrees.
HORIZON = 0.01

#: Declarations prepended to the model snippets.
PRELUDE = """\
const float VL_PI = 3.14159265358979;
const float VL_EPS = 1e-6;
const float VL_HORIZON = 0.01;
// x^e for x >= 0, with 0^0 = 1 and 0^e = 0 for e > 0 (GLSL's pow is undefined at x = 0).
float vl_pow(float x, float e) { return x > 0.0 ? pow(x, e) : (e == 0.0 ? 1.0 : 0.0); }
// normalize(x), or fallback where x is (nearly) the zero vector.
vec3 vl_safe_normalize(vec3 x, vec3 fallback) {
  float len2 = dot(x, x);
  return len2 > 1e-30 ? x * inversesqrt(len2) : fallback;
}
// Horizon fade: 0 for c <= 0, 1 for c >= VL_HORIZON, smoothstep (C1) between.
// Multiplying a term by vl_horizon(n.l) makes it go to 0 continuously at the terminator.
float vl_horizon(float c) {
  float t = clamp(c * (1.0 / VL_HORIZON), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
// max(x, 0)^e for a lobe: for e < 1 and x < VL_HORIZON the power (infinite slope at 0, and
// 0^0 = 1 against 0^e = 0) is replaced by the line through 0 and (VL_HORIZON, VL_HORIZON^e),
// so the result is continuous in x and in e (e = 0 gives min(x / VL_HORIZON, 1)).
float vl_lobe(float x, float e) {
  float c = max(x, 0.0);
  // c^e as c * c^(e - 1), and c * VL_HORIZON^(e - 1) below the horizon: one power either way
  return c * vl_pow(e >= 1.0 ? c : max(c, VL_HORIZON), e - 1.0);
}
// What a half-vector specular lobe starts from: cl = n.l, cv = n.v, the horizon weight
// w = H(n.l) H(n.v) and the half vector h. w is 0 where either cosine is <= 0 (h is then n):
// the term is 0 there, so a snippet returns 0 when w is.
struct VlHalf { float cl; float cv; float w; vec3 h; };
VlHalf vl_half(vec3 n, vec3 l, vec3 v) {
  VlHalf f;
  f.cl = dot(n, l);
  f.cv = dot(n, v);
  if (f.cl <= 0.0 || f.cv <= 0.0) {
    f.w = 0.0;
    f.h = n;
  } else {
    f.w = vl_horizon(f.cl) * vl_horizon(f.cv);
    f.h = vl_safe_normalize(l + v, n);
  }
  return f;
}
// The tangent frame of models that need "tangent-frame": set by the glue before the terms run.
vec3 vl_t = vec3(1.0, 0.0, 0.0);
vec3 vl_b = vec3(0.0, 1.0, 0.0);
// The unit tangent along axis: axis minus its part along n, normalised; where n is (nearly)
// parallel to axis, the same construction with the axis (1, 0, 0), or (0, 0, 1) if n is near that.
vec3 vl_tangent(vec3 n, vec3 axis) {
  vec3 t = axis - n * dot(n, axis);
  if (dot(t, t) < 1e-8) {
    vec3 alt = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 0.0, 1.0);
    t = alt - n * dot(n, alt);
  }
  return normalize(t);
}
"""


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape[-1:] == (3,) and b.shape[-1:] == (3,):
        # The same sum, in the same order, as np.sum(a * b, axis=-1), five times faster.
        return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]
    return np.sum(a * b, axis=-1)


def vl_pow(x, e):
    """``x**e`` for ``x >= 0`` with ``0**0 = 1`` and ``0**e = 0`` for ``e > 0`` (as the GLSL)."""
    x = np.asarray(x, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pos = np.power(np.where(x > 0, x, 1.0), e)
    return np.where(x > 0, pos, np.where(e == 0, 1.0, 0.0))


def reflect(i: np.ndarray, n: np.ndarray) -> np.ndarray:
    """GLSL ``reflect(i, n) = i - 2 (n.i) n``."""
    return i - 2.0 * dot(n, i)[..., None] * n


def safe_normalize(x: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``x / |x|``, or ``fallback`` where ``x`` is (nearly) zero."""
    len2 = dot(x, x)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = x / np.sqrt(np.where(len2 > 1e-30, len2, 1.0))
    return np.where(len2 > 1e-30, unit, np.broadcast_to(fallback, x.shape))


def horizon(c):
    """The horizon fade ``vl_horizon``: 0 for ``c <= 0``, 1 for ``c >= HORIZON``,
    the smoothstep ``t^2 (3 - 2t)`` of ``t = c / HORIZON`` between."""
    t = np.clip(np.asarray(c, dtype=np.float64) * (1.0 / HORIZON), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def lobe(x, e):
    """The lobe power ``vl_lobe``: ``max(x, 0)^e``, except for ``e < 1`` below ``x = HORIZON``
    where it is the line through 0 and ``(HORIZON, HORIZON^e)`` (continuous in ``x`` and ``e``)."""
    c = np.maximum(np.asarray(x, dtype=np.float64), 0.0)
    e = np.asarray(e, dtype=np.float64)
    return np.where((c >= HORIZON) | (e >= 1.0), vl_pow(c, e), c * np.power(HORIZON, e - 1.0))


def half(n: np.ndarray, l: np.ndarray, v: np.ndarray):
    """NumPy twin of ``vl_half``: ``(cl, cv, w, h)`` with ``w = H(n.l) H(n.v)`` (0 where either
    cosine is <= 0) and ``h`` the half vector (``n`` where ``l + v = 0``)."""
    cl, cv = dot(n, l), dot(n, v)
    return cl, cv, horizon(cl) * horizon(cv), safe_normalize(l + v, n)


def tangent(n: np.ndarray, axis) -> np.ndarray:
    """NumPy twin of ``vl_tangent``: the unit tangent along ``axis`` at normals ``n`` (..., 3)."""
    n = np.asarray(n, dtype=np.float64)
    axis = np.broadcast_to(np.asarray(axis, dtype=np.float64), n.shape)
    t = axis - n * dot(n, axis)[..., None]
    alt = np.where((np.abs(n[..., 0]) < 0.9)[..., None], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    t = np.where((dot(t, t) < 1e-8)[..., None], alt - n * dot(n, alt)[..., None], t)
    return t / np.linalg.norm(t, axis=-1, keepdims=True)
