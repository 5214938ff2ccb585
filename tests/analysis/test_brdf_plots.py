"""BRDF plots and the albedo (vislight.analysis.brdf_plots, brdf_albedo): against the formulas
and against independent quadratures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.analysis.brdf_albedo import ALBEDO_ANGLES, albedo, hammersley
from vislight.analysis.brdf_plots import (
    Brdf,
    BrdfError,
    geodesic_hemisphere,
    half_difference,
    incident,
    lobe,
    lobe_points,
    plane_direction,
    polar,
    shown,
    slice_grid,
    theta_h_curve,
)
from vislight.models import FloatParam, LightingModel, default_registry

REG = default_registry()


def brdf(name, params=None, **material):
    return Brdf.of(REG.get(name), params or {}, material)


# ----------------------------------------------------------------------
# An independent quadrature: tensor Gauss-Legendre in (theta_o, phi_o) about the normal,
# with breakpoints crowding geometrically about the mirror direction (theta_o = theta_i,
# phi_o = 0), fine enough for Ward's alpha = 1e-4 highlight.
def _rule(edges, k=16):
    x, w = np.polynomial.legendre.leggauss(k)
    nodes = [(b - a) / 2 * x + (a + b) / 2 for a, b in zip(edges[:-1], edges[1:])]
    weights = [(b - a) / 2 * w for a, b in zip(edges[:-1], edges[1:])]
    return np.concatenate(nodes), np.concatenate(weights)


def _edges(centre, lo, hi, extra=()):
    e = {lo, hi, centre, *extra}
    for s in np.geomspace(1e-6, hi - lo, 30):
        e.update(x for x in (centre - s, centre + s) if lo < x < hi)
    return np.array(sorted(e))


def quadrature(f, theta_in_deg, theta_extra=(), phi_extra=()):
    """``integral of f(theta_o, phi_o) cos theta_o dw`` over the hemisphere (f vectorised)."""
    t = math.radians(theta_in_deg)
    th, wt = _rule(_edges(t, 0.0, math.pi / 2, theta_extra))
    ph, wp = _rule(_edges(0.0, -math.pi, math.pi, phi_extra))
    total = 0.0
    for i in range(0, len(th), 64):
        tt = th[i : i + 64, None]
        val = f(tt, ph[None, :])
        total += float(np.sum(val * np.cos(tt) * np.sin(tt) * wt[i : i + 64, None] * wp))
    return total


def model_quadrature(b, theta_in_deg, channel=1):
    l = incident(theta_in_deg)

    def f(t, p):
        v = np.stack(
            np.broadcast_arrays(np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)), -1
        )
        return b(l, v)[..., channel]

    return quadrature(f, theta_in_deg)


# ----------------------------------------------------------------------
def test_lambert_polar_is_one_over_pi_at_every_angle():
    b = brdf("lambert", kd=1.0)
    for ti in (0.0, 30.0, 60.0, 89.0):
        c = polar(b, ti)
        assert c.x_deg[0] == -90.0 and c.x_deg[-1] == 90.0
        assert np.max(np.diff(c.x_deg)) <= 1.0
        np.testing.assert_allclose(c.values, 1.0 / math.pi, rtol=1e-12)


def test_lambert_albedo_is_one_at_every_angle():
    a = albedo(brdf("lambert", kd=1.0))
    assert list(a.theta_in_deg) == list(ALBEDO_ANGLES)
    assert {0.0, 30.0, 60.0} <= set(a.theta_in_deg) and a.theta_in_deg[-1] == 89.0
    np.testing.assert_allclose(a.albedo, 1.0, atol=1e-12)
    assert np.all(a.stderr < 1e-12)  # cosine sampling is exact for Lambert
    assert all(t == {"cosine": 0.0} for t in a.techniques)


def test_polar_geometry_follows_the_contract():
    l = incident(30.0)
    np.testing.assert_allclose(l, [-0.5, 0.0, math.cos(math.radians(30))], atol=1e-15)
    v = plane_direction([-90.0, 30.0, 90.0])
    np.testing.assert_allclose(v[1], [0.5, 0.0, math.cos(math.radians(30))], atol=1e-15)
    # the plane of incidence turned by phi_i about the normal
    np.testing.assert_allclose(incident(30.0, 90.0), [0.0, -0.5, l[2]], atol=1e-15)


@pytest.mark.parametrize(
    "name,params,tolerance",
    [
        ("phong", {"shininess": 32.0}, 0.0),
        ("blinn-phong", {"shininess": 64.0}, 0.0),
        # The normalised form's 1/sqrt(cos theta_o) moves the peak towards the horizon by
        # about alpha^2 tan(theta_o) radians: 1 degree at alpha = 0.1 and theta_i = 60.
        ("ward", {"form": "normalized", "alpha": 0.1}, 1.0),
    ],
)
def test_specular_lobes_peak_at_the_mirror_direction(name, params, tolerance):
    b = brdf(name, params, kd=0.0, ks=1.0)
    for ti in (0.0, 20.0, 40.0, 60.0):
        c = polar(b, ti)
        peak = float(c.x_deg[np.argmax(c.values[:, 0])])
        assert ti <= peak <= ti + tolerance + 1e-9, (name, ti, peak)
        # ... and in the lobe: the largest value at the vertex nearest the mirror direction
        lb = lobe(b, max(ti, 1.0), frequency=48)
        top = lb.directions[np.argmax(lb.values[:, 0])]
        mirror = lb.l * [-1, -1, 1]
        assert math.degrees(math.acos(min(1.0, top @ mirror))) < 2.0 + tolerance


@pytest.mark.parametrize("alpha", [1e-4, 0.01, 0.2, 0.5, 1.0])
def test_normalised_ward_albedo_is_at_most_one(alpha):
    b = brdf("ward", {"form": "normalized", "alpha": alpha}, kd=0.0, ks=1.0)
    a = albedo(b)
    assert np.all(a.albedo[:, 0] <= 1.0 + 3 * a.stderr[:, 0]), a.albedo[:, 0]
    assert model_quadrature(b, 0.0) <= 1.0 + 1e-6


def oren_nayar_albedo(sigma, theta_in_deg):
    """Oren-Nayar's qualitative model written from the paper (angles, not vectors), integrated
    over the outgoing hemisphere: the light at azimuth 180 degrees."""
    s2 = sigma * sigma
    a = 1.0 - 0.5 * s2 / (s2 + 0.33)
    b = 0.45 * s2 / (s2 + 0.09)
    ti = math.radians(theta_in_deg)

    def f(to, po):
        alpha = np.maximum(to, ti)
        beta = np.minimum(to, ti)
        return (
            a + b * np.maximum(0.0, np.cos(po - math.pi)) * np.sin(alpha) * np.tan(beta)
        ) / math.pi

    # kinks at theta_o = theta_i (alpha/beta swap) and |phi_o| = 90 degrees (the max)
    return quadrature(f, theta_in_deg, phi_extra=(-math.pi / 2, math.pi / 2))


@pytest.mark.parametrize("sigma", [0.3, math.pi / 2])
def test_oren_nayar_albedo_matches_an_independent_quadrature(sigma):
    angles = (0.0, 30.0, 60.0, 80.0, 89.0)
    a = albedo(brdf("oren-nayar", {"sigma": sigma}, kd=1.0), angles)
    for k, t in enumerate(angles):
        want = oren_nayar_albedo(sigma, t)
        got, err = a.albedo[k, 0], a.stderr[k, 0]
        assert abs(got - want) <= 4 * err + 1e-9, (t, got, want, err)
        assert abs(got - want) < 1e-2 * want


# The panel of the standard-error test: BRDFs with sharp, stretched, heavy-tailed and grazing
# highlights beside a diffuse term (kd = 0.3, ks = 0.7).
COVERAGE = [
    ("phong", {"shininess": 32.0}),
    ("phong", {"shininess": 10000.0}),
    ("cook-torrance", {"alpha": 0.02}),
    ("ward", {"form": "normalized", "alpha": 0.2}),
    ("blinn-phong-normalized", {}),
]


def test_the_stated_standard_error_covers_the_true_value():
    """Against the quadrature: within 4 standard errors everywhere and within 2 in at least
    85 % of the cases (a replicate mean over 10 replicates is t-distributed with 9 degrees of
    freedom: 92 % within 2, 99.7 % within 4)."""
    angles = (0.0, 45.0, 80.0, 89.0)
    z = []
    for name, params in COVERAGE:
        b = brdf(name, params, kd=0.3, ks=0.7)
        truth = np.array([model_quadrature(b, t) for t in angles])
        for seed in (0, 1):
            a = albedo(b, angles, seed=seed)
            err = a.albedo[:, 1] - truth
            assert np.all(a.stderr[:, 1] > 0)
            z.extend(err / a.stderr[:, 1])
    z = np.abs(np.array(z))
    assert np.all(z <= 4.0), z.max()
    assert np.mean(z <= 2.0) >= 0.85, np.mean(z <= 2.0)


def test_albedo_is_per_channel_and_reproducible():
    b = brdf("phong", kd=(0.2, 0.4, 0.6), ks=(0.5, 0.25, 0.0))
    a1, a2 = albedo(b, (0.0, 45.0)), albedo(b, (0.0, 45.0))
    np.testing.assert_array_equal(a1.albedo, a2.albedo)
    d = albedo(brdf("phong", kd=1.0, ks=0.0), (0.0, 45.0)).albedo[:, 0]
    s = albedo(brdf("phong", kd=0.0, ks=1.0), (0.0, 45.0)).albedo[:, 0]
    # kd D + ks S per channel (the estimates of the terms differ by their sampling noise)
    np.testing.assert_allclose(a1.albedo[:, 2], 0.6 * d, rtol=5e-3)
    np.testing.assert_allclose(a1.albedo[:, 0], 0.2 * d + 0.5 * s, rtol=5e-3)


def test_hammersley_is_the_radical_inverse():
    h = hammersley(8)
    np.testing.assert_allclose(h[:, 0], np.arange(8) / 8)
    np.testing.assert_allclose(h[:, 1], [0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875])


def test_geodesic_hemisphere():
    for f in (1, 6, 32):
        p, t = geodesic_hemisphere(f)
        assert t.shape == (4 * f * f, 3)
        np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0)
        assert p[:, 2].min() >= 0.0 and len(np.unique(np.round(p, 9), axis=0)) == len(p)
        a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
        normal = np.cross(b - a, c - a)
        assert np.all(np.sum(normal * (a + b + c), axis=1) > 0)  # counter-clockwise outside
        area = 0.5 * np.linalg.norm(normal, axis=1).sum()
        if f == 32:
            assert area == pytest.approx(2 * math.pi, rel=2e-3)
    assert len(geodesic_hemisphere(1)[0]) == 5


def test_lobe_options():
    lb = lobe(brdf("lambert", kd=1.0), 60.0, frequency=8)
    r = np.linalg.norm(lobe_points(lb), axis=1)
    np.testing.assert_allclose(r, 1 / math.pi)
    r = np.linalg.norm(lobe_points(lb, log=True, times_cos=True), axis=1)
    np.testing.assert_allclose(r, np.log10(0.5 / math.pi + 1))


def test_half_difference_angles():
    # theta_d = 0: l = v = h; theta_h = 0: v is the mirror of l about the normal
    l, v = half_difference([0.0, 30.0], 0.0)
    np.testing.assert_allclose(l, v, atol=1e-15)
    np.testing.assert_allclose(l[1], [0.5, 0.0, math.cos(math.radians(30))], atol=1e-15)
    l, v = half_difference(0.0, [20.0, 70.0])
    np.testing.assert_allclose(v, l * [-1, -1, 1], atol=1e-15)
    np.testing.assert_allclose(l[:, 0], 0.0, atol=1e-15)  # phi_d = 90: out of the h plane
    s = slice_grid(brdf("lambert", kd=1.0), resolution=30)
    up = (s.cos_in > 0) & (
        half_difference(s.theta_h_deg[None, :], s.theta_d_deg[:, None])[1][..., 2] >= 0
    )
    np.testing.assert_allclose(s.values[up], 1 / math.pi)
    assert np.all(s.values[~up] == 0)


def test_theta_h_curve_peaks_at_zero_for_blinn_phong():
    c = theta_h_curve(brdf("blinn-phong", kd=0.0, ks=1.0), 30.0)
    assert c.x_deg[np.argmax(c.values[:, 0])] == 0.0
    assert np.all(np.diff(c.values[:60, 0]) <= 0)


def test_shown_channels():
    x = np.array([[1.0, 2.0, 3.0]])
    assert shown(x, "g")[0] == 2.0
    assert shown(x, "luminance")[0] == pytest.approx(0.2126 + 2 * 0.7152 + 3 * 0.0722)
    with pytest.raises(BrdfError, match="unknown channel"):
        shown(x, "alpha")


class _Broken(LightingModel):
    name = "broken-nan"
    terms = ("diffuse",)
    params = (FloatParam("level", 0.5, 0.0, 1.0),)
    glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return u_level; }"

    def diffuse(self, n, l, v, p):
        out = np.full(np.broadcast_shapes(n.shape, l.shape, v.shape)[:-1], p["level"])
        return np.where(v[..., 0] > 0.5, np.nan, out)


def test_non_finite_values_are_an_error_not_a_picture():
    b = Brdf.of(_Broken)
    with pytest.raises(BrdfError, match="'broken-nan' gives non-finite BRDF values"):
        polar(b, 30.0)
    with pytest.raises(BrdfError, match="incident angle must be in"):
        polar(b, 90.0)
