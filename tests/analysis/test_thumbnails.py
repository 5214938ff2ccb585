"""vislight.analysis.thumbnails: lit-sphere pictures of a model, NumPy only."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.analysis.thumbnails import LIGHTS, lit_sphere, srgb8
from vislight.models import default_registry
from vislight.models.lambert import Lambert


def test_srgb8_encodes_clips_and_zeroes_nan():
    got = srgb8(np.array([0.0, 0.0031308, 0.5, 1.0, 2.0, -1.0, np.nan]))
    assert got.dtype == np.uint8
    assert got.tolist() == [0, 10, 188, 255, 255, 0, 0]  # 12.92 x 0.0031308 = 0.0404


def test_lit_sphere_is_the_model_on_a_sphere():
    img = lit_sphere(Lambert, size=32, background=(10, 20, 30))
    assert img.shape == (32, 32, 4) and img.dtype == np.uint8
    assert img[0, 0].tolist() == [10, 20, 30, 0]  # outside the sphere
    assert img[16, 16, 3] == 255
    # the key light comes from the upper left: that quarter is brighter than the lower right
    assert img[8, 8, 0] > img[24, 24, 0]
    phong = default_registry().get("phong")
    shiny = lit_sphere(phong, {"shininess": 200.0}, size=32, background=(10, 20, 30))
    # Phong is Lambert's picture plus a highlight (ks = 0.5): nowhere darker, somewhere brighter
    assert (shiny[..., :3] >= img[..., :3]).all() and (shiny != img).any()
    assert len(LIGHTS) == 2
    with pytest.raises(ValueError, match="at least 2 pixels"):
        lit_sphere(Lambert, size=1)
