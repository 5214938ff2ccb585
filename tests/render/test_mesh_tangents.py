"""Per-vertex tangents from texture coordinates (vislight.render.meshes.uv_tangents): the built-in
objects have them, a UV sphere's follow dP/du, a mirrored mapping flips the handedness, and a
mesh without texture coordinates of its own has none (the shader's y-axis fallback)."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.render.meshes import TANGENT_ARRAY, builtin_mesh, get_mesh, uv_sphere, uv_tangents


def _arrays(poly):
    faces = np.asarray(poly.regular_faces)
    return (
        np.asarray(poly.points, np.float64),
        faces,
        np.asarray(poly.point_data["Normals"], np.float64),
        np.asarray(poly.active_texture_coordinates, np.float64),
    )


def test_uv_sphere_tangents_follow_dp_du():
    poly = uv_sphere(n_lon=64, n_lat=32)
    t = np.asarray(poly.point_data[TANGENT_ARRAY], np.float64)
    p, _, n, _ = _arrays(poly)
    away = np.abs(p[:, 1]) < 0.99  # dP/du vanishes at the poles
    # u grows with the azimuth atan2(x, z): dP/du is along (z, 0, -x)
    want = np.stack([p[:, 2], np.zeros(len(p)), -p[:, 0]], axis=1)[away]
    want /= np.linalg.norm(want, axis=1, keepdims=True)
    assert np.allclose(np.linalg.norm(t[away, :3], axis=1), 1.0, atol=1e-6)
    assert np.abs(np.einsum("ij,ij->i", t[:, :3], n)).max() < 1e-6
    assert np.einsum("ij,ij->i", t[away, :3], want).min() > 0.998  # half a 64-cell step at the seam
    assert np.all(t[:, 3] == 1.0)  # v grows towards +y = n x t: right-handed


def test_mirrored_mapping_flips_the_handedness():
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    n = np.tile([0.0, 0.0, 1.0], (3, 1))
    right = uv_tangents(p, [[0, 1, 2]], n, [[0, 0], [1, 0], [0, 1]])
    mirrored = uv_tangents(p, [[0, 1, 2]], n, [[0, 0], [1, 0], [0, -1]])
    assert right[:, 3].tolist() == [1.0] * 3 and mirrored[:, 3].tolist() == [-1.0] * 3
    assert np.allclose(right[:, :3], [1.0, 0.0, 0.0]) and np.allclose(mirrored[:, :3], right[:, :3])


def test_degenerate_texture_coordinates_give_the_fallback():
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    n = np.tile([0.0, 0.0, 1.0], (3, 1))
    t = uv_tangents(p, [[0, 1, 2]], n, np.zeros((3, 2)))
    assert t.tolist() == [[0.0, 0.0, 0.0, 1.0]] * 3


@pytest.mark.parametrize("name", ["sphere", "torus", "cube", "plane"])
def test_builtin_objects_have_tangents(name):
    poly = builtin_mesh(name).poly
    t = np.asarray(poly.point_data[TANGENT_ARRAY], np.float64)
    _, _, n, _ = _arrays(poly)
    length = np.linalg.norm(t[:, :3], axis=1)
    assert t.shape == (poly.n_points, 4) and (length > 0.99).mean() > 0.99
    assert np.abs(np.einsum("ij,ij->i", t[:, :3], n)).max() < 1e-5


def test_mesh_files_tangents_only_from_their_own_uvs(tmp_path):
    with_uv = tmp_path / "quad.obj"
    with_uv.write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 0 1\nvt -1 1\nvt -1 0\nvn 0 0 1\n"
        "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"
    )  # u runs along -y
    t = np.asarray(get_mesh(str(with_uv)).poly.point_data[TANGENT_ARRAY])
    assert np.allclose(t[:, :3], [0.0, -1.0, 0.0], atol=1e-6)
    bare = tmp_path / "quad_bare.obj"
    bare.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n")
    assert TANGENT_ARRAY not in get_mesh(str(bare)).poly.point_data


@pytest.mark.gpu
def test_picked_points_take_the_meshs_tangent(tmp_path):
    """ObjectView.tangent_axis (the probe's and the BRDF dock's tangent) is the mesh's own
    tangent at a surface point, turned with the object; a mesh without one gives the y axis."""
    import pyvista as pv

    from vislight.render.offscreen import OffscreenRenderer
    from vislight.scene.document import Scene

    bare = tmp_path / "bare.ply"
    sphere = builtin_mesh("sphere").poly
    pv.PolyData(np.asarray(sphere.points), sphere.faces).save(bare)
    with OffscreenRenderer((32, 32)) as r:
        scene = Scene.single(mesh="sphere", model="ggx-anisotropic")
        scene.objects[0].rotate = (0.0, 0.0, 90.0)  # its y axis is the world's -x
        r.load(scene)
        ov = r.view.objects[0]
        point = ov.obj.matrix()[:3, :3] @ np.array([0.0, 0.0, 1.0])  # the sphere's u = 0.5
        t = ov.tangent_axis(point)
        # dP/du at (0, 0, 1) is +x in the sphere's frame: +y in the world's
        assert np.allclose(t / np.linalg.norm(t), [0.0, 1.0, 0.0], atol=1e-3)
        r.load(Scene.single(mesh=str(bare), model="ggx-anisotropic"))
        assert np.allclose(r.view.objects[0].tangent_axis((0.0, 0.0, 1.0)), [0.0, 1.0, 0.0])
