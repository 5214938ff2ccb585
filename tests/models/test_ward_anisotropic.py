"""Ward's anisotropic model (vislight.models.ward_anisotropic) through check_model, equal to the
normalised isotropic Ward at alpha_x = alpha_y, and Ward's (1992) formula at known angles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_ggx_anisotropic import random_frames

from vislight.models import default_registry
from vislight.models.ward import Ward
from vislight.models.ward_anisotropic import WardAnisotropic


def test_registered():
    assert default_registry().get("ward-anisotropic") is WardAnisotropic


def test_passes_check_model(vislight_check_model):
    rows = vislight_check_model(WardAnisotropic)
    assert {r.case for r in rows if r.kind == "claims"} == {"reciprocal", "energy-conserving"}


@pytest.mark.parametrize("alpha", [0.05, 0.2, 1.0])
def test_isotropic_form_is_ward_normalized(alpha):
    n, l, v, t = random_frames(2000, seed=9)
    _, s = WardAnisotropic.evaluate(n, l, v, {"alpha_x": alpha, "alpha_y": alpha}, t=t)
    _, ref = Ward.evaluate(n, l, v, {"alpha": alpha, "form": "normalized"})
    assert ref.max() > 0.1
    assert np.allclose(s, ref, rtol=1e-9, atol=1e-12)


def test_isotropic_form_on_the_gpu(vislight_gpu):
    n, l, v, _ = random_frames(500, seed=2)
    _, s = vislight_gpu.evaluate(WardAnisotropic, n, l, v, {"alpha_x": 0.3, "alpha_y": 0.3})
    _, ref = vislight_gpu.evaluate(Ward, n, l, v, {"alpha": 0.3, "form": "normalized"})
    assert np.abs(s - ref).max() <= 1e-4 * max(1.0, ref.max())


def test_published_formula_at_a_point():
    """Ward (1992) eq. 5 times pi n.l, by hand: l at 30 degrees in the xz plane, v at 20
    degrees in the yz plane, t = x."""
    n, t = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    a = math.radians(30.0)
    l = np.array([math.sin(a), 0.0, math.cos(a)])
    b = math.radians(20.0)
    v = np.array([0.0, math.sin(b), math.cos(b)])
    ax, ay = 0.15, 0.35
    h = (l + v) / np.linalg.norm(l + v)
    brdf = math.exp(-((h[0] / ax) ** 2 + (h[1] / ay) ** 2) / h[2] ** 2) / (
        4 * math.pi * ax * ay * math.sqrt(l[2] * v[2])
    )
    _, s = WardAnisotropic.evaluate(n, l, v, {"alpha_x": ax, "alpha_y": ay}, t=t)
    assert float(s) == pytest.approx(math.pi * brdf * l[2], rel=1e-12)
