"""Object transforms: scale, then rotate about x, y and z (degrees), then translate."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["IDENTITY", "Transform", "check_transform", "rotation", "transform_matrix"]

#: (translate, rotate in degrees, scale) of an untransformed object.
IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
#: ``(translate, rotate, scale)``, three float triples (the type of :data:`IDENTITY`).
Transform = tuple


def check_transform(t: Any) -> Transform:
    """``(translate, rotate, scale)`` as float triples (a scalar scale is uniform).

    Parameters
    ----------
    t : Any
        ``(translate, rotate, scale)``, each three numbers (``scale`` may be one).

    Returns
    -------
    Transform

    Raises
    ------
    ValueError
        Naming the problem: not three finite numbers each, or a scale that is not positive.

    Examples
    --------
    >>> check_transform(([0, 0, 1], [0, 45, 0], 2))
    ((0.0, 0.0, 1.0), (0.0, 45.0, 0.0), (2.0, 2.0, 2.0))
    """
    try:
        translate, rotate, scale = t
        if isinstance(scale, (int, float)):
            scale = (scale,) * 3
        out = tuple(tuple(float(c) for c in v) for v in (translate, rotate, scale))
    except (TypeError, ValueError):
        out = ()
    if (
        len(out) != 3
        or any(len(v) != 3 for v in out)
        or not all(math.isfinite(c) for v in out for c in v)
    ):
        raise ValueError(
            f"a transform needs 3 finite numbers each for translate, rotate and scale, got {t!r}"
        )
    if min(out[2]) <= 0:
        raise ValueError(f"scale must be positive, got {list(out[2])}")
    return out  # type: ignore[return-value]


def rotation(axis: int, degrees: float) -> np.ndarray:
    """The 3x3 rotation of ``degrees`` about one axis, right-handed.

    Parameters
    ----------
    axis : int
        0, 1, 2: x, y, z.
    degrees : float
        The angle.

    Returns
    -------
    ndarray (3, 3)
        About y, ``[[c, 0, s], [0, 1, 0], [-s, 0, c]]`` (Mitsuba's ``rotate([0, 1, 0],
        degrees)``).

    Examples
    --------
    >>> (rotation(2, 90) @ [1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0.])
    """
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m = np.eye(3)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def transform_matrix(
    translate: Sequence[float] = (0.0, 0.0, 0.0),
    rotate: Sequence[float] = (0.0, 0.0, 0.0),
    scale: Any = 1.0,
) -> np.ndarray:
    """The 4x4 object-to-world matrix: scale, rotate about x, y, z (degrees, in that order),
    translate.

    Parameters
    ----------
    translate, rotate : (x, y, z)
        The translation, and the rotations about x, y and z in degrees.
    scale : float or (x, y, z)
        The scale (one number: uniform).

    Returns
    -------
    ndarray (4, 4)

    Examples
    --------
    >>> transform_matrix((1, 2, 3), scale=2.0)[:3].tolist()
    [[2.0, 0.0, 0.0, 1.0], [0.0, 2.0, 0.0, 2.0], [0.0, 0.0, 2.0, 3.0]]
    """
    if isinstance(scale, (int, float)):
        scale = (scale,) * 3
    rx, ry, rz = rotate
    m = np.eye(4)
    m[:3, :3] = rotation(2, rz) @ rotation(1, ry) @ rotation(0, rx) @ np.diag(scale)
    m[:3, 3] = translate
    return m
