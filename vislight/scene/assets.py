"""Names of the built-in objects and the files that come with them (no VTK)."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["BUILTIN_MESHES", "MESH_SUFFIXES", "BUILTIN_TEXTURES", "assets_dir"]

#: The built-in objects, in the order the app lists them.
BUILTIN_MESHES = ("sphere", "planet", "cube", "rock", "torus", "plane")
#: Mesh files read through trimesh.
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")
#: Texture roles and files of the built-in objects that have their own ("auto").
BUILTIN_TEXTURES = {"planet": {"diffuse": "planet.png", "specular": "planet_specular.png"}}


def assets_dir() -> Path:
    """The folder of built-in asset files.

    Returns
    -------
    Path
        ``$VISLIGHT_ASSETS`` if set, else the repository's ``assets/``.
    """
    env = os.environ.get("VISLIGHT_ASSETS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "assets"
