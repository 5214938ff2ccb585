"""Lambert (vislight.models.lambert) as a plugin author tests a model: check_model, and
the published formula D = max(n.l, 0) at known angles, in NumPy and on the GPU."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.lambert import Lambert
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_lambert():
    assert default_registry().get(Lambert.name) is Lambert


def test_lambert_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(Lambert)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(Lambert.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(Lambert)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


@pytest.mark.parametrize("theta, want", [(0.0, 1.0), (60.0, 0.5), (90.0, 0.0), (120.0, 0.0)])
def test_known_values(vislight_gpu, theta, want):
    """D = cos(theta_l) above the horizon, 0 below; S = 0; the view does not matter."""
    l = at(theta)
    for v in (N, at(70.0, 135.0)):
        d, s = Lambert.evaluate(N, l, v)
        assert float(d) == pytest.approx(want, abs=1e-12) and float(s) == 0.0
        gd, gs = vislight_gpu.evaluate(Lambert, N, l, v)
        assert (
            float(np.ravel(gd)[0]) == pytest.approx(want, abs=1e-6)
            and float(np.ravel(gs)[0]) == 0.0
        )
    assert Lambert.supplied_terms() == ("diffuse",)
