"""Physical sanity of lighting models: Helmholtz reciprocity and energy conservation (NumPy).

In vislight's (the thesis's) units ``D`` and ``S`` are ``pi * BRDF * cos(theta_l)``
(:mod:`vislight.models.base`), so for a model term ``T``

* the BRDF is ``T / (pi n.l)``; **reciprocity** is ``T(l, v) / n.l = T(v, l) / n.v``;
* the **directional albedo** seen from ``v`` (the fraction of the light
  arriving from every direction that is reflected towards ``v``, the
  white-furnace test) is ``rho(v) = (1/pi) * integral over the sphere of T(l, v) dl``.
  Lambert gives exactly 1; energy conservation is ``rho <= 1``.

A model states what it claims in its ``claims`` class attribute
(:attr:`vislight.models.base.LightingModel.claims`); :func:`energy_report`
measures every model, claimed or not, and lists the violations.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vislight.analysis.hardcases import parameter_settings
from vislight.models.base import LightingModel
from vislight.models.glsl import reflect

__all__ = [
    "claim_applies",
    "reciprocity_error",
    "directional_albedo",
    "AlbedoRow",
    "energy_report",
    "format_energy_report",
    "VIEW_COSINES",
    "ENERGY_TOLERANCE",
]

#: ``n.v`` of the view directions the energy report integrates at.
VIEW_COSINES = (1.0, 0.7, 0.3, 0.1, 0.03, 0.01, 0.003)


def claim_applies(
    model: type[LightingModel], claim: str, values: Mapping[str, Any] | None = None
) -> bool:
    """Whether ``model`` claims ``claim`` (``"reciprocal"``, ``"energy-conserving"``) there.

    A condition's value is the parameter's value, or a tuple of the values it may have
    (``{"g": ("smith-ggx", "smith-ggx-correlated")}``)."""
    cond = dict(getattr(model, "claims", {}) or {}).get(claim)
    if cond is None:
        return False
    p = model.resolve(values)
    return all(
        p.get(k) in v if isinstance(v, tuple) else p.get(k) == v for k, v in dict(cond).items()
    )


def _unit(a):
    a = np.asarray(a, dtype=np.float64)
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def reciprocity_error(
    model: type[LightingModel],
    values: Mapping[str, Any] | None = None,
    count: int = 20000,
    seed: int = 3,
    min_cos: float = 1e-3,
) -> float:
    """Largest relative asymmetry of the BRDF, ``|f(l, v) - f(v, l)| / max(|f|, 1e-12)``.

    ``f = (D + S) / n.l`` over ``count`` random pairs of directions above
    the surface (``n.l, n.v >= min_cos``, near-grazing pairs included).
    0 (to rounding) for a reciprocal model.
    """
    rng = np.random.default_rng(seed)
    n = np.array([0.0, 0.0, 1.0])
    l = _unit(rng.normal(size=(count, 3)))
    v = _unit(rng.normal(size=(count, 3)))
    l[:, 2], v[:, 2] = np.abs(l[:, 2]), np.abs(v[:, 2])
    # a tenth of the pairs close to grazing
    k = count // 10
    l[:k, 2] *= 0.02
    v[k : 2 * k, 2] *= 0.02
    l, v = _unit(l), _unit(v)
    keep = (l[:, 2] >= min_cos) & (v[:, 2] >= min_cos)
    l, v = l[keep], v[keep]
    d1, s1 = model.evaluate(n, l, v, values)
    d2, s2 = model.evaluate(n, v, l, values)
    f1 = (d1 + s1) / l[:, 2]
    f2 = (d2 + s2) / v[:, 2]
    scale = np.maximum(np.maximum(np.abs(f1), np.abs(f2)), 1e-12)
    return float(np.max(np.abs(f1 - f2) / scale))


def _polar_rule() -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights of the polar angle on [0, pi], dense near 0.

    Breakpoints at 1e-6 ... 0.3 rad resolve lobes down to 1e-5 rad wide
    (Ward's alpha = 1e-4 highlight).
    """
    edges = [
        0.0,
        1e-6,
        1e-5,
        3e-5,
        1e-4,
        3e-4,
        1e-3,
        3e-3,
        1e-2,
        3e-2,
        0.1,
        0.3,
        0.6,
        1.0,
        1.4,
        1.7,
        2.1,
        2.6,
        math.pi,
    ]
    x, w = np.polynomial.legendre.leggauss(24)
    nodes, weights = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        nodes.append((b - a) / 2 * x + (a + b) / 2)
        weights.append((b - a) / 2 * w)
    return np.concatenate(nodes), np.concatenate(weights)


def directional_albedo(
    model: type[LightingModel],
    values: Mapping[str, Any] | None = None,
    cos_view: float = 1.0,
    azimuths: int = 512,
) -> tuple[float, float]:
    """Directional albedo ``(rho_D, rho_S)`` of the two terms at ``n.v = cos_view``.

    Quadrature over the whole sphere of light directions (wrap-around lighting
    reaches past the horizon) in polar coordinates about the mirror direction
    ``reflect(-v, n)``, where every built-in specular lobe peaks: Gauss-Legendre
    in the polar angle, refined near the pole (:func:`_polar_rule`), and the
    trapezoid rule in azimuth. ``rho_D`` of Lambert is 1 to 1e-6.
    """
    n = np.array([0.0, 0.0, 1.0])
    cv = float(np.clip(cos_view, -1.0, 1.0))
    v = np.array([math.sqrt(max(0.0, 1.0 - cv * cv)), 0.0, cv])
    pole = reflect(-v, n)
    a = _unit(
        np.cross(pole, [0.0, 1.0, 0.0]) if abs(pole[1]) < 0.9 else np.cross(pole, [1.0, 0.0, 0.0])
    )
    b = np.cross(pole, a)
    theta, wt = _polar_rule()
    phi = np.arange(azimuths) * (2 * math.pi / azimuths)
    st, ct = np.sin(theta)[:, None, None], np.cos(theta)[:, None, None]
    l = ct * pole + st * (np.cos(phi)[None, :, None] * a + np.sin(phi)[None, :, None] * b)
    w = (wt * np.sin(theta))[:, None] * (2 * math.pi / azimuths)
    d, s = model.evaluate(n, l, v, values)
    return float(np.sum(d * w) / math.pi), float(np.sum(s * w) / math.pi)


@dataclass(frozen=True)
class AlbedoRow:
    """The largest directional albedo of each term of one model setting over :data:`VIEW_COSINES`.

    Each term is scaled by its own reflectance (``kd``, ``ks``); the shading
    conserves energy for every material with ``kd + ks <= 1`` exactly when
    both ``rho_d`` and ``rho_s`` are at most 1.
    """

    model: str
    setting: str
    claimed: bool
    rho_d: float
    rho_s: float
    cos_view_d: float
    cos_view_s: float

    @property
    def violation(self) -> float:
        """How far the larger term's albedo exceeds 1 (0 if neither does)."""
        return max(0.0, max(self.rho_d, self.rho_s) - 1.0)


#: Albedo excess tolerated as quadrature error (Lambert's is below 3e-5).
ENERGY_TOLERANCE = 1e-3


def energy_report(
    models: Iterable[type[LightingModel]], settings=None, cos_views: Sequence[float] = VIEW_COSINES
) -> list[AlbedoRow]:
    """Directional albedo of every model's terms at its parameter extremes.

    ``settings(model)`` gives ``[(name, values)]``; the default is
    :func:`vislight.analysis.hardcases.parameter_settings`.
    """
    settings = settings or parameter_settings
    rows = []
    for m in models:
        for name, values in settings(m):
            res = [(cv,) + directional_albedo(m, values, cv) for cv in cos_views]
            cd, rd, _ = max(res, key=lambda r: r[1])
            cs, _, rs = max(res, key=lambda r: r[2])
            rows.append(
                AlbedoRow(
                    m.name, name, claim_applies(m, "energy-conserving", values), rd, rs, cd, cs
                )
            )
    return rows


def format_energy_report(rows: Sequence[AlbedoRow]) -> str:
    """The report as a text table, violations marked."""
    lines = [
        f"{'model':<12} {'setting':<42} {'rho_D':>9} {'at n.v':>6} {'rho_S':>10} {'at n.v':>6}  "
        "verdict"
    ]
    for r in rows:
        if r.violation > ENERGY_TOLERANCE:
            verdict = f"exceeds 1 by {r.violation:.3g}" + ("  CLAIM BROKEN" if r.claimed else "")
        else:
            verdict = "<= 1" + ("  (claimed)" if r.claimed else "")
        lines.append(
            f"{r.model:<12} {r.setting[:42]:<42} {r.rho_d:>9.4g} {r.cos_view_d:>6g} "
            f"{r.rho_s:>10.4g} "
            f"{r.cos_view_s:>6g}  {verdict}"
        )
    return "\n".join(lines)
