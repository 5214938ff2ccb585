"""Wrap-around lighting (vislight.models.wrap) through check_model, and its formula
D = max(n.l + f, 0) / (1 + f) at known angles (light past the terminator included)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.wrap import WrapAround
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_wrap():
    assert default_registry().get(WrapAround.name) is WrapAround


def test_wrap_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(WrapAround)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(WrapAround.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(WrapAround)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


@pytest.mark.parametrize(
    "wrap, theta, want",
    [
        (0.5, 0.0, 1.0),
        (0.5, 60.0, 2.0 / 3.0),  # (0.5 + 0.5) / 1.5
        (0.5, 90.0, 1.0 / 3.0),  # the terminator is lit: f / (1 + f)
        (0.5, 120.0, 0.0),  # n.l = -0.5 = -f: the wrapped terminator
        (1.0, 120.0, 0.25),  # (-0.5 + 1) / 2
        (0.0, 60.0, 0.5),  # f = 0 is Lambert
    ],
)
def test_known_values(vislight_gpu, wrap, theta, want):
    values = {"wrap": wrap}
    d, s = WrapAround.evaluate(N, at(theta), N, values)
    assert float(d) == pytest.approx(want, abs=1e-12) and float(s) == 0.0
    gd, _ = vislight_gpu.evaluate(WrapAround, N, at(theta), N, values)
    assert float(np.ravel(gd)[0]) == pytest.approx(want, abs=1e-6)


def test_not_reciprocal_nor_energy_conserving():
    """Wrap-around light claims neither property: its albedo is 1 + f (check_model would fail a
    false claim)."""
    assert WrapAround.claims == {}
