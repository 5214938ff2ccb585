"""Geometry and light cases: scenes rendered through the pipeline, with a per-pixel reference.

``geometry``: meshes that produce bad normals or bad precision (zero-length
and NaN normals, zero-area and sliver triangles, duplicated vertices, a mesh
far from the origin, a tiny mesh, no normals, inverted normals). ``light``: a
point light on the surface, a spot light with a zero cut-off, a directional
light of zero length, zero and very large intensity.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from vislight.render.meshes import MeshData, from_arrays, uv_sphere
from vislight.scene.lights import Light

__all__ = ["SceneCase", "GEOMETRY_CASES", "LIGHT_CASES"]


@dataclass(frozen=True)
class SceneCase:
    """A mesh and lights rendered through VTK, with the reference per pixel.

    ``build()`` returns ``(mesh, lights, expect)``: a
    :class:`~vislight.render.meshes.MeshData`, resolved lights, and a function
    ``expect(x, y) -> (mask, n, p)`` giving, for world pixel-centre
    coordinates of the orthographic front view, the pixels to compare and
    their surface normals and positions (for :func:`vislight.shaders.equation.shade`,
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
