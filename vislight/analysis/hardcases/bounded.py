"""The error of a model's bounded formulation against its exact formula.

A model gives its exact (textbook, unbounded) formulas through the optional
hooks ``exact_diffuse`` / ``exact_specular`` and the region where the bounded
terms equal them through ``exact_region`` (:mod:`vislight.models.base`); the
built-in Phong, Blinn-Phong (plain and normalised), Ward, Cook-Torrance,
Minnaert and Oren-Nayar do. Where ``n.l > 0`` and ``n.v > 0`` their exact
formulas are finite (Minnaert's thesis form needs ``k <= 1`` or ``n.v < 1``);
the specular ones keep the hard ``n.l > 0`` cut-off (the thesis has none).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from vislight.analysis.hardcases.directions import Z, unit
from vislight.models.base import LightingModel
from vislight.models.glsl import dot

__all__ = ["bounded_error"]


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
    """Error of a model's bounded formulation against its exact formula.

    Compares every term of :meth:`~vislight.models.base.LightingModel.exact_terms`
    (the model's ``exact_diffuse`` / ``exact_specular`` hooks, the reused
    diffuse model's included) with what the model computes, on ``count``
    uniformly distributed pairs of directions above the surface plus a
    log-spaced grid reaching ``n.l, n.v = 1e-6``, keeping the pairs where the
    exact formula is finite.

    Parameters
    ----------
    model : LightingModel subclass
    values : mapping, optional
        Parameter values (defaults fill the rest).
    count : int
        Uniformly drawn direction pairs.
    seed : int
        Seed of the draw.

    Returns
    -------
    dict
        ``max_abs`` and ``max_rel`` (relative to the exact value, where it is
        above 1e-12) over all pairs; ``fraction``: the fraction of the uniform
        pairs (solid angle of ``l`` x solid angle of ``v``) where the two
        differ by more than 1e-9 relative; ``max_abs_bulk``: the largest
        difference inside the model's ``exact_region`` (0 by construction).
        With several exact terms, the largest of each over the terms, and the
        fraction of pairs where any term differs.

    Raises
    ------
    ValueError
        If the model defines no exact formula (no ``exact_diffuse`` or
        ``exact_specular``): there is nothing to compare with.
    """
    if not model.exact_terms():
        raise ValueError(
            f"model {model.name!r} defines no exact formula to compare its bounded one with "
            "(give it the hooks exact_diffuse and/or exact_specular, see vislight.models.base)"
        )
    p = model.resolve(values)
    n, l, v = _hemisphere_pairs(count, seed)
    ours = dict(zip(("diffuse", "specular"), model.evaluate(n, l, v, p)))
    exact = model.evaluate_exact(n, l, v, p)
    cl, cv = dot(n, l), dot(n, v)
    uniform = np.zeros(len(cl), dtype=bool)
    uniform[:count] = True
    above = (cl > 0) & (cv > 0)
    all_finite = above.copy()
    differs = np.zeros(len(cl), dtype=bool)
    out = {"max_abs": 0.0, "max_rel": 0.0, "fraction": 0.0, "max_abs_bulk": 0.0}
    for term, (ref, region) in exact.items():
        finite = np.isfinite(ref) & above
        all_finite &= finite
        with np.errstate(invalid="ignore"):
            err = np.abs(ours[term] - ref)
            rel = np.where(np.abs(ref) > 1e-12, err / np.maximum(np.abs(ref), 1e-300), 0.0)
            differs |= finite & (err > 1e-9 * (1.0 + np.abs(ref)))
        bulk = finite & region
        if finite.any():
            out["max_abs"] = max(out["max_abs"], float(np.max(err[finite])))
            out["max_rel"] = max(out["max_rel"], float(np.max(rel[finite])))
        if bulk.any():
            out["max_abs_bulk"] = max(out["max_abs_bulk"], float(np.max(err[bulk])))
    f = all_finite & uniform
    out["fraction"] = float(np.mean(differs[f])) if f.any() else 0.0
    return out
