"""Lafortune's one isotropic lobe (vislight.models.lafortune) through check_model (reciprocity
and energy conservation are claimed), its published lobe at known angles, the mirror lobe as
Phong's, and the scale of C carried by ks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.analysis.physics import directional_albedo, reciprocity_error
from vislight.models import default_registry
from vislight.models.lafortune import Lafortune
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_lafortune():
    assert default_registry().get("lafortune") is Lafortune


def test_lafortune_passes_check_model(vislight_check_model):
    rows = vislight_check_model(Lafortune)
    assert {r.kind for r in rows} >= set(KINDS)
    assert {r.case for r in rows if r.kind == "claims"} == {"reciprocal", "energy-conserving"}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(Lafortune)]


def published(l, v, cxy, cz, n):
    """Lafortune et al. (1997), local frame: pi x (Cxy (lx vx + ly vy) + Cz lz vz)^n / pi x cos_l,
    the lobe divided by max(|Cxy|, |Cz|)^n (vislight's ks carries the scale)."""
    x = cxy * (l[0] * v[0] + l[1] * v[1]) + cz * l[2] * v[2]
    return max(x, 0.0) ** n / max(abs(cxy), abs(cz)) ** n * l[2]


@pytest.mark.parametrize(
    "values, l_theta, l_phi, v_theta, v_phi",
    [
        ({"cxy": -1.0, "cz": 1.0, "n": 20.0}, 30.0, 0.0, 25.0, 180.0),
        ({"cxy": -0.8, "cz": 1.0, "n": 5.0}, 50.0, 10.0, 40.0, 200.0),
        ({"cxy": 0.6, "cz": 0.9, "n": 3.0}, 45.0, 30.0, 45.0, 30.0),  # retro-reflective
        ({"cxy": -0.3, "cz": 0.5, "n": 20.0}, 20.0, 0.0, 20.0, 180.0),
    ],
)
def test_known_values(vislight_gpu, values, l_theta, l_phi, v_theta, v_phi):
    l, v = at(l_theta, l_phi), at(v_theta, v_phi)
    want = published(l, v, values["cxy"], values["cz"], values["n"])
    assert want > 1e-3
    _, s = Lafortune.evaluate(N, l, v, values)
    assert float(s) == pytest.approx(want, rel=1e-9)
    _, gs = vislight_gpu.evaluate(Lafortune, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3)


def test_the_mirror_lobe_is_phong_times_cos():
    """cxy = -cz: x / c = r.v, the lobe of Phong around the mirror direction."""
    l, v = at(40.0, 15.0), at(30.0, 170.0)
    r = np.array([-l[0], -l[1], l[2]])
    _, s = Lafortune.evaluate(N, l, v, {"cxy": -0.7, "cz": 0.7, "n": 30.0})
    assert float(s) == pytest.approx(float(r @ v) ** 30 * l[2], rel=1e-12)


def test_claims_hold_over_the_range():
    """Reciprocal to rounding and directional albedo <= 1 (ks = 1) at every view, for lobes
    wide, narrow, tilted and retro-reflective."""
    for values in (
        {"n": 1.0, "cxy": -1.0, "cz": 1.0},
        {"n": 1.0, "cxy": 0.0, "cz": 1.0},
        {"n": 3.0, "cxy": 1.0, "cz": 1.0},
        {"n": 500.0, "cxy": -0.9, "cz": 1.0},
    ):
        assert reciprocity_error(Lafortune, values, count=4000) < 1e-9
        for cv in (1.0, 0.5, 0.1, 0.01):
            _, rs = directional_albedo(Lafortune, values, cos_view=cv)
            assert rs <= 1.0 + 1e-6
