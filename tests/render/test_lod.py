"""The decimated stand-in a big mesh is drawn with while the camera moves (issue 16)."""

from __future__ import annotations

import numpy as np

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
