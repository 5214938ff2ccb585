"""Phong (vislight.models.phong) through check_model, and S = max(v.r, 0)^shininess at known
angles (r the mirror direction of l), Lambert's D beside it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.phong import Phong
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_phong():
    assert default_registry().get(Phong.name) is Phong


def test_phong_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(Phong)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(Phong.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(Phong)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


@pytest.mark.parametrize(
    "shininess, v_theta, v_phi, want",
    [
        (2.0, 0.0, 0.0, 0.25),  # l at 60 degrees, v = n: v.r = cos(60)
        (1000.0, 60.0, 180.0, 1.0),  # v = r: the peak, whatever the shininess
        (10.0, 30.0, 180.0, math.cos(math.radians(30.0)) ** 10),  # 30 degrees off r
        (32.0, 60.0, 0.0, 0.0),  # v = l: v.r = cos(120) < 0
    ],
)
def test_known_values(vislight_gpu, shininess, v_theta, v_phi, want):
    l, v = at(60.0), at(v_theta, v_phi)
    values = {"shininess": shininess}
    d, s = Phong.evaluate(N, l, v, values)
    assert float(s) == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert float(d) == pytest.approx(0.5)  # Lambert's n.l
    _, gs = vislight_gpu.evaluate(Phong, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3, abs=1e-6)


def test_no_highlight_from_a_light_below_the_horizon():
    """A light 5 degrees below the horizon, the viewer near its mirror direction (v.r > 0.98):
    the thesis's formula has a highlight there, vislight's (cut off at n.l <= 0) none."""
    l, v = at(95.0), at(85.0, 180.0)
    r = -l + 2.0 * np.dot(N, l) * N
    assert np.dot(v, r) > 0.98
    assert float(Phong.evaluate(N, l, v)[1]) == 0.0
