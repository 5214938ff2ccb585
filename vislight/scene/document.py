"""What is rendered: one mesh, one model with its values, material, lights, camera view."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vislight.scene.lights import Light

__all__ = ["VIEWS", "PROJECTIONS", "Scene"]

VIEWS = ("front", "side", "top", "iso")
PROJECTIONS = ("perspective", "ortho")


def _default_lights() -> list[Light]:
    return [Light(kind="point")]


@dataclass
class Scene:
    """A scene for the off-screen renderer (and the app).

    Parameters
    ----------
    mesh : str or MeshData
        A built-in name (``sphere``, ``planet``, ``cube``, ``rock``, ``torus``,
        ``plane``), a mesh file path, or a mesh built in code
        (:class:`vislight.meshes.MeshData`).
    model : str
        A registered model name.
    params : dict
        Model parameter values (defaults fill the rest).
    material : dict
        ``ka``, ``kd``, ``ks`` colours (defaults fill the rest).
    lights : list of Light
        Light sources; positions of ``None`` are placed automatically.
    ambient : float or (r, g, b)
        Ambient light ``Ia``.
    diffuse_texture, specular_texture : str, ``"auto"`` or None
        Image files; ``"auto"`` uses the mesh's own (the planet's), None none.
    normal_texture : str or None
        A tangent-space normal map (the mesh gets point tangents for it).
    light_markers : bool
        Draw a small sphere in the light's colour at each point or spot light.
    view, projection : str
        Camera preset (``front``: on +z looking at the mesh centre, up +y;
        ``side``: on +x; ``top``: on +y, up -z; ``iso``: on (1, 1, 1)) and
        projection.
    """

    mesh: str = "torus"
    model: str = "lambert"
    params: dict[str, Any] = field(default_factory=dict)
    material: dict[str, Any] = field(default_factory=dict)
    lights: list[Light] = field(default_factory=_default_lights)
    ambient: Any = 0.1
    diffuse_texture: str | Path | None = "auto"
    specular_texture: str | Path | None = "auto"
    normal_texture: str | Path | None = None
    light_markers: bool = True
    view: str = "front"
    projection: str = "perspective"

    def __post_init__(self) -> None:
        if self.view not in VIEWS:
            raise ValueError(f"unknown view {self.view!r} (expected {', '.join(VIEWS)})")
        if self.projection not in PROJECTIONS:
            raise ValueError(
                f"unknown projection {self.projection!r} (expected {', '.join(PROJECTIONS)})"
            )
