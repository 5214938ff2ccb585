"""Names of the built-in objects and the files that come with them (no VTK)."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = [
    "BUILTIN_MESHES",
    "MESH_SUFFIXES",
    "IMAGE_SUFFIXES",
    "BUILTIN_TEXTURES",
    "assets_dir",
    "image_problem",
]

#: The built-in objects, in the order the app lists them.
BUILTIN_MESHES = ("sphere", "planet", "cube", "rock", "torus", "plane")
#: Mesh files read through trimesh.
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")
#: Texture images VTK reads (by suffix), and how each kind of file begins.
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pnm", ".ppm", ".pgm")
_IMAGE_MAGIC = {
    ".png": (b"\x89PNG\r\n\x1a\n",),
    ".jpg": (b"\xff\xd8\xff",),
    ".jpeg": (b"\xff\xd8\xff",),
    ".bmp": (b"BM",),
    ".tif": (b"II*\x00", b"MM\x00*"),
    ".tiff": (b"II*\x00", b"MM\x00*"),
    ".pnm": tuple(f"P{k}".encode() for k in range(1, 7)),
    ".ppm": (b"P3", b"P6"),
    ".pgm": (b"P2", b"P5"),
}
#: Texture roles and files of the built-in objects that have their own ("auto").
BUILTIN_TEXTURES = {"planet": {"diffuse": "planet.png", "specular": "planet_specular.png"}}


def assets_dir() -> Path:
    """The folder of built-in asset files (``$VISLIGHT_ASSETS`` overrides)."""
    env = os.environ.get("VISLIGHT_ASSETS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "assets"


def image_problem(path: str | os.PathLike) -> str | None:
    """Why ``path`` cannot be a texture image (missing, not an image, an image of another
    kind than its suffix says), or None. Reads the first bytes only."""
    p = Path(path)
    kinds = "PNG, JPEG, BMP, TIFF and PNM"
    if not p.is_file():
        return "no such file"
    suffix = p.suffix.lower()
    if suffix not in IMAGE_SUFFIXES:
        return f"not an image (vislight reads {kinds} files: {', '.join(IMAGE_SUFFIXES)})"
    try:
        with open(p, "rb") as f:
            head = f.read(8)
    except OSError as exc:
        return f"cannot read it: {exc.strerror or exc}"
    if not head.startswith(_IMAGE_MAGIC[suffix]):
        return f"not a {suffix.lstrip('.').upper()} image (its content is not one)"
    return None
