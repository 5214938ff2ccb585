"""Oren-Nayar (vislight.models.oren_nayar) through check_model, and the published qualitative
model D = cos(theta_l) (A + B max(0, cos(phi_v - phi_l)) sin(alpha) tan(beta)) at known angles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.oren_nayar import OrenNayar
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_oren_nayar():
    assert default_registry().get(OrenNayar.name) is OrenNayar


def test_oren_nayar_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(OrenNayar)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(OrenNayar.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(OrenNayar)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


def published(theta_l, theta_v, dphi, sigma):
    """Oren and Nayar (1994), the qualitative model, in angles (their eq. 30)."""
    s2 = sigma * sigma
    a = 1.0 - 0.5 * s2 / (s2 + 0.33)
    b = 0.45 * s2 / (s2 + 0.09)
    tl, tv = math.radians(theta_l), math.radians(theta_v)
    alpha, beta = max(tl, tv), min(tl, tv)
    return math.cos(tl) * (
        a + b * max(0.0, math.cos(math.radians(dphi))) * math.sin(alpha) * math.tan(beta)
    )


@pytest.mark.parametrize(
    "theta_l, theta_v, dphi, sigma",
    [
        (30.0, 60.0, 0.0, 0.5),  # same azimuth: the retro-reflective term at its largest
        (60.0, 30.0, 0.0, 0.5),  # alpha and beta swap: the same value (reciprocal)
        (30.0, 60.0, 180.0, 0.5),  # opposite azimuths: the B term drops, D = A cos(theta_l)
        (45.0, 45.0, 90.0, math.pi / 2),
        (30.0, 60.0, 0.0, 0.0),  # sigma = 0 is Lambert
    ],
)
def test_known_values(vislight_gpu, theta_l, theta_v, dphi, sigma):
    l, v = at(theta_l), at(theta_v, dphi)
    want = published(theta_l, theta_v, dphi, sigma)
    d, _ = OrenNayar.evaluate(N, l, v, {"sigma": sigma})
    assert float(d) == pytest.approx(want, rel=1e-9)
    gd, _ = vislight_gpu.evaluate(OrenNayar, N, l, v, {"sigma": sigma})
    assert float(np.ravel(gd)[0]) == pytest.approx(want, rel=1e-5)


def test_a_value_from_the_formula_by_hand():
    """theta_l = 30, theta_v = 60 degrees, same azimuth, sigma = 0.5: A = 1 - 0.125 / 0.58,
    B = 0.1125 / 0.34, sin(60) tan(30) = 1/2, D = cos(30) (A + B / 2) = 0.822658."""
    d, _ = OrenNayar.evaluate(N, at(30.0), at(60.0), {"sigma": 0.5})
    assert float(d) == pytest.approx(0.822658, abs=1e-6)
