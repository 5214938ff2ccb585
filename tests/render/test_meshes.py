"""Built-in objects and mesh files (through trimesh)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from vislight.render.meshes import BUILTIN_MESHES, MeshError, get_mesh, load_mesh


@pytest.mark.parametrize("name", BUILTIN_MESHES)
def test_builtins_have_normals_and_uvs(name):
    m = get_mesh(name)
    poly = m.poly
    assert poly.n_cells > 100 and poly.is_all_triangles
    n = np.asarray(poly.point_data["Normals"])
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-5)
    uv = np.asarray(poly.active_texture_coordinates)
    assert uv.shape == (poly.n_points, 2) and np.isfinite(uv).all()
    # Faces are wound so that their geometric normal agrees with the vertex normals.
    pts = np.asarray(poly.points)
    f = poly.regular_faces
    fn = np.cross(pts[f[:, 1]] - pts[f[:, 0]], pts[f[:, 2]] - pts[f[:, 0]])
    assert (np.einsum("ij,ij->i", fn, n[f].mean(axis=1)) > 0).mean() > 0.99


def test_sphere_is_a_fine_unit_sphere():
    poly = get_mesh("sphere").poly
    pts = np.asarray(poly.points)
    assert np.allclose(np.linalg.norm(pts, axis=1), 1.0)
    assert np.allclose(poly.point_data["Normals"], pts, atol=1e-6)
    assert poly.n_cells > 50_000


def test_planet_has_its_textures():
    m = get_mesh("planet")
    assert set(m.textures) == {"diffuse", "specular"}
    assert all(p.is_file() for p in m.textures.values())


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "off", "glb"])
def test_reads_mesh_files(tmp_path, ext):
    src = trimesh.creation.icosphere(subdivisions=2, radius=2.0)
    path = tmp_path / f"ball.{ext}"
    src.export(path)
    m = load_mesh(path)
    pts = np.asarray(m.poly.points)
    assert m.poly.n_cells == len(src.faces)
    assert np.allclose(np.linalg.norm(pts, axis=1), 2.0, atol=1e-4)
    n = np.asarray(m.poly.point_data["Normals"])
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-5)
    # Normals point outwards whether they came from the file or were computed.
    assert (np.einsum("ij,ij->i", n, pts) > 0).mean() > 0.99


def test_missing_normals_are_computed(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n")
    n = np.asarray(load_mesh(path).poly.point_data["Normals"])
    assert np.allclose(n, [0, 0, 1])


def test_file_normals_are_kept(tmp_path):
    path = tmp_path / "tri.obj"
    path.write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0.6 0.8\nvn 0 0.6 0.8\nvn 0 0.6 0.8\nf 1//1 2//2 3//3\n"
    )
    n = np.asarray(load_mesh(path).poly.point_data["Normals"])
    assert np.allclose(n, [0, 0.6, 0.8], atol=1e-6)


@pytest.mark.parametrize(
    "content,fragment",
    [
        (b"", "the file is empty"),
        (
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n",
            "malformed PLY file",
        ),
        (b"v 0 0 0\nv 1 0 0\n", "has no triangles"),
        (b"\x00\x01garbage\xff" * 10, "has no triangles"),
    ],
)
def test_bad_files_give_clear_errors(tmp_path, content, fragment):
    suffix = ".ply" if content.startswith(b"ply") or content == b"" else ".obj"
    path = tmp_path / f"bad{suffix}"
    path.write_bytes(content)
    with pytest.raises(MeshError) as info:
        load_mesh(path)
    msg = str(info.value)
    assert path.name in msg
    assert "\n" not in msg
    assert fragment in msg


def test_missing_file_and_unknown_name():
    with pytest.raises(MeshError, match="no such file"):
        load_mesh("/nonexistent/mesh.obj")
    with pytest.raises(MeshError, match="unknown mesh 'teapot'"):
        get_mesh("teapot")
