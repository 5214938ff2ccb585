"""Normalised Blinn-Phong (vislight.models.blinn_phong_normalized) through check_model, and
S = (s + 8) / 8 max(n.h, 0)^s n.l (pi x the BRDF (s + 8) / (8 pi) (n.h)^s x n.l) at known angles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.blinn_phong_normalized import BlinnPhongNormalized
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_blinn_phong_normalized():
    assert default_registry().get(BlinnPhongNormalized.name) is BlinnPhongNormalized


def test_blinn_phong_normalized_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(BlinnPhongNormalized)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(BlinnPhongNormalized.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(BlinnPhongNormalized)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


@pytest.mark.parametrize(
    "shininess, l_theta, v_theta, v_phi, want",
    [
        (4.0, 60.0, 0.0, 0.0, 12.0 / 8.0 * math.cos(math.radians(30.0)) ** 4 * 0.5),  # 0.421875
        (100.0, 45.0, 45.0, 180.0, 108.0 / 8.0 * math.cos(math.radians(45.0))),  # h = n
        (0.0, 60.0, 30.0, 90.0, 1.0 * 0.5),  # s = 0: (8 / 8) n.l
    ],
)
def test_known_values(vislight_gpu, shininess, l_theta, v_theta, v_phi, want):
    l, v = at(l_theta), at(v_theta, v_phi)
    values = {"shininess": shininess}
    _, s = BlinnPhongNormalized.evaluate(N, l, v, values)
    assert float(s) == pytest.approx(want, rel=1e-9)
    _, gs = vislight_gpu.evaluate(BlinnPhongNormalized, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3)


def test_the_peak_grows_with_the_shininess_as_s_over_8():
    """At h = n the normalised lobe's peak is (s + 8) / 8 x n.l: it keeps its energy as it
    narrows, where the plain Blinn-Phong's peak stays 1."""
    l, v = at(30.0), at(30.0, 180.0)
    peaks = [float(BlinnPhongNormalized.evaluate(N, l, v, {"shininess": s})[1]) for s in (8, 80)]
    cl = math.cos(math.radians(30.0))
    assert peaks == pytest.approx([2.0 * cl, 11.0 * cl], rel=1e-9)
