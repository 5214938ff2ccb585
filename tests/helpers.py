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


# ----------------------------------------------------------------------
# MERL tables written by the tests (vislight.models.merl_table)
#: The analytic model the tests' MERL table holds: a Lambert term (per channel) plus a
#: normalised Blinn-Phong lobe in theta_h, times a Schlick factor in theta_d and a
#: reciprocal (pi-periodic) ripple in phi_d, so that every axis of the table is checked.
MERL_KD = np.array([0.55, 0.35, 0.12])
MERL_KS, MERL_EXPONENT = 0.25, 30.0


def merl_analytic(theta_h, theta_d, phi_d):
    """The tests' analytic BRDF (1/sr, RGB) of the Rusinkiewicz angles (broadcast)."""
    th, td, pd = np.broadcast_arrays(
        *(np.asarray(a, dtype=np.float64) for a in (theta_h, theta_d, phi_d))
    )
    lobe = MERL_KS * (MERL_EXPONENT + 2.0) / (2.0 * np.pi) * np.cos(th) ** MERL_EXPONENT
    fresnel = 0.2 + 0.8 * (1.0 - np.cos(td)) ** 5
    ripple = 1.0 + 0.3 * np.cos(2.0 * pd)
    return MERL_KD / np.pi + (lobe * fresnel * ripple)[..., None] * np.array([1.0, 0.9, 0.8])


def write_merl_analytic(path):
    """Write :func:`merl_analytic` as a full-size MERL table (35 MB) at ``path``; returns it."""
    from vislight.models import merl_table

    return merl_table.write_table(path, merl_table.table_from_function(merl_analytic))
