"""Image and mesh file headers: every size read and bounded before anything is decoded.

A reader trusts the size a file's header claims: a 1.1 MB PNG of 20000 x 20000 pixels
decompresses to 5.5 GB, a Radiance ``.hdr`` whose header says ``-Y 0 +X 0`` crashes VTK's
reader, one of 152 bytes claiming 16384 x 8192 pixels allocates 14.5 GB and fills it with
uninitialised memory, and a 1 TB sparse OBJ is read into memory line by line. The functions
here read only the header (a few bytes to a few KiB) and say what is wrong in one line, so the
readers (:func:`vislight.scene.images.image_problem`, the environment map reader, the mesh
loader) refuse such a file before they allocate anything.

Limits (``docs/reliability.md``):

- :data:`MAX_TEXTURE_PIXELS`: a texture image's width x height;
- :data:`MAX_ENVIRONMENT_PIXELS`, :data:`MAX_ENVIRONMENT_BYTES`: an environment map's pixels
  and file size;
- :data:`MAX_ENVIRONMENT_WIDTH`: wider maps are downsampled (with a warning) to fit the GPU's
  texture size (:func:`fit_environment_width`);
- :data:`MAX_MESH_BYTES`, :data:`MAX_MESH_VERTICES`, :data:`MAX_MESH_FACES`: a mesh file.

Examples
--------
>>> pixels_problem(0, 16, MAX_TEXTURE_PIXELS)
'its header says 0 x 16 pixels (a zero or negative size)'
>>> pixels_problem(20000, 20000, MAX_TEXTURE_PIXELS)
'20000 x 20000 pixels; vislight reads images of at most 67108864 pixels'
"""

from __future__ import annotations

import logging
import math
import os
import re
import struct
from pathlib import Path

import numpy as np

__all__ = [
    "MAX_TEXTURE_PIXELS",
    "MAX_TEXTURE_SIDE",
    "MAX_ENVIRONMENT_PIXELS",
    "MAX_ENVIRONMENT_SIDE",
    "MAX_ENVIRONMENT_BYTES",
    "MAX_ENVIRONMENT_WIDTH",
    "MAX_MESH_BYTES",
    "MAX_MESH_VERTICES",
    "MAX_MESH_FACES",
    "HeaderError",
    "pixels_problem",
    "texture_size_problem",
    "radiance_size",
    "exr_size",
    "environment_file_problem",
    "fit_environment_width",
    "mesh_file_problem",
]

_log = logging.getLogger("vislight")

#: Width x height of a texture image (8192 x 8192: 256 MiB as RGBA bytes).
MAX_TEXTURE_PIXELS = 8192 * 8192
#: Width x height of an environment map (16384 x 4096 or 8192 x 8192: 1 GiB as float32 RGBA,
#: and the reader's, the sampling tables' and the irradiance map's copies besides).
MAX_ENVIRONMENT_PIXELS = 8192 * 8192
#: Longest side of a texture image (``GL_MAX_TEXTURE_SIZE`` on llvmpipe, the least OpenGL 4.1
#: guarantees).
MAX_TEXTURE_SIDE = 16384
#: Longest side of an environment map (wider ones than :data:`MAX_ENVIRONMENT_WIDTH` are
#: downsampled; this bounds how far).
MAX_ENVIRONMENT_SIDE = 65536
#: Size of an environment map file.
MAX_ENVIRONMENT_BYTES = 1 << 30
#: Widest environment map sent to the GPU: its sampling CDF is one texel wider than the map,
#: and 16384 is ``GL_MAX_TEXTURE_SIZE`` on llvmpipe and the least OpenGL 4.1 guarantees
#: (a 16384-pixel map rendered 18 % too dark, silently). Wider maps are downsampled.
MAX_ENVIRONMENT_WIDTH = 16383
#: Size of a mesh file (checked before trimesh reads it: a 1 TB sparse OBJ).
MAX_MESH_BYTES = 2 << 30
#: Vertices a mesh file's header may declare (PLY, OFF, binary STL: 3 per triangle).
MAX_MESH_VERTICES = 50_000_000
#: Faces a mesh file's header may declare.
MAX_MESH_FACES = 50_000_000

_HEADER_BYTES = 64 * 1024  # the longest header read (Radiance, OpenEXR, PLY, OFF)


class HeaderError(ValueError):
    """A file's header is damaged, claims a size vislight refuses, or the file is shorter
    than its header says (the message: one line, without the file's name)."""


def pixels_problem(width: int, height: int, max_pixels: int, max_side: int = 0) -> str | None:
    """Why an image of ``width`` x ``height`` pixels is refused, or None.

    Parameters
    ----------
    width, height : int
        What the image's header says.
    max_pixels : int
        The limit on ``width * height``.
    max_side : int, optional
        The limit on each side (0: none).

    Returns
    -------
    str or None
        A zero or negative size, more pixels than ``max_pixels`` or a side longer than
        ``max_side``.
    """
    if width <= 0 or height <= 0:
        return f"its header says {width} x {height} pixels (a zero or negative size)"
    if width * height > max_pixels:
        return f"{width} x {height} pixels; vislight reads images of at most {max_pixels} pixels"
    if max_side and max(width, height) > max_side:
        return f"{width} x {height} pixels; vislight reads images of at most {max_side} a side"
    return None


# ----------------------------------------------------------------------
# Texture images
def _png_size(head: bytes) -> tuple[int, int] | None:
    if len(head) < 24 or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def _jpeg_size(f) -> tuple[int, int] | None:
    """The first start-of-frame marker's size (walking the segments, not the data)."""
    f.seek(2)
    for _ in range(10_000):
        b = f.read(1)
        while b == b"\xff":
            b = f.read(1)
        if not b:
            return None
        marker = b[0]
        if marker in (0x01, *range(0xD0, 0xD8)):  # markers without a length
            continue
        n = f.read(2)
        if len(n) < 2:
            return None
        (length,) = struct.unpack(">H", n)
        if marker in (0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE,
                      0xCF):  # fmt: skip
            body = f.read(5)
            if len(body) < 5:
                return None
            h, w = struct.unpack(">HH", body[1:5])
            return w, h
        if marker == 0xDA or length < 2:  # image data before any frame header
            return None
        f.seek(length - 2, os.SEEK_CUR)
    return None


def _bmp_size(head: bytes) -> tuple[int, int] | None:
    if len(head) < 26:
        return None
    (size,) = struct.unpack("<I", head[14:18])
    if size == 12:
        return struct.unpack("<HH", head[18:22])
    w, h = struct.unpack("<ii", head[18:26])
    return w, abs(h) if h != 0 else 0


def _pnm_size(head: bytes) -> tuple[int, int] | None:
    text = re.sub(rb"#[^\n]*", b" ", head[2:4096])
    parts = text.split()
    if len(parts) < 2 or not all(p.lstrip(b"-").isdigit() for p in parts[:2]):
        return None
    return int(parts[0]), int(parts[1])


def _tiff_size(f, head: bytes) -> tuple[int, int] | None:
    e = "<" if head[:2] == b"II" else ">"
    (ifd,) = struct.unpack(e + "I", head[4:8])
    f.seek(ifd)
    n = f.read(2)
    if len(n) < 2:
        return None
    (count,) = struct.unpack(e + "H", n)
    size: dict[int, int] = {}
    for _ in range(min(count, 1000)):
        entry = f.read(12)
        if len(entry) < 12:
            return None
        tag, kind = struct.unpack(e + "HH", entry[:4])
        if tag in (256, 257):
            short = kind == 3
            size[tag] = struct.unpack(e + ("H" if short else "I"), entry[8 : 10 if short else 12])[
                0
            ]
    return (size[256], size[257]) if len(size) == 2 else None


def texture_size_problem(path: str | os.PathLike, kind: str) -> str | None:
    """Why a texture image's size (from its header) is refused, or None.

    Parameters
    ----------
    path : path
        A regular file whose first bytes are those of a ``kind`` image.
    kind : str
        ``"PNG"``, ``"JPEG"``, ``"BMP"``, ``"TIFF"``, ``"PNM"``, ``"PPM"`` or ``"PGM"``.

    Returns
    -------
    str or None
        A header without a size, a zero or negative size, or more than
        :data:`MAX_TEXTURE_PIXELS` pixels or :data:`MAX_TEXTURE_SIDE` a side.
    """
    with open(path, "rb") as f:
        head = f.read(4096)
        if kind == "PNG":
            size = _png_size(head)
        elif kind == "JPEG":
            size = _jpeg_size(f)
        elif kind == "BMP":
            size = _bmp_size(head)
        elif kind == "TIFF":
            size = _tiff_size(f, head)
        else:
            size = _pnm_size(head)
    if size is None:
        return f"the {kind} file is damaged (no image size in its header)"
    return pixels_problem(size[0], size[1], MAX_TEXTURE_PIXELS, MAX_TEXTURE_SIDE)


# ----------------------------------------------------------------------
# Environment maps
_RESOLUTION = re.compile(rb"([-+])([XY]) +(-?\d+) +([-+])([XY]) +(-?\d+)")


def _check_map_bytes(path: str | os.PathLike) -> None:
    """:class:`HeaderError` where an environment map file is over the size limit."""
    size = os.path.getsize(path)
    if size > MAX_ENVIRONMENT_BYTES:
        raise HeaderError(f"{size} bytes; vislight reads maps of at most {MAX_ENVIRONMENT_BYTES}")


def radiance_size(path: str | os.PathLike) -> tuple[int, int]:
    """The width and height of a Radiance RGBE (``.hdr``) file, its data checked complete.

    The header is parsed here, not by ``vtkHDRReader``: a zero size crashes it, a huge one
    aborts the process, and a file shorter than its size gives uninitialised pixels. A run-
    length encoded file is walked scanline by scanline (the run lengths only).

    Parameters
    ----------
    path : path
        The file.

    Returns
    -------
    (int, int)
        Width and height.

    Raises
    ------
    HeaderError
        Not a Radiance file, a damaged header, a refused size, or truncated data.
    """
    _check_map_bytes(path)
    with open(path, "rb") as f:
        head = f.read(_HEADER_BYTES)
        if not head.startswith(b"#?"):
            raise HeaderError("not a Radiance HDR file (it does not start with '#?')")
        end = head.find(b"\n\n")
        if end < 0:
            raise HeaderError("not a Radiance HDR file (no end of its header)")
        line_end = head.find(b"\n", end + 2)
        line = head[end + 2 : line_end if line_end >= 0 else len(head)].strip()
        m = _RESOLUTION.fullmatch(line)
        if m is None or m.group(2) == m.group(5):
            raise HeaderError(f"its resolution line {line[:40].decode('latin-1')!r} is damaged")
        first, second = int(m.group(3)), int(m.group(6))
        width, height = (second, first) if m.group(2) == b"Y" else (first, second)
        problem = pixels_problem(width, height, MAX_ENVIRONMENT_PIXELS, MAX_ENVIRONMENT_SIDE)
        if problem:
            raise HeaderError(problem)
        f.seek(line_end + 1)
        data = f.read()
    _check_rgbe_data(data, width, height)
    return width, height


def _check_rgbe_data(data: bytes, width: int, height: int) -> None:
    """Raise :class:`HeaderError` if ``data`` holds fewer scanlines than ``height``."""
    least = height * (4 + 8 * math.ceil(width / 128)) if 8 <= width < 32768 else 4 * width * height
    if len(data) < min(least, 4 * width * height):
        raise HeaderError(
            f"truncated: {len(data)} bytes of pixels, the header's {width} x {height} needs "
            f"at least {min(least, 4 * width * height)}"
        )
    rle = bytes((2, 2, width >> 8, width & 0xFF)) if 8 <= width < 32768 else None
    pos, n = 0, len(data)
    for row in range(height):
        if rle is None or data[pos : pos + 4] != rle:
            pos += 4 * width  # a flat scanline
        else:
            pos += 4
            for _channel in range(4):
                done = 0
                while done < width and pos < n:
                    c = data[pos]
                    if c > 128:
                        done += c - 128
                        pos += 2
                    elif c:
                        done += c
                        pos += 1 + c
                    else:
                        raise HeaderError(f"its pixel data is damaged (scanline {row})")
                if done > width:
                    raise HeaderError(f"its pixel data is damaged (scanline {row})")
        if pos > n or (pos == n and row < height - 1):
            whole = row if pos > n else row + 1
            raise HeaderError(
                f"truncated: {n} bytes of pixels hold {whole} of the header's {height} scanlines"
            )


def exr_size(path: str | os.PathLike) -> tuple[int, int]:
    """The width and height of an OpenEXR file's data window (its first part).

    Parameters
    ----------
    path : path
        The file.

    Returns
    -------
    (int, int)
        Width and height.

    Raises
    ------
    HeaderError
        Not an OpenEXR file, no ``dataWindow``, or a refused size.
    """
    _check_map_bytes(path)
    with open(path, "rb") as f:
        head = f.read(_HEADER_BYTES)
    if head[:4] != b"\x76\x2f\x31\x01":
        raise HeaderError("not an OpenEXR file (its first bytes)")
    pos = 8
    while pos < len(head):
        name_end = head.find(b"\0", pos)
        if name_end < 0 or name_end == pos:
            break
        type_end = head.find(b"\0", name_end + 1)
        if type_end < 0 or type_end + 5 > len(head):
            break
        (n,) = struct.unpack("<i", head[type_end + 1 : type_end + 5])
        value = head[type_end + 5 : type_end + 5 + n]
        if head[pos:name_end] == b"dataWindow" and len(value) == 16:
            x0, y0, x1, y1 = struct.unpack("<iiii", value)
            width, height = x1 - x0 + 1, y1 - y0 + 1
            problem = pixels_problem(width, height, MAX_ENVIRONMENT_PIXELS, MAX_ENVIRONMENT_SIDE)
            if problem:
                raise HeaderError(problem)
            return width, height
        if n < 0:
            break
        pos = type_end + 5 + n
    raise HeaderError("its header is damaged (no dataWindow)")


def environment_file_problem(path: str | os.PathLike) -> str | None:
    """Why an environment map file is refused before its reader sees it, or None.

    Parameters
    ----------
    path : path
        A ``.hdr``/``.pic`` (Radiance) or ``.exr`` (OpenEXR) file; other suffixes are left
        to the reader.

    Returns
    -------
    str or None
        Not a regular file, a damaged header, a zero, negative or too large size, or
        (Radiance) fewer bytes than the header's size needs.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".hdr", ".pic", ".exr"):
        return None
    try:
        if not p.is_file():
            return "not a regular file"
        (exr_size if suffix == ".exr" else radiance_size)(p)
    except HeaderError as exc:
        return str(exc)
    except OSError as exc:
        return f"cannot read it: {exc.strerror or exc}"
    return None


def fit_environment_width(image: np.ndarray, label: str) -> np.ndarray:
    """``image`` (``H x W x C``) box-filtered by a power of two until it is at most
    :data:`MAX_ENVIRONMENT_WIDTH` wide, with a warning; unchanged when it fits.

    The mean radiance is kept (each output pixel the mean of its block; the last block of a
    side may be smaller). The warning goes to the ``vislight`` logger.

    Parameters
    ----------
    image : ndarray
        The map, row 0 at the top.
    label : str
        The map's name, for the warning.

    Returns
    -------
    ndarray
        ``image`` or its downsampled copy (float32).

    Examples
    --------
    >>> import numpy as np
    >>> fit_environment_width(np.ones((2, 4, 3), np.float32), "tiny").shape
    (2, 4, 3)
    """
    h, w = image.shape[:2]
    factor = 1
    while w > factor * MAX_ENVIRONMENT_WIDTH:
        factor *= 2
    if factor == 1:
        return image
    out = np.asarray(image, dtype=np.float64)
    for axis, n in ((0, h), (1, w)):
        starts = np.arange(0, n, factor)
        counts = np.diff(np.append(starts, n)).reshape((-1, 1, 1) if axis == 0 else (1, -1, 1))
        out = np.add.reduceat(out, starts, axis=axis) / counts
    out = out.astype(np.float32)
    _log.warning(
        "vislight: warning: environment %s: %d x %d pixels downsampled to %d x %d (the GPU's "
        "textures hold at most %d)",
        label, w, h, out.shape[1], out.shape[0], MAX_ENVIRONMENT_WIDTH,
    )  # fmt: skip
    return out


# ----------------------------------------------------------------------
# Meshes
def _ply_counts(head: bytes) -> dict[str, int]:
    end = head.find(b"end_header")
    counts = {}
    for line in head[: end if end >= 0 else len(head)].splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] == b"element" and parts[2].lstrip(b"-").isdigit():
            counts[parts[1].decode("latin-1")] = int(parts[2])
    return counts


def _off_counts(head: bytes) -> dict[str, int]:
    lines = [ln.split(b"#")[0].split() for ln in head.splitlines()]
    lines = [ln for ln in lines if ln]
    if not lines or not lines[0][0].endswith(b"OFF"):
        return {}
    nums = lines[0][1:] if len(lines[0]) > 1 else (lines[1] if len(lines) > 1 else [])
    if len(nums) < 2 or not all(x.lstrip(b"-").isdigit() for x in nums[:2]):
        return {}
    return {"vertex": int(nums[0]), "face": int(nums[1])}


def mesh_file_problem(path: str | os.PathLike) -> str | None:
    """Why a mesh file is refused before it is read, or None.

    The file's size against :data:`MAX_MESH_BYTES`; the vertex and face counts a PLY or OFF
    header declares, or a binary STL's triangle count, against :data:`MAX_MESH_VERTICES` and
    :data:`MAX_MESH_FACES` (a binary STL's count also against its file size).

    Parameters
    ----------
    path : path
        The mesh file (other problems are the mesh reader's).

    Returns
    -------
    str or None
        One line, or None.
    """
    p = Path(path)
    try:
        if not p.is_file():
            return None  # the reader's "no such file"
        size = p.stat().st_size
        if size > MAX_MESH_BYTES:
            return f"{size} bytes; vislight reads mesh files of at most {MAX_MESH_BYTES} bytes"
        with p.open("rb") as f:
            head = f.read(_HEADER_BYTES)
    except OSError as exc:
        return f"cannot read it: {exc.strerror or exc}"
    suffix = p.suffix.lower()
    counts: dict[str, int] = {}
    if suffix == ".ply" and head.startswith(b"ply"):
        counts = _ply_counts(head)
    elif suffix == ".off":
        counts = _off_counts(head)
    elif suffix == ".stl" and len(head) >= 84 and not head.lstrip().startswith(b"solid"):
        (n,) = struct.unpack("<I", head[80:84])
        if 84 + 50 * n > size:
            return f"truncated: {size} bytes, its header's {n} triangles need {84 + 50 * n}"
        counts = {"vertex": 3 * n, "face": n}
    for key, limit, what in (
        ("vertex", MAX_MESH_VERTICES, "vertices"),
        ("face", MAX_MESH_FACES, "faces"),
    ):
        n = counts.get(key, 0)
        if n < 0:
            return f"its header declares {n} {what}"
        if n > limit:
            return f"its header declares {n} {what}; vislight reads at most {limit}"
    return None
