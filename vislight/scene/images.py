"""Texture image files: which ones vislight reads, and whether a file is one (no VTK).

VTK's image readers trust their input: a truncated PNG crashes the process
inside libpng (a segmentation fault, no Python exception), so a PNG is walked
chunk by chunk (checksums, the end chunk, the compressed data complete) before
VTK sees it. Other kinds are checked by their first bytes; VTK's own errors
while reading them are caught by :func:`vislight.render.shading.load_texture`.
"""

from __future__ import annotations

import math
import os
import struct
import zlib
from pathlib import Path

from vislight.scene.headers import MAX_TEXTURE_PIXELS, texture_size_problem

__all__ = ["IMAGE_SUFFIXES", "MAX_IMAGE_BYTES", "MAX_TEXTURE_PIXELS", "image_problem"]

#: Texture images VTK reads (by suffix).
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pnm", ".ppm", ".pgm")
#: Size of a texture image file.
MAX_IMAGE_BYTES = 256 * 1024 * 1024

_KINDS = {
    ".png": ("PNG", (b"\x89PNG\r\n\x1a\n",)),
    ".jpg": ("JPEG", (b"\xff\xd8\xff",)),
    ".jpeg": ("JPEG", (b"\xff\xd8\xff",)),
    ".bmp": ("BMP", (b"BM",)),
    ".tif": ("TIFF", (b"II*\x00", b"MM\x00*")),
    ".tiff": ("TIFF", (b"II*\x00", b"MM\x00*")),
    ".pnm": ("PNM", tuple(f"P{k}".encode() for k in range(1, 7))),
    ".ppm": ("PPM", (b"P3", b"P6")),
    ".pgm": ("PGM", (b"P2", b"P5")),
}
_PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


def _png_problem(data: bytes) -> str | None:
    """Why a PNG file's content is damaged or truncated, or None."""
    pos, header, compressed = 8, None, []
    while True:
        if pos + 12 > len(data):
            return "the PNG file is truncated"
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        end = pos + 12 + n
        if end > len(data):
            return "the PNG file is truncated"
        body = data[pos + 8 : pos + 8 + n]
        if zlib.crc32(kind + body) != struct.unpack(">I", data[end - 4 : end])[0]:
            return f"the PNG file is damaged (checksum of its {kind.decode('latin-1')!r} chunk)"
        if kind == b"IHDR":
            header = body
        elif kind == b"IDAT":
            compressed.append(body)
        elif kind == b"IEND":
            break
        pos = end
    if header is None or len(header) != 13 or not compressed:
        return "the PNG file is damaged (no header or no image data)"
    w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", header)
    if colour not in _PNG_CHANNELS or w == 0 or h == 0:
        return "the PNG file is damaged (its header)"
    z = zlib.decompressobj()
    try:
        raw_len = len(z.decompress(b"".join(compressed)))
    except zlib.error:
        return "the PNG file is damaged (its image data)"
    row = math.ceil(w * _PNG_CHANNELS[colour] * depth / 8)
    if not z.eof or (interlace == 0 and raw_len < h * (1 + row)):
        return "the PNG file is truncated (its image data)"
    return None


def image_problem(path: str | os.PathLike) -> str | None:
    """Why ``path`` cannot be a texture image, or None.

    Parameters
    ----------
    path : path
        The file.

    Returns
    -------
    str or None
        One line: missing, too large (the file, or the pixels its header claims:
        :func:`vislight.scene.headers.texture_size_problem`), unreadable, not an image, an
        image of another kind than its suffix says, a damaged PNG; None for a readable image.

    Examples
    --------
    >>> image_problem("no-such-file.png")
    'no such file'
    """
    p = Path(path)
    if not p.is_file():
        return "no such file"
    suffix = p.suffix.lower()
    if suffix not in _KINDS:
        return f"not an image (vislight reads {', '.join(IMAGE_SUFFIXES)} files)"
    kind, magic = _KINDS[suffix]
    try:
        size = p.stat().st_size
        if size > MAX_IMAGE_BYTES:
            return f"{size} bytes; vislight reads images of at most {MAX_IMAGE_BYTES} bytes"
        with p.open("rb") as f:
            data = f.read() if suffix == ".png" else f.read(8)
    except OSError as exc:
        return f"cannot read it: {exc.strerror or exc}"
    if not data.startswith(magic):
        return f"not a {kind} image (its content is not one)"
    try:
        problem = texture_size_problem(p, kind)  # before anything is decompressed
    except OSError as exc:
        return f"cannot read it: {exc.strerror or exc}"
    if problem:
        return problem
    return _png_problem(data) if suffix == ".png" else None
