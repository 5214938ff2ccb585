"""Every size bounded before reading: images (environment maps, textures) by the width x
height their header claims, meshes by their file size and declared counts. One line naming
the file and the size, before anything is decoded or allocated (crafted headers; sparse
files for huge sizes)."""

from __future__ import annotations

import logging
import os
import struct
import zlib

import numpy as np
import pytest

from reliability.catalogue import Case, assert_refused, check_case, params, snapshot
from vislight.scene import headers
from vislight.scene.headers import (
    HeaderError,
    exr_size,
    fit_environment_width,
    mesh_file_problem,
    radiance_size,
)

pytestmark = pytest.mark.gpu  # children of these tests may render

R = ["render", "--size", "8", "--out", "old.png"]


def hdr(width: int, height: int, data: bytes = b"", res: str | None = None) -> bytes:
    """A Radiance file: its header, resolution line and ``data``."""
    res = res or f"-Y {height} +X {width}"
    return b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + res.encode() + b"\n" + data


def rle_scanline(width: int) -> bytes:
    """One run-length encoded scanline of grey pixels."""
    out = bytes((2, 2, width >> 8, width & 0xFF))
    for channel in range(4):
        n = width
        while n:
            k = min(n, 127)
            out += bytes((128 + k, 128 if channel < 3 else 129))
            n -= k
    return out


def exr_header(x0: int, y0: int, x1: int, y1: int) -> bytes:
    """An OpenEXR header whose data window is ``(x0, y0) .. (x1, y1)`` (no pixels)."""
    box = struct.pack("<iiii", x0, y0, x1, y1)
    attr = b"dataWindow\0box2i\0" + struct.pack("<i", 16) + box
    return b"\x76\x2f\x31\x01" + struct.pack("<I", 2) + attr + b"\0"


def png_claiming(width: int, height: int) -> bytes:
    """A PNG whose header claims ``width`` x ``height`` (checksums right, little data)."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (
            struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
        )

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    idat = zlib.compress(b"\0" * 1000)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


def jpeg_claiming(width: int, height: int) -> bytes:
    """A JPEG start and a baseline frame header claiming ``width`` x ``height``."""
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, height, width, 1) + b"\x01\x11\x00"
    return b"\xff\xd8\xff\xe0\x00\x04ab" + sof + b"\xff\xd9"


def sparse(size: int):
    def make(path):
        with open(path, "wb") as f:
            f.truncate(size)
            f.seek(0)
            f.write(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")

    return make


def env_case(id, name, content, *says):
    return Case(id, [*R, "--environment", name], [name, *says], {name: content})


ENVIRONMENT_CASES = [
    env_case("hdr-zero-size", "zero.hdr", hdr(0, 0), "0 x 0 pixels (a zero or negative size)"),
    env_case(
        "hdr-negative-size", "neg.hdr", hdr(0, 0, res="-Y -4 +X 8"), "8 x -4 pixels (a zero or"
    ),
    env_case("hdr-100000-squared", "huge.hdr", hdr(100000, 100000), "100000 x 100000 pixels"),
    env_case(
        "hdr-152-bytes-claiming-8192-squared",
        "small.hdr",
        hdr(8192, 8192, b"\x02\x02\x20\x00" + bytes(80)),
        "truncated: 84 bytes of pixels, the header's 8192 x 8192 needs at least",
    ),
    env_case(
        "hdr-truncated-flat",
        "cut.hdr",
        hdr(6, 32, b"\x80\x80\x80\x81" * 6 * 10),
        "truncated: 240 bytes of pixels, the header's 6 x 32 needs at least 768",
    ),
    env_case(
        "hdr-truncated-rle",
        "cutrle.hdr",
        hdr(256, 128, rle_scanline(256) * 100),
        "truncated",
        "hold 100 of the header's 128 scanlines",
    ),
    env_case("hdr-no-resolution", "nores.hdr", hdr(0, 0, res="hello"), "resolution line"),
    env_case("exr-100000-by-2", "wide.exr", exr_header(0, 0, 99999, 1), "100000 x 2 pixels"),
    env_case("exr-empty-window", "empty.exr", exr_header(5, 5, 4, 9), "0 x 5 pixels"),
    env_case("exr-no-data-window", "nowin.exr", exr_header(0, 0, 1, 1)[:8] + b"\0", "dataWindow"),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(ENVIRONMENT_CASES))
def test_bad_environment_size(case, ws, cli):
    check_case(case, ws, cli)


@pytest.mark.bad_input
def test_environment_that_is_a_fifo(ws, cli):
    fifo = ws.parent / "fifo.hdr"  # beside the folder: its snapshot reads every file
    os.mkfifo(fifo)
    before = snapshot(ws)
    proc = cli([*R, "--environment", str(fifo)])
    assert_refused(proc, ["fifo.hdr", "not a regular file"], ws, before)


def tex_case(id, name, content, *says):
    return Case(id, [*R, "--diffuse-texture", name], [name, *says], {name: content})


TEXTURE_CASES = [
    tex_case("png-claiming-20000-squared", "big.png", png_claiming(20000, 20000), "20000 x 20000"),
    tex_case("png-claiming-zero-width", "zero.png", png_claiming(0, 8), "0 x 8 pixels"),
    tex_case("png-wider-than-gpu", "wide.png", png_claiming(20000, 2), "at most 16384 a side"),
    tex_case(
        "jpeg-claiming-30000-squared", "big.jpg", jpeg_claiming(30000, 30000), "30000 x 30000"
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(TEXTURE_CASES))
def test_bad_texture_size(case, ws, cli):
    check_case(case, ws, cli)


def mesh_case(id, name, content, *says):
    return Case(id, [*R, "--mesh", name], [name, *says], {name: content})


MESH_CASES = [
    mesh_case(
        "obj-sparse-3-gb", "huge.obj", sparse(3 << 30), "vislight reads mesh files of at most"
    ),
    mesh_case(
        "ply-declaring-a-billion-vertices",
        "big.ply",
        "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n0 0 0\n",
        "declares 1000000000 vertices",
    ),
    mesh_case(
        "off-declaring-a-billion-faces",
        "big.off",
        "OFF\n3 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "declares 1000000000 faces",
    ),
    mesh_case(
        "binary-stl-claiming-more-than-it-holds",
        "big.stl",
        b"\0" * 80 + struct.pack("<I", 100_000_000) + b"\0" * 50,
        "truncated: 134 bytes, its header's 100000000 triangles need 5000000084",
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(MESH_CASES))
def test_bad_mesh_size(case, ws, cli):
    check_case(case, ws, cli)


# ----------------------------------------------------------------------
# The header functions themselves
def test_radiance_size_reads_flat_and_rle_files(tmp_path):
    flat, rle = tmp_path / "flat.hdr", tmp_path / "rle.hdr"
    flat.write_bytes(hdr(6, 4, b"\x80\x80\x80\x81" * 24))
    rle.write_bytes(hdr(300, 5, rle_scanline(300) * 5, res="-Y 5 +X 300"))
    assert radiance_size(flat) == (6, 4)
    assert radiance_size(rle) == (300, 5)
    rle.write_bytes(hdr(300, 5, rle_scanline(300) * 5 + b"", res="+X 300 -Y 5"))
    assert radiance_size(rle) == (300, 5)
    damaged = rle_scanline(300)[:4] + b"\x00" + rle_scanline(300)[5:]
    rle.write_bytes(hdr(300, 1, damaged))
    with pytest.raises(HeaderError, match="damaged"):
        radiance_size(rle)


def test_exr_size_reads_a_real_file(tmp_path):
    import OpenEXR

    path = tmp_path / "m.exr"
    pixels = np.ones((3, 7, 3), np.float32)
    with OpenEXR.File({"type": OpenEXR.scanlineimage}, {"RGB": pixels}) as f:
        f.write(str(path))
    assert exr_size(path) == (7, 3)


def test_a_map_wider_than_the_gpu_holds_is_downsampled_with_a_warning(tmp_path, caplog):
    from vislight.render.environment_map import read_radiance

    width = headers.MAX_ENVIRONMENT_WIDTH + 1
    path = tmp_path / "wide.hdr"
    path.write_bytes(hdr(width, 4, b"\x80\x80\x80\x81" * width * 4))
    with caplog.at_level(logging.WARNING, logger="vislight"):
        img = read_radiance(path)
    assert img.shape == (2, 8192, 3)
    assert np.allclose(img, img[0, 0]) and img[0, 0, 0] > 0
    assert any("downsampled to 8192 x 2" in r.getMessage() for r in caplog.records)


def test_downsampling_takes_block_means(monkeypatch):
    monkeypatch.setattr(headers, "MAX_ENVIRONMENT_WIDTH", 4)
    img = np.random.default_rng(1).random((6, 10, 3)).astype(np.float32)
    out = fit_environment_width(img, "x")
    assert out.shape == (2, 3, 3)  # by 4: blocks of 4 x 4, the last ones smaller
    assert np.allclose(out[0, 0], img[:4, :4].mean(axis=(0, 1)))
    assert np.allclose(out[1, 2], img[4:, 8:].mean(axis=(0, 1)))
    assert fit_environment_width(img[:, :4], "x") is not None
    assert fit_environment_width(img[:, :4], "x").shape == (6, 4, 3)


def test_mesh_file_problem_passes_ordinary_files(tmp_path):
    p = tmp_path / "m.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 3\nelement face 1\nend_header\n")
    assert mesh_file_problem(p) is None
    p = tmp_path / "m.stl"
    p.write_bytes(b"\0" * 80 + struct.pack("<I", 1) + b"\0" * 50)
    assert mesh_file_problem(p) is None


# ----------------------------------------------------------------------
# Counts: each option bounded where it is parsed, before any work
STUDY = ["study", "--materials", "notebook", "--models", "lambert"]
ENV = ["--environment", "sky"]
COUNT_CASES = [
    Case(
        "render-samples-1e9",
        [*R, *ENV, "--samples", "1000000000"],
        ["--samples must be at most 65536"],
    ),
    Case("render-frames-1e9", [*R, "--frames", "1000000000"], ["--frames must be at most 10000"]),
    Case(
        "scene-render-frames-1e9",
        ["scene", "render", "old.toml", "--frames", "1000000000", "--out", "old.png"],
        ["--frames must be at most 10000"],
    ),
    Case(
        "scene-render-samples-1e9",
        ["scene", "render", "old.toml", *ENV, "--samples", "1000000000", "--out", "old.png"],
        ["--samples must be at most 65536"],
    ),
    Case("cost-frames-1e9", ["cost", "--frames", "1000000000"], ["--frames must be at most 10000"]),
    Case("cost-spp-1e9", ["cost", "--spp", "1000000000"], ["--spp must be at most 65536"]),
    Case(
        "cost-samples-1e9", ["cost", "--samples", "1000000000"], ["--samples must be at most 65536"]
    ),
    Case(
        "study-frames-1e8",
        [*STUDY, "--workers", "0", "--frames", "100000000"],
        ["--frames must be at most 10000"],
    ),
    Case(
        "study-brdf-samples-1e8",
        [*STUDY, "--workers", "0", "--brdf-samples", "100000000"],
        ["--brdf-samples must be at most 1048576"],
    ),
    Case(
        "study-workers-1000",
        [*STUDY, "--workers", "1000"],
        ["--workers must be at most", "processors"],
    ),
]


@pytest.mark.bad_input
@pytest.mark.parametrize("case", params(COUNT_CASES))
def test_count_beyond_its_limit(case, ws, cli):
    check_case(case, ws, cli)


@pytest.mark.bad_input
def test_an_error_of_vtks_hdr_reader_fails_the_load_with_its_line(ws, cli):
    """A flat (not run-length encoded) map narrower than 8 pixels: VTK's reader says "Unable
    to read as expected" and used to return garbage (called negative, NaN or infinite)."""
    case = env_case(
        "hdr-vtk-cannot-read",
        "narrow.hdr",
        hdr(7, 5, b"\x80\x80\x80\x81" * 35),
        "VTK's HDR reader: Unable to read as expected",
    )
    check_case(case, ws, cli)
