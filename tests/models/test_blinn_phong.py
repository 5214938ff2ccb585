"""Blinn-Phong (vislight.models.blinn_phong) through check_model, and S = max(n.h, 0)^shininess
at known angles (h the half vector of l and v)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.blinn_phong import BlinnPhong
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_blinn_phong():
    assert default_registry().get(BlinnPhong.name) is BlinnPhong


def test_blinn_phong_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(BlinnPhong)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(BlinnPhong.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(BlinnPhong)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


@pytest.mark.parametrize(
    "shininess, l_theta, v_theta, v_phi, want",
    [
        (500.0, 40.0, 40.0, 180.0, 1.0),  # mirror configuration: h = n
        (4.0, 60.0, 0.0, 0.0, math.cos(math.radians(30.0)) ** 4),  # h at 30 degrees: 0.5625
        (1.0, 60.0, 60.0, 0.0, 0.5),  # l = v: h = l
    ],
)
def test_known_values(vislight_gpu, shininess, l_theta, v_theta, v_phi, want):
    l, v = at(l_theta), at(v_theta, v_phi)
    values = {"shininess": shininess}
    _, s = BlinnPhong.evaluate(N, l, v, values)
    assert float(s) == pytest.approx(want, rel=1e-9)
    _, gs = vislight_gpu.evaluate(BlinnPhong, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3)


def test_light_opposite_the_viewer_is_the_limit_zero():
    """l = -v has no half vector; S is 0 there, its limit (one of n.l, n.v is <= 0)."""
    l = at(30.0)
    assert float(BlinnPhong.evaluate(N, l, -l)[1]) == 0.0
