"""Disney's principled BRDF (vislight.models.disney) through check_model; against an independent
transcription of the BRDF Explorer's disney.brdf at a few points; its limits (Cook-Torrance GGX,
a metal's colour); and its known energy excess (retro-reflection at grazing)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_ggx_anisotropic import random_frames

from vislight.analysis.physics import directional_albedo
from vislight.models import default_registry
from vislight.models.cook_torrance import CookTorrance
from vislight.models.disney import Disney


def disney_brdf(L, V, N, X, Y, P):
    """disney.brdf (github.com/wdas/brdf), line by line in scalar Python, linear base colour
    (no mon2lin): the BRDF itself, per channel."""

    def sqr(x):
        return x * x

    def schlick(u):
        return (1 - min(max(u, 0.0), 1.0)) ** 5

    def gtr1(nh, a):
        a2 = a * a
        return (a2 - 1) / (math.pi * math.log(a2) * (1 + (a2 - 1) * nh * nh))

    def gtr2_aniso(nh, hx, hy, ax, ay):
        return 1 / (math.pi * ax * ay * sqr(sqr(hx / ax) + sqr(hy / ay) + nh * nh))

    def smith_g_ggx(nv, ag):
        a, b = ag * ag, nv * nv
        return 1 / (nv + math.sqrt(a + b - a * b))

    def smith_g_ggx_aniso(nv, vx, vy, ax, ay):
        return 1 / (nv + math.sqrt(sqr(vx * ax) + sqr(vy * ay) + sqr(nv)))

    nl, nv = float(np.dot(N, L)), float(np.dot(N, V))
    if nl < 0 or nv < 0:
        return np.zeros(3)
    H = (L + V) / np.linalg.norm(L + V)
    nh, lh = float(np.dot(N, H)), float(np.dot(L, H))
    cd = np.asarray(P["base_color"], float)
    lum = 0.3 * cd[0] + 0.6 * cd[1] + 0.1 * cd[2]
    tint = cd / lum if lum > 0 else np.ones(3)
    cspec0 = (
        P["specular"] * 0.08 * (np.ones(3) * (1 - P["specular_tint"]) + tint * P["specular_tint"])
    )
    cspec0 = cspec0 * (1 - P["metallic"]) + cd * P["metallic"]
    csheen = np.ones(3) * (1 - P["sheen_tint"]) + tint * P["sheen_tint"]
    fl, fv = schlick(nl), schlick(nv)
    fd90 = 0.5 + 2 * lh * lh * P["roughness"]
    fd = (1 + (fd90 - 1) * fl) * (1 + (fd90 - 1) * fv)
    fss90 = lh * lh * P["roughness"]
    fss = (1 + (fss90 - 1) * fl) * (1 + (fss90 - 1) * fv)
    ss = 1.25 * (fss * (1 / (nl + nv) - 0.5) + 0.5)
    aspect = math.sqrt(1 - P["anisotropic"] * 0.9)
    ax = max(0.001, sqr(P["roughness"]) / aspect)
    ay = max(0.001, sqr(P["roughness"]) * aspect)
    ds = gtr2_aniso(nh, float(np.dot(H, X)), float(np.dot(H, Y)), ax, ay)
    fh = schlick(lh)
    fs = cspec0 * (1 - fh) + fh
    gs = smith_g_ggx_aniso(nl, float(np.dot(L, X)), float(np.dot(L, Y)), ax, ay)
    gs *= smith_g_ggx_aniso(nv, float(np.dot(V, X)), float(np.dot(V, Y)), ax, ay)
    fsheen = fh * P["sheen"] * csheen
    dr = gtr1(nh, 0.1 * (1 - P["clearcoat_gloss"]) + 0.001 * P["clearcoat_gloss"])
    fr = 0.04 * (1 - fh) + fh
    gr = smith_g_ggx(nl, 0.25) * smith_g_ggx(nv, 0.25)
    diffuse = (1 / math.pi) * (fd * (1 - P["subsurface"]) + ss * P["subsurface"]) * cd + fsheen
    return diffuse * (1 - P["metallic"]) + gs * fs * ds + 0.25 * P["clearcoat"] * gr * fr * dr


EVERYTHING = {
    "base_color": (0.7, 0.3, 0.2),
    "metallic": 0.3,
    "subsurface": 0.4,
    "specular": 0.6,
    "specular_tint": 0.5,
    "roughness": 0.45,
    "anisotropic": 0.7,
    "sheen": 0.8,
    "sheen_tint": 0.3,
    "clearcoat": 0.9,
    "clearcoat_gloss": 0.6,
}


def test_registered():
    assert default_registry().get("disney") is Disney


def test_passes_check_model(vislight_check_model):
    rows = vislight_check_model(Disney)
    assert {r.case for r in rows if r.kind == "claims"} == {"reciprocal"}


@pytest.mark.parametrize("values", [{}, EVERYTHING], ids=["defaults", "everything"])
def test_equals_the_brdf_explorer_formula(values):
    """D + S = pi BRDF n.l per channel, at random directions (both cosines above 0.01)."""
    n, l, v, t = random_frames(200, seed=4)
    keep = (np.einsum("ij,ij->i", n, l) > 0.01) & (np.einsum("ij,ij->i", n, v) > 0.01)
    n, l, v, t = n[keep], l[keep], v[keep], t[keep]
    p = Disney.resolve(values)
    d, s = Disney.evaluate_rgb(n, l, v, values, t=t)
    b = np.cross(n, t)
    want = np.array(
        [
            math.pi * disney_brdf(l[i], v[i], n[i], t[i], b[i], p) * float(np.dot(n[i], l[i]))
            for i in range(len(n))
        ]
    )
    assert len(n) > 50 and want.max() > 0.3
    assert np.allclose(d + s, want, rtol=1e-9, atol=1e-12)


def test_colour_terms_on_the_gpu(vislight_gpu):
    """The GLSL's colour terms against NumPy (the scalar terms are their means)."""
    n, l, v, _ = random_frames(300, seed=8)
    got = vislight_gpu.run(Disney, n, l, v, exprs=["vl_diffuse_rgb(n, l, v).g",
                                                    "vl_specular_rgb(n, l, v).b"],
                           values=EVERYTHING)  # fmt: skip
    d, s = Disney.evaluate_rgb(n, l, v, EVERYTHING)
    assert np.abs(got[:, 0] - d[:, 1]).max() < 1e-4 * max(1.0, d.max())
    assert np.abs(got[:, 1] - s[:, 2]).max() < 1e-3 * max(1.0, s.max())


def test_specular_is_cook_torrance_ggx_without_tint_metal_or_coat():
    """metallic = specular_tint = clearcoat = anisotropic = 0: S is Cook-Torrance's GGX of alpha
    = roughness^2 and f0 = 0.08 specular (Schlick's l.h = v.h), the 2015 masking unremapped."""
    n, l, v, t = random_frames(2000, seed=11)
    _, s = Disney.evaluate(n, l, v, {"roughness": 0.6, "specular": 0.5}, t=t)
    _, ref = CookTorrance.evaluate(n, l, v, {"alpha": 0.36, "f0": 0.04})
    assert ref.max() > 0.05
    assert np.allclose(s, ref, rtol=1e-9, atol=1e-12)


def test_a_metal_reflects_its_base_colour():
    """metallic = 1: no diffuse; at normal incidence the specular's colour is the base colour."""
    n = np.array([0.0, 0.0, 1.0])
    values = {"metallic": 1.0, "base_color": (0.9, 0.6, 0.2), "roughness": 0.3}
    d, s = Disney.evaluate_rgb(n, n, n, values)
    assert np.all(d == 0.0)
    assert np.allclose(s / s[0], np.array([0.9, 0.6, 0.2]) / 0.9, rtol=1e-12)


def test_known_energy_excess():
    """The documented exception: a white rough base reflects more than it receives at grazing
    view (retro-reflection, F_D90 = 2.5), while the defaults stay below 1."""
    rough_white = {"base_color": (1.0, 1.0, 1.0), "roughness": 1.0, "specular": 0.0}
    rho_d, _ = directional_albedo(Disney, rough_white, cos_view=0.1, azimuths=64)
    assert rho_d > 1.05
    rho_d, rho_s = directional_albedo(Disney, {}, cos_view=1.0, azimuths=64)
    assert rho_d + rho_s < 1.0
