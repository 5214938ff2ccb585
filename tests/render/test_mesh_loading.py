"""Big meshes read without copies or per-corner loops, and a file read once (issue 16)."""

from __future__ import annotations

import os

import numpy as np

from vislight.render import meshes


def _reference_normals(points, faces):  # the former implementation: np.add.at per corner
    tri = points[faces]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    vn = np.zeros_like(points)
    for k in range(3):
        np.add.at(vn, faces[:, k], fn)
    length = np.linalg.norm(vn, axis=1, keepdims=True)
    ok = np.isfinite(length) & (length > 1e-30)
    return np.where(ok, vn / np.where(ok, length, 1.0), np.array([0.0, 0.0, 1.0]))


def test_vertex_normals_are_the_area_weighted_sums_chunk_by_chunk():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(400, 3))
    faces = rng.integers(0, 400, size=(2500, 3))
    faces[:7] = [5, 5, 6]  # degenerate faces
    pts[399] = np.nan  # a vertex of no usable face... and one of NaN
    for chunk in (1, 333, 1 << 19):
        got = meshes.vertex_normals(pts, faces, chunk=chunk)
        assert np.allclose(got, _reference_normals(pts, faces), atol=1e-12, equal_nan=True)
    lonely = meshes.vertex_normals(np.zeros((4, 3)), np.array([[0, 1, 2]]))
    assert np.array_equal(lonely, np.tile([0.0, 0.0, 1.0], (4, 1)))


def _write_ply(path, pts, faces):
    head = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(pts)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    rec = np.zeros(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    rec["n"], rec["v"] = 3, faces
    path.write_bytes(head.encode() + np.asarray(pts, "<f4").tobytes() + rec.tobytes())


def test_a_file_is_read_once_until_it_changes(tmp_path, monkeypatch):
    path = tmp_path / "tet.ply"
    pts = np.array([[1.0, 1, 1], [-1, 1, -1], [1, -1, -1], [-1, -1, 1]])
    faces = np.array([[0, 1, 2], [1, 3, 2], [0, 2, 3], [0, 3, 1]])
    _write_ply(path, pts, faces)
    reads = []
    real = meshes.load_mesh
    monkeypatch.setattr(meshes, "load_mesh", lambda p, *a: reads.append(p) or real(p, *a))
    a, b = meshes.get_mesh(str(path)), meshes.get_mesh(str(path))
    assert len(reads) == 1
    assert a.poly is not b.poly  # each caller its own object ...
    assert np.shares_memory(np.asarray(a.poly.points), np.asarray(b.poly.points))  # ... no copy
    assert np.allclose(a.poly.points, pts) and a.n_triangles == 4
    _write_ply(path, pts * 2.0, faces)  # the file changes: read again
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    c = meshes.get_mesh(str(path))
    assert len(reads) == 2 and np.allclose(c.poly.points, pts * 2.0)
    for k in range(meshes.FILE_CACHE_SIZE + 1):  # only the last few files are kept
        other = tmp_path / f"other{k}.ply"
        _write_ply(other, pts + k, faces)
        meshes.get_mesh(str(other))
    meshes.get_mesh(str(path))
    assert len(reads) == 2 + meshes.FILE_CACHE_SIZE + 2
