"""Ashikhmin-Shirley (vislight.models.ashikhmin_shirley) through check_model, the paper's BRDF at
known angles (isotropic and anisotropic, in a given tangent frame), its reduction to the
isotropic form at nu = nv and reciprocity in any frame."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.ashikhmin_shirley import AshikhminShirley
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])
T = np.array([0.0, 1.0, 0.0])  # the default tangent of n = z (the y axis)


def at(theta_deg, phi_deg=0.0):
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_ashikhmin_shirley():
    assert default_registry().get("ashikhmin-shirley") is AshikhminShirley


def test_ashikhmin_shirley_passes_check_model(vislight_check_model):
    rows = vislight_check_model(AshikhminShirley)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == {"reciprocal"}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(AshikhminShirley)]


def published(l, v, t, nu, nv, rs):
    """Ashikhmin and Shirley (2000), eq. 4, times pi cos_l: sqrt((nu+1)(nv+1)) / (8 pi)
    (n.h)^((nu cos^2 phi + nv sin^2 phi)) / ((h.k) max(cos_l, cos_v)) F(h.k), phi the half
    vector's azimuth from the tangent."""
    h = (l + v) / np.linalg.norm(l + v)
    b = np.cross(N, t)
    phi = math.atan2(float(h @ b), float(h @ t))
    e = nu * math.cos(phi) ** 2 + nv * math.sin(phi) ** 2
    hk = float(h @ l)
    f = rs + (1.0 - rs) * (1.0 - hk) ** 5
    brdf = math.sqrt((nu + 1) * (nv + 1)) / (8 * math.pi) * h[2] ** e / (hk * max(l[2], v[2])) * f
    return math.pi * brdf * l[2]


@pytest.mark.parametrize(
    "values, l_dir, v_dir",
    [
        ({"nu": 100.0, "nv": 100.0, "rs": 0.05}, (30.0, 0.0), (25.0, 180.0)),
        ({"nu": 10.0, "nv": 1000.0, "rs": 0.3}, (40.0, 10.0), (35.0, 200.0)),
        ({"nu": 1000.0, "nv": 10.0, "rs": 0.9}, (40.0, 80.0), (35.0, 250.0)),
        ({"nu": 5.0, "nv": 50.0, "rs": 0.0}, (70.0, 30.0), (60.0, 160.0)),
    ],
)
def test_known_values(vislight_gpu, values, l_dir, v_dir):
    l, v = at(*l_dir), at(*v_dir)
    want = published(l, v, T, values["nu"], values["nv"], values["rs"])
    assert want > 1e-3
    _, s = AshikhminShirley.evaluate(N, l, v, values, t=T)
    assert float(s) == pytest.approx(want, rel=1e-9)
    _, s_default = AshikhminShirley.evaluate(N, l, v, values)  # the default frame is T's
    assert float(s_default) == pytest.approx(want, rel=1e-12)
    _, gs = vislight_gpu.evaluate(AshikhminShirley, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3)


def test_isotropic_at_nu_equal_nv_whatever_the_frame():
    rng = np.random.default_rng(1)
    l = np.array([at(a, b) for a, b in zip(rng.uniform(0, 85, 200), rng.uniform(0, 360, 200))])
    v = np.array([at(a, b) for a, b in zip(rng.uniform(0, 85, 200), rng.uniform(0, 360, 200))])
    values = {"nu": 40.0, "nv": 40.0, "rs": 0.2}
    _, s1 = AshikhminShirley.evaluate(N, l, v, values, t=np.array([1.0, 0.0, 0.0]))
    _, s2 = AshikhminShirley.evaluate(N, l, v, values, t=np.array([0.6, 0.8, 0.0]))
    assert np.allclose(s1, s2, rtol=1e-12, atol=0)
    assert s1.max() > 0.1
    # and anisotropic exponents do depend on it
    values = {"nu": 10.0, "nv": 400.0, "rs": 0.2}
    _, a1 = AshikhminShirley.evaluate(N, l, v, values, t=np.array([1.0, 0.0, 0.0]))
    _, a2 = AshikhminShirley.evaluate(N, l, v, values, t=np.array([0.0, 1.0, 0.0]))
    assert np.abs(a1 - a2).max() > 0.1


def test_reciprocal_in_a_rotated_frame():
    rng = np.random.default_rng(2)
    l = np.array([at(a, b) for a, b in zip(rng.uniform(0, 89, 300), rng.uniform(0, 360, 300))])
    v = np.array([at(a, b) for a, b in zip(rng.uniform(0, 89, 300), rng.uniform(0, 360, 300))])
    t = np.array([0.6, 0.8, 0.0])
    values = {"nu": 20.0, "nv": 300.0, "rs": 0.4}
    _, s1 = AshikhminShirley.evaluate(N, l, v, values, t=t)
    _, s2 = AshikhminShirley.evaluate(N, v, l, values, t=t)
    assert np.allclose(s1 / l[:, 2], s2 / v[:, 2], rtol=1e-10, atol=1e-300)
