"""Cook-Torrance (vislight.models.cook_torrance) through check_model, and the microfacet BRDF
D F G1 G1 / (4 n.l n.v) (GGX and Beckmann, Smith G1, Schlick F) at known angles, in vislight's
units S = pi BRDF n.l."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.cook_torrance import CookTorrance
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_cook_torrance():
    assert default_registry().get(CookTorrance.name) is CookTorrance


def test_cook_torrance_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(CookTorrance)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(CookTorrance.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(CookTorrance)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


def published(l, v, alpha, f0, distribution):
    """pi x D(h) F(v.h) G1(l) G1(v) / (4 n.l n.v) x n.l, from the papers' formulas."""
    h = (l + v) / np.linalg.norm(l + v)
    c, cl, cv, vh = h[2], l[2], v[2], float(np.dot(v, h))
    a2 = alpha * alpha
    if distribution == "ggx":  # Walter et al. (2007), eqs. 33 and 34
        d = a2 / (math.pi * (c * c * (a2 - 1.0) + 1.0) ** 2)

        def g1(x):
            return 2.0 * x / (x + math.sqrt(a2 + (1.0 - a2) * x * x))

    else:  # Beckmann, with Walter et al.'s rational G1 (eqs. 25 and 27)
        d = math.exp(-(1.0 - c * c) / (c * c * a2)) / (math.pi * a2 * c**4)

        def g1(x):
            a = x / (alpha * math.sqrt(1.0 - x * x)) if x < 1.0 else math.inf
            return (
                (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a) if a < 1.6 else 1.0
            )

    f = f0 + (1.0 - f0) * (1.0 - vh) ** 5  # Schlick (1994)
    return math.pi * d * f * g1(cl) * g1(cv) / (4.0 * cl * cv) * cl


@pytest.mark.parametrize("distribution", ["ggx", "beckmann"])
@pytest.mark.parametrize(
    "alpha, f0, l_theta, v_theta, v_phi",
    [
        (
            0.5,
            0.5,
            0.0,
            0.0,
            0.0,
        ),  # l = v = n: D = 1 / (pi alpha^2), F = f0, G = 1: f0 / (4 alpha^2)
        (0.5, 0.04, 60.0, 0.0, 0.0),
        (0.3, 0.04, 45.0, 45.0, 180.0),  # the mirror configuration
        (0.8, 0.9, 70.0, 30.0, 120.0),
    ],
)
def test_known_values(vislight_gpu, distribution, alpha, f0, l_theta, v_theta, v_phi):
    l, v = at(l_theta), at(v_theta, v_phi)
    values = {"alpha": alpha, "f0": f0, "distribution": distribution}
    want = published(l, v, alpha, f0, distribution)
    _, s = CookTorrance.evaluate(N, l, v, values)
    assert float(s) == pytest.approx(want, rel=1e-9)
    _, gs = vislight_gpu.evaluate(CookTorrance, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3)


def test_normal_incidence_by_hand():
    """l = v = n: f0 / (4 alpha^2) for both distributions (0.5 / (4 x 0.25) = 0.5)."""
    for distribution in ("ggx", "beckmann"):
        values = {"alpha": 0.5, "f0": 0.5, "distribution": distribution}
        assert float(CookTorrance.evaluate(N, N, N, values)[1]) == pytest.approx(0.5, rel=1e-12)
