"""BRDF plots of lighting models (NumPy only): polar, albedo, 3D lobe, theta_h/theta_d slice.

What Disney's BRDF Explorer shows of a BRDF, computed from a model's NumPy twin
(:meth:`vislight.models.base.LightingModel.evaluate`, tested equal to its GLSL) and
vectorised. Everything is in the surface's local frame: the normal ``n = +z``, the
model's tangent the default one along ``+y`` (:func:`vislight.models.glsl.tangent`).

The BRDF
    ``D`` and ``S`` are ``pi * BRDF * cos(theta_l)`` in vislight's units
    (:mod:`vislight.models.base`), so with the material's colours ``kd`` and ``ks``
    (:mod:`vislight.scene.material`; ``ka`` multiplies ambient light and is left
    out) the BRDF in 1/sr is ``f(l, v) = (kd D + ks S) / (pi cos theta_l)``, an RGB
    triple (:class:`Brdf`). It is 0 where ``l`` or ``v`` is below the surface.
The plane of incidence
    At incident angle ``theta_i`` and azimuth ``phi_i`` the light is at
    ``l = Rz(phi_i) (-sin theta_i, 0, cos theta_i)`` and the viewer at
    ``v = Rz(phi_i) (sin theta_o, 0, cos theta_o)``: with ``phi_i = 0`` the light
    is at azimuth 180 degrees, ``theta_o`` runs from -90 to 90 and the mirror
    direction is ``theta_o = +theta_i`` (:func:`polar`).
Half and difference angles
    Rusinkiewicz's ``(theta_h, phi_h, theta_d, phi_d)``: ``h`` at ``(theta_h,
    phi_h)``, ``l`` at ``(theta_d, phi_d)`` about ``h``, ``v = reflect(-l, h)``
    (:func:`half_difference`); :func:`slice_grid` is BRDF Explorer's image slice
    (``phi_d = 90`` degrees), :func:`theta_h_curve` its cartesian plot against ``theta_h``.
Albedo
    ``a(theta_i) = integral over the hemisphere of f(l, v) cos theta_o dv``
    (Lambert with ``kd = 1``: 1 at every angle), estimated by :func:`albedo` with
    randomly shifted Hammersley points and multiple importance sampling; its
    standard error comes from independent replicates, so it is an honest one.

Each plot function takes anything with the :class:`Brdf` call signature
(``brdf(l, v) -> (..., 3)``, a ``label``), not only a model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.scene.material import resolve_material

__all__ = [
    "VIEW_COLOURS",
    "slice_levels",
    "CHANNELS",
    "LUMINANCE",
    "check_theta_in",
    "BrdfError",
    "Brdf",
    "Curve",
    "Slice",
    "Lobe",
    "incident",
    "plane_direction",
    "half_difference",
    "polar",
    "theta_h_curve",
    "slice_grid",
    "geodesic_hemisphere",
    "lobe",
    "lobe_points",
    "channel",
    "shown",
]

#: The colours of the app's two views (left, right): the dock and ``vislight plot`` draw each
#: view's model (``--model``, ``--compare``) in its view's colour.
VIEW_COLOURS = {"left": "#1f77b4", "right": "#e6550d"}
#: What a plot shows of the RGB BRDF.
CHANNELS = ("luminance", "r", "g", "b")
#: Rec. 709 luminance of linear RGB.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
_N = np.array([0.0, 0.0, 1.0])


class BrdfError(ValueError):
    """A BRDF cannot be plotted: non-finite values, an angle out of range."""


def check_theta_in(theta_in_deg: float) -> float:
    """``theta_in_deg`` as a float if it is in [0, 90) degrees, else :class:`BrdfError`."""
    t = float(theta_in_deg)
    if not (math.isfinite(t) and 0.0 <= t < 90.0):
        raise BrdfError(f"the incident angle must be in [0, 90) degrees, got {theta_in_deg!r}")
    return t


@dataclass(frozen=True)
class Brdf:
    """A lighting model with its parameter values and the material's colours, as a BRDF.

    Build it with :meth:`of`. Calling it gives ``f(l, v)`` in 1/sr, shape ``(..., 3)``.
    """

    model: type[LightingModel]
    params: Mapping[str, Any]
    kd: tuple[float, float, float] = (0.8, 0.8, 0.8)
    ks: tuple[float, float, float] = (0.5, 0.5, 0.5)

    @classmethod
    def of(
        cls,
        model: type[LightingModel],
        params: Mapping[str, Any] | None = None,
        material: Mapping[str, Any] | None = None,
    ) -> Brdf:
        """``model`` with ``params`` (defaults fill the rest) and the material's ``kd``, ``ks``
        (validated: :class:`~vislight.models.schema.ParamValueError` names a bad value); 1 for
        a factor the model does not use, as its picture (``uses_material``: the measured
        model's BRDF is the material's as measured, whatever the object's ``kd``)."""
        mat = resolve_material(material)
        uses = model.uses_material
        kd, ks = (tuple(mat[k]) if k in uses else (1.0, 1.0, 1.0) for k in ("kd", "ks"))
        return cls(model, model.resolve(params), kd, ks)

    @property
    def label(self) -> str:
        return self.model.label

    @property
    def rgb(self) -> bool:
        """Whether the model has colour terms (``rgb_terms``, e.g. a measured material)."""
        return self.model.has_rgb_terms()

    @property
    def grey(self) -> bool:
        """Whether the BRDF is the same in every channel (grey ``kd``, ``ks``, no colour term)."""
        return len(set(self.kd)) == 1 and len(set(self.ks)) == 1 and not self.rgb

    def weights(self) -> tuple[float, float]:
        """Luminance of ``kd`` and ``ks``: how much each term counts (importance sampling)."""
        return float(LUMINANCE @ self.kd), float(LUMINANCE @ self.ks)

    def terms(self, l: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The model's ``(D, S)`` at unit ``l``, ``v`` (..., 3) about ``n = +z``."""
        return self.model.evaluate(_N, l, v, self.params)

    def terms_rgb(self, l: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The model's ``(D, S)`` per channel, ``(..., 3)`` each (colour terms in colour)."""
        return self.model.evaluate_rgb(_N, l, v, self.params)

    def scalar(self, l: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``lum(kd) D + lum(ks) S``, 0 below the surface: the importance of a direction."""
        d, s = self.terms(l, v)
        wd, ws = self.weights()
        ok = (l[..., 2] > 0) & (v[..., 2] >= 0)
        with np.errstate(invalid="ignore"):
            return np.where(ok & np.isfinite(d + s), wd * d + ws * s, 0.0)

    def __call__(self, l: np.ndarray, v: np.ndarray) -> np.ndarray:
        l, v = np.asarray(l, dtype=np.float64), np.asarray(v, dtype=np.float64)
        if self.rgb:
            d, s = self.terms_rgb(l, v)
        else:
            d, s = (t[..., None] for t in self.terms(l, v))
        cl = l[..., 2]
        ok = (cl > 0) & (v[..., 2] >= 0)
        kd, ks = np.asarray(self.kd), np.asarray(self.ks)
        with np.errstate(all="ignore"):
            f = (kd * d + ks * s) / (math.pi * cl[..., None])
            f = np.where(ok[..., None], f, 0.0)
        bad = ~np.isfinite(f).all(axis=-1)
        if bad.any():
            lb, vb = np.broadcast_arrays(l, v)
            raise BrdfError(
                f"model {self.model.name!r} gives non-finite BRDF values at {int(bad.sum())} of "
                f"{bad.size} directions (first: l = {_fmt(lb[bad][0])}, v = {_fmt(vb[bad][0])})"
            )
        return f


def _fmt(x: np.ndarray) -> str:
    return "(" + ", ".join(f"{c:.4g}" for c in x) + ")"


# ----------------------------------------------------------------------
# Directions
def _rz(phi: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def incident(theta_in_deg: float, phi_in_deg: float = 0.0) -> np.ndarray:
    """The unit direction towards the light, ``Rz(phi_i) (-sin theta_i, 0, cos theta_i)``."""
    t = math.radians(theta_in_deg)
    return _rz(math.radians(phi_in_deg)) @ np.array([-math.sin(t), 0.0, math.cos(t)])


def plane_direction(theta_deg, phi_in_deg: float = 0.0) -> np.ndarray:
    """Unit directions ``Rz(phi_i) (sin theta, 0, cos theta)`` in the plane of incidence."""
    t = np.radians(np.asarray(theta_deg, dtype=np.float64))
    d = np.stack([np.sin(t), np.zeros_like(t), np.cos(t)], axis=-1)
    return d @ _rz(math.radians(phi_in_deg)).T


def half_difference(theta_h, theta_d, phi_d_deg: float = 90.0, phi_h_deg: float = 0.0):
    """``(l, v)`` of half angle ``theta_h`` (degrees, at azimuth ``phi_h``) and difference
    angles ``(theta_d, phi_d)`` (Rusinkiewicz 1998); ``theta_h``, ``theta_d`` broadcast."""
    th, td = np.broadcast_arrays(
        np.radians(np.asarray(theta_h, dtype=np.float64)),
        np.radians(np.asarray(theta_d, dtype=np.float64)),
    )
    pd, ph = math.radians(phi_d_deg), math.radians(phi_h_deg)
    d = np.stack([np.sin(td) * math.cos(pd), np.sin(td) * math.sin(pd), np.cos(td)], axis=-1)
    ct, st = np.cos(th), np.sin(th)
    # rotate d about y by theta_h (z goes to h), then about z by phi_h
    x = ct * d[..., 0] + st * d[..., 2]
    z = -st * d[..., 0] + ct * d[..., 2]
    l = np.stack([x, d[..., 1], z], axis=-1) @ _rz(ph).T
    h = np.stack([st, np.zeros_like(st), ct], axis=-1) @ _rz(ph).T
    v = 2.0 * np.sum(h * l, axis=-1)[..., None] * h - l
    return l, v


# ----------------------------------------------------------------------
# Curves and grids
@dataclass(frozen=True)
class Curve:
    """BRDF values along one angle (degrees): ``values`` (N, 3) in 1/sr, ``cos_in`` the cosine
    of the light direction at each sample (the "x cos theta" option)."""

    x_deg: np.ndarray
    values: np.ndarray
    cos_in: np.ndarray
    label: str = ""


def polar(brdf, theta_in_deg: float, phi_in_deg: float = 0.0, step_deg: float = 0.5) -> Curve:
    """The BRDF in the plane of incidence, ``theta_o`` from -90 to 90 degrees (module docstring).

    ``step_deg`` divides 180 (BRDF Explorer's 0.5 degrees by default).
    """
    theta_in_deg = check_theta_in(theta_in_deg)
    steps = int(round(180.0 / step_deg))
    theta_o = np.linspace(-90.0, 90.0, steps + 1)
    l = incident(theta_in_deg, phi_in_deg)
    v = plane_direction(theta_o, phi_in_deg)
    cos_in = np.full(theta_o.shape, math.cos(math.radians(theta_in_deg)))
    return Curve(theta_o, brdf(l, v), cos_in, getattr(brdf, "label", ""))


def theta_h_curve(
    brdf, theta_d_deg: float, phi_d_deg: float = 90.0, phi_h_deg: float = 0.0, step_deg=0.5
) -> Curve:
    """The BRDF against ``theta_h`` (0 to 90 degrees) at fixed ``theta_d``, ``phi_d``."""
    theta_d_deg = check_theta_in(theta_d_deg)
    theta_h = np.linspace(0.0, 90.0, int(round(90.0 / step_deg)) + 1)
    l, v = half_difference(theta_h, theta_d_deg, phi_d_deg, phi_h_deg)
    return Curve(theta_h, brdf(l, v), np.clip(l[..., 2], 0.0, 1.0), getattr(brdf, "label", ""))


@dataclass(frozen=True)
class Slice:
    """The BRDF on a ``theta_h`` x ``theta_d`` grid (cell centres, degrees): ``values`` is
    (len(theta_d), len(theta_h), 3), row ``i`` at ``theta_d[i]``."""

    theta_h_deg: np.ndarray
    theta_d_deg: np.ndarray
    values: np.ndarray
    cos_in: np.ndarray
    phi_d_deg: float = 90.0
    label: str = ""


def slice_grid(brdf, resolution: int = 90, phi_d_deg: float = 90.0, phi_h_deg=0.0) -> Slice:
    """BRDF Explorer's image slice: ``theta_h`` on x, ``theta_d`` on y, 0-90 degrees each, at
    ``phi_d`` (90 degrees), ``resolution`` cells a side (sampled at the cells' centres)."""
    if resolution < 2:
        raise BrdfError(f"a slice needs at least 2 cells a side, got {resolution}")
    centres = (np.arange(resolution) + 0.5) * (90.0 / resolution)
    l, v = half_difference(centres[None, :], centres[:, None], phi_d_deg, phi_h_deg)
    return Slice(
        centres,
        centres.copy(),
        brdf(l, v),
        np.clip(l[..., 2], 0.0, 1.0),
        float(phi_d_deg),
        getattr(brdf, "label", ""),
    )


# ----------------------------------------------------------------------
# The 3D lobe
def geodesic_hemisphere(frequency: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """A geodesic hemisphere (z >= 0): the upper half of an octahedron, each of its 4 faces
    cut into ``frequency**2`` triangles, projected onto the unit sphere.

    Returns unit vertices (P, 3) and triangles (4 frequency^2, 3) of vertex indices,
    counter-clockwise seen from outside; the rim lies exactly on the equator.
    """
    f = int(frequency)
    if f < 1:
        raise BrdfError(f"the hemisphere's frequency must be at least 1, got {frequency!r}")
    corners = np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0], [0, -1.0, 0]])
    top = np.array([0.0, 0.0, 1.0])
    i, j = np.meshgrid(np.arange(f + 1), np.arange(f + 1), indexing="ij")
    keep = i + j <= f
    i, j = i[keep], j[keep]
    index = -np.ones((f + 1, f + 1), dtype=np.int64)
    index[i, j] = np.arange(len(i))
    a, b = np.meshgrid(np.arange(f), np.arange(f), indexing="ij")
    up = a + b <= f - 1
    down = a + b <= f - 2
    tri = [
        np.stack([index[a[up], b[up]], index[a[up] + 1, b[up]], index[a[up], b[up] + 1]], -1),
        np.stack(
            [
                index[a[down] + 1, b[down]],
                index[a[down] + 1, b[down] + 1],
                index[a[down], b[down] + 1],
            ],
            -1,
        ),
    ]
    tri = np.concatenate(tri)
    points, faces = [], []
    for k in range(4):
        p0, p1 = corners[k], corners[(k + 1) % 4]
        # barycentric: vertex (i, j) = (1 - (i + j)/f) top + (i/f) p0 + (j/f) p1
        pts = ((f - i - j)[:, None] * top + i[:, None] * p0 + j[:, None] * p1) / f
        faces.append(tri + k * len(i))
        points.append(pts)
    pts = np.concatenate(points)
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    key = np.round(pts * 1e9).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # keep the first-seen order (stable across numpy versions)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return pts[first[order]], rank[inverse.reshape(-1)][np.concatenate(faces)]


@dataclass(frozen=True)
class Lobe:
    """The BRDF over the outgoing hemisphere: unit ``directions`` (P, 3), ``triangles`` of a
    geodesic hemisphere, ``values`` (P, 3) for the incident direction ``l``."""

    directions: np.ndarray
    triangles: np.ndarray
    values: np.ndarray
    l: np.ndarray
    theta_in_deg: float
    phi_in_deg: float
    label: str = ""

    @property
    def cos_in(self) -> float:
        return float(self.l[2])


def lobe(brdf, theta_in_deg: float, phi_in_deg: float = 0.0, frequency: int = 32) -> Lobe:
    """The 3D lobe: the BRDF at every vertex of :func:`geodesic_hemisphere` for the light at
    ``(theta_i, phi_i)``."""
    theta_in_deg = check_theta_in(theta_in_deg)
    dirs, tris = geodesic_hemisphere(frequency)
    l = incident(theta_in_deg, phi_in_deg)
    return Lobe(
        dirs, tris, brdf(l, dirs), l, theta_in_deg, float(phi_in_deg), getattr(brdf, "label", "")
    )


def lobe_points(lb: Lobe, which: str = "luminance", log: bool = False, times_cos=False):
    """The lobe's vertices moved outward by the shown value (:func:`shown`): (P, 3)."""
    r = shown(lb.values, which, log, lb.cos_in if times_cos else None)
    return lb.directions * r[:, None]


# ----------------------------------------------------------------------
# What a plot shows
def channel(values: np.ndarray, which: str = "luminance") -> np.ndarray:
    """One channel of RGB ``values`` (..., 3): ``luminance`` (Rec. 709), ``r``, ``g`` or ``b``."""
    values = np.asarray(values, dtype=np.float64)
    if which == "luminance":
        return values @ LUMINANCE
    if which in ("r", "g", "b"):
        return values[..., "rgb".index(which)]
    raise BrdfError(f"unknown channel {which!r} (expected {', '.join(CHANNELS)})")


def shown(values, which: str = "luminance", log: bool = False, cos_in=None) -> np.ndarray:
    """What a plot draws of ``values``: a channel, times ``cos_in`` (the "x cos theta"
    option: the reflected radiance per unit irradiance, what the views render / pi), then
    ``log10(x + 1)`` if ``log``."""
    x = channel(values, which)
    if cos_in is not None:
        x = x * np.asarray(cos_in)
    return np.log10(np.maximum(x, 0.0) + 1.0) if log else x


def slice_levels(values: Sequence[np.ndarray]) -> tuple[float, float | None]:
    """The θh/θd slices' colour scales (one rule for ``vislight plot --kind slice`` and the
    BRDF dock).

    Parameters
    ----------
    values : sequence of ndarray
        The values shown of each model's slice (one or two).

    Returns
    -------
    top : float
        The models' shared scale, 0 to the larger 95th percentile (grazing peaks would hide
        the rest).
    lim : float or None
        The difference of two (right minus left), symmetric about 0 to the 99th percentile
        of its magnitude; ``None`` for one model. A scale that would be 0 is 1.
    """
    top = max([float(np.percentile(x, 95)) for x in values] + [0.0]) or 1.0
    if len(values) != 2:
        return top, None
    return top, float(np.percentile(np.abs(values[1] - values[0]), 99)) or 1.0
