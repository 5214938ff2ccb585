"""GLSL helpers in scope for every model snippet, and their NumPy twins.

:data:`PRELUDE` is prepended to every model's GLSL: the constants ``VL_PI``, ``VL_EPS`` and
``VL_HORIZON``, the struct ``VlHalf`` and the functions ``vl_pow``, ``vl_safe_normalize``,
``vl_horizon``, ``vl_lobe``, ``vl_half`` and ``vl_tangent`` (and the tangent-frame globals
``vl_t``, ``vl_b``). Each function has a NumPy twin here of the same name that gives the same
values everywhere, edge cases included (cosines <= 0, zero vectors, grazing angles), up to
float32 rounding on the GPU; ``tests/models/test_prelude.py`` compares them on the GPU. GLSL's
own ``dot`` and ``reflect`` have the twins :func:`dot` and :func:`reflect`.

The NumPy functions take float64 arrays of vectors ``(..., 3)`` (or scalars and arrays of
cosines) and broadcast like NumPy operators. The names without the ``vl_`` prefix
(``half``, ``horizon``, ``lobe``, ``safe_normalize``, ``tangent``) are aliases kept for
plugins written before the twins were named like the GLSL.

Examples
--------
>>> import numpy as np
>>> from vislight.models.glsl import vl_half, vl_lobe, dot
>>> n = np.array([0.0, 0.0, 1.0]); l = np.array([0.6, 0.0, 0.8]); v = np.array([-0.6, 0.0, 0.8])
>>> f = vl_half(n, l, v)
>>> float(f.w), f.h.tolist(), round(float(vl_lobe(dot(n, f.h), 8.0)), 6)
(1.0, [0.0, 0.0, 1.0], 1.0)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "PRELUDE",
    "HORIZON",
    "VlHalf",
    "dot",
    "reflect",
    "vl_pow",
    "vl_safe_normalize",
    "vl_horizon",
    "vl_lobe",
    "vl_half",
    "vl_tangent",
    # the names before the twins were named like the GLSL (kept for existing plugins)
    "safe_normalize",
    "horizon",
    "lobe",
    "half",
    "tangent",
]

#: Width (in cosine) of the horizon fade :func:`vl_horizon` (``VL_HORIZON``): about 0.57 degrees.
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
    """Dot product over the last axis: the twin of GLSL's ``dot``.

    Parameters
    ----------
    a, b : array_like
        Vectors ``(..., k)``; they broadcast against each other.

    Returns
    -------
    numpy.ndarray
        ``sum(a * b, axis=-1)``, shape ``(...)``.
    """
    a, b = np.asarray(a), np.asarray(b)
    if a.shape[-1:] == (3,) and b.shape[-1:] == (3,):
        # The same sum, in the same order, as np.sum(a * b, axis=-1), five times faster.
        return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]
    return np.sum(a * b, axis=-1)


def reflect(i: np.ndarray, n: np.ndarray) -> np.ndarray:
    """GLSL's ``reflect(i, n) = i - 2 (n.i) n``.

    Parameters
    ----------
    i : numpy.ndarray
        Incident vectors ``(..., 3)`` (pointing towards the surface, as in GLSL: pass ``-l``
        to mirror the direction towards the light).
    n : numpy.ndarray
        Unit normals ``(..., 3)``.

    Returns
    -------
    numpy.ndarray
        The mirrored vectors ``(..., 3)``.
    """
    return i - 2.0 * dot(n, i)[..., None] * n


def vl_pow(x, e):
    """``vl_pow(x, e)``: ``x^e`` for ``x > 0``; at ``x <= 0``, 1 if ``e == 0`` else 0.

    GLSL's ``pow`` is undefined for ``x <= 0``; ``vl_pow`` defines it as the limit from
    ``x > 0`` of a non-negative base: ``0^0 = 1`` and ``0^e = 0`` for ``e != 0`` (also for
    ``e < 0``, where the limit would be infinite). A negative ``x`` counts as 0.

    Parameters
    ----------
    x, e : float or array_like
        Base and exponent; they broadcast.

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape of ``x`` and ``e``.

    Examples
    --------
    >>> vl_pow([0.0, 0.0, -1.0, 4.0], [0.0, 2.0, 2.0, 0.5]).tolist()
    [1.0, 0.0, 0.0, 2.0]
    """
    x = np.asarray(x, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pos = np.power(np.where(x > 0, x, 1.0), e)
    return np.where(x > 0, pos, np.where(e == 0, 1.0, 0.0))


def vl_safe_normalize(x: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``vl_safe_normalize(x, fallback)``: ``x / |x|``, or ``fallback`` where ``|x|^2 <= 1e-30``.

    Parameters
    ----------
    x : numpy.ndarray
        Vectors ``(..., 3)``.
    fallback : array_like
        What a (nearly) zero ``x`` gives, broadcast to ``x``'s shape; returned as given
        (not normalised).

    Returns
    -------
    numpy.ndarray
        ``(..., 3)``.

    Examples
    --------
    >>> vl_safe_normalize(np.array([[3.0, 0.0, 4.0], [0.0, 0.0, 0.0]]), [0.0, 0.0, 1.0]).tolist()
    [[0.6, 0.0, 0.8], [0.0, 0.0, 1.0]]
    """
    len2 = dot(x, x)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = x / np.sqrt(np.where(len2 > 1e-30, len2, 1.0))
    return np.where(len2 > 1e-30, unit, np.broadcast_to(fallback, np.shape(unit)))


def vl_horizon(c):
    """``vl_horizon(c)``: the horizon fade, 0 for ``c <= 0``, 1 for ``c >= HORIZON``.

    Between, the smoothstep ``t^2 (3 - 2t)`` of ``t = c / HORIZON`` (C1: value and slope
    continuous). A term multiplied by ``vl_horizon(n.l)`` goes to 0 continuously at the
    terminator instead of jumping there.

    Parameters
    ----------
    c : float or array_like
        A cosine (``n.l``, ``n.v``).

    Returns
    -------
    numpy.ndarray
        float64 in ``[0, 1]``, ``c``'s shape.

    Examples
    --------
    >>> vl_horizon([-0.5, 0.0, 0.005, 0.01, 0.7]).tolist()
    [0.0, 0.0, 0.5, 1.0, 1.0]
    """
    t = np.clip(np.asarray(c, dtype=np.float64) * (1.0 / HORIZON), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def vl_lobe(x, e):
    """``vl_lobe(x, e)``: the lobe power ``max(x, 0)^e``, without an infinite slope at 0.

    For ``e >= 1``, or ``x >= HORIZON``, it is ``max(x, 0)^e`` (so 0 for ``x <= 0``). For
    ``e < 1`` and ``x < HORIZON`` the power (whose slope is infinite at 0, and which jumps
    from ``0^0 = 1`` to ``0^e = 0``) is replaced by the line through 0 and
    ``(HORIZON, HORIZON^e)``: ``max(x, 0) * HORIZON^(e - 1)``. The result is continuous in
    ``x`` and in ``e``; ``e = 0`` gives ``min(max(x, 0) / HORIZON, 1)``.

    Parameters
    ----------
    x : float or array_like
        A cosine (``n.h``, ``r.v``).
    e : float or array_like
        The exponent (``>= 0``).

    Returns
    -------
    numpy.ndarray
        float64, the broadcast shape of ``x`` and ``e``.

    Examples
    --------
    >>> vl_lobe([-0.2, 0.0, 0.005, 0.25], 0.5).tolist()
    [0.0, 0.0, 0.05, 0.5]
    """
    c = np.maximum(np.asarray(x, dtype=np.float64), 0.0)
    e = np.asarray(e, dtype=np.float64)
    return np.where((c >= HORIZON) | (e >= 1.0), vl_pow(c, e), c * np.power(HORIZON, e - 1.0))


class VlHalf(NamedTuple):
    """What :func:`vl_half` returns: the NumPy twin of the GLSL struct ``VlHalf``.

    A named tuple, so both ``f.w`` (as in GLSL) and ``cl, cv, w, h = vl_half(n, l, v)`` work.

    Attributes
    ----------
    cl : numpy.ndarray
        ``n.l``, not clamped (negative below the horizon), shape ``(...)``.
    cv : numpy.ndarray
        ``n.v``, not clamped, shape ``(...)``.
    w : numpy.ndarray
        The horizon weight ``vl_horizon(n.l) * vl_horizon(n.v)``: in ``[0, 1]``, 0 where
        either cosine is ``<= 0`` (there the term is 0: multiply by ``w``, or return 0 where
        ``w`` is 0), 1 where both are ``>= HORIZON``.
    h : numpy.ndarray
        The unit half vector ``(l + v) / |l + v|`` where ``w > 0``; ``n`` where either cosine
        is ``<= 0`` or ``l + v`` is (nearly) the zero vector. Shape ``(..., 3)``.
    """

    cl: np.ndarray
    cv: np.ndarray
    w: np.ndarray
    h: np.ndarray


def vl_half(n: np.ndarray, l: np.ndarray, v: np.ndarray) -> VlHalf:
    """``vl_half(n, l, v)``: what a half-vector specular lobe starts from (see :class:`VlHalf`).

    Parameters
    ----------
    n, l, v : numpy.ndarray
        Unit normal, direction towards the light, direction towards the viewer ``(..., 3)``;
        they broadcast.

    Returns
    -------
    VlHalf
        ``(cl, cv, w, h)``: ``n.l``, ``n.v``, the horizon weight and the half vector (``n``
        where either cosine is ``<= 0``, as in the GLSL).

    Examples
    --------
    >>> n = np.array([0.0, 0.0, 1.0])
    >>> f = vl_half(n, np.array([0.0, 0.6, 0.8]), np.array([0.0, 0.6, -0.8]))  # v below
    >>> float(f.cv), float(f.w), f.h.tolist()
    (-0.8, 0.0, [0.0, 0.0, 1.0])
    """
    n, l, v = (np.asarray(a, dtype=np.float64) for a in (n, l, v))
    cl, cv = dot(n, l), dot(n, v)
    below = (cl <= 0.0) | (cv <= 0.0)
    h = vl_safe_normalize(l + v, n)
    h = np.where(below[..., None], np.broadcast_to(n, h.shape), h)
    return VlHalf(cl, cv, vl_horizon(cl) * vl_horizon(cv), h)


def vl_tangent(n: np.ndarray, axis) -> np.ndarray:
    """``vl_tangent(n, axis)``: the unit tangent along ``axis`` in the plane normal to ``n``.

    ``axis`` minus its part along ``n``, normalised. Where ``n`` is (nearly) parallel to
    ``axis`` (the remainder's squared length ``< 1e-8``), the same construction with the
    axis ``(1, 0, 0)``, or ``(0, 0, 1)`` where ``|n.x| >= 0.9``.

    Parameters
    ----------
    n : numpy.ndarray
        Unit normals ``(..., 3)``.
    axis : array_like
        The preferred direction ``(3,)`` or ``(..., 3)`` (the glue of ``"tangent-frame"``
        models uses the object's y axis).

    Returns
    -------
    numpy.ndarray
        Unit tangents ``(..., 3)``, orthogonal to ``n``.

    Examples
    --------
    >>> vl_tangent(np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]), (0.0, 1.0, 0.0)).tolist()
    [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
    """
    n = np.asarray(n, dtype=np.float64)
    axis = np.broadcast_to(np.asarray(axis, dtype=np.float64), n.shape)
    t = axis - n * dot(n, axis)[..., None]
    short = dot(t, t) < 1e-8
    if np.any(short):  # the fallback axis, only where it is needed
        ns = n[short] if n.ndim > 1 else n
        alt = np.where((np.abs(ns[..., 0]) < 0.9)[..., None], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
        t[short] = alt - ns * dot(ns, alt)[..., None]
    # |t| as np.linalg.norm sums the squares, in the same order
    return t / np.sqrt(dot(t, t))[..., None]


#: Old name of :func:`vl_safe_normalize` (kept for existing plugins).
safe_normalize = vl_safe_normalize
#: Old name of :func:`vl_horizon` (kept for existing plugins).
horizon = vl_horizon
#: Old name of :func:`vl_lobe` (kept for existing plugins).
lobe = vl_lobe
#: Old name of :func:`vl_half` (kept for existing plugins).
half = vl_half
#: Old name of :func:`vl_tangent` (kept for existing plugins).
tangent = vl_tangent
