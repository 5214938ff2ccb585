"""Direction cases: ``(n, l, v)`` configurations where lighting formulas break, and their samples.

Each :class:`DirectionCase` holds exact points and *sweeps*: paths of
directions through the singular configuration, on which a result must be
continuous (:func:`vislight.analysis.hardcases.sweeps.sweep_jumps`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "SWEEP_POINTS",
    "SWEEP_HALF_WIDTH",
    "X",
    "Y",
    "Z",
    "unit",
    "Samples",
    "DirectionCase",
    "DIRECTION_CASES",
    "direction_samples",
]

#: Points per sweep.
SWEEP_POINTS = 513
#: Sweeps span the singular configuration +- this angle (radians), as ``t = w u^3``,
#: ``u`` in [-1, 1].
SWEEP_HALF_WIDTH = 0.05


def unit(a) -> np.ndarray:
    """``a`` normalised along its last axis (float64)."""
    a = np.asarray(a, dtype=np.float64)
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _rot(axis, angle) -> np.ndarray:
    """Rotation matrices about unit ``axis`` by ``angle`` (array), Rodrigues."""
    axis = unit(axis)
    angle = np.asarray(angle, dtype=np.float64)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def _sweep_t() -> np.ndarray:
    u = np.linspace(-1.0, 1.0, SWEEP_POINTS)
    return SWEEP_HALF_WIDTH * u**3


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
        n, l, v = np.broadcast_arrays(unit(n), unit(l), unit(v))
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
    r = _rot(unit([0.3, -0.8, 0.5]), 2.1)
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
    for v in (Z, unit(-X + Z), unit(-X + 0.05 * Z), unit(X + Z), Y, unit([0.3, 0.5, 0.8])):
        b.sweep(Z, l, v)
    ls = [X, unit(X + 1e-7 * Z), unit(X - 1e-7 * Z), unit(X + Y), unit(X + Y + 1e-7 * Z)]
    vs = [Z, unit(-X + Z), unit(X + Z), unit(-X - Y + 0.1 * Z), Y, -X]
    for l_ in ls:
        for v_ in vs:
            b.points(Z, l_, v_)


def _grazing_view(b: _Builder) -> None:
    t = _sweep_t()
    v = _tilt(X, Z, t)  # n.v = sin t crosses 0: the silhouette
    for l in (
        Z,
        unit(-X + Z),
        unit(-X + 0.05 * Z),
        unit(X + Z),
        Y,
        -X,
        X,
        unit([0.3, 0.5, 0.8]),
    ):
        b.sweep(Z, l, v)
    vs = [X, unit(X + 1e-7 * Z), unit(X - 1e-7 * Z), unit(X + Y)]
    ls = [Z, unit(-X + Z), -X, X, unit(-X + 1e-7 * Z), unit(X + Y + 0.5 * Z)]
    for v_ in vs:
        for l_ in ls:
            b.points(Z, l_, v_)


def _light_behind_viewer(b: _Builder) -> None:
    t = _sweep_t()
    for v in (Z, unit(X + Z), unit(X + 0.01 * Z), X, unit(X - 0.2 * Z), unit([0.3, 0.5, 0.8])):
        a1 = unit(np.cross(v, Y if abs(v[1]) < 0.9 else X))
        a2 = np.cross(v, a1)
        for axis in (a1, a2):
            b.sweep(Z, (-v) @ _rot(axis, t).transpose(0, 2, 1), v)
        b.points(Z, -v, v)


def _light_behind_surface(b: _Builder) -> None:
    rng = np.random.default_rng(41)
    l = unit(rng.normal(size=(96, 3)))
    l[:, 2] = -np.abs(l[:, 2])
    v = unit(rng.normal(size=(96, 3)))
    b.points(Z, l, v)
    b.points(Z, -Z, [Z, X, unit(X + Z), -Z, unit(-X + 0.2 * Z)])
    t = _sweep_t()
    b.sweep(Z, _tilt(-Z, X, t), unit(X + Z))  # around l = -n


def _normal_incidence(b: _Builder) -> None:
    t = _sweep_t()
    b.points(Z, Z, Z)
    b.points(Z, Z, [X, unit(X + Z), -Z, unit(-X + 0.01 * Z)])
    b.points(Z, [X, unit(X + Z), -Z, unit(-X + 0.01 * Z)], Z)
    tilted = _tilt(Z, X, t)
    b.sweep(Z, tilted, Z)  # l through n, v = n
    b.sweep(Z, Z, tilted)  # v through n, l = n
    b.sweep(Z, tilted, tilted)  # l = v through n (the azimuth is undefined at t = 0)
    b.sweep(Z, tilted, _tilt(Z, X, -t))  # mirror pair, h = n all along
    b.sweep(Z, _tilt(Z, Y, t), tilted)  # perpendicular azimuths


def _light_equals_view(b: _Builder) -> None:
    t = _sweep_t()
    for v in (unit(X + Z), unit(X + 0.01 * Z), X, unit([0.3, 0.5, 0.8]), unit(X - 0.3 * Z)):
        b.points(Z, v, v)
        axis = unit(np.cross(v, Z)) if abs(v[2]) < 0.99 else X
        b.sweep(Z, v @ _rot(axis, t).transpose(0, 2, 1), v)
        b.sweep(Z, v @ _rot(np.cross(v, axis), t).transpose(0, 2, 1), v)


def _back_faces(b: _Builder) -> None:
    rng = np.random.default_rng(43)
    v = unit(rng.normal(size=(96, 3)))
    v[:, 2] = -np.abs(v[:, 2])
    l = unit(rng.normal(size=(96, 3)))
    b.points(Z, l, v)
    b.points(Z, [Z, unit(X + Z), -Z, X], -Z)
    t = _sweep_t()
    b.sweep(Z, unit(X + Z), _tilt(-Z, X, t))  # around v = -n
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
