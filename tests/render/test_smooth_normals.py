"""Smooth normals at a crease angle for mesh files without normals (STL by default)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from vislight.render.meshes import crease_normals, get_mesh, load_mesh
from vislight.scene import Scene, scene_from_toml, scene_to_toml
from vislight.scene.document import SceneObject, check_smooth_normals


def normals(mesh) -> np.ndarray:
    return np.asarray(mesh.poly.point_data["Normals"], dtype=np.float64)


def angle_to_radius(mesh) -> np.ndarray:
    """Degrees between each vertex normal of a ball about the origin and its radius."""
    p = np.asarray(mesh.poly.points, dtype=np.float64)
    radial = p / np.linalg.norm(p, axis=1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normals(mesh), radial), -1, 1)))


@pytest.fixture
def ball_stl(tmp_path):
    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(subdivisions=3).export(path)
    return path


@pytest.fixture
def box_stl(tmp_path):
    path = tmp_path / "box.stl"
    trimesh.creation.box().export(path)
    return path


def test_an_stl_ball_is_smooth_at_the_crease_angle_and_faceted_without(ball_stl):
    faceted, smooth = load_mesh(ball_stl), load_mesh(ball_stl, crease_angle=30.0)
    assert faceted.n_triangles == smooth.n_triangles == 1280
    # STL repeats every vertex per face: the faces' own normals show each facet ...
    assert faceted.poly.n_points == 3 * 1280
    assert angle_to_radius(faceted).mean() > 2.0
    # ... smoothed, the vertices are shared again and the normals follow the ball.
    assert smooth.poly.n_points == 642
    assert angle_to_radius(smooth).max() < 1.0
    # Outward, as the faces wind.
    p = np.asarray(smooth.poly.points)
    assert (np.einsum("ij,ij->i", normals(smooth), p) > 0).all()


def test_edges_sharper_than_the_crease_angle_stay_sharp(box_stl):
    sharp = load_mesh(box_stl, crease_angle=30.0)
    n = normals(sharp)
    assert sharp.poly.n_points == 24  # each corner split among its three faces
    assert np.allclose(np.abs(n).max(axis=1), 1.0)  # every normal along an axis
    rounded = load_mesh(box_stl, crease_angle=180.0)
    assert rounded.poly.n_points == 8  # one normal per corner, outward along its diagonal
    corner = np.asarray(rounded.poly.points) * 2 / np.sqrt(3)
    assert (np.einsum("ij,ij->i", normals(rounded), corner) > 0.8).all()


def test_texture_seams_are_kept():
    # Two triangles meeting at an edge whose vertices are repeated with other texture
    # coordinates (a seam): one smoothing group, but the seam's vertices stay apart.
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.2]], float)
    faces = np.array([[0, 1, 2], [3, 5, 4]])
    source, n, out_faces = crease_normals(points, faces, 30.0, seams=True)
    assert sorted(source) == [0, 1, 2, 3, 4, 5]
    assert np.array_equal(source[out_faces], faces)  # each corner copies its own vertex
    shared = {tuple(np.round(n[i], 6)) for i in np.flatnonzero(np.isin(source, [1, 3]))}
    assert len(shared) == 1  # the seam's two vertices, one normal: smooth across it
    source, n, out_faces = crease_normals(points, faces, 30.0, seams=False)
    assert len(source) == 4  # welded


def test_a_file_with_normals_keeps_them(tmp_path):
    mesh = trimesh.creation.icosphere(subdivisions=2)
    odd = np.tile([0.0, 0.0, 1.0], (len(mesh.vertices), 1))  # the file's (odd) normals
    path = tmp_path / "ball.ply"
    trimesh.Trimesh(mesh.vertices, mesh.faces, vertex_normals=odd, process=False).export(
        path, include_attributes=True
    )
    loaded = load_mesh(path, crease_angle=30.0)
    assert np.allclose(normals(loaded), odd)


def test_get_mesh_keeps_one_copy_per_crease_angle(ball_stl):
    a, b = get_mesh(ball_stl, crease_angle=30.0), get_mesh(ball_stl)
    assert a.poly.n_points == 642 and b.poly.n_points == 3840


def test_the_document_smooths_stl_files_unless_told_otherwise():
    assert SceneObject(mesh="a.stl").crease_angle == 30.0
    assert SceneObject(mesh="A.STL", smooth_normals=False).crease_angle is None
    assert SceneObject(mesh="a.obj").crease_angle is None
    assert SceneObject(mesh="a.obj", smooth_normals=45.0).crease_angle == 45.0
    assert SceneObject(mesh="sphere", smooth_normals=45.0).crease_angle is None  # exact normals
    assert check_smooth_normals(True) == 30.0
    for bad in (0, -5, 200, "yes", [30]):
        with pytest.raises(ValueError, match="smooth_normals"):
            check_smooth_normals(bad)


def test_smooth_normals_in_a_scene_file(ball_stl):
    scene = Scene()
    scene.subject.mesh = str(ball_stl)
    assert "smooth_normals =" not in scene_to_toml(scene)  # the default is not written
    scene.subject.smooth_normals = False
    text = scene_to_toml(scene)
    assert "smooth_normals = false" in text
    assert scene_from_toml(text).subject.smooth_normals is False
    scene.subject.smooth_normals = 60.0
    assert scene_from_toml(scene_to_toml(scene)).subject.crease_angle == 60.0
    bad = scene_to_toml(scene).replace("smooth_normals = 60.0", "smooth_normals = 500")
    with pytest.raises(Exception, match=r"objects\.0\.smooth_normals"):
        scene_from_toml(bad)
