"""Fitting a lighting model to a reference BRDF, and the BRDF-space error.

A *BRDF table* holds pairs of directions in the local shading frame (``n =
z``; ``wi`` towards the viewer, ``wo`` towards the light, uniform in solid
angle over the hemisphere up to 80 degrees, see
:func:`vislight.reference.brdf_directions`) and the reference's
``f * cos(theta_l)`` there (RGB). In vislight's units a model gives
``f * cos(theta_l) = (kd * D + ks * S) / pi`` (``D``, ``S`` are ``pi * BRDF *
cos(theta_l)``), so model and reference are compared directly.

Error
-----
:func:`brdf_l2` is the cosine-weighted L2 distance of Ngan, Durand and
Matusik (2005)::

    E = sqrt( mean over the table and RGB of ((f_ref - f_model) * cos(theta_l))^2 )

a Monte Carlo estimate of ``sqrt(int int (df cos theta_l)^2 dw_i dw_o /
int int dw_i dw_o)``, in units of 1/sr.

Fit
---
In BRDF space (a :class:`BRDFTable`, Ngan et al.'s fit) or in image space (an
:class:`ImageTable`: the object's pixels in the user's scene, least squares over
pixels and channels), :func:`fit_model` minimises ``E`` over the model's float parameters (within
their schema ranges; every combination of its choice parameters is tried)
and the material colours ``kd``, ``ks``. For given model parameters the
image is linear in ``kd`` and ``ks``, so those are solved exactly per
channel (non-negative least squares in two unknowns); the model parameters
are searched by a grid and then Nelder-Mead in the unit cube (log-scaled
where a range spans decades). Int and bool parameters keep their values.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.reference import ReferenceCancelled
from vislight.shaders.equation import light_vectors

__all__ = [
    "BRDFTable",
    "ImageTable",
    "FitResult",
    "model_brdf_cos",
    "brdf_l2",
    "fit_model",
    "rel_rmse",
    "object_mask",
]


@dataclass
class BRDFTable:
    """Directions and reference values; see the module docstring.

    Attributes
    ----------
    wi, wo : ndarray (N, 3)
        Towards the viewer, towards the light (local frame, z = normal).
    value : ndarray (N, 3)
        Reference ``f * cos(theta_l)`` (RGB).
    """

    wi: np.ndarray
    wo: np.ndarray
    value: np.ndarray

    @classmethod
    def from_reference(cls, brdf: Mapping[str, np.ndarray]) -> BRDFTable:
        return cls(
            np.asarray(brdf["wi"], float),
            np.asarray(brdf["wo"], float),
            np.asarray(brdf["value"], float),
        )


@dataclass
class FitResult:
    """A fitted model.

    Attributes
    ----------
    model : str
    params : dict
        Fitted model parameters (every parameter of the model).
    material : dict
        Fitted ``kd`` and ``ks`` colours.
    brdf_l2 : float
        :func:`brdf_l2` at the fit.
    evaluations : int
        Objective evaluations used.
    """

    model: str
    params: dict[str, Any]
    material: dict[str, tuple[float, float, float]]
    brdf_l2: float
    evaluations: int

    def all_values(self) -> dict[str, Any]:
        """Model parameters and material colours in one dict (as the JSON reports them)."""
        out = dict(self.params)
        out.update({k: list(v) for k, v in self.material.items()})
        return out


def _terms(model: type[LightingModel], values: Mapping[str, Any], table) -> tuple[np.ndarray, ...]:
    """``(d, s)`` the model's terms at the table's samples, ``(N,)`` or ``(N, 3)`` per channel."""
    if hasattr(table, "terms"):  # an ImageTable
        return table.terms(model, values)
    n = np.broadcast_to([0.0, 0.0, 1.0], table.wi.shape)
    if model.has_rgb_terms():
        d, s = model.evaluate_rgb(n, table.wo, table.wi, values)
    else:
        d, s = model.evaluate(n, table.wo, table.wi, values)
    return d / math.pi, s / math.pi


@dataclass
class ImageTable:
    """The pixels of an image as a fitting table: least squares in image space.

    Attributes
    ----------
    n, p, v : ndarray (P, 3)
        Normal, position and view vector of each pixel (view coordinates,
        :class:`vislight.render.gbuffer.SurfaceBuffers`).
    lights : list of Light
        The lights, resolved, in the same coordinates.
    value : ndarray (P, 3)
        The reference's pixels (ambient 0).
    """

    n: np.ndarray
    p: np.ndarray
    v: np.ndarray
    lights: list
    value: np.ndarray

    def terms(self, model: type[LightingModel], values: Mapping[str, Any]):
        """``(d, s)``, ``(P, 3)``: each term summed over the lights with their colours and
        attenuation, so that the image is ``kd d + ks s`` channel by channel."""
        d = np.zeros(self.n.shape)
        s = np.zeros(self.n.shape)
        for light in self.lights:
            l, att = light_vectors(light, self.p, self.n)
            dd, ss = model.evaluate_rgb(self.n, l, self.v, values)
            d += att[:, None] * dd * light.diffuse_rgb
            s += att[:, None] * ss * light.specular_rgb
        return d, s


def model_brdf_cos(
    model: type[LightingModel], values: Mapping[str, Any] | None, kd, ks, table: BRDFTable
) -> np.ndarray:
    """The model's ``f * cos(theta_l)`` (RGB, ``(N, 3)``) at the table's directions (``kd``,
    ``ks``: 1 where the model does not use them, ``uses_material``)."""
    d, s = _terms(model, model.resolve(values), table)
    kd = np.broadcast_to(np.asarray(kd if "kd" in model.uses_material else 1.0, float), (3,))
    ks = np.broadcast_to(np.asarray(ks if "ks" in model.uses_material else 1.0, float), (3,))
    d = d if d.ndim == 2 else d[:, None]
    s = s if s.ndim == 2 else s[:, None]
    return d * kd + s * ks


def brdf_l2(
    model: type[LightingModel], values: Mapping[str, Any] | None, kd, ks, table: BRDFTable
) -> float:
    """The cosine-weighted BRDF-space L2 error (Ngan et al. 2005), 1/sr."""
    r = model_brdf_cos(model, values, kd, ks, table) - table.value
    return float(np.sqrt(np.mean(r * r)))


def _solve_kd_ks(
    dd: float, ss: float, ds: float, dy: float, sy: float, yy: float, has_d: bool, has_s: bool
) -> tuple[float, float, float]:
    """Non-negative least squares of ``kd d + ks s = y`` from the sums of products ``d.d``,
    ``s.s``, ``d.s``, ``d.y``, ``s.y``, ``y.y``: (kd, ks, residual sum of squares)."""

    def rss(a, b):
        return max(yy - 2 * a * dy - 2 * b * sy + a * a * dd + 2 * a * b * ds + b * b * ss, 0.0)

    cands = [(0.0, 0.0)]
    if has_d and dd > 0:
        cands.append((max(dy / dd, 0.0), 0.0))
    if has_s and ss > 0:
        cands.append((0.0, max(sy / ss, 0.0)))
    det = dd * ss - ds * ds
    if has_d and has_s and det > 1e-12 * max(dd * ss, 1e-300):
        a = (dy * ss - sy * ds) / det
        b = (sy * dd - dy * ds) / det
        if a >= 0 and b >= 0:
            cands.append((a, b))
    best = min(cands, key=lambda c: rss(*c))
    return best[0], best[1], rss(*best)


def _linear_fit(model, values, table) -> tuple[np.ndarray, np.ndarray, float]:
    y = table.value
    if y.size == 0:  # an image table of an object that covers no pixel
        raise ValueError("nothing to fit to: the table has no samples (no pixel of the object)")
    d, s = _terms(model, values, table)
    terms = model.supplied_terms()
    if d.ndim == 1 and s.ndim == 1:  # the same terms in every channel: one Gram matrix
        dd, ss, ds = (np.full(3, float(x @ z)) for x, z in ((d, d), (s, s), (d, s)))
        dy, sy = d @ y, s @ y
    else:
        d = d if d.ndim == 2 else d[:, None] * np.ones(3)
        s = s if s.ndim == 2 else s[:, None] * np.ones(3)
        dd, ss, ds = (np.einsum("ij,ij->j", x, z) for x, z in ((d, d), (s, s), (d, s)))
        dy, sy = np.einsum("ij,ij->j", d, y), np.einsum("ij,ij->j", s, y)
    yy = np.einsum("ij,ij->j", y, y)
    # A factor the model does not use (uses_material: the measured model's kd) stays 1, as it
    # renders: fitted is what is left of y after that term.
    a0 = 1.0 if "diffuse" in terms and "kd" not in model.uses_material else 0.0
    b0 = 1.0 if "specular" in terms and "ks" not in model.uses_material else 0.0
    yy = yy - 2 * a0 * dy - 2 * b0 * sy + a0 * a0 * dd + 2 * a0 * b0 * ds + b0 * b0 * ss
    dy, sy = dy - a0 * dd - b0 * ds, sy - a0 * ds - b0 * ss
    kd, ks, total = np.zeros(3), np.zeros(3), 0.0
    for c in range(3):
        kd[c], ks[c], r = _solve_kd_ks(
            float(dd[c]),
            float(ss[c]),
            float(ds[c]),
            float(dy[c]),
            float(sy[c]),
            float(yy[c]),
            "diffuse" in terms and not a0,
            "specular" in terms and not b0,
        )
        total += r
    return kd + a0, ks + b0, math.sqrt(total / y.size)


class _Axis:
    """Maps [0, 1] onto a float parameter's range (log-scaled when it spans decades)."""

    def __init__(self, p) -> None:
        self.p = p
        lo, hi = float(p.min), float(p.max)
        self.lo, self.hi = lo, hi
        self.log = lo >= 0 and hi / max(lo, (p.step or 1e-3)) > 100

    def value(self, u: float) -> float:
        """The parameter value at ``u``; exactly inside ``[min, max]`` (the log map's rounding
        can overshoot a bound: ``lo + expm1(log1p(hi - lo))`` is not always ``hi``)."""
        u = min(max(u, 0.0), 1.0)
        if self.log:
            v = self.lo + math.expm1(u * math.log1p(self.hi - self.lo))
        else:
            v = self.lo + u * (self.hi - self.lo)
        return self.clamp(v)

    def clamp(self, v: float) -> float:
        return min(max(float(v), self.lo), self.hi)


def _nelder_mead(
    f: Callable[[np.ndarray], float],
    x0: np.ndarray,
    step: float = 0.08,
    iters: int = 200,
    tol: float = 1e-10,
) -> tuple[np.ndarray, float, int]:
    """Minimise ``f`` on the unit cube (points are clipped) from ``x0``."""
    k = len(x0)
    pts = [np.clip(x0, 0, 1)] + [np.clip(x0 + step * np.eye(k)[i], 0, 1) for i in range(k)]
    vals = [f(p) for p in pts]
    evals = len(pts)
    for _ in range(iters):
        order = np.argsort(vals)
        pts = [pts[i] for i in order]
        vals = [vals[i] for i in order]
        if abs(vals[-1] - vals[0]) <= tol * (abs(vals[0]) + tol):
            break
        centroid = np.mean(pts[:-1], axis=0)
        xr = np.clip(centroid + (centroid - pts[-1]), 0, 1)
        fr = f(xr)
        evals += 1
        if fr < vals[0]:
            xe = np.clip(centroid + 2 * (centroid - pts[-1]), 0, 1)
            fe = f(xe)
            evals += 1
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = np.clip(centroid + 0.5 * (pts[-1] - centroid), 0, 1)
            fc = f(xc)
            evals += 1
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                for i in range(1, len(pts)):
                    pts[i] = pts[0] + 0.5 * (pts[i] - pts[0])
                    vals[i] = f(pts[i])
                    evals += 1
    i = int(np.argmin(vals))
    return pts[i], vals[i], evals


#: Start points of a fit before Nelder-Mead: a grid of at most this many points...
MAX_GRID_POINTS = 1024
#: ... else (many parameters) a fixed sample of this many.
SAMPLED_START_POINTS = 400
#: Combinations of a model's choice parameters a fit tries, at most (each a fit of its own).
MAX_CHOICE_COMBINATIONS = 1024


def _start_points(k: int, grid: int) -> tuple[list[np.ndarray], int]:
    """The fit's start points in the unit cube of ``k`` parameters: the centres of a grid of
    ``per`` ticks per axis (``per`` = 400 ** (1 / k) rounded, at least 2, at most ``grid``)
    while that grid has at most :data:`MAX_GRID_POINTS` points (``k <= 10``); for more
    parameters a fixed sample of :data:`SAMPLED_START_POINTS` points (seeded: the same fit
    every time), so that a model with many parameters costs a bounded number of evaluations
    instead of ``2 ** k``. Returns the points and ``per`` (Nelder-Mead's first step is half a
    tick)."""
    per = max(2, min(grid, int(round(400 ** (1.0 / k)))))
    if per**k <= MAX_GRID_POINTS:
        ticks = (np.arange(per) + 0.5) / per
        return [np.array(c) for c in itertools.product(ticks, repeat=k)], per
    return list(np.random.default_rng(0).random((SAMPLED_START_POINTS, k))), per


def fit_model(
    model: type[LightingModel],
    table: BRDFTable,
    start: Mapping[str, Any] | None = None,
    grid: int = 12,
    cancel: Any = None,
    fixed: Collection[str] = (),
) -> FitResult:
    """Fit ``model``'s float parameters and ``kd``, ``ks`` to ``table`` (least squares).

    Parameters
    ----------
    model : LightingModel subclass
    table : BRDFTable
    start : dict, optional
        Values of the parameters that are not fitted (int, bool; defaults otherwise).
    grid : int
        Grid points per fitted parameter before Nelder-Mead (about 400 start points in
        all; :func:`_start_points`). A model whose choice parameters make more than
        :data:`MAX_CHOICE_COMBINATIONS` combinations is refused (``ValueError``).
    cancel : threading.Event or callable, optional
        Checked between choice combinations.
    fixed : collection of str
        Parameters held at their ``start`` value, not fitted (a float) nor tried (a choice):
        a model spec's (:mod:`vislight.analysis.model_specs`, ``microfacet:d=beckmann``).

    Returns
    -------
    FitResult
    """
    base = model.resolve(start)
    fixed = set(fixed)
    floats = [p for p in model.all_params() if p.type == "float" and p.name not in fixed]
    choices = [p for p in model.all_params() if p.type == "choice" and p.name not in fixed]
    combos = math.prod(len(p.choices) for p in choices)
    if combos > MAX_CHOICE_COMBINATIONS:
        raise ValueError(
            f"model {model.name!r}: its choices make {combos} combinations to fit, more than "
            f"{MAX_CHOICE_COMBINATIONS} (each is a fit of its own); fit fewer choices"
        )
    best: tuple[float, dict, np.ndarray, np.ndarray, list] | None = None
    evals = 0
    for combo in itertools.product(*[p.choices for p in choices]) if choices else [()]:
        if cancel is not None and (cancel.is_set() if hasattr(cancel, "is_set") else cancel()):
            raise ReferenceCancelled("fit cancelled")
        values = dict(base)
        values.update({p.name: c for p, c in zip(choices, combo)})
        inactive = set(model.inactive_params(values))  # an unchosen term's: left as it is
        axes = [_Axis(p) for p in floats if p.name not in inactive]

        def at(u: np.ndarray, values: dict = values, axes: list = axes) -> dict:
            v = dict(values)
            v.update({a.p.name: a.value(float(x)) for a, x in zip(axes, u)})
            return v

        def objective(u: np.ndarray) -> float:
            return _linear_fit(model, at(u), table)[2]

        if axes:
            cands, per = _start_points(len(axes), grid)
            scores = [objective(c) for c in cands]
            evals += len(cands)
            u0 = cands[int(np.argmin(scores))]
            u, _, e = _nelder_mead(objective, u0, step=0.5 / per)
            evals += e
            v = at(u)
        else:
            v = values
        kd, ks, err = _linear_fit(model, v, table)
        evals += 1
        if best is None or err < best[0]:
            best = (err, v, kd, ks, axes)
    assert best is not None
    err, v, kd, ks, axes = best
    # Clamp after the optimiser: every fitted value within its parameter's range, exactly.
    v = dict(v)
    for a in axes:
        v[a.p.name] = a.clamp(v[a.p.name])
    material = {"kd": tuple(float(x) for x in kd), "ks": tuple(float(x) for x in ks)}
    return FitResult(model.name, dict(model.resolve(v)), material, float(err), evals)


def object_mask(coverage: np.ndarray, ref_coverage: np.ndarray | None = None) -> np.ndarray:
    """The object's interior pixels: covered, with all four neighbours covered (and fully covered in
    the reference).

    Silhouette pixels are left out: the reference averages each pixel's area
    (box filter) while the rasteriser samples its centre, a difference of the
    pixel grid, not of the lighting model.
    """
    c = np.asarray(coverage, bool)
    m = np.zeros_like(c)
    m[1:-1, 1:-1] = c[1:-1, 1:-1] & c[:-2, 1:-1] & c[2:, 1:-1] & c[1:-1, :-2] & c[1:-1, 2:]
    if ref_coverage is not None:
        m &= np.asarray(ref_coverage) > 0.999
    return m


def rel_rmse(image: np.ndarray, reference: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Relative RMSE ``rms(image - reference) / rms(reference)`` over ``mask`` (all channels;
    no mask: every value)."""
    a = np.asarray(image, np.float64)
    b = np.asarray(reference, np.float64)
    if mask is not None:
        a, b = a[mask], b[mask]
    den = math.sqrt(float(np.mean(b * b))) if b.size else 0.0
    return math.sqrt(float(np.mean((a - b) ** 2))) / den if den > 0 else float("nan")
