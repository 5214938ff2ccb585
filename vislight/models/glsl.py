"""GLSL helpers in scope for every model snippet, and their NumPy twins.

The NumPy functions mirror the GLSL ones exactly so that a model's GLSL and
NumPy implementations read the same.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PRELUDE", "dot", "vl_pow", "reflect", "safe_normalize"]

#: Declarations prepended to the model snippets.
PRELUDE = """\
const float VL_PI = 3.14159265358979;
const float VL_EPS = 1e-6;
// x^e for x >= 0, with 0^0 = 1 and 0^e = 0 for e > 0 (GLSL's pow is undefined at x = 0).
float vl_pow(float x, float e) { return x > 0.0 ? pow(x, e) : (e == 0.0 ? 1.0 : 0.0); }
// normalize(x), or fallback where x is (nearly) the zero vector.
vec3 vl_safe_normalize(vec3 x, vec3 fallback) {
  float len2 = dot(x, x);
  return len2 > 1e-30 ? x * inversesqrt(len2) : fallback;
}
"""


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis."""
    return np.sum(np.asarray(a) * np.asarray(b), axis=-1)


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
