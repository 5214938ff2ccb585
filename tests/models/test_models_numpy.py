"""The NumPy references: the documented formulas, checked against the thesis's own forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.models import default_registry
from vislight.models.glsl import reflect


def unit(a):
    a = np.asarray(a, dtype=float)
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


@pytest.fixture(scope="module")
def dirs():
    """Random directions in the upper hemisphere (n = +z), away from grazing."""
    rng = np.random.default_rng(1)
    l = unit(rng.normal(size=(4000, 3)))
    v = unit(rng.normal(size=(4000, 3)))
    l[:, 2] = np.abs(l[:, 2])
    v[:, 2] = np.abs(v[:, 2])
    ok = (l[:, 2] > 0.05) & (v[:, 2] > 0.05)
    l, v = l[ok], v[ok]
    n = np.broadcast_to([0.0, 0.0, 1.0], l.shape)
    return n, l, v


def get(name):
    return default_registry().get(name)


def test_lambert(dirs):
    n, l, v = dirs
    d, s = get("lambert").evaluate(n, l, v)
    assert np.allclose(d, l[:, 2])
    assert np.all(s == 0)


def test_wrap_is_lambert_at_zero(dirs):
    n, l, v = dirs
    assert np.allclose(get("wrap").evaluate(n, l, v, {"wrap": 0.0})[0], l[:, 2])
    d = get("wrap").evaluate(n, -l, v, {"wrap": 0.5})[
        0
    ]  # light below: wraps to max(-n.l + f, 0)/(1+f)
    assert np.allclose(d, np.maximum(-l[:, 2] + 0.5, 0) / 1.5)


@pytest.mark.parametrize("sigma", [0.0, 0.3, 1.0, math.pi / 2])
def test_oren_nayar_equals_thesis_listing(dirs, sigma):
    """The acos/tan-free form equals listing 4.4 (with the typos of eqs. 2.10-2.12 fixed)."""
    n, l, v = dirs
    s2 = sigma * sigma
    a = 1 - 0.5 * s2 / (s2 + 0.33)
    b = 0.45 * s2 / (s2 + 0.09)
    vn, ln = v[:, 2], l[:, 2]
    th_v, th_l = np.arccos(vn), np.arccos(ln)
    vp = unit(v - n * vn[:, None])
    lp = unit(l - n * ln[:, None])
    cos_phi = np.maximum(0, np.sum(vp * lp, -1))
    alpha, beta = np.maximum(th_v, th_l), np.minimum(th_v, th_l)
    listing = np.maximum(ln, 0) * (a + b * cos_phi * np.sin(alpha) * np.tan(beta))
    ours = get("oren-nayar").evaluate(n, l, v, {"sigma": sigma})[0]
    assert np.allclose(ours, listing, atol=1e-9)
    if sigma == 0:
        assert np.allclose(ours, ln)


def test_minnaert_forms(dirs):
    n, l, v = dirs
    m = get("minnaert")
    law = m.evaluate(n, l, v, {"k": 0.7})[0]
    assert np.allclose(law, l[:, 2] ** 0.7 * v[:, 2] ** (0.7 - 1))
    assert np.allclose(m.evaluate(n, l, v, {"k": 1.0})[0], l[:, 2])  # k = 1 is Lambert
    thesis = m.evaluate(n, l, v, {"k": 0.8, "form": "thesis"})[0]
    away = 1 - v[:, 2] >= 0.01  # nearer v = n the power is linearised (bounded formulation)
    assert away.mean() > 0.9
    assert np.allclose(thesis[away], l[away, 2] ** 1.8 * (1 - v[away, 2]) ** 0.2)
    # Minnaert's law is reciprocal (D / n.l symmetric in l and v).
    f_lv = m.evaluate(n, l, v, {"k": 0.7})[0] / l[:, 2]
    f_vl = m.evaluate(n, v, l, {"k": 0.7})[0] / v[:, 2]
    assert np.allclose(f_lv, f_vl)


def test_phong_and_blinn_phong(dirs):
    n, l, v = dirs
    r = reflect(-l, n)
    s = get("phong").evaluate(n, l, v, {"shininess": 20.0})[1]
    assert np.allclose(s, np.maximum(np.sum(v * r, -1), 0) ** 20)
    h = unit(l + v)
    s = get("blinn-phong").evaluate(n, l, v, {"shininess": 20.0})[1]
    assert np.allclose(s, h[:, 2] ** 20)
    # No highlight where n.l <= 0, for both.
    for name in ("phong", "blinn-phong", "ward"):
        assert np.all(get(name).evaluate(n, -l, v)[1] == 0)
    # Phong, Blinn-Phong and Ward reuse Lambert's diffuse term.
    for name in ("phong", "blinn-phong", "ward"):
        assert get(name).diffuse_model is get("lambert")
        assert np.allclose(get(name).evaluate(n, l, v)[0], l[:, 2])


def test_ward_forms(dirs):
    n, l, v = dirs
    h = unit(l + v)
    c = h[:, 2]
    tan2 = (1 - c * c) / (c * c)
    alpha = 0.25
    thesis = get("ward").evaluate(n, l, v, {"alpha": alpha})[1]
    assert np.allclose(thesis, np.exp(-(1 / alpha**2) * tan2))  # the listing's k = 1/alpha^2
    norm = get("ward").evaluate(n, l, v, {"alpha": alpha, "form": "normalized"})[1]
    brdf = np.exp(-tan2 / alpha**2) / (4 * math.pi * alpha**2 * np.sqrt(l[:, 2] * v[:, 2]))
    assert np.allclose(norm, math.pi * brdf * l[:, 2])


@pytest.mark.parametrize(
    "name", ["lambert", "wrap", "oren-nayar", "minnaert", "phong", "blinn-phong", "ward"]
)
def test_finite_and_non_negative_everywhere(name):
    """Every direction pair, grazing and behind included, at the parameter extremes."""
    rng = np.random.default_rng(5)
    l = unit(rng.normal(size=(3000, 3)))
    v = unit(rng.normal(size=(3000, 3)))
    extra = np.array([[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, 1, 1e-7]], dtype=float)
    l = np.concatenate([l, unit(extra), unit(extra)])
    v = np.concatenate([v, unit(extra), -unit(extra)])
    n = np.broadcast_to([0.0, 0.0, 1.0], l.shape)
    model = get(name)
    settings = [{}]
    for p in model.all_params():
        if p.type in ("float", "int"):
            settings += [{p.name: p.min}, {p.name: p.max}]
        if p.type == "choice":
            settings += [{p.name: c} for c in p.choices]
    for values in settings:
        d, s = model.evaluate(n, l, v, values)
        assert np.isfinite(d).all() and np.isfinite(s).all(), values
        assert (d >= 0).all() and (s >= 0).all(), values
