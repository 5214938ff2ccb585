"""The catalogue of hard cases: inputs where lighting formulas break, named and explained.

Used by the test suite and by ``vislight check``. Four kinds:

``direction``
    ``(n, l, v)`` configurations where a formula divides by zero, takes an
    undefined vector or jumps: grazing light and view, the light behind the
    viewer (``l = -v``), the light behind the surface, normal incidence,
    ``l = v``, back faces. Each case holds exact points and *sweeps*: paths
    of directions through the singular configuration, on which the result
    must be continuous (:func:`sweep_jumps`).
``parameter``
    Every parameter of a model at its minimum, maximum and the values a
    slider reaches next to them, generated from the model's schema
    (:func:`parameter_settings`), so third-party models get them too.
``geometry``
    Meshes that produce bad normals or bad precision: zero-length and NaN
    normals, zero-area and sliver triangles, duplicated vertices, a mesh far
    from the origin, a tiny mesh, no normals, inverted normals.
``light``
    A point light on the surface, a spot light with a zero cut-off, a
    directional light of zero length, zero and very large intensity.

A result passes when it is finite and non-negative everywhere, continuous on
every sweep, and (on the GPU) within :func:`allowed_difference` of the NumPy
reference evaluated on the same float32 inputs.

:func:`bounded_error` measures how far the bounded formulations of the
built-in models (documented in their docstrings) are from the exact formulas,
on the region where the exact ones are finite.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.models.glsl import dot, reflect
from vislight.scene.lights import Light

__all__ = [
    "SWEEP_POINTS",
    "SWEEP_HALF_WIDTH",
    "Samples",
    "DirectionCase",
    "SceneCase",
    "DIRECTION_CASES",
    "GEOMETRY_CASES",
    "LIGHT_CASES",
    "parameter_settings",
    "direction_samples",
    "sweep_jumps",
    "perturbation_sensitivity",
    "allowed_difference",
    "EXACT",
    "bounded_error",
]

#: Points per sweep.
SWEEP_POINTS = 513
#: Sweeps span the singular configuration +- this angle (radians), as ``t = w u^3``, ``u`` in [-1, 1].
SWEEP_HALF_WIDTH = 0.05


def _unit(a) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _rot(axis, angle) -> np.ndarray:
    """Rotation matrices about unit ``axis`` by ``angle`` (array), Rodrigues."""
    axis = _unit(axis)
    angle = np.asarray(angle, dtype=np.float64)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def _sweep_t() -> np.ndarray:
    u = np.linspace(-1.0, 1.0, SWEEP_POINTS)
    return SWEEP_HALF_WIDTH * u**3


# ----------------------------------------------------------------------
# Direction cases
@dataclass
class Samples:
    """Direction samples of one case: unit vectors ``(K, 3)`` and the sweeps among them.

    ``sweeps`` are ``(start, stop)`` slices of consecutive samples forming a
    path through a singular configuration (:data:`SWEEP_POINTS` each).
    """

    n: np.ndarray
    l: np.ndarray
    v: np.ndarray
    sweeps: list[tuple[int, int]] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.n)


class _Builder:
    """Accumulates points and sweeps in several frames (canonical and rotated)."""

    def __init__(self, frames: Sequence[np.ndarray]) -> None:
        self.frames = frames
        self.n: list[np.ndarray] = []
        self.l: list[np.ndarray] = []
        self.v: list[np.ndarray] = []
        self.sweeps: list[tuple[int, int]] = []
        self.count = 0

    def _add(self, n, l, v, sweep: bool) -> None:
        n, l, v = np.broadcast_arrays(_unit(n), _unit(l), _unit(v))
        for r in self.frames:
            k = len(n)
            self.n.append(n @ r.T)
            self.l.append(l @ r.T)
            self.v.append(v @ r.T)
            if sweep:
                self.sweeps.append((self.count, self.count + k))
            self.count += k

    def points(self, n, l, v) -> None:
        n, l, v = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (n, l, v))
        self._add(n, l, v, sweep=False)

    def sweep(self, n, l, v) -> None:
        """A path: any of ``n, l, v`` may be ``(SWEEP_POINTS, 3)``, the others fixed."""
        self._add(np.atleast_2d(n), np.atleast_2d(l), np.atleast_2d(v), sweep=True)

    def samples(self) -> Samples:
        return Samples(
            np.concatenate(self.n), np.concatenate(self.l), np.concatenate(self.v), self.sweeps
        )


def _frames() -> list[np.ndarray]:
    """The canonical frame (n = +z) and one fixed, generic rotation of it."""
    r = _rot(_unit([0.3, -0.8, 0.5]), 2.1)
    return [np.eye(3), r]


Z = np.array([0.0, 0.0, 1.0])
X = np.array([1.0, 0.0, 0.0])
Y = np.array([0.0, 1.0, 0.0])


def _tilt(a, b, t) -> np.ndarray:
    """Unit vectors ``cos(t) a + sin(t) b`` (``a``, ``b`` orthonormal)."""
    t = np.asarray(t, dtype=float)[..., None]
    return np.cos(t) * a + np.sin(t) * b


def _grazing_light(b: _Builder) -> None:
    t = _sweep_t()
    l = _tilt(X, Z, t)  # n.l = sin t crosses 0 at t = 0
    for v in (Z, _unit(-X + Z), _unit(-X + 0.05 * Z), _unit(X + Z), Y, _unit([0.3, 0.5, 0.8])):
        b.sweep(Z, l, v)
    ls = [X, _unit(X + 1e-7 * Z), _unit(X - 1e-7 * Z), _unit(X + Y), _unit(X + Y + 1e-7 * Z)]
    vs = [Z, _unit(-X + Z), _unit(X + Z), _unit(-X - Y + 0.1 * Z), Y, -X]
    for l_ in ls:
        for v_ in vs:
            b.points(Z, l_, v_)


def _grazing_view(b: _Builder) -> None:
    t = _sweep_t()
    v = _tilt(X, Z, t)  # n.v = sin t crosses 0: the silhouette
    for l in (
        Z,
        _unit(-X + Z),
        _unit(-X + 0.05 * Z),
        _unit(X + Z),
        Y,
        -X,
        X,
        _unit([0.3, 0.5, 0.8]),
    ):
        b.sweep(Z, l, v)
    vs = [X, _unit(X + 1e-7 * Z), _unit(X - 1e-7 * Z), _unit(X + Y)]
    ls = [Z, _unit(-X + Z), -X, X, _unit(-X + 1e-7 * Z), _unit(X + Y + 0.5 * Z)]
    for v_ in vs:
        for l_ in ls:
            b.points(Z, l_, v_)


def _light_behind_viewer(b: _Builder) -> None:
    t = _sweep_t()
    for v in (Z, _unit(X + Z), _unit(X + 0.01 * Z), X, _unit(X - 0.2 * Z), _unit([0.3, 0.5, 0.8])):
        a1 = _unit(np.cross(v, Y if abs(v[1]) < 0.9 else X))
        a2 = np.cross(v, a1)
        for axis in (a1, a2):
            b.sweep(Z, (-v) @ _rot(axis, t).transpose(0, 2, 1), v)
        b.points(Z, -v, v)


def _light_behind_surface(b: _Builder) -> None:
    rng = np.random.default_rng(41)
    l = _unit(rng.normal(size=(96, 3)))
    l[:, 2] = -np.abs(l[:, 2])
    v = _unit(rng.normal(size=(96, 3)))
    b.points(Z, l, v)
    b.points(Z, -Z, [Z, X, _unit(X + Z), -Z, _unit(-X + 0.2 * Z)])
    t = _sweep_t()
    b.sweep(Z, _tilt(-Z, X, t), _unit(X + Z))  # around l = -n


def _normal_incidence(b: _Builder) -> None:
    t = _sweep_t()
    b.points(Z, Z, Z)
    b.points(Z, Z, [X, _unit(X + Z), -Z, _unit(-X + 0.01 * Z)])
    b.points(Z, [X, _unit(X + Z), -Z, _unit(-X + 0.01 * Z)], Z)
    tilted = _tilt(Z, X, t)
    b.sweep(Z, tilted, Z)  # l through n, v = n
    b.sweep(Z, Z, tilted)  # v through n, l = n
    b.sweep(Z, tilted, tilted)  # l = v through n (the azimuth is undefined at t = 0)
    b.sweep(Z, tilted, _tilt(Z, X, -t))  # mirror pair, h = n all along
    b.sweep(Z, _tilt(Z, Y, t), tilted)  # perpendicular azimuths


def _light_equals_view(b: _Builder) -> None:
    t = _sweep_t()
    for v in (_unit(X + Z), _unit(X + 0.01 * Z), X, _unit([0.3, 0.5, 0.8]), _unit(X - 0.3 * Z)):
        b.points(Z, v, v)
        axis = _unit(np.cross(v, Z)) if abs(v[2]) < 0.99 else X
        b.sweep(Z, v @ _rot(axis, t).transpose(0, 2, 1), v)
        b.sweep(Z, v @ _rot(np.cross(v, axis), t).transpose(0, 2, 1), v)


def _back_faces(b: _Builder) -> None:
    rng = np.random.default_rng(43)
    v = _unit(rng.normal(size=(96, 3)))
    v[:, 2] = -np.abs(v[:, 2])
    l = _unit(rng.normal(size=(96, 3)))
    b.points(Z, l, v)
    b.points(Z, [Z, _unit(X + Z), -Z, X], -Z)
    t = _sweep_t()
    b.sweep(Z, _unit(X + Z), _tilt(-Z, X, t))  # around v = -n
    b.sweep(Z, _tilt(-Z, X, t), _tilt(-Z, X, -t))  # both below, mirror pair


@dataclass(frozen=True)
class DirectionCase:
    """A named configuration of ``n``, ``l``, ``v`` and why it is hard."""

    name: str
    explanation: str
    build: Callable[[_Builder], None]

    def samples(self) -> Samples:
        b = _Builder(_frames())
        self.build(b)
        return b.samples()


DIRECTION_CASES: tuple[DirectionCase, ...] = (
    DirectionCase(
        "grazing-light",
        "n.l = 0 and +-1e-7, light sweeping through the terminator: a hard "
        "n.l > 0 cut-off jumps there; (n.l)^k with k < 1 has an infinite slope",
        _grazing_light,
    ),
    DirectionCase(
        "grazing-view",
        "n.v = 0 and +-1e-7, view sweeping through the silhouette: "
        "1/sqrt(n.v) (Ward), (n.v)^(k-1) (Minnaert) and tan(beta) (Oren-Nayar) blow up",
        _grazing_view,
    ),
    DirectionCase(
        "light-behind-viewer",
        "l = -v: l + v = 0, the half vector is undefined (Blinn-Phong, Ward)",
        _light_behind_viewer,
    ),
    DirectionCase(
        "light-behind-surface",
        "n.l < 0 down to l = -n: no light may leak onto the unlit "
        "side, powers of negative numbers are undefined",
        _light_behind_surface,
    ),
    DirectionCase(
        "normal-incidence",
        "v = n and l = n: Oren-Nayar's azimuth is undefined, "
        "1 - n.v = 0 (Minnaert thesis form), h = n (the specular peak)",
        _normal_incidence,
    ),
    DirectionCase(
        "light-equals-view",
        "l = v (retro-reflection): h = l = v, r.v = 2(n.l)^2 - 1",
        _light_equals_view,
    ),
    DirectionCase(
        "back-faces",
        "n.v < 0: the viewer is behind the surface (interpolated normals at "
        "silhouettes, open meshes)",
        _back_faces,
    ),
)


def direction_samples(names: Sequence[str] | None = None) -> dict[str, Samples]:
    """Samples of the direction cases (all, or those named)."""
    cases = DIRECTION_CASES if names is None else [c for c in DIRECTION_CASES if c.name in names]
    return {c.name: c.samples() for c in cases}


# ----------------------------------------------------------------------
# Parameter cases
def _numeric_values(p) -> list[tuple[str, Any]]:
    lo, hi = p.min, p.max
    if p.type == "int":
        step = max(1, int(p.step or 1))
        vals = [
            ("min", int(lo)),
            ("min+step", int(lo) + step),
            ("max-step", int(hi) - step),
            ("max", int(hi)),
        ]
    else:
        step = float(p.step) if p.step else (hi - lo) * 1e-3
        if p.log and lo > 0:
            near_lo, near_hi = lo * (hi / lo) ** 1e-3, hi / (hi / lo) ** 1e-3
        else:
            near_lo, near_hi = lo + step, hi - step
        vals = [
            ("min", float(lo)),
            ("min+step", near_lo),
            ("max-step", near_hi),
            ("max", float(hi)),
        ]
    out, seen = [], set()
    for label, x in vals:
        if lo <= x <= hi and x not in seen:
            seen.add(x)
            out.append((label, x))
    return out


def parameter_settings(model: type[LightingModel]) -> list[tuple[str, dict[str, Any]]]:
    """Named parameter settings covering every parameter's extremes, from the schema.

    The defaults; each ``float``/``int`` parameter at its minimum, maximum and
    one slider step inside them (the others at their defaults); each ``bool``
    both ways; each ``color`` at 0 and at its maximum (100 when unbounded).
    Every combination of ``choice`` values (they switch formulas) is crossed
    with all of these.
    """
    params = model.all_params()
    single: list[tuple[str, dict[str, Any]]] = [("defaults", {})]
    for p in params:
        if p.type in ("float", "int"):
            for label, x in _numeric_values(p):
                single.append((f"{p.name}={x:g} ({label})", {p.name: x}))
        elif p.type == "bool":
            single += [(f"{p.name}={b}", {p.name: b}) for b in (False, True)]
        elif p.type == "color":
            hi = p.max if p.max is not None else 100.0
            single += [
                (f"{p.name}=0", {p.name: (0.0, 0.0, 0.0)}),
                (f"{p.name}={hi:g}", {p.name: (hi, hi, hi)}),
            ]
    choices = [p for p in params if p.type == "choice"]
    combos: list[dict[str, Any]] = [{}]
    for p in choices:
        combos = [dict(c, **{p.name: ch}) for c in combos for ch in p.choices]
    out = []
    for combo in combos:
        tag = ", ".join(
            f"{k}={v}"
            for k, v in combo.items()
            if v != next(p.default for p in choices if p.name == k)
        )
        for label, values in single:
            merged = dict(values, **combo)
            name = label if not tag else (tag if label == "defaults" else f"{tag}, {label}")
            out.append((name, merged))
    return out


# ----------------------------------------------------------------------
# Continuity
#: Bisection steps :func:`sweep_jumps` takes on each suspect interval (down to ~1e-15 rad).
BISECTIONS = 40
#: Suspect intervals per sweep: the largest steps between neighbouring samples.
SUSPECTS = 4


def _midpoint(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    m = a + b
    return m / np.linalg.norm(m, axis=-1, keepdims=True)


def sweep_jumps(
    model: type[LightingModel],
    values: Mapping[str, Any] | None,
    samples: Samples,
    terms: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[float, float]:
    """The largest jump of ``D`` and of ``S`` along the sweeps of ``samples`` (0 where continuous).

    On each sweep the :data:`SUSPECTS` largest steps between neighbouring
    samples are bisected :data:`BISECTIONS` times in float64 (the midpoint of
    two directions is their normalised sum), keeping the half with the larger
    step. A continuous function's step shrinks with the interval, however
    steep it is (Ward's alpha = 1e-4 highlight is 1e-4 rad wide); a jump's
    does not. A step that keeps more than half of its size down to ~1e-15 rad
    (and is above 1e-6 of the values' size) is reported as a jump of that
    size. Functions with an infinite slope of Hölder exponent below ~0.025
    (``x^0.01``, visually a jump) count as jumps too.

    Returns
    -------
    (float, float)
        The largest jump of ``D`` and of ``S``.
    """
    p = model.resolve(values)
    d, s = terms if terms is not None else model.evaluate(samples.n, samples.l, samples.v, p)
    out = []
    for which, f in enumerate((d, s)):
        idx = []
        for a, b in samples.sweeps:
            steps = np.abs(np.diff(f[a:b]))
            top = np.argsort(steps)[-SUSPECTS:]
            idx.extend(a + top[steps[top] > 0])
        if not idx:
            out.append(0.0)
            continue
        i = np.asarray(idx)
        A = [x[i] for x in (samples.n, samples.l, samples.v)]
        B = [x[i + 1] for x in (samples.n, samples.l, samples.v)]
        fa, fb = f[i].copy(), f[i + 1].copy()
        initial = np.abs(fb - fa)
        for _ in range(BISECTIONS):
            M = [_midpoint(x, y) for x, y in zip(A, B)]
            fm = model.evaluate(*M, p)[which]
            left = np.abs(fm - fa) >= np.abs(fb - fm)
            for k in range(3):
                B[k] = np.where(left[:, None], M[k], B[k])
                A[k] = np.where(left[:, None], A[k], M[k])
            fb = np.where(left, fm, fb)
            fa = np.where(left, fa, fm)
        left_over = np.abs(fb - fa)
        floor = 1e-6 * max(1.0, float(np.max(np.abs(f))))
        jump = np.where((left_over > 0.5 * initial) & (left_over > floor), left_over, 0.0)
        out.append(float(np.max(jump)))
    return out[0], out[1]


# ----------------------------------------------------------------------
# GPU vs NumPy tolerance
def perturbation_sensitivity(
    model: type[LightingModel], n, l, v, values, reps: int = 2, rel: float = 2.0**-21, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """How much ``(D, S)`` move when the inputs move by a few float32 ulps.

    Each component of ``n``, ``l``, ``v`` is multiplied by ``1 +- rel``
    (random signs, ``rel`` = 4 float32 ulps), ``reps`` times; returns the
    largest change of ``D`` and of ``S``. Where a formula is steep (a highlight
    of shininess 10 000, Ward's alpha = 1e-4) float32 rounding inside the GPU
    moves the result by about this much.
    """
    rng = np.random.default_rng(seed)
    d0, s0 = model.evaluate(n, l, v, values)
    sd, ss = np.zeros_like(d0), np.zeros_like(s0)
    for _ in range(reps):
        pert = [a * (1.0 + rel * rng.choice([-1.0, 1.0], size=a.shape)) for a in (n, l, v)]
        d, s = model.evaluate(*pert, values)
        sd = np.maximum(sd, np.abs(d - d0))
        ss = np.maximum(ss, np.abs(s - s0))
    return sd, ss


#: Relative GPU/NumPy tolerance. GLSL's exp2/log2 are only required to be good to 3 ulp and
#: llvmpipe's polynomial ones differ from NumPy by up to ~2e-4 relative; pow(x, 1e4) near x = 1
#: amplifies its log2 error to ~3e-3 (Phong at shininess 10 000).
RTOL = 4e-3


def allowed_difference(reference: np.ndarray, sensitivity: np.ndarray) -> np.ndarray:
    """The GPU/NumPy difference allowed at each sample: ``1e-5 + RTOL |ref| + 4 sensitivity``.

    ``sensitivity`` is :func:`perturbation_sensitivity`: the change float32
    rounding of the inputs alone can make.
    """
    return 1e-5 + RTOL * np.abs(reference) + 4.0 * sensitivity


# ----------------------------------------------------------------------
# Geometry and light cases: scenes rendered through the whole pipeline
@dataclass(frozen=True)
class SceneCase:
    """A mesh and lights rendered through VTK, with the reference per pixel.

    ``build()`` returns ``(mesh, lights, expect)``: a
    :class:`~vislight.meshes.MeshData`, resolved lights, and a function
    ``expect(x, y) -> (mask, n, p)`` giving, for world pixel-centre
    coordinates of the orthographic front view, the pixels to compare and
    their surface normals and positions (for :func:`vislight.evaluate.shade`,
    with ``v = +z``).
    """

    name: str
    kind: str
    explanation: str
    build: Callable[[], tuple[Any, list[Light], Callable]]


def _plane_expect(z=0.0, half=1.0, normal=(0.0, 0.0, 1.0), margin=0.06):
    def expect(x, y):
        mask = (np.abs(x) < half - margin) & (np.abs(y) < half - margin)
        n = np.broadcast_to(np.asarray(normal, dtype=float), x.shape + (3,))
        p = np.stack([x, y, np.full_like(x, z)], axis=-1)
        return mask, n, p

    return expect


def _sphere_expect(centre=(0.0, 0.0, 0.0), radius=1.0, sign=1.0, inner=0.97):
    c = np.asarray(centre, dtype=float)

    def expect(x, y):
        dx, dy = (x - c[0]) / radius, (y - c[1]) / radius
        r2 = dx * dx + dy * dy
        mask = r2 < inner**2
        nz = np.sqrt(np.clip(1.0 - r2, 0.0, None))
        n = np.stack([dx, dy, nz], axis=-1)
        p = c + radius * n
        return mask, sign * n, p

    return expect


def _plane_arrays(n: int = 8, half: float = 1.0):
    s = np.linspace(-half, half, n + 1)
    xx, yy = np.meshgrid(s, s, indexing="ij")
    pts = np.stack([xx, yy, np.zeros_like(xx)], axis=-1).reshape(-1, 3)
    faces = []
    for i in range(n):
        for j in range(n):
            q = i * (n + 1) + j
            faces += [(q, q + n + 1, q + n + 2), (q, q + n + 2, q + 1)]
    return pts, np.array(faces)


def _mesh(name, pts, faces, normals=None, keep_normals=True):
    from vislight.render.meshes import MeshData, from_arrays

    poly = from_arrays(pts, faces, normals)
    if not keep_normals:
        poly.point_data.remove("Normals")
    return MeshData(name, poly)


_SUN = (0.3, 0.4, 0.87)


def _sun():
    return [Light("directional", direction=_SUN, color=(1.0, 0.95, 0.9))]


def _g_zero_normals():
    pts, faces = _plane_arrays()
    return _mesh("zero-normals", pts, faces, np.zeros_like(pts)), _sun(), _plane_expect()


def _g_nan_normals():
    pts, faces = _plane_arrays()
    nrm = np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    nrm[::2] = np.nan
    return _mesh("nan-normals", pts, faces, nrm), _sun(), _plane_expect()


def _g_zero_area():
    pts, faces = _plane_arrays()
    k = len(pts)
    extra = np.array(
        [
            [0.2, 0.2, 0.0],
            [0.2, 0.2, 0.0],
            [0.2, 0.2, 0.0],  # a point
            [-0.5, 0.1, 0.0],
            [0.0, 0.1, 0.0],
            [0.5, 0.1, 0.0],
        ]
    )  # a segment
    faces = np.concatenate([faces, [[k, k + 1, k + 2], [k + 3, k + 4, k + 5], [0, 0, 1]]])
    return _mesh("zero-area", np.concatenate([pts, extra]), faces), _sun(), _plane_expect()


def _g_slivers():
    pts, faces = _plane_arrays()
    k = len(pts)
    xs = np.linspace(-0.8, 0.8, 9)
    extra, more = [], []
    for i, x in enumerate(xs):  # long, 1e-7 thin triangles, counter-clockwise seen from +z
        extra += [[x, -0.9, 0.0], [x + 1e-7, 0.9, 0.0], [x, 0.9, 0.0]]
        more.append([k + 3 * i, k + 3 * i + 1, k + 3 * i + 2])
    return (
        _mesh("slivers", np.concatenate([pts, extra]), np.concatenate([faces, more])),
        _sun(),
        _plane_expect(),
    )


def _g_duplicated():
    pts, faces = _plane_arrays()
    tri = pts[faces].reshape(-1, 3)  # every triangle its own three vertices
    f = np.arange(len(tri)).reshape(-1, 3)
    f = np.concatenate([f, f[: len(f) // 2]])  # and half of the faces twice
    return _mesh("duplicated-vertices", tri, f), _sun(), _plane_expect()


def _sphere(radius=1.0, centre=(0.0, 0.0, 0.0), flip=False, name="sphere"):
    from vislight.render.meshes import MeshData, uv_sphere

    poly = uv_sphere(radius, 96, 48)
    poly.points = np.asarray(poly.points) + np.asarray(centre)
    if flip:
        poly.point_data["Normals"] = -np.asarray(poly.point_data["Normals"])
    return MeshData(name, poly)


def _g_far():
    c = (1e5, 0.0, 0.0)
    return _sphere(1.0, c, name="far-from-origin"), _sun(), _sphere_expect(c, 1.0)


def _g_tiny():
    return _sphere(1e-4, name="tiny"), _sun(), _sphere_expect((0.0, 0.0, 0.0), 1e-4)


def _g_no_normals():
    pts, faces = _plane_arrays()
    return _mesh("no-normals", pts, faces, keep_normals=False), _sun(), _plane_expect()


def _g_inverted():
    return _sphere(flip=True, name="inverted-normals"), _sun(), _sphere_expect(sign=-1.0)


def _l_point_on_surface():
    pts, faces = _plane_arrays()
    # On the plane, between pixel centres: every pixel sees it at grazing incidence.
    light = Light("point", position=(0.0, 0.0, 0.0), color=(1.0, 0.95, 0.9))
    return _mesh("plane", pts, faces), [light], _plane_expect()


def _l_point_on_surface_attenuated():
    pts, faces = _plane_arrays()
    light = Light("point", position=(0.0, 0.0, 0.0), attenuation=(0.0, 0.0, 1.0))
    return _mesh("plane", pts, faces), [light], _plane_expect()


def _l_spot_zero_cutoff():
    pts, faces = _plane_arrays()
    light = Light(
        "spot", position=(0.0, 0.0, 2.0), direction=(0.0, 0.0, 1.0), cutoff=0.0, exponent=2.0
    )
    return _mesh("plane", pts, faces), [light], _plane_expect()


def _l_zero_direction():
    return _sphere(), [Light("directional", direction=(0.0, 0.0, 0.0))], _sphere_expect()


def _l_intensity(value):
    def build():
        return _sphere(), [Light("directional", direction=_SUN, intensity=value)], _sphere_expect()

    return build


GEOMETRY_CASES: tuple[SceneCase, ...] = (
    SceneCase(
        "zero-normals",
        "geometry",
        "every normal (0, 0, 0): normalize() gives NaN; the fragment "
        "is shaded as facing the viewer (n = v)",
        _g_zero_normals,
    ),
    SceneCase(
        "nan-normals",
        "geometry",
        "every other vertex normal NaN (a broken file): triangles touching "
        "one are shaded as facing the viewer",
        _g_nan_normals,
    ),
    SceneCase(
        "zero-area-triangles",
        "geometry",
        "triangles collapsed to a point and to a segment, with "
        "vertices of their own (no face to take a normal from)",
        _g_zero_area,
    ),
    SceneCase("sliver-triangles", "geometry", "1e-7 thin triangles across the mesh", _g_slivers),
    SceneCase(
        "duplicated-vertices",
        "geometry",
        "no shared vertices and half of the faces twice",
        _g_duplicated,
    ),
    SceneCase(
        "far-from-origin",
        "geometry",
        "a unit sphere 1e5 units from the origin (float32 positions keep 3 digits there)",
        _g_far,
    ),
    SceneCase("tiny-mesh", "geometry", "a sphere of radius 1e-4", _g_tiny),
    SceneCase(
        "no-normals",
        "geometry",
        "a mesh without a normals array: VTK derives facet normals",
        _g_no_normals,
    ),
    SceneCase(
        "inverted-normals",
        "geometry",
        "normals pointing inwards: n.v < 0 on every visible point",
        _g_inverted,
    ),
)

LIGHT_CASES: tuple[SceneCase, ...] = (
    SceneCase(
        "point-light-on-surface",
        "light",
        "a point light lying on the lit plane: l is tangent "
        "(n.l = 0) everywhere, |to_l| = 0 beneath the light",
        _l_point_on_surface,
    ),
    SceneCase(
        "point-light-on-surface-attenuated",
        "light",
        "the same with 1/d^2 attenuation: infinite at d = 0",
        _l_point_on_surface_attenuated,
    ),
    SceneCase(
        "spot-zero-cutoff",
        "light",
        "a spot light with a 0-degree cut-off: a cone of no solid angle lights nothing",
        _l_spot_zero_cutoff,
    ),
    SceneCase(
        "directional-zero-length",
        "light",
        "a directional light of direction (0, 0, 0): taken as (0, 0, 1)",
        _l_zero_direction,
    ),
    SceneCase(
        "intensity-zero",
        "light",
        "light intensity 0: ambient only, 0 x D must not be NaN",
        _l_intensity(0.0),
    ),
    SceneCase(
        "intensity-large",
        "light",
        "light intensity 1e6: values near 1e6 stay finite in float32",
        _l_intensity(1e6),
    ),
)


# ----------------------------------------------------------------------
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
        a = _unit(rng.normal(size=(k, 3)))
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
