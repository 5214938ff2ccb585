"""The display transform's NumPy twin: the sRGB curve, linear, the ACES filmic fit."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.shaders.compose import DISPLAY_STAGE, DISPLAY_UNIFORMS
from vislight.shaders.display import (
    DISPLAY_TRANSFORMS,
    aces_narkowicz,
    display_code,
    display_encode,
    srgb_encode,
)


def test_srgb_is_the_iec_piecewise_curve_not_a_gamma():
    x = np.array([0.0, 0.001, 0.0031308, 0.18, 0.5, 1.0, 2.0], np.float32)
    y = srgb_encode(x)
    assert y[1] == pytest.approx(12.92 * 0.001, rel=1e-6)  # the linear toe
    assert y[3] == pytest.approx(1.055 * 0.18 ** (1 / 2.4) - 0.055, rel=1e-6)
    assert round(float(y[3]) * 255) == 118  # mid-grey; a 2.2 gamma gives 117
    assert round(0.18 ** (1 / 2.2) * 255) != round(float(y[4]) * 255)
    assert y[0] == 0.0 and y[5] == pytest.approx(1.0) and y[6] == pytest.approx(1.0)
    # continuous at the joint (the two pieces agree within float32)
    below, above = srgb_encode(np.float32([0.0031307, 0.0031309]))
    assert abs(above - below) < 1e-5


def test_linear_clamps_only_and_exposure_applies_first():
    x = np.array([-1.0, 0.18, 0.5, 3.0], np.float32)
    assert display_encode(x, "linear").tolist() == pytest.approx([0.0, 0.18, 0.5, 1.0])
    assert display_encode(x, "linear", exposure=2.0)[2] == 1.0
    assert display_encode(np.float32(0.09), "srgb", exposure=2.0) == srgb_encode(np.float32(0.18))


def test_filmic_is_monotonic_maps_zero_to_zero_and_rolls_highlights_off():
    x = np.concatenate([np.linspace(0, 1, 1001), np.geomspace(1, 1e4, 1001)]).astype(np.float32)
    y = display_encode(x, "filmic")
    assert y[0] == 0.0
    assert np.all(np.diff(y) >= 0)
    assert aces_narkowicz(np.float32(1.0)) == pytest.approx(0.8, abs=0.01)  # "pre-exposed"
    assert display_encode(np.float32(2.0), "filmic") < 1.0  # not clipped at 1, as srgb is
    assert display_encode(np.float32(8.0), "filmic") == 1.0


def test_nan_and_infinity_read_as_a_png_has_them():
    y = display_encode(np.array([np.nan, np.inf, -np.inf], np.float32), "srgb")
    assert y.tolist() == [0.0, 1.0, 0.0]


def test_the_names_and_the_stage():
    assert [display_code(n) for n in DISPLAY_TRANSFORMS] == [0, 1, 2]
    with pytest.raises(ValueError, match="srgb, linear, filmic"):
        display_code("gamma")
    assert ("vl_display_transform", "int") in DISPLAY_UNIFORMS
    assert "vl_display_transform" in DISPLAY_STAGE and "2.51" in DISPLAY_STAGE
    # clipped is decided before the transform (over 1 after exposure)
    assert DISPLAY_STAGE.index("vl_clipped =") < DISPLAY_STAGE.index("vl_display_transform")
