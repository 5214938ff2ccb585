"""Minimal PNG writing (no imaging library needed) and float image helpers.

A linear float image becomes 8 bits through a display transform (:func:`to_uint8`; the NumPy
twin of the views' display stage, :mod:`vislight.shaders.display`): sRGB unless told
otherwise, as a PNG file is viewed."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from vislight.files import atomic_write
from vislight.shaders.display import DEFAULT_DISPLAY, display_encode

__all__ = ["write_png", "png_bytes", "write_npy", "to_uint8"]


def to_uint8(linear: np.ndarray, display: str = DEFAULT_DISPLAY) -> np.ndarray:
    """Linear values through the display transform ``display`` (``srgb``: the sRGB curve,
    the default; ``linear``: clamped to [0, 1] only, as the thesis; ``filmic``: ACES, then
    sRGB; :func:`vislight.shaders.display.display_encode`), quantised to 8 bits. NaN reads
    0 and +infinity 1."""
    return np.round(display_encode(linear, display) * 255.0).astype(np.uint8)


def write_png(path: str | Path, image: np.ndarray) -> Path:
    """Write an ``H x W x 3`` (or ``x 4``, or ``H x W``) uint8 array, row 0 at the top, as a
    PNG file, atomically (:func:`vislight.files.atomic_write`)."""
    return atomic_write(path, png_bytes(image))


def png_bytes(image: np.ndarray) -> bytes:
    """The PNG file of an ``H x W x 3`` (or ``x 4``, or ``H x W``) uint8 array."""
    img = np.asarray(image)
    if img.dtype != np.uint8:
        raise TypeError("write_png expects uint8 data; use to_uint8() for floats")
    if img.ndim == 2:
        img = img[..., None]
    h, w, c = img.shape
    color_type = {1: 0, 3: 2, 4: 6}[c]
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data))
            + tag
            + data
            + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
        )

    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw, 9))
        + chunk(b"IEND", b"")
    )


def write_npy(path: str | Path, array: np.ndarray) -> Path:
    """Write a NumPy ``.npy`` file atomically (a kill mid-write leaves the old file whole),
    streamed into the file (no second copy of the array in memory)."""
    array = np.asarray(array)
    return atomic_write(path, lambda f: np.save(f, array))
