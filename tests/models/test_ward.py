"""Ward's isotropic model (vislight.models.ward) through check_model, and both forms at known
angles: the thesis's exp(-tan^2(theta_h) / alpha^2) and Ward (1992), normalised, in vislight's
units."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.ward import Ward
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_ward():
    assert default_registry().get(Ward.name) is Ward


def test_ward_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(Ward)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(Ward.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(Ward)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


def published_normalized(l, v, alpha):
    """pi x Ward's (1992) isotropic BRDF exp(-tan^2 theta_h / alpha^2) / (4 pi alpha^2
    sqrt(cos theta_i cos theta_o)) x cos theta_i."""
    h = (l + v) / np.linalg.norm(l + v)
    tan2 = (1.0 - h[2] ** 2) / h[2] ** 2
    brdf = math.exp(-tan2 / alpha**2) / (4.0 * math.pi * alpha**2 * math.sqrt(l[2] * v[2]))
    return math.pi * brdf * l[2]


@pytest.mark.parametrize(
    "values, l_theta, v_theta, v_phi, want",
    [
        ({"alpha": 0.5}, 60.0, 0.0, 0.0, math.exp(-(1.0 / 3.0) / 0.25)),  # tan^2(30) = 1/3
        ({"alpha": 0.2}, 50.0, 50.0, 180.0, 1.0),  # h = n
        ({"alpha": 0.5, "form": "normalized"}, 0.0, 0.0, 0.0, 1.0),  # l = v = n: 1 / (4 alpha^2)
        ({"alpha": 0.5, "form": "normalized"}, 60.0, 0.0, 0.0, None),
        ({"alpha": 0.3, "form": "normalized"}, 40.0, 20.0, 150.0, None),
    ],
)
def test_known_values(vislight_gpu, values, l_theta, v_theta, v_phi, want):
    l, v = at(l_theta), at(v_theta, v_phi)
    if want is None:
        want = published_normalized(l, v, values["alpha"])
    _, s = Ward.evaluate(N, l, v, values)
    assert float(s) == pytest.approx(want, rel=1e-9)
    _, gs = vislight_gpu.evaluate(Ward, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3)


def test_the_normalized_form_by_hand():
    """l at 60 degrees, v = n, alpha = 0.5: exp(-4/3) x sqrt(1/2) / (4 x 0.25) = 0.186391."""
    _, s = Ward.evaluate(N, at(60.0), N, {"alpha": 0.5, "form": "normalized"})
    assert float(s) == pytest.approx(0.186391, abs=1e-6)
