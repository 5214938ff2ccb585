"""The error of the built-in models' bounded formulations against their exact formulas."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from vislight.analysis.hardcases.directions import Z, unit
from vislight.models.base import LightingModel
from vislight.models.glsl import dot, reflect

__all__ = ["EXACT", "bounded_error"]


# Exact formulas of the built-in models, for the error of the bounded ones
def _exact_phong(n, l, v, p):
    cl = dot(n, l)
    r = reflect(-l, n)
    with np.errstate(all="ignore"):
        s = np.maximum(dot(v, r), 0.0) ** p["shininess"]
    return np.where(cl > 0, s, 0.0)


def _half(l, v):
    hv = l + v
    return hv / np.linalg.norm(hv, axis=-1, keepdims=True)


def _exact_blinn(n, l, v, p):
    with np.errstate(all="ignore"):
        s = np.maximum(dot(n, _half(l, v)), 0.0) ** p["shininess"]
    return np.where(dot(n, l) > 0, s, 0.0)


def _exact_ward(n, l, v, p):
    cl, cv = dot(n, l), dot(n, v)
    c = dot(n, _half(l, v))
    a2 = p["alpha"] ** 2
    with np.errstate(all="ignore"):
        s = np.exp(-(1.0 - c * c) / (c * c) / a2)
        if p["form"] == "normalized":
            s = s * np.sqrt(cl / cv) / (4.0 * a2)
    return np.where(cl > 0, s, 0.0)


def _exact_minnaert(n, l, v, p):
    k = p["k"]
    cl, cv = dot(n, l), dot(n, v)
    with np.errstate(all="ignore"):
        if p["form"] == "thesis":
            d = np.maximum(cl, 0.0) ** (1 + k) * (1.0 - cv) ** (1 - k)
        else:
            d = np.maximum(cl, 0.0) ** k * cv ** (k - 1)
    return np.where(cl > 0, d, 0.0)


def _exact_oren_nayar(n, l, v, p):
    s2 = p["sigma"] ** 2
    a = 1.0 - 0.5 * s2 / (s2 + 0.33)
    b = 0.45 * s2 / (s2 + 0.09)
    cl, cv = dot(n, l), dot(n, v)
    with np.errstate(all="ignore"):
        g = np.maximum(0.0, dot(v, l) - cl * cv) / np.maximum(cl, cv)
    return np.maximum(cl, 0.0) * (a + b * g)


def _bulk(n, l, v, p):
    return (dot(n, l) >= 0.01) & (dot(n, v) >= 0.01)


def _bulk_phong(n, l, v, p):
    return _bulk(n, l, v, p) & ((dot(v, reflect(-l, n)) >= 0.01) | (p["shininess"] >= 1))


def _bulk_blinn(n, l, v, p):
    return _bulk(n, l, v, p) & ((dot(n, _half(l, v)) >= 0.01) | (p["shininess"] >= 1))


def _bulk_minnaert(n, l, v, p):
    if p["form"] == "thesis":
        return (dot(n, l) > 0) & (1.0 - dot(n, v) >= 0.01)
    return _bulk(n, l, v, p)


#: Exact (unbounded) formulas of the built-in models' hardened terms:
#: ``name -> (term, f(n, l, v, p), bulk(n, l, v, p))``, ``bulk`` the region where the bounded
#: formulation is documented to equal the exact one. Where ``n.l > 0`` and ``n.v > 0`` the exact
#: formulas are finite (Minnaert's thesis form needs ``k <= 1`` or ``n.v < 1``); the specular ones
#: keep the hard ``n.l > 0`` cut-off (the thesis has none).
EXACT: dict[str, tuple[str, Callable, Callable]] = {
    "phong": ("specular", _exact_phong, _bulk_phong),
    "blinn-phong": ("specular", _exact_blinn, _bulk_blinn),
    "ward": ("specular", _exact_ward, _bulk),
    "minnaert": ("diffuse", _exact_minnaert, _bulk_minnaert),
    "oren-nayar": ("diffuse", _exact_oren_nayar, _bulk),
}


def _hemisphere_pairs(count: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Uniform (solid angle) pairs of directions above n = +z, plus log-spaced near-grazing ones."""
    rng = np.random.default_rng(seed)

    def upper(k):
        a = unit(rng.normal(size=(k, 3)))
        a[:, 2] = np.abs(a[:, 2])
        return a

    l, v = upper(count), upper(count)
    # Near the horizons and the poles: cosines from 1e-6 to 1, every pairing, a few azimuths.
    c = np.concatenate([np.logspace(-6, 0, 25), 1 - np.logspace(-6, -1, 6)])
    cl, cv, phi = np.meshgrid(c, c, np.linspace(0.0, math.pi, 7), indexing="ij")
    cl, cv, phi = cl.ravel(), cv.ravel(), phi.ravel()
    sl, sv = np.sqrt(1 - cl**2), np.sqrt(1 - cv**2)
    lg = np.stack([sl, np.zeros_like(sl), cl], axis=-1)
    vg = np.stack([sv * np.cos(phi), sv * np.sin(phi), cv], axis=-1)
    n = np.broadcast_to(Z, (count + len(cl), 3))
    return n, np.concatenate([l, lg]), np.concatenate([v, vg])


def bounded_error(
    model: type[LightingModel],
    values: Mapping[str, Any] | None = None,
    count: int = 200_000,
    seed: int = 7,
) -> dict[str, float]:
    """Error of a built-in model's bounded formulation against its exact formula.

    Evaluated on ``count`` uniformly distributed pairs of directions above the
    surface plus a log-spaced grid reaching ``n.l, n.v = 1e-6``, keeping the
    pairs where the exact formula is finite.

    Returns
    -------
    dict
        ``max_abs`` and ``max_rel`` (relative to the exact value, where it is
        above 1e-12) over all pairs; ``fraction``: the fraction of the uniform
        pairs (solid angle of ``l`` x solid angle of ``v``) where the two
        differ by more than 1e-9 relative; ``max_abs_bulk``: the largest
        difference where ``n.l, n.v >= 0.01`` (0 by construction).
    """
    term, exact, in_bulk = EXACT[model.name]
    p = model.resolve(values)
    n, l, v = _hemisphere_pairs(count, seed)
    d, s = model.evaluate(n, l, v, p)
    ours = d if term == "diffuse" else s
    ref = exact(n, l, v, p)
    cl, cv = dot(n, l), dot(n, v)
    finite = np.isfinite(ref) & (cl > 0) & (cv > 0)
    err = np.abs(ours - ref)
    rel = np.where(np.abs(ref) > 1e-12, err / np.maximum(np.abs(ref), 1e-300), 0.0)
    differs = err > 1e-9 * (1.0 + np.abs(ref))
    uniform = np.zeros(len(cl), dtype=bool)
    uniform[:count] = True
    bulk = finite & in_bulk(n, l, v, p)
    f = finite & uniform
    return {
        "max_abs": float(np.max(err[finite])) if finite.any() else 0.0,
        "max_rel": float(np.max(rel[finite])) if finite.any() else 0.0,
        "fraction": float(np.mean(differs[f])) if f.any() else 0.0,
        "max_abs_bulk": float(np.max(err[bulk])) if bulk.any() else 0.0,
    }
