"""vislight.scene.transform: scale, then rotate about x, y, z, then translate."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.scene.transform import IDENTITY, check_transform, rotation, transform_matrix


def test_check_transform_normalises_and_refuses():
    assert check_transform(IDENTITY) == IDENTITY
    assert check_transform(([1, 2, 3], (0, 90, 0), 2)) == (
        (1.0, 2.0, 3.0),
        (0.0, 90.0, 0.0),
        (2.0,) * 3,
    )
    for bad, words in (
        (((0, 0), (0, 0, 0), 1), "3 finite numbers"),
        (((0, 0, 0), (0, float("nan"), 0), 1), "3 finite numbers"),
        ("abc", "3 finite numbers"),
        (((0, 0, 0), (0, 0, 0), (1, 0, 1)), "scale must be positive"),
    ):
        with pytest.raises(ValueError, match=words):
            check_transform(bad)


def test_rotations_are_right_handed():
    np.testing.assert_allclose(rotation(2, 90) @ [1, 0, 0], [0, 1, 0], atol=1e-15)  # x -> y
    np.testing.assert_allclose(rotation(0, 90) @ [0, 1, 0], [0, 0, 1], atol=1e-15)  # y -> z
    np.testing.assert_allclose(rotation(1, 90) @ [0, 0, 1], [1, 0, 0], atol=1e-15)  # z -> x
    for axis in range(3):
        r = rotation(axis, 37.0)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)


def test_transform_matrix_scales_then_rotates_then_translates():
    m = transform_matrix((1.0, 2.0, 3.0), (0.0, 0.0, 90.0), (2.0, 1.0, 1.0))
    # the point (1, 0, 0): scaled to (2, 0, 0), rotated about z to (0, 2, 0), moved
    np.testing.assert_allclose(m @ [1, 0, 0, 1], [1, 4, 3, 1], atol=1e-12)
    np.testing.assert_allclose(transform_matrix(), np.eye(4))
    # x first, then y: about x takes y to z, about y then takes z to x
    np.testing.assert_allclose(
        transform_matrix(rotate=(90, 90, 0)) @ [0, 1, 0, 0], [1, 0, 0, 0], atol=1e-12
    )
