"""Anisotropic GGX (vislight.models.ggx_anisotropic) through check_model, equal to Cook-Torrance's
GGX at alpha_x = alpha_y, and its highlight stretched along the rougher direction."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models import default_registry
from vislight.models.cook_torrance import CookTorrance
from vislight.models.ggx_anisotropic import GGXAnisotropic
from vislight.models.glsl import dot, vl_tangent


def random_frames(count, seed=5):
    """``n, l, v, t``: unit vectors, ``l``, ``v`` above the surface, ``t`` orthogonal to ``n``."""
    rng = np.random.default_rng(seed)
    n = rng.normal(size=(count, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    l, v = (rng.normal(size=(count, 3)) for _ in range(2))
    l, v = (a / np.linalg.norm(a, axis=1, keepdims=True) for a in (l, v))
    l, v = (np.where(dot(n, a)[:, None] < 0, -a, a) for a in (l, v))
    t = vl_tangent(n, rng.normal(size=(count, 3)))
    return n, l, v, t


def test_registered():
    assert default_registry().get("ggx-anisotropic") is GGXAnisotropic


def test_passes_check_model(vislight_check_model):
    rows = vislight_check_model(GGXAnisotropic)
    assert {r.case for r in rows if r.kind == "claims"} == {"reciprocal"}


@pytest.mark.parametrize("alpha", [0.02, 0.3, 1.0])
def test_isotropic_form_is_cook_torrance_ggx(alpha):
    """alpha_x = alpha_y = alpha: Cook-Torrance with distribution = ggx, whatever the tangent."""
    n, l, v, t = random_frames(2000)
    _, s = GGXAnisotropic.evaluate(n, l, v, {"alpha_x": alpha, "alpha_y": alpha, "f0": 0.3}, t=t)
    _, ref = CookTorrance.evaluate(n, l, v, {"alpha": alpha, "f0": 0.3})
    assert ref.max() > 0.1
    assert np.allclose(s, ref, rtol=1e-9, atol=1e-12)


def test_isotropic_form_on_the_gpu(vislight_gpu):
    n, l, v, _ = random_frames(500)
    values = {"alpha_x": 0.25, "alpha_y": 0.25}
    _, s = vislight_gpu.evaluate(GGXAnisotropic, n, l, v, values)
    _, ref = vislight_gpu.evaluate(CookTorrance, n, l, v, {"alpha": 0.25})
    assert np.abs(s - ref).max() <= 1e-4 * max(1.0, ref.max())


def test_peak_and_stretch():
    """At h = n, D = 1/(pi ax ay); the highlight falls off slower along the rougher axis."""
    n = np.array([0.0, 0.0, 1.0])
    t = np.array([1.0, 0.0, 0.0])
    values = {"alpha_x": 0.1, "alpha_y": 0.4, "f0": 1.0}
    _, peak = GGXAnisotropic.evaluate(n, n, n, values, t=t)
    # l = v = n: pi D F G1 G1 / 4 with F = G1 = 1 and G1(v)/n.v = 1
    assert float(peak) == pytest.approx(np.pi / (np.pi * 0.1 * 0.4) / 4.0, rel=1e-12)
    tilt = np.radians(10.0)
    v = np.array([0.0, 0.0, 1.0])
    along_t = np.array([np.sin(2 * tilt), 0.0, np.cos(2 * tilt)])  # h tilted 10 deg towards t
    along_b = np.array([0.0, np.sin(2 * tilt), np.cos(2 * tilt)])
    _, st = GGXAnisotropic.evaluate(n, along_t, v, values, t=t)
    _, sb = GGXAnisotropic.evaluate(n, along_b, v, values, t=t)
    assert float(sb) > 5.0 * float(st)  # rougher along b: wider there
    # turning the tangent by 90 degrees swaps the two
    _, st2 = GGXAnisotropic.evaluate(n, along_b, v, values, t=np.array([0.0, 1.0, 0.0]))
    assert float(st2) == pytest.approx(float(st), rel=1e-12)
