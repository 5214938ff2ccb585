"""Small lit-sphere pictures of a model (the app's material browser), NumPy only.

A unit sphere seen from +z (orthographic), lit by a key light from the upper left and
a weak fill from the right, shaded by the model's NumPy twin
(:func:`vislight.shaders.equation.shade`, tested equal to its GLSL) and shown through the
sRGB display transform: what a view shows of :func:`thumbnail_scene` (the same sphere,
lights, camera and material) at thumbnail size, pixel for pixel within the display's rounding.
A measured material is the same whatever an object's ``kd``, ``ks``, ambient light and
textures (:attr:`~vislight.models.base.LightingModel.uses_material`): its thumbnail is what
the view shows of it on any object, under these lights.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vislight.models.base import LightingModel
from vislight.scene.document import Scene
from vislight.scene.lights import Light
from vislight.shaders.display import display_encode
from vislight.shaders.equation import shade

__all__ = ["LIGHTS", "MATERIAL", "CAMERA", "lit_sphere", "srgb8", "thumbnail_scene"]

#: The thumbnails' lights: a key light from the upper left-front and a fill from the right.
LIGHTS = (
    Light("directional", direction=(-0.45, 0.55, 0.70), color=(1.0, 1.0, 1.0), intensity=1.0),
    Light("directional", direction=(0.8, -0.1, 0.6), color=(1.0, 1.0, 1.0), intensity=0.25),
)
#: The thumbnails' material (no ambient light): a measured material uses none of it.
MATERIAL = {"ka": 0.0, "kd": 1.0, "ks": 0.5}
#: The thumbnails' camera: orthographic from +z, the unit sphere filling the picture.
CAMERA = {
    "position": (0.0, 0.0, 5.0),
    "focal_point": (0.0, 0.0, 0.0),
    "view_up": (0.0, 1.0, 0.0),
    "parallel": True,
    "parallel_scale": 1.0,
}


def srgb8(linear: np.ndarray) -> np.ndarray:
    """Linear RGB in [0, 1] (clipped; NaN as 0) as 8-bit sRGB."""
    c = np.clip(np.nan_to_num(np.asarray(linear, dtype=np.float64), nan=0.0), 0.0, 1.0)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)


def lit_sphere(
    model: type[LightingModel],
    params: Mapping[str, Any] | None = None,
    material: Mapping[str, Any] | None = None,
    size: int = 48,
    background: tuple[int, int, int] = (0, 0, 0),
    display: str = "srgb",
) -> np.ndarray:
    """A ``size`` x ``size`` RGBA picture (uint8, row 0 at the top) of ``model`` on a sphere.

    ``material`` defaults to :data:`MATERIAL` (``ka = 0``, ``kd = 1``, ``ks = 0.5``), the
    ambient light is 0; pixels outside the sphere are ``background`` with alpha 0. The
    picture is what a view shows of :func:`thumbnail_scene` at ``size`` x ``size`` pixels,
    through the display transform ``display`` (:func:`vislight.shaders.display.display_encode`;
    sRGB by default, as the views).
    """
    size = int(size)
    if size < 2:
        raise ValueError(f"thumbnail size must be at least 2 pixels, got {size}")
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, -c)  # row 0 at the top: +y up
    r2 = x * x + y * y
    inside = r2 < 1.0
    n = np.stack([x[inside], y[inside], np.sqrt(1.0 - r2[inside])], axis=-1)
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    mat = {**MATERIAL, **(material or {})}
    rgb = shade(model, n, n, v, list(LIGHTS), params, mat, ambient=0.0)
    out = np.zeros((size, size, 4), dtype=np.uint8)
    out[..., :3] = background
    out[inside, :3] = np.round(display_encode(np.nan_to_num(rgb, nan=0.0), display) * 255.0)
    out[inside, 3] = 255
    return out


def thumbnail_scene(
    model: str, params: Mapping[str, Any] | None = None, material: Mapping[str, Any] | None = None
) -> Scene:
    """The scene a thumbnail pictures: the unit sphere, :data:`LIGHTS`, no ambient light,
    :data:`MATERIAL` (or ``material``) and :data:`CAMERA`, a square view of it.

    Parameters
    ----------
    model : str
        The model's registered name.
    params : mapping, optional
        Its parameter values.
    material : mapping, optional
        The object's material (default :data:`MATERIAL`).

    Returns
    -------
    Scene
        Rendered at ``size`` x ``size`` and shown through the sRGB transform, it is
        :func:`lit_sphere` of the same model and values within the display's rounding.
    """
    scene = Scene.single(
        mesh="sphere",
        model=model,
        params=dict(params or {}),
        material={**MATERIAL, **(material or {})},
        lights=list(LIGHTS),
        ambient=0.0,
        diffuse_texture=None,
        specular_texture=None,
        projection="ortho",
    )
    scene.camera = dict(CAMERA)
    scene.background = (0.0, 0.0, 0.0)
    return scene
