"""He-Torrance-Sillion-Greenberg (vislight.models.he) through check_model, and against an
independent evaluation of the published directional-diffuse formula (He et al. 1991: the
polarisation vectors of G, z0 by bisection, math.erfc, Snell's Fresnel, the series summed in
logarithms until its terms vanish) at a few points; the series' truncation rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis import hardcases as hc
from vislight.models import default_registry
from vislight.models.he import HE_MAX_TERMS, He, he_series, he_terms
from vislight.testing import KINDS

N = np.array([0.0, 0.0, 1.0])


def at(theta_deg, phi_deg=0.0):
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_registered_as_he():
    assert default_registry().get("he") is He


def test_he_passes_check_model(vislight_check_model):
    rows = vislight_check_model(He)
    assert {r.kind for r in rows} >= set(KINDS) - {"claims"}
    assert {r.case for r in rows if r.kind == "claims"} == {"reciprocal"}
    settings = [r.case for r in rows if r.kind == "parameter"]
    assert settings == [name for name, _ in hc.parameter_settings(He)]


# ----------------------------------------------------------------------
# An independent evaluation of He et al. (1991), scalar, wavelength 1.
def _fresnel(c, eta):
    """Unpolarised Fresnel reflectance from Snell's law and the s and p amplitudes."""
    s2 = 1.0 - c * c
    ct = math.sqrt(1.0 - s2 / (eta * eta))
    rs = (c - eta * ct) / (c + eta * ct)
    rp = (eta * c - ct) / (eta * c + ct)
    return 0.5 * (rs * rs + rp * rp)


def _z0(sigma0, tau, ci, cr):
    """z0 of sqrt(pi/2) z0 = sigma0/4 (K_i + K_r) exp(-z0^2 / (2 sigma0^2)), by bisection."""

    def k(c):
        tan = math.sqrt(1.0 - c * c) / c
        return tan * math.erfc(tau / (2.0 * sigma0 * tan))

    kk = k(ci) + k(cr)

    def f(z):
        return math.sqrt(math.pi / 2.0) * z - sigma0 / 4.0 * kk * math.exp(-z * z / (2 * sigma0**2))

    lo, hi = 0.0, 10.0 * sigma0 + kk * sigma0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def _shadow(c, sigma0, tau):
    """S(theta) = (1 - erfc(a)/2) / (Lambda + 1), a = tau cot / (2 sigma0)."""
    a = tau * (c / math.sqrt(1.0 - c * c)) / (2.0 * sigma0)
    lam = 0.5 * (math.exp(-a * a) / (a * math.sqrt(math.pi)) - math.erfc(a))
    return (1.0 - 0.5 * math.erfc(a)) / (lam + 1.0)


def he_published(l, v, sigma0, tau, eta):
    """pi x rho_dd x cos_i, rho_dd = F G S D / (pi cos_i cos_r) (He et al. 1991, eqs. for the
    directional-diffuse term), lambda = 1."""
    ki, kr = -l, v  # the incident wave travels towards the surface
    vv = kr - ki
    ci, cr = l[2], v[2]
    # G with the polarisation vectors: s = k x n / |k x n|, p = s x k
    si = np.cross(ki, N)
    si /= np.linalg.norm(si)
    pi_ = np.cross(si, ki)
    sr = np.cross(kr, N)
    sr /= np.linalg.norm(sr)
    pr = np.cross(sr, kr)
    cross = np.linalg.norm(np.cross(kr, ki))
    g_fac = (
        (vv @ vv / vv[2]) ** 2
        / cross**4
        * ((sr @ ki) ** 2 + (pr @ ki) ** 2)
        * ((si @ kr) ** 2 + (pi_ @ kr) ** 2)
    )
    z0 = _z0(sigma0, tau, ci, cr)
    sigma = sigma0 / math.sqrt(1.0 + (z0 / sigma0) ** 2)
    g = (2.0 * math.pi * sigma * (ci + cr)) ** 2
    vxy2 = (2.0 * math.pi) ** 2 * (vv[0] ** 2 + vv[1] ** 2)  # wave vectors of |k| = 2 pi
    total, m = 0.0, 1
    while True:
        log_w = m * math.log(g) - g - math.lgamma(m + 1) - math.log(m)
        term = math.exp(log_w - vxy2 * tau * tau / (4.0 * m))
        total += term
        if m > g and math.exp(log_w) < 1e-30:
            break
        m += 1
    d = math.pi**2 * tau * tau / 4.0 * total
    c_local = float(np.linalg.norm(vv)) / 2.0
    f = _fresnel(c_local, eta)
    rho = f * g_fac * _shadow(ci, sigma0, tau) * _shadow(cr, sigma0, tau) * d
    rho /= math.pi * ci * cr
    return math.pi * rho * ci


POINTS = [
    ({"sigma": 0.1, "tau": 4.0, "eta": 1.5}, (30.0, 0.0), (30.0, 180.0)),
    ({"sigma": 0.1, "tau": 4.0, "eta": 1.5}, (50.0, 0.0), (40.0, 160.0)),
    ({"sigma": 0.4, "tau": 3.0, "eta": 2.0}, (60.0, 20.0), (20.0, 230.0)),
    ({"sigma": 0.02, "tau": 30.0, "eta": 1.3}, (20.0, 0.0), (20.5, 179.0)),
    ({"sigma": 0.3, "tau": 1.0, "eta": 5.0}, (75.0, 0.0), (70.0, 90.0)),
]


@pytest.mark.parametrize("values, l_dir, v_dir", POINTS)
def test_against_the_published_formula(values, l_dir, v_dir):
    l, v = at(*l_dir), at(*v_dir)
    want = he_published(l, v, values["sigma"], values["tau"], values["eta"])
    assert want > 1e-4
    _, s = He.evaluate(N, l, v, values)
    # the twin's erfc is Numerical Recipes' fit (fractional error < 1.2e-7)
    assert float(s) == pytest.approx(want, rel=2e-6)
    exact = He().exact_specular(N, l, v, He.resolve(values))
    assert float(exact) == pytest.approx(want, rel=1e-9)


@pytest.mark.parametrize("values, l_dir, v_dir", POINTS)
def test_gpu_at_the_points(vislight_gpu, values, l_dir, v_dir):
    l, v = at(*l_dir), at(*v_dir)
    want = he_published(l, v, values["sigma"], values["tau"], values["eta"])
    _, gs = vislight_gpu.evaluate(He, N, l, v, values)
    assert float(np.ravel(gs)[0]) == pytest.approx(want, rel=4e-3)


def test_the_truncated_series_is_float32_exact():
    """he_terms(g) terms against 400, q = 0 (the lobe's peak, where the tail weighs most), over
    the g the schema allows; the GLSL loop's bound holds the largest."""
    g = np.linspace(
        0.0, (4.0 * math.pi * next(p for p in He.params if p.name == "sigma").max) ** 2, 400
    )
    full, w = np.zeros_like(g), np.exp(-g)
    for m in range(1, 401):
        w = w * g / m
        full += w / m
    got = he_series(g, np.zeros_like(g))
    assert np.max(np.abs(got - full) / np.maximum(full, 1e-300)) < 2.0**-24
    assert he_terms(g.max()) <= HE_MAX_TERMS
