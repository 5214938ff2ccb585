"""Helpers shared by the tests (importable as ``helpers``: tests/ is on the path)."""

from __future__ import annotations

import numpy as np


def sphere_pixels(size: int, scale: float, inner: float = 0.97):
    """Pixel centres of an orthographic front view of the unit sphere.

    Returns the (row, col) index arrays and the analytic normals of the
    pixels whose centre lies within ``inner`` of the silhouette radius.
    ``scale`` is the camera's parallel scale (half the view height).
    """
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x = c[None, :] * scale
    y = -c[:, None] * scale  # row 0 is the top
    xx, yy = np.broadcast_arrays(x, y)
    r2 = xx**2 + yy**2
    inside = r2 < inner**2
    rows, cols = np.nonzero(inside)
    n = np.stack([xx[inside], yy[inside], np.sqrt(1.0 - r2[inside])], axis=-1)
    return rows, cols, n


def rendered_sphere(renderer, scene, inner: float = 0.97):
    """Load ``scene`` (the unit sphere, front, orthographic) and render it: ``(image, rows,
    cols, normals)`` with :func:`sphere_pixels` of the renderer's own camera."""
    renderer.load(scene)
    img = renderer.render().linear
    scale = renderer.renderer.GetActiveCamera().GetParallelScale()
    return (img, *sphere_pixels(img.shape[0], scale, inner))


def sphere_uv_tangent(n, rotation=None):
    """dP/du of the built-in sphere (u along the azimuth about its y axis, render.meshes.uv_sphere)
    at the world normals ``n`` of the sphere turned by the 3 x 3 ``rotation`` (default none)."""
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=np.float64)
    no = n @ rot  # R^T n: the normal in the object's frame
    to = np.stack([no[:, 2], np.zeros(len(no)), -no[:, 0]], axis=1)
    return (to / np.linalg.norm(to, axis=1, keepdims=True)) @ rot.T
