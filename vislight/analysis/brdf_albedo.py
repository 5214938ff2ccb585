"""The directional albedo of a BRDF against the incident angle, with an honest standard error.

``a(theta_i) = integral over the outgoing hemisphere of f(l, v) cos theta_o dv`` for the
light at ``l = Rz(phi_i) (-sin theta_i, 0, cos theta_i)`` (:mod:`vislight.analysis.brdf_plots`),
per colour channel: Lambert with ``kd = 1`` gives 1 at every angle.

How it is estimated (:func:`albedo`)
------------------------------------
Randomised quasi-Monte Carlo with multiple importance sampling, vectorised over every angle
and sample at once:

* ``samples`` directions per angle in ``replicates`` independent sets. Each set is, per
  sampling technique, a 2D Hammersley point set shifted by its own uniform random vector
  modulo 1 (a Cranley-Patterson rotation; seeded, so results are reproducible).
* Three techniques, a third of each set each: cosine-weighted directions about the normal
  (density ``cos theta / pi``), a cosine-power lobe about the mirror direction
  (``(e + 1) / (2 pi) cos^e`` of the angle from it: Phong-like highlights) and a
  cosine-power lobe of the half vector about the normal mapped to ``v = reflect(-l, h)``
  (density ``p(h) / (4 v.h)``: microfacet and Blinn-like highlights, which stretch at
  grazing angles). The lobes are used only where the BRDF has a highlight at the mirror
  direction (its value there at least :data:`PEAK` times its mean over the hemisphere);
  their exponents match the highlight's half width, probed along rings about the mirror
  direction and about the normal (:func:`techniques`). Elsewhere -- a matte BRDF -- every
  sample is cosine-weighted, which makes Lambert's estimate exact.
* The samples are combined by the balance heuristic (``f cos / sum_k n_k p_k``, the
  multi-sample estimator of Veach and Guibas); the cosine technique covers the whole
  hemisphere, so every replicate is an unbiased estimate whatever the lobes are.
* The estimate is the mean of the replicates and its standard error their standard
  deviation over ``sqrt(replicates)``: computed from independent estimates, not from
  correlated quasi-random points (BRDF Explorer compares with a two-thirds subset instead).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vislight.analysis.brdf_plots import BrdfError, check_theta_in, incident

__all__ = ["ALBEDO_ANGLES", "TECHNIQUES", "PEAK", "Albedo", "albedo", "hammersley", "techniques"]

#: Incident angles of the albedo plot, in degrees (0 to 85 in steps of 5, then 89).
ALBEDO_ANGLES = tuple(range(0, 90, 5)) + (89,)
TECHNIQUES = ("cosine", "mirror lobe", "half-vector GGX")
#: How many times its hemisphere mean the integrand must be at the mirror direction for the
#: lobes to be sampled (a Lambertian integrand is at most 2 times its mean).
PEAK = 4.0
_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Albedo:
    """The albedo ``integral of f cos theta_o`` (M, 3) against the incident angle (M,) in
    degrees, its standard error (M, 3), and per angle the techniques used with their
    exponents."""

    theta_in_deg: np.ndarray
    albedo: np.ndarray
    stderr: np.ndarray
    samples: int
    replicates: int
    techniques: list[dict[str, float]] = field(default_factory=list)
    label: str = ""


@functools.lru_cache(maxsize=64)
def _hammersley(count: int) -> np.ndarray:
    i = np.arange(count, dtype=np.uint64)
    bits = i.copy()
    inv = np.zeros(count, dtype=np.float64)
    scale = 0.5
    while bits.any():
        inv += (bits & np.uint64(1)).astype(np.float64) * scale
        bits >>= np.uint64(1)
        scale *= 0.5
    out = np.stack([i.astype(np.float64) / count, inv], axis=-1)
    out.flags.writeable = False
    return out


def hammersley(count: int) -> np.ndarray:
    """The 2D Hammersley set ``(i / count, radical_inverse_2(i))``, shape (count, 2)."""
    return _hammersley(int(count)).copy()


def _frames(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit ``a``, ``b`` with ``(a, b, axis)`` orthonormal and right-handed, axes (..., 3)."""
    helper = np.where((np.abs(axis[..., 1]) < 0.9)[..., None], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
    a = np.cross(helper, axis)
    a /= np.linalg.norm(a, axis=-1, keepdims=True)
    return a, np.cross(axis, a)


def _cosine(u: np.ndarray) -> np.ndarray:
    """Cosine-weighted directions about ``+z`` from points ``u`` (..., 2) of the unit square."""
    r, phi = np.sqrt(u[..., 0]), 2.0 * math.pi * u[..., 1]
    z = np.sqrt(np.maximum(0.0, 1.0 - u[..., 0]))
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=-1)


def _power(u: np.ndarray, a, b, axis, e) -> np.ndarray:
    """Directions of density ``(e + 1) / (2 pi) cos^e(alpha)`` about ``axis`` (frame a, b)."""
    with np.errstate(divide="ignore"):
        one_minus = -np.expm1(np.log(u[..., 0]) / (e + 1.0))  # 1 - cos(alpha), precise
    sin_a = np.sqrt(np.maximum(0.0, one_minus * (2.0 - one_minus)))
    phi = 2.0 * math.pi * u[..., 1]
    return (
        (sin_a * np.cos(phi))[..., None] * a
        + (sin_a * np.sin(phi))[..., None] * b
        + (1.0 - one_minus)[..., None] * axis
    )


def _power_pdf(c: np.ndarray, e) -> np.ndarray:
    """``(e + 1) / (2 pi) c^e`` for ``c > 0``, else 0."""
    with np.errstate(divide="ignore", under="ignore", over="ignore"):
        return np.where(
            c > 0, (e + 1.0) / (2.0 * math.pi) * np.exp(e * np.log(np.maximum(c, 1e-300))), 0.0
        )


def _reflect(l: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``v = 2 (l.h) h - l`` and whether it is the mirror of ``l`` about ``h`` (``l.h > 0``)."""
    lh = np.sum(l * h, axis=-1)
    return 2.0 * lh[..., None] * h - l, lh > 0


def _ggx(u: np.ndarray, alpha) -> np.ndarray:
    """Half vectors of density ``D(h) cos theta_h`` about ``+z``, ``D`` the GGX (Trowbridge-Reitz)
    distribution of roughness ``alpha``: heavy tails, so it covers the tails of narrower lobes."""
    t2 = alpha * alpha * u[..., 0] / np.maximum(1.0 - u[..., 0], 1e-300)  # tan^2(theta_h)
    c = 1.0 / np.sqrt(1.0 + t2)
    s = np.sqrt(t2) * c
    phi = 2.0 * math.pi * u[..., 1]
    return np.stack([s * np.cos(phi), s * np.sin(phi), c], axis=-1)


def _half_pdf(l: np.ndarray, v: np.ndarray, alpha) -> np.ndarray:
    """Density over ``v`` of :func:`_ggx` half vectors reflected: ``p(h) / (4 v.h)`` with
    ``h = normalize(l + v)`` and ``p(h) = alpha^2 c / (pi (1 + (alpha^2 - 1) c^2)^2)``,
    ``c = cos theta_h``."""
    s = l + v
    norm = np.linalg.norm(s, axis=-1)
    a2 = alpha * alpha
    with np.errstate(divide="ignore", invalid="ignore"):
        c = s[..., 2] / norm
        vh = np.sum(v * s, axis=-1) / norm
        # 1 + (a2 - 1) c^2 = (1 - c^2) + a2 c^2, 1 - c^2 = |h_xy|^2 (no cancellation)
        k = np.sum(s[..., :2] ** 2, axis=-1) / (norm * norm) + a2 * c * c
        p = a2 * c / (math.pi * k * k) / (4.0 * vh)
    return np.where((norm > 1e-12) & (vh > 0) & (c > 0), p, 0.0)


# ----------------------------------------------------------------------
# Which techniques, with which exponents
_DELTAS = np.geomspace(1e-5, 1.0, 21)  # radians from the ring centre (steps of 1.8)
_RING = np.linspace(0.0, 2.0 * math.pi, 6, endpoint=False)
_MEAN_POINTS = 64


def _half_width(g0: float, g: np.ndarray) -> float:
    """The first probe angle where the ring mean ``g`` falls below half of ``g0``."""
    below = np.nonzero(g < 0.5 * g0)[0]
    return float(_DELTAS[below[0]]) if len(below) else float(_DELTAS[-1])


def _exponent(width: float) -> float:
    """``e`` with ``cos^e(width) = 1/2`` (about ``2 log 2 / width^2``), 1 to 1e9."""
    return min(max(math.log(2.0) / -math.log(math.cos(width)), 1.0), 1e9)


def _roughness(width: float) -> float:
    """GGX ``alpha`` whose distribution falls to half at ``theta_h = width``
    (``(alpha^2 / (alpha^2 + tan^2))^2 = 1/2``: ``alpha = tan(width) / sqrt(sqrt 2 - 1)``)."""
    return min(max(math.tan(width) / math.sqrt(math.sqrt(2.0) - 1.0), 1e-6), 1.0)


def techniques(brdf, l: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which lobes to sample at each incident direction ``l`` (A, 3), and their exponents.

    Returns ``has`` (A,) bool and ``e`` (A, 2): the exponent of the lobe about the mirror
    direction and the GGX roughness of the half-vector lobe (see the module docstring).
    """
    mirror = l * [-1.0, -1.0, 1.0]
    n_a, n_d, n_r = len(l), len(_DELTAS), len(_RING)
    # Rings about the mirror direction and (half vectors) about the normal, the mirror
    # direction itself and cosine-weighted directions (the mean): one evaluation for all.
    a, b = _frames(mirror)
    ring = np.cos(_RING)[:, None, None] * a + np.sin(_RING)[:, None, None] * b  # (R, A, 3)
    cd, sd = np.cos(_DELTAS)[:, None, None, None], np.sin(_DELTAS)[:, None, None, None]
    v_ring = cd * mirror + sd * ring  # (D, R, A, 3)
    ha, hb = _frames(np.broadcast_to(_Z, mirror.shape))
    h_ring = cd * _Z + sd * (np.cos(_RING)[:, None, None] * ha + np.sin(_RING)[:, None, None] * hb)
    v_h, ok = _reflect(l, h_ring)
    v_h = np.where(ok[..., None], v_h, -_Z)  # not a reflection: below the surface, 0
    cos_dirs = np.broadcast_to(
        _cosine(_hammersley(_MEAN_POINTS))[:, None, :], (_MEAN_POINTS, n_a, 3)
    )
    dirs = np.concatenate(
        [v_ring.reshape(-1, n_a, 3), v_h.reshape(-1, n_a, 3), mirror[None], cos_dirs]
    )
    g = brdf.scalar(l, dirs)  # (P, A)
    # The integrand's mean over the hemisphere: (1/2) the mean of f over cosine samples.
    mean = 0.5 * g[-_MEAN_POINTS:].mean(axis=0)  # (A,)
    g = g[:-_MEAN_POINTS] * np.clip(dirs[:-_MEAN_POINTS, :, 2], 0.0, None)
    m = n_d * n_r
    g_v, g_h = g[:m].reshape(n_d, n_r, n_a), g[m : 2 * m].reshape(n_d, n_r, n_a)
    g0 = g[2 * m]
    # A highlight: the integrand peaks near the mirror direction (at grazing angles above
    # it) at PEAK times its mean or more; a Lambertian one never exceeds twice its mean.
    peak = np.maximum(g0, np.maximum(g_v.max(axis=(0, 1)), g_h.max(axis=(0, 1))))
    has = (peak > 0) & (peak >= PEAK * mean)
    e = np.ones((len(l), 2))
    for k in np.nonzero(has)[0]:
        ref = float(max(g0[k], 1e-300))
        e[k, 0] = _exponent(_half_width(ref, g_v[:, :, k].mean(axis=1)))
        e[k, 1] = _roughness(_half_width(ref, g_h[:, :, k].mean(axis=1)))
    return has, e


# ----------------------------------------------------------------------
@functools.lru_cache(maxsize=16)
def _shifted(seed: int, angles: int, replicates: int, counts: tuple[int, ...]):
    """Per angle, replicate and technique, a Hammersley set shifted by its own random vector:
    (A, R, per, 2), with their cosine-weighted directions (A, R, per, 3). Read-only and
    cached: they depend on nothing else."""
    rng = np.random.default_rng(seed)
    u = np.concatenate([_hammersley(m) for m in counts])
    shift = rng.random((angles, replicates, len(counts), 2))
    u = (u + np.repeat(shift, counts, axis=2)) % 1.0
    v = _cosine(u)
    u.flags.writeable = False
    v.flags.writeable = False
    return u, v


def _split(total: int) -> tuple[int, int, int]:
    """``total`` samples between the three techniques (the cosine one gets the remainder)."""
    third = max(1, total // 3)
    return (total - 2 * third, third, third)


def albedo(
    brdf,
    theta_in_deg: Sequence[float] = ALBEDO_ANGLES,
    samples: int = 2500,
    phi_in_deg: float = 0.0,
    replicates: int = 10,
    seed: int = 0,
) -> Albedo:
    """The directional albedo and its standard error at each incident angle (degrees).

    Parameters
    ----------
    brdf : Brdf
        Anything with ``brdf.terms(l, v) -> (D, S)``, ``brdf.scalar(l, v)``, ``kd``, ``ks``
        and, where ``brdf.rgb``, ``brdf.terms_rgb(l, v)`` (per channel;
        :class:`vislight.analysis.brdf_plots.Brdf`).
    theta_in_deg : sequence of float
        Incident angles, each in [0, 90).
    samples : int
        Outgoing directions per angle (BRDF Explorer's default: 2,500).
    phi_in_deg : float
        Azimuth of the plane of incidence (anisotropic models).
    replicates : int
        Independent randomisations the samples are split into (the standard error's).
    seed : int
        Seed of the random shifts.

    Returns
    -------
    Albedo
        See the module docstring for the estimator.
    """
    samples, replicates = int(samples), int(replicates)
    if replicates < 2 or samples < 4 * replicates:
        raise BrdfError(
            f"the albedo needs at least 2 replicates of 4 samples, got {samples} samples in "
            f"{replicates} replicates"
        )
    per = samples // replicates
    angles = np.array([check_theta_in(t) for t in theta_in_deg], dtype=np.float64)
    l = np.array([incident(t, phi_in_deg) for t in angles]).reshape(-1, 3)
    mirror = l * [-1.0, -1.0, 1.0]
    lobed, e = techniques(brdf, l)
    counts = _split(per)
    u, v = _shifted(seed, len(angles), replicates, counts)
    if lobed.any():
        # The lobes' samples replace cosine ones where the angle has lobes.
        v = v.copy()
        rows = np.nonzero(lobed)[0]
        lr = l[rows, None, None, :]
        m1 = slice(counts[0], counts[0] + counts[1])
        m2 = slice(counts[0] + counts[1], per)
        a, b = (x[:, None, None, :] for x in _frames(mirror[rows]))
        ax = mirror[rows, None, None, :]
        v[rows, :, m1] = _power(u[rows, :, m1], a, b, ax, e[rows, 0, None, None])
        h = _ggx(u[rows, :, m2], e[rows, 1, None, None])
        vh, ok = _reflect(lr, h)
        v[rows, :, m2] = np.where(ok[..., None], vh, -_Z)  # not a reflection: no sample
    n_cos = np.where(lobed, counts[0], per)
    mix = n_cos[:, None, None] * np.clip(v[..., 2], 0.0, None) / math.pi
    if lobed.any():
        vr = v[rows]
        c = np.sum(vr * mirror[rows, None, None, :], axis=-1)
        mix[rows] += counts[1] * _power_pdf(c, e[rows, 0, None, None])
        mix[rows] += counts[2] * _half_pdf(lr, vr, e[rows, 1, None, None])
    if getattr(brdf, "rgb", False):  # colour terms: D and S per channel, (A, R, N, 3)
        d, s = brdf.terms_rgb(l[:, None, None, :], v)
    else:
        d, s = (t[..., None] for t in brdf.terms(l[:, None, None, :], v))
    up = ((v[..., 2] > 0) & (mix > 0))[..., None]
    with np.errstate(all="ignore"):
        w = np.where(up, (v[..., 2] / (math.pi * l[:, None, None, 2] * mix))[..., None], 0.0)
        ed = np.sum(np.where(up, w * d, 0.0), axis=-2)  # (A, R, 3)
        es = np.sum(np.where(up, w * s, 0.0), axis=-2)
    kd, ks = np.asarray(brdf.kd, dtype=float), np.asarray(brdf.ks, dtype=float)
    rep = ed * kd + es * ks  # (A, R, 3)
    bad = ~np.isfinite(rep).all(axis=(1, 2))
    if bad.any():
        raise BrdfError(
            f"model {getattr(brdf, 'label', '?')!r}: the albedo at {angles[bad][0]:g} degrees "
            "is not finite (the BRDF has non-finite values)"
        )
    used = []
    for k in range(len(angles)):
        t = {"cosine": 0.0}
        if lobed[k]:
            t.update({"mirror lobe": float(e[k, 0]), "half-vector GGX": float(e[k, 1])})
        used.append(t)
    return Albedo(
        angles,
        rep.mean(axis=1),
        rep.std(axis=1, ddof=1) / math.sqrt(replicates),
        per * replicates,
        replicates,
        used,
        getattr(brdf, "label", ""),
    )
