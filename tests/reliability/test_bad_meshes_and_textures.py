"""Mesh files and texture images that cannot be used: one line naming the file and why."""

from __future__ import annotations

import tempfile

import numpy as np
import pytest

from reliability.catalogue import TRIANGLE, Case, check_case, params, scene
from vislight.render.imageio import png_bytes
from vislight.render.meshes import MeshError, load_mesh
from vislight.render.shading import TextureError, load_texture
from vislight.scene.images import image_problem

pytestmark = pytest.mark.gpu  # children of these tests may render

R = ["render", "--size", "16", "--out", "old.png"]


def mesh_case(id, name, content, *says):
    return Case(id, [*R, "--mesh", name], [name, *says], {name: content})


MESH_CASES = [
    mesh_case(
        "obj-face-index-0",
        "zero.obj",
        TRIANGLE.replace("f 1 2 3", "f 0 1 2"),
        "line 4: face index 0",
    ),
    mesh_case(
        "obj-face-index-0-with-uvs",
        "zero-uv.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 0/1\n",
        "line 5: face index 0",
    ),
    mesh_case("off-garbage", "garbage.off", "garbage here\n", "malformed OFF file"),
    mesh_case(
        "off-index-out-of-range",
        "range.off",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n",
        "face index outside the range",
    ),
    mesh_case("empty-obj", "empty.obj", "", "the file is empty"),
    mesh_case("obj-without-faces", "points.obj", "v 0 0 0\nv 1 0 0\n", "has no triangles"),
    mesh_case("obj-nan-vertex", "nan.obj", TRIANGLE.replace("v 1 0 0", "v nan 0 0"), "non-finite"),
    mesh_case("ply-random-bytes", "junk.ply", bytes(range(256)) * 8, "cannot read mesh"),
    mesh_case("stl-text-garbage", "junk.stl", "solid x\nnot a facet\n", "has no triangles"),
    mesh_case("glb-empty-json", "junk.glb", b"glTF\x02\x00\x00\x00", "cannot read mesh"),
    Case("missing-mesh", [*R, "--mesh", "gone.obj"], ["gone.obj", "no such file"]),
    Case("unknown-builtin", [*R, "--mesh", "teapot"], ["unknown mesh 'teapot'"]),
    Case(
        "mesh-is-a-folder",
        [*R, "--mesh", "folder"],
        ["folder"],
    ),
    Case(
        "obj-face-index-0-in-a-scene",
        ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"],
        ["zero.obj", "face index 0"],
        {
            "zero.obj": TRIANGLE.replace("f 1 2 3", "f 1 0 2"),
            "s.toml": scene("", objects='[[objects]]\nmesh = "zero.obj"\n'),
        },
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(MESH_CASES))
def test_bad_mesh(case, ws, cli):
    check_case(case, ws, cli)


def _written(writer_name: str, suffix: str) -> bytes:
    """A 32 x 32 image written by VTK's own writer."""
    import pyvista as pv
    from vtkmodules import vtkIOImage

    img = pv.ImageData(dimensions=(32, 32, 1))
    img.point_data["rgb"] = np.arange(32 * 32 * 3, dtype=np.uint8).reshape(-1, 3)
    with tempfile.TemporaryDirectory() as td:
        w = getattr(vtkIOImage, writer_name)()
        w.SetFileName(f"{td}/x{suffix}")
        w.SetInputData(img)
        w.Write()
        with open(f"{td}/x{suffix}", "rb") as f:
            return f.read()


def _jpeg() -> bytes:
    return _written("vtkJPEGWriter", ".jpg")


def _bmp() -> bytes:
    return _written("vtkBMPWriter", ".bmp")


def tex_case(id, option, name, content, *says):
    files = {name: content} if content is not None else {}
    return Case(id, [*R, option, name], [option, name, *says], files)


TEXTURE_CASES = [
    Case(
        "diffuse-texture-is-a-mesh",
        [*R, "--diffuse-texture", "mesh.obj"],
        ["--diffuse-texture", "mesh.obj", "not an image"],
    ),
    tex_case("png-that-is-text", "--diffuse-texture", "fake.png", "hello\n", "not a PNG image"),
    tex_case("jpeg-that-is-a-png", "--specular-texture", "x.jpg", None, "not a JPEG image"),
    tex_case("missing-texture", "--diffuse-texture", "gone.png", None, "no such file"),
    tex_case("gif-texture", "--diffuse-texture", "a.gif", b"GIF89a", "not an image"),
    tex_case("texture-is-a-folder", "--specular-texture", "folder", None, "no such file"),
    Case(
        "scene-diffuse-texture-is-a-mesh",
        ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"],
        ["s.toml", "objects.0.textures.diffuse (line 7): 'mesh.obj': not an image"],
        {"s.toml": scene('[objects.textures]\ndiffuse = "mesh.obj"\n')},
    ),
    Case(
        "scene-normal-map-that-is-text",
        ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"],
        ["objects.0.textures.normal (line 7): 'n.png': not a PNG image"],
        {"n.png": "text", "s.toml": scene('[objects.textures]\nnormal = "n.png"\n')},
    ),
    Case(
        "truncated-jpeg",
        [*R, "--diffuse-texture", "cut.jpg"],
        ["cut.jpg", "VTK cannot read it"],
        {"cut.jpg": _jpeg()[:300]},
    ),
    Case(
        "truncated-bmp",
        [*R, "--diffuse-texture", "cut.bmp"],
        ["cut.bmp", "VTK cannot read it"],
        {"cut.bmp": _bmp()[:1000]},
    ),
    Case(
        "scene-truncated-png",
        ["scene", "render", "s.toml", "--size", "16", "--out", "old.png"],
        ["objects.0.textures.diffuse", "'cut.png': the PNG file is truncated"],
        {
            "cut.png": png_bytes(np.zeros((64, 64, 3), np.uint8))[:40],
            "s.toml": scene('[objects.textures]\ndiffuse = "cut.png"\n'),
        },
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(TEXTURE_CASES))
def test_bad_texture(case, ws, cli):
    if case.id == "jpeg-that-is-a-png":
        (ws / "x.jpg").write_bytes((ws / "good.png").read_bytes())
    check_case(case, ws, cli)


def test_load_mesh_and_load_texture_raise_one_line(tmp_path):
    p = tmp_path / "m.obj"
    p.write_text(TRIANGLE.replace("f 1 2 3", "f 3 2 0"))
    with pytest.raises(MeshError, match="line 4: face index 0"):
        load_mesh(p)
    p.write_text(TRIANGLE.replace("f 1 2 3", "f -1 -2 -3"))  # negative indices count back
    assert load_mesh(p).n_triangles == 1
    assert image_problem(p) is not None
    with pytest.raises(TextureError, match=r"as the diffuse texture: not an image"):
        load_texture(p, "diffuse")
