"""Meshes: the built-in objects and any mesh file trimesh reads.

Every mesh comes out as a :class:`pyvista.PolyData` of triangles with point
normals (``Normals``, active) and texture coordinates (active), plus the
textures that belong to it (the planet's).

Tangents. A mesh whose texture coordinates are its own (the built-in objects, a file with
UVs) also has per-vertex tangents, the point array :data:`TANGENT_ARRAY` (4 components:
the unit tangent along ``dP/du`` and the handedness sign ``w = +-1`` of ``dP/dv``), built
by :func:`uv_tangents` the way MikkTSpace does: per triangle from the derivatives of its
positions against its texture coordinates, summed per vertex (weighted by the triangle's
area), made orthogonal to the vertex normal (Gram-Schmidt) and normalised. The shading
glue of the models that need ``"tangent-frame"`` passes it to the fragment shader as a
vertex attribute (:mod:`vislight.render.shading`) and orthogonalises the interpolated
tangent against the fragment's normal again. The fallback, where a mesh has no texture
coordinates of its own (their stand-in :func:`spherical_uv` gets no tangents), where a
vertex's triangles have degenerate texture coordinates (tangent ``(0, 0, 0)``), or on a
mesh made without them: the tangent along the object's y axis in the tangent plane
(:func:`vislight.models.glsl.vl_tangent`), as before tangents existed.
"""

from __future__ import annotations

import collections
import functools
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vislight.scene.assets import BUILTIN_MESHES, BUILTIN_TEXTURES, MESH_SUFFIXES, assets_dir
from vislight.scene.headers import mesh_file_problem

__all__ = [
    "BUILTIN_MESHES",
    "MESH_SUFFIXES",
    "MeshError",
    "MeshData",
    "assets_dir",
    "builtin_mesh",
    "load_mesh",
    "get_mesh",
    "uv_sphere",
    "torus",
    "cube",
    "plane",
    "from_arrays",
    "with_tangents",
    "uv_tangents",
    "tangents_at",
    "TANGENT_ARRAY",
    "vertex_normals",
    "crease_normals",
    "spherical_uv",
    "LOD_ABOVE",
    "LOD_TRIANGLES",
    "interactive_lod",
]


class MeshError(ValueError):
    """A mesh could not be read or used."""


@dataclass
class MeshData:
    """A triangle mesh ready for rendering."""

    name: str
    poly: object  # pyvista.PolyData
    textures: dict[str, Path] = field(default_factory=dict)

    @property
    def n_triangles(self) -> int:
        return int(self.poly.n_cells)


#: The point array of a mesh's per-vertex tangents ``(x, y, z, w)`` (:func:`uv_tangents`).
TANGENT_ARRAY = "vl_tangent"


def uv_tangents(points, faces, normals, uv, chunk: int = 1 << 19) -> np.ndarray:
    """Per-vertex tangents from texture coordinates, MikkTSpace-style.

    Per triangle, ``T = (e1 dv2 - e2 dv1) / r`` and ``B = (e2 du1 - e1 du2) / r`` (``e1``,
    ``e2`` its edges, ``du``, ``dv`` their texture-coordinate differences, ``r = du1 dv2 -
    du2 dv1``): ``dP/du`` and ``dP/dv``. Their unit directions, weighted by the triangle's
    area, are summed onto its corners (triangles of ``|r| <= 1e-12`` are left out); each
    vertex's sum is made orthogonal to its normal and normalised, and ``w`` is the sign of
    ``(n x t) . B`` (``-1``: a mirrored mapping).

    Parameters
    ----------
    points : (N, 3) array
    faces : (F, 3) int array
    normals : (N, 3) array
        Unit vertex normals.
    uv : (N, 2) array
        Texture coordinates.
    chunk : int
        Triangles summed at a time (memory stays linear).

    Returns
    -------
    (N, 4) float32 array
        ``(t, w)``; ``(0, 0, 0, 1)`` at a vertex no usable triangle reaches (the shader's
        fallback: the object's y axis).

    Examples
    --------
    >>> p = np.array([[0.0, 0, 0], [2, 0, 0], [0, 1, 0]])
    >>> uv_tangents(p, [[0, 1, 2]], [[0, 0, 1.0]] * 3, [[0, 0], [1, 0], [0, 1]])[0].tolist()
    [1.0, 0.0, 0.0, 1.0]
    """
    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    normals = np.asarray(normals, dtype=np.float64)
    uv = np.asarray(uv, dtype=np.float64)
    count = len(points)
    acc = np.zeros((6, count))
    for s in range(0, len(faces), chunk):
        f = faces[s : s + chunk]
        e1, e2 = points[f[:, 1]] - points[f[:, 0]], points[f[:, 2]] - points[f[:, 0]]
        d1, d2 = uv[f[:, 1]] - uv[f[:, 0]], uv[f[:, 2]] - uv[f[:, 0]]
        r = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        ok = np.abs(r) > 1e-12
        r = np.where(ok, r, 1.0)[:, None]
        t = (e1 * d2[:, 1:] - e2 * d1[:, 1:]) / r
        b = (e2 * d1[:, :1] - e1 * d2[:, :1]) / r
        area = np.linalg.norm(np.cross(e1, e2), axis=1) * ok
        rows = []
        for x in (t, b):
            length = np.linalg.norm(x, axis=1)
            rows.append(x * (area / np.where(length > 0, length, 1.0))[:, None])
        weights = np.concatenate(rows, axis=1)
        corners = f.ravel()
        for c in range(6):
            acc[c] += np.bincount(corners, weights=np.repeat(weights[:, c], 3), minlength=count)
    t, b = acc[:3].T, acc[3:].T
    t = t - normals * np.einsum("ij,ij->i", normals, t)[:, None]
    length = np.linalg.norm(t, axis=1)
    ok = np.isfinite(length) & (length > 1e-12)
    t = np.where(ok[:, None], t / np.where(ok, length, 1.0)[:, None], 0.0)
    w = np.where(np.einsum("ij,ij->i", np.cross(normals, t), b) < 0.0, -1.0, 1.0)
    return np.column_stack([t, w]).astype(np.float32)


def tangents_at(poly, points) -> np.ndarray:
    """The mesh's tangents (:data:`TANGENT_ARRAY`) interpolated at surface points, as the
    rasteriser interpolates the vertex attribute: at each point's closest point on the mesh,
    by its triangle's barycentric weights.

    Parameters
    ----------
    poly : pyvista.PolyData
        A triangle mesh.
    points : (N, 3) array
        Points on (or next to) its surface, in its coordinates.

    Returns
    -------
    (N, 3) float64 array
        The interpolated tangents, not normalised; zeros where the mesh has none (no
        :data:`TANGENT_ARRAY`, or a vertex without one: the fallback's cue).
    """
    from vtkmodules.vtkCommonCore import mutable
    from vtkmodules.vtkCommonDataModel import vtkGenericCell, vtkStaticCellLocator

    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    out = np.zeros((len(points), 3))
    if TANGENT_ARRAY not in poly.point_data.keys() or poly.n_cells == 0:
        return out
    tangents = np.asarray(poly.point_data[TANGENT_ARRAY], dtype=np.float64)[:, :3]
    faces = np.asarray(poly.regular_faces)
    corners = np.asarray(poly.points, dtype=np.float64)
    locator = vtkStaticCellLocator()
    locator.SetDataSet(poly)
    locator.BuildLocator()
    cell, cell_id, sub_id, dist2 = vtkGenericCell(), mutable(0), mutable(0), mutable(0.0)
    closest = [0.0, 0.0, 0.0]
    for k, x in enumerate(points):
        locator.FindClosestPoint(x.tolist(), closest, cell, cell_id, sub_id, dist2)
        f = faces[int(cell_id)]
        a, b, c = corners[f]
        # barycentric weights of the closest point in its triangle
        v0, v1, v2 = b - a, c - a, np.asarray(closest) - a
        d00, d01, d11 = v0 @ v0, v0 @ v1, v1 @ v1
        d20, d21 = v2 @ v0, v2 @ v1
        den = d00 * d11 - d01 * d01
        if den <= 0.0:
            out[k] = tangents[f[0]]
            continue
        wb = (d11 * d20 - d01 * d21) / den
        wc = (d00 * d21 - d01 * d20) / den
        out[k] = (1.0 - wb - wc) * tangents[f[0]] + wb * tangents[f[1]] + wc * tangents[f[2]]
    return out


def from_arrays(points, faces, normals=None, uv=None, tangents=None):
    """A PolyData from triangle arrays; normals are computed when missing or unusable.

    ``uv`` None gives the stand-in :func:`spherical_uv`. ``tangents``: None computes them
    (:func:`uv_tangents`) from a ``uv`` given, ``False`` leaves them out, an ``(N, 4)``
    array is used as it is (the point array :data:`TANGENT_ARRAY`).
    """
    import pyvista as pv

    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    poly = pv.PolyData.from_regular_faces(points, faces)
    if normals is None:
        normals = vertex_normals(points, faces)
    normals = np.asarray(normals, dtype=np.float32)
    poly.point_data["Normals"] = normals
    poly.point_data.active_normals_name = "Normals"
    if tangents is None and uv is not None:
        tangents = uv_tangents(points, faces, normals, uv)
    if uv is None:
        uv = spherical_uv(points)
    poly.active_texture_coordinates = np.asarray(uv, dtype=np.float32)
    if tangents is not None and tangents is not False:
        poly.point_data[TANGENT_ARRAY] = np.asarray(tangents, dtype=np.float32)
    return poly


def with_tangents(poly):
    """A copy of ``poly`` with point tangents (``vtkPolyDataTangents``: from normals and texture
    coordinates), which VTK's normal-map code (``normalTex``) needs."""
    import pyvista as pv
    from vtkmodules.vtkFiltersCore import vtkPolyDataTangents

    f = vtkPolyDataTangents()
    f.SetInputData(poly)
    f.Update()
    return pv.wrap(f.GetOutput())


#: Meshes of more triangles than this get a decimated stand-in while the camera is dragged
#: (the built-in meshes have fewer).
LOD_ABOVE = 100_000
#: About how many triangles the stand-in has.
LOD_TRIANGLES = 5_000


def interactive_lod(poly, triangles: int | None = None, above: int | None = None):
    """A decimated stand-in of ``poly`` for camera drags, or None for a mesh of at most
    ``above`` triangles (default :data:`LOD_TRIANGLES`, :data:`LOD_ABOVE`).

    On llvmpipe a frame of many small triangles costs per triangle, not per pixel (a
    552 x 655 view of a sphere: 26 ms at 4k triangles, 36 ms at 16k, 54 ms at 40k, 106 ms at
    82k); while the camera moves the views draw this instead, and the mesh itself on the
    frame after. (Beside two such frames, Qt's composition of a 1500 x 860 window costs
    ~33 ms: 5,000 triangles keep a drag's move under 100 ms.)
    ``vtkBinnedDecimation`` keeps one input vertex per occupied bin of a regular grid with its
    own normal and texture coordinates (``ProducePointData``, no interpolation): the
    shading inputs of the stand-in are the mesh's own, its silhouette within one bin.
    """
    import pyvista as pv
    from vtkmodules.vtkFiltersCore import vtkBinnedDecimation

    triangles = LOD_TRIANGLES if triangles is None else triangles
    if poly.n_cells <= (LOD_ABOVE if above is None else above):
        return None
    n = max(8, int(math.sqrt(triangles / 6.0)))
    out = None
    for _ in range(4):
        f = vtkBinnedDecimation()
        f.SetInputData(poly)
        f.SetNumberOfDivisions(n, n, n)
        f.AutoAdjustNumberOfDivisionsOn()
        f.SetPointGenerationModeToBinPoints()
        f.ProducePointDataOn()
        f.Update()
        out = pv.wrap(f.GetOutput())
        if out.n_cells <= 1.3 * triangles:
            break
        n = max(8, int(n * 0.9 * math.sqrt(triangles / out.n_cells)))
    if out is None or out.n_cells == 0 or out.n_cells >= poly.n_cells:
        return None
    pd, src = out.GetPointData(), poly.GetPointData()
    for get, set_ in (("GetNormals", "SetActiveNormals"), ("GetTCoords", "SetActiveTCoords")):
        array = getattr(src, get)()
        if array is not None and array.GetName():
            getattr(pd, set_)(array.GetName())
    _face_the_normals(out)
    return out


def _face_the_normals(poly) -> None:
    """Turn each triangle whose winding disagrees with its vertices' normals (clustering
    reverses some): a two-sided shader shades the back of such a triangle with the normal
    negated, a dark speck on the lit side and a lit one on the dark side."""
    normals = poly.point_data.active_normals
    if normals is None or poly.n_cells == 0 or not poly.is_all_triangles:
        return
    faces = np.asarray(poly.faces).reshape(-1, 4)[:, 1:]
    p = np.asarray(poly.points, dtype=np.float64)[faces]
    facing = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = np.einsum("ij,ij->i", facing, np.asarray(normals, np.float64)[faces].sum(axis=1)) < 0
    if flip.any():
        faces = faces.copy()
        faces[flip] = faces[flip][:, ::-1]
        poly.faces = np.column_stack([np.full(len(faces), 3, faces.dtype), faces]).ravel()


def vertex_normals(points: np.ndarray, faces: np.ndarray, chunk: int = 1 << 19) -> np.ndarray:
    """Area-weighted vertex normals; vertices of no usable face get (0, 0, 1).

    The faces are summed onto their corners ``chunk`` at a time with ``np.bincount`` (no
    per-corner triangle copy of the mesh, no ``np.add.at``): time and memory stay linear
    and small on meshes of millions of triangles.
    """
    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n = len(points)
    vn = np.zeros((3, n))
    for s in range(0, len(faces), chunk):
        f = faces[s : s + chunk]
        p0 = points[f[:, 0]]
        e1 = points[f[:, 1]] - p0
        e2 = points[f[:, 2]] - p0
        del p0
        fn = (
            e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1],
            e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2],
            e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0],
        )
        del e1, e2
        corners = f.ravel()
        for c in range(3):
            vn[c] += np.bincount(corners, weights=np.repeat(fn[c], 3), minlength=n)
    vn = vn.T
    length = np.sqrt(np.einsum("ij,ij->i", vn, vn))[:, None]
    ok = np.isfinite(length) & (length > 1e-30)
    return np.where(ok, vn / np.where(ok, length, 1.0), np.array([0.0, 0.0, 1.0]))


def crease_normals(
    points: np.ndarray, faces: np.ndarray, angle: float, seams: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Smooth normals of a triangle soup, kept sharp across edges whose faces meet at more than
    ``angle`` degrees (``vtkPolyDataNormals``: feature angle, splitting).

    The vertices are welded by position first (an STL file repeats each vertex for every face
    it is in), so faces that share a corner position share its normal unless a crease parts
    them. With ``seams`` a vertex of the input stays apart from another at the same position
    (a texture seam: their texture coordinates differ); without, one vertex is left per
    position and smoothing group. A vertex on a crease is split in two.

    Parameters
    ----------
    points : (N, 3) array
    faces : (F, 3) int array
    angle : float
        The crease angle, degrees.
    seams : bool
        Keep the input's vertices apart (True) or weld them (False: for a mesh whose only
        per-vertex data is its positions).

    Returns
    -------
    source : (M,) int array
        For each output vertex, the input vertex it copies (its position, texture coordinates).
    normals : (M, 3) float array
        Unit normals of the output vertices.
    faces : (F, 3) int array
        The faces, in the input's order, over the output vertices.
    """
    import pyvista as pv
    from vtkmodules.vtkFiltersCore import vtkPolyDataNormals

    points = np.asarray(points, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    welded, weld = np.unique(points, axis=0, return_inverse=True)
    f = vtkPolyDataNormals()
    f.SetInputData(pv.PolyData.from_regular_faces(welded, weld.reshape(-1)[faces]))
    f.SetFeatureAngle(float(angle))
    f.SplittingOn()
    f.ConsistencyOff()  # the faces' windings (and corner order) as they are
    f.AutoOrientNormalsOff()
    f.ComputeCellNormalsOff()
    f.Update()
    out = pv.wrap(f.GetOutput())
    out_faces = np.asarray(out.regular_faces, dtype=np.int64) if out.n_cells else faces[:0]
    normals = np.asarray(out.point_data["Normals"], dtype=np.float64)
    if out_faces.shape != faces.shape or not np.array_equal(
        np.asarray(out.points)[out_faces], welded[weld.reshape(-1)[faces]]
    ):  # not the faces put in: the faces' own normals, averaged
        return np.arange(len(points)), vertex_normals(points, faces), faces
    if not seams:  # one vertex per output point, a copy of any input vertex at its position
        unique, corner = np.unique(out_faces.ravel(), return_inverse=True)
        source = np.empty(len(unique), np.int64)
        source[corner] = faces.ravel()
        return source, normals[unique], corner.reshape(-1, 3)
    # One output vertex per (input vertex, smoothing group) met at a corner.
    key = faces.ravel() * len(normals) + out_faces.ravel()
    unique, corner = np.unique(key, return_inverse=True)
    return unique // len(normals), normals[unique % len(normals)], corner.reshape(-1, 3)


def spherical_uv(points: np.ndarray) -> np.ndarray:
    c = points - points.mean(axis=0) if len(points) else points
    r = np.linalg.norm(c, axis=1)
    r = np.where(r > 0, r, 1.0)
    u = 0.5 + np.arctan2(c[:, 0], c[:, 2]) / (2 * math.pi)
    v = 0.5 + np.arcsin(np.clip(c[:, 1] / r, -1, 1)) / math.pi
    return np.stack([u, v], axis=1)


# ----------------------------------------------------------------------
# Built-in objects
def uv_sphere(radius: float = 1.0, n_lon: int = 256, n_lat: int = 128):
    """Unit sphere, poles on +-y, exact smooth normals, equirectangular UVs."""
    i = np.arange(n_lat + 1)
    j = np.arange(n_lon + 1)
    theta = math.pi * i / n_lat  # 0 at +y
    phi = 2 * math.pi * j / n_lon - math.pi  # u = 0.5 faces +z
    th, ph = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(th) * np.sin(ph), np.cos(th), np.sin(th) * np.cos(ph)], axis=-1).reshape(
        -1, 3
    )
    uv = np.stack([(ph + math.pi) / (2 * math.pi), 1.0 - th / math.pi], axis=-1).reshape(-1, 2)
    a, b = np.meshgrid(np.arange(n_lat), np.arange(n_lon), indexing="ij")
    p0 = a * (n_lon + 1) + b
    p1, p2 = p0 + 1, p0 + n_lon + 1
    p3 = p2 + 1  # per quad (a, b): (p0, p2, p1) but at the top, (p1, p2, p3) but at the bottom
    both = np.stack([np.stack([p0, p2, p1], -1), np.stack([p1, p2, p3], -1)], axis=2)
    keep = np.stack([a != 0, a != n_lat - 1], axis=2)
    return from_arrays(n * radius, both[keep], n, uv)


def torus(major: float = 1.0, minor: float = 0.4, n_major: int = 192, n_minor: int = 96):
    """Torus around the z axis, exact normals, UVs along both angles."""
    u = 2 * math.pi * np.arange(n_major + 1) / n_major
    v = 2 * math.pi * np.arange(n_minor + 1) / n_minor
    uu, vv = np.meshgrid(u, v, indexing="ij")
    nrm = np.stack([np.cos(vv) * np.cos(uu), np.cos(vv) * np.sin(uu), np.sin(vv)], axis=-1)
    centre = np.stack([major * np.cos(uu), major * np.sin(uu), np.zeros_like(uu)], axis=-1)
    pts = (centre + minor * nrm).reshape(-1, 3)
    uv = np.stack([uu / (2 * math.pi), vv / (2 * math.pi)], axis=-1).reshape(-1, 2)
    a, b = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    p0 = (a * (n_minor + 1) + b).ravel()
    p1, p2 = p0 + 1, p0 + n_minor + 1
    p3 = p2 + 1  # per quad (a, b): (p0, p2, p1), (p1, p2, p3), quads in order
    faces = np.stack([p0, p2, p1, p1, p2, p3], axis=-1).reshape(-1, 3)
    return from_arrays(pts, faces, nrm.reshape(-1, 3), uv)


def cube(half: float = 1.0, n: int = 8):
    """Cube ``[-half, half]^3``: 6 faces of ``n x n`` quads, flat normals, UVs per face."""
    pts, nrms, uvs, faces = [], [], [], []
    s = np.linspace(-half, half, n + 1)
    t = np.linspace(0.0, 1.0, n + 1)
    for axis in range(3):
        for sign in (1.0, -1.0):
            normal = np.zeros(3)
            normal[axis] = sign
            a1, a2 = [(axis + 1) % 3, (axis + 2) % 3][:: int(sign)]
            base = len(pts)
            for i in range(n + 1):
                for j in range(n + 1):
                    p = np.zeros(3)
                    p[axis] = sign * half
                    p[a1], p[a2] = s[i], s[j]
                    pts.append(p)
                    nrms.append(normal)
                    uvs.append((t[i], t[j]))
            for i in range(n):
                for j in range(n):
                    q0 = base + i * (n + 1) + j
                    q1, q2, q3 = q0 + (n + 1), q0 + 1, q0 + (n + 1) + 1
                    faces += [(q0, q1, q3), (q0, q3, q2)]
    return from_arrays(np.array(pts), faces, np.array(nrms), np.array(uvs))


def plane(half: float = 1.0, n: int = 16):
    """Square ``[-half, half]^2`` in the xy plane, facing +z."""
    s = np.linspace(-half, half, n + 1)
    xx, yy = np.meshgrid(s, s, indexing="ij")
    pts = np.stack([xx, yy, np.zeros_like(xx)], axis=-1).reshape(-1, 3)
    uv = (pts[:, :2] + half) / (2 * half)
    faces = []
    for i in range(n):
        for j in range(n):
            q0 = i * (n + 1) + j
            faces += [(q0, q0 + n + 1, q0 + n + 2), (q0, q0 + n + 2, q0 + 1)]
    return from_arrays(pts, faces, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), uv)


@functools.cache
def _builtin(name: str) -> MeshData:
    if name == "sphere":
        return MeshData(name, uv_sphere())
    if name == "planet":
        tex = {}
        for role, file in BUILTIN_TEXTURES["planet"].items():
            path = assets_dir() / file
            if not path.is_file():
                raise MeshError(
                    f"built-in mesh 'planet': texture {path} is missing (run "
                    "scripts/make_assets.py)"
                )
            tex[role] = path
        return MeshData(name, uv_sphere(), tex)
    if name == "torus":
        return MeshData(name, torus())
    if name == "cube":
        return MeshData(name, cube())
    if name == "plane":
        return MeshData(name, plane())
    if name == "rock":
        path = assets_dir() / "rock.obj"
        if not path.is_file():
            raise MeshError(f"built-in mesh 'rock': {path} is missing (run scripts/make_assets.py)")
        m = load_mesh(path)
        return MeshData(name, m.poly)
    raise MeshError(f"unknown built-in mesh {name!r} (built-ins: {', '.join(BUILTIN_MESHES)})")


def builtin_mesh(name: str) -> MeshData:
    """A fresh copy of the built-in object ``name``."""
    m = _builtin(name)
    return MeshData(m.name, m.poly.copy(), dict(m.textures))


#: Messages of Python itself (not of trimesh's readers) that a malformed file can raise.
_PYTHON_MESSAGE = re.compile(
    r"unpack|invalid literal|could not convert|out of (range|bounds)|reshape|has no attribute|"
    r"not subscriptable|codec can't decode"
)
#: An OBJ face line with a vertex index 0 (indices start at 1; negative ones count back).
_OBJ_ZERO_INDEX = re.compile(rb"(?m)^[ \t]*f[ \t][^\n]*?(?<![^ \t])-?0+(?=[/ \t\r\n]|$)")


def _check_obj_indices(path: Path) -> None:
    """Refuse an OBJ file with a face index 0 (trimesh would quietly wrap it around)."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MeshError(f"cannot read mesh {path.name!r}: {exc.strerror or exc}") from None
    m = _OBJ_ZERO_INDEX.search(data)
    if m:
        line = data.count(b"\n", 0, m.start()) + 1
        raise MeshError(
            f"cannot read mesh {path.name!r}: line {line}: face index 0 (OBJ vertex indices "
            "start at 1)"
        )


def load_mesh(path: str | os.PathLike, crease_angle: float | None = None) -> MeshData:
    """Read OBJ, PLY, STL, OFF, GLB or glTF through trimesh.

    A geometry with normals of its own keeps them. One without gets smooth normals at
    ``crease_angle`` degrees (:func:`crease_normals`), or with None the area-weighted mean of
    its faces' normals at each vertex (an STL file, whose faces share no vertex, shows its
    facets; :attr:`vislight.scene.document.SceneObject.crease_angle` says which an object asks
    for).

    Raises :class:`MeshError` with one clear line when the file is missing,
    unreadable, empty or has no triangles.
    """
    import trimesh

    p = Path(path)
    if not p.is_file():  # a FIFO or a device exists: "no such file" misled
        what = "not a regular file" if p.exists() else "no such file"
        raise MeshError(f"cannot read mesh {str(p)!r}: {what}")
    if p.stat().st_size == 0:
        raise MeshError(f"cannot read mesh {p.name!r}: the file is empty")
    if problem := mesh_file_problem(p):  # sizes and counts before anything is allocated
        raise MeshError(f"cannot read mesh {p.name!r}: {problem}")
    if p.suffix.lower() == ".obj":
        _check_obj_indices(p)
    try:
        scene = trimesh.load(p, force="scene", process=False)
    except Exception as exc:  # noqa: BLE001 - trimesh raises many kinds
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        if (
            isinstance(exc, (KeyError, IndexError, TypeError, AttributeError, UnicodeError))
            or len(text) < 8
            or _PYTHON_MESSAGE.search(text)
        ):
            kind = p.suffix.lstrip(".").upper() or "mesh"
            text = f"malformed {kind} file ({type(exc).__name__}: {text})"
        raise MeshError(f"cannot read mesh {p.name!r}: {text}") from None
    pts_all, faces_all, nrm_all, uv_all, tan_all = [], [], [], [], []
    offset = 0
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        g = scene.geometry.get(geom_name)
        if not isinstance(g, trimesh.Trimesh) or len(g.faces) == 0:
            continue
        # Normals stored in the file live in trimesh's cache; read them first.
        stored = g._cache.cache.get("vertex_normals") if hasattr(g, "_cache") else None
        pts = np.asarray(g.vertices, dtype=np.float64)
        faces = np.asarray(g.faces, dtype=np.int64)
        moved = not np.array_equal(transform, np.eye(4))
        if moved:
            pts = pts @ transform[:3, :3].T + transform[:3, 3]
        if not np.all(np.isfinite(pts)):
            raise MeshError(f"mesh {p.name!r} has non-finite vertex coordinates")
        if stored is not None and len(stored) == len(pts):
            normals = np.asarray(stored, dtype=np.float64)
            if moved:
                normals = normals @ np.linalg.inv(transform[:3, :3])
            length = np.sqrt(np.einsum("ij,ij->i", normals, normals))[:, None]
            ok = np.isfinite(length) & (length > 1e-12)
            normals = normals / np.where(ok, length, 1.0)
            if not ok.all():  # computed only where the file's normals are unusable
                normals = np.where(ok, normals, vertex_normals(pts, faces))
        elif crease_angle is None:
            normals = vertex_normals(pts, faces)
        uv = getattr(getattr(g, "visual", None), "uv", None)
        own_uv = uv is not None and len(uv) == len(pts)
        if crease_angle is not None and (stored is None or len(stored) != len(pts)):
            source, normals, faces = crease_normals(pts, faces, crease_angle, seams=own_uv)
            pts, uv = pts[source], np.asarray(uv)[source] if own_uv else None
        uv = np.asarray(uv, dtype=np.float64) if own_uv else spherical_uv(pts)
        # tangents from the file's own texture coordinates; none (the fallback) without
        tan_all.append(
            uv_tangents(pts, faces, normals, uv) if own_uv else np.zeros((len(pts), 4), np.float32)
        )
        pts_all.append(pts)
        faces_all.append(faces + offset if offset else faces)
        nrm_all.append(normals)
        uv_all.append(uv)
        offset += len(pts)
    if not faces_all:
        raise MeshError(f"mesh {p.name!r} has no triangles")

    def joined(parts):  # one geometry (the usual case): its arrays as they are, no copy
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    del scene
    return MeshData(
        p.stem,
        from_arrays(
            joined(pts_all),
            joined(faces_all),
            joined(nrm_all),
            joined(uv_all),
            joined(tan_all) if any(t.any() for t in tan_all) else False,
        ),
    )


def get_mesh(
    name_or_path: str | os.PathLike | MeshData, crease_angle: float | None = None
) -> MeshData:
    """A built-in object by name, or a mesh file by path (a :class:`MeshData` as it is); a
    file without normals gets smooth ones at ``crease_angle`` (see :func:`load_mesh`)."""
    if isinstance(name_or_path, MeshData):
        return name_or_path
    s = str(name_or_path)
    if s in BUILTIN_MESHES:
        return builtin_mesh(s)
    if Path(s).suffix.lower() not in MESH_SUFFIXES and not Path(s).exists():
        raise MeshError(
            f"unknown mesh {s!r}: not a built-in ({', '.join(BUILTIN_MESHES)}) and no such file"
        )
    return _cached_file(s, crease_angle)


#: The last mesh files read by :func:`get_mesh`, by (resolved path, inode, size, mtime, ctime,
#: crease angle):
#: the app's two views (and the window's check of the command line before them) read a file once.
_FILES: collections.OrderedDict[tuple, MeshData] = collections.OrderedDict()
FILE_CACHE_SIZE = 2


def _cached_file(path: str, crease_angle: float | None = None) -> MeshData:
    p = Path(path)
    try:
        st = p.stat()
        key = (str(p.resolve()), st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
    except OSError:
        return load_mesh(p, crease_angle)  # its one-line error
    key += (crease_angle,)
    m = _FILES.get(key)
    if m is None:
        m = load_mesh(p, crease_angle)
        _FILES[key] = m
        while len(_FILES) > FILE_CACHE_SIZE:
            _FILES.popitem(last=False)
    else:
        _FILES.move_to_end(key)
    # A shallow copy: the arrays are shared (nothing in vislight writes to them), the object is not.
    return MeshData(m.name, m.poly.copy(deep=False), dict(m.textures))
