"""The decimated stand-in a big mesh is drawn with while the camera moves (issue 16)."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.render import meshes


def test_the_stand_in_keeps_the_mesh_s_own_vertices_normals_and_texture_coordinates():
    poly = meshes.uv_sphere()  # 65,280 triangles
    assert poly.n_cells < meshes.LOD_ABOVE and meshes.interactive_lod(poly) is None  # small: none
    lod = meshes.interactive_lod(poly, triangles=3000, above=10_000)
    assert lod is not None and 0 < lod.n_cells <= 1.3 * 3000
    n, uv = lod.point_data.active_normals, lod.active_texture_coordinates
    assert n is not None and uv is not None
    # Every vertex of the stand-in is a vertex of the mesh, with that vertex's normal and uv.
    src: dict[tuple, list[int]] = {}
    for i, p in enumerate(np.asarray(poly.points, dtype=np.float32)):
        src.setdefault(tuple(p), []).append(i)
    mesh_n = np.asarray(poly.point_data.active_normals)
    mesh_uv = np.asarray(poly.active_texture_coordinates)
    for p, pn, puv in zip(np.asarray(lod.points, dtype=np.float32), n, uv):
        assert any(
            np.allclose(pn, mesh_n[i], atol=1e-6) and np.allclose(puv, mesh_uv[i], atol=1e-6)
            for i in src[tuple(p)]
        )


def test_the_stand_in_s_triangles_face_the_way_their_normals_do():
    """Clustering reverses the winding of some triangles; a two-sided shader then draws them
    with the normal negated (dark specks on the lit side: seen in the window during drags)."""
    poly = meshes.uv_sphere()
    for triangles in (3000, 20000):
        lod = meshes.interactive_lod(poly, triangles=triangles, above=10_000)
        faces = np.asarray(lod.faces).reshape(-1, 4)[:, 1:]
        p = np.asarray(lod.points, dtype=np.float64)[faces]
        facing = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        n = np.asarray(lod.point_data.active_normals, dtype=np.float64)[faces].sum(axis=1)
        assert np.all(np.einsum("ij,ij->i", facing, n) >= 0), triangles


@pytest.mark.gpu
def test_the_stand_in_looks_like_the_mesh():
    """As drawn: the stand-in's pixels those of the mesh but for a few at the silhouette: no
    specks of reversed triangles (0.2 % of the sphere's pixels before they were turned)."""
    import pyvista as pv

    from vislight.render.offscreen import OffscreenRenderer
    from vislight.scene.document import Scene, SceneObject

    ico = pv.Icosphere(nsub=7)  # 327,680 triangles, the drag benchmark's mesh
    poly = meshes.from_arrays(ico.points, ico.faces.reshape(-1, 4)[:, 1:])
    images = []
    for p in (poly, pv.wrap(meshes.interactive_lod(poly, triangles=20_000, above=10_000))):
        scene = Scene(objects=[SceneObject(mesh=meshes.MeshData("s", p), model="blinn-phong",
                                           material={"ks": 0.5})])  # fmt: skip
        with OffscreenRenderer((240, 240)) as r:
            r.load(scene)
            images.append(r.render().linear)
    full, stand_in = images
    drawn = full.sum(-1) > 0.02
    off = np.abs(full - stand_in).max(-1)[drawn]
    assert drawn.sum() > 10_000
    specks = (off > 0.2).mean()
    assert np.median(off) < 0.01 and specks < 0.0005, (np.median(off), specks)
