"""Minnaert (vislight.models.minnaert) through check_model, and both forms at known cosines:
the law D = (n.l)^k (n.v)^(k - 1) and the thesis's max(n.l, 0)^(1 + k) (1 - n.v)^(1 - k)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.minnaert import Minnaert
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    """The unit vector at polar angle theta (from n = +z) and azimuth phi, in degrees."""
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_minnaert():
    assert default_registry().get(Minnaert.name) is Minnaert


def test_minnaert_passes_check_model(vislight_check_model):
    """Every check a plugin author runs (vislight.testing.check_model): the NumPy contract, the
    claims, the GPU against NumPy on every direction case x parameter setting, the scenes."""
    rows = vislight_check_model(Minnaert)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == set(Minnaert.claims)
    directions = {r.case for r in rows if r.kind == "direction"}
    assert directions == {c.name for c in hc.DIRECTION_CASES}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(Minnaert)]
    scenes = {r.case for r in rows if r.kind in ("geometry", "light")}
    assert scenes == {c.name for c in hc.GEOMETRY_CASES + hc.LIGHT_CASES}
    assert all(r.samples > 0 for r in rows if r.kind in ("numpy", "direction", "parameter"))


def with_cosines(cl, cv):
    """l and v with n.l = cl and n.v = cv, on opposite azimuths."""
    return at(math.degrees(math.acos(cl))), at(math.degrees(math.acos(cv)), 180.0)


@pytest.mark.parametrize(
    "values, cl, cv, want",
    [
        ({"k": 0.5}, 0.64, 0.25, 0.8 * 2.0),  # 0.64^0.5 0.25^-0.5
        ({"k": 1.5}, 0.64, 0.25, 0.64**1.5 * 0.25**0.5),
        ({"k": 1.0}, 0.3, 0.9, 0.3),  # k = 1 is Lambert
        ({"k": 0.5, "form": "thesis"}, 0.64, 0.25, 0.64**1.5 * 0.75**0.5),
        ({"k": 0.8, "form": "thesis"}, 0.5, 0.5, 0.5**1.8 * 0.5**0.2),
    ],
)
def test_known_values(vislight_gpu, values, cl, cv, want):
    l, v = with_cosines(cl, cv)
    d, s = Minnaert.evaluate(N, l, v, values)
    assert float(d) == pytest.approx(want, rel=1e-9) and float(s) == 0.0
    gd, _ = vislight_gpu.evaluate(Minnaert, N, l, v, values)
    assert float(np.ravel(gd)[0]) == pytest.approx(want, rel=1e-4)


def test_light_below_the_horizon_is_dark_in_both_forms():
    l, v = at(100.0), at(30.0)
    for form in ("law", "thesis"):
        assert float(Minnaert.evaluate(N, l, v, {"form": form})[0]) == 0.0
