"""Schlick's rational BRDF, tested with vislight's kit for plugin authors (vislight.testing).

``pip install ./examples/vislight-schlick`` (or put it on ``PYTHONPATH`` with its entry
point), then ``pytest examples/vislight-schlick``. The fixtures ``vislight_check_model``,
``vislight_gpu`` and ``vislight_renderer`` come from vislight's pytest plugin (nothing to
import); they need OpenGL (EGL or a display).
"""

from __future__ import annotations

import numpy as np
import pytest
from vislight_schlick import Schlick

from vislight.analysis.hardcases import bounded_error
from vislight.models import default_registry
from vislight.scene import Light, Scene
from vislight.testing import check_model


def _directions(count, seed=1, upper=True):
    """Random unit ``l`` and ``v`` (above the surface if ``upper``) about ``n = +z``."""
    rng = np.random.default_rng(seed)
    n = np.array([0.0, 0.0, 1.0])
    l, v = (rng.normal(size=(count, 3)) for _ in range(2))
    l, v = (a / np.linalg.norm(a, axis=1, keepdims=True) for a in (l, v))
    if upper:
        l[:, 2], v[:, 2] = np.abs(l[:, 2]), np.abs(v[:, 2])
    return n, l, v


def test_schlick_passes_vislight_checks(vislight_check_model):
    """The NumPy contract, reciprocity, the GPU hard cases and the scene cases, all extremes."""
    rows = vislight_check_model(Schlick)
    kinds = {r.kind for r in rows}
    assert {"numpy", "direction", "parameter", "geometry", "light", "reciprocity"} <= kinds


def test_numpy_contract_without_a_gpu():
    check_model(Schlick, kinds=("numpy", "claims"))


def test_found_through_its_entry_point():
    reg = default_registry()
    assert reg.get("schlick") is Schlick
    assert "schlick = vislight_schlick:Schlick" in reg.source("schlick")


def test_flat_lobe_closed_form():
    """At ``r = 1``: ``Z = 1``, ``G(c) = c``, so ``S = F(h.v) n.l / 4`` (above the fade)."""
    n, l, v = _directions(2000)
    keep = (l[:, 2] > 0.01) & (v[:, 2] > 0.01)
    n, l, v = n, l[keep], v[keep]
    _, s = Schlick.evaluate(n, l, v, {"roughness": 1.0, "f0": 0.3})
    h = (l + v) / np.linalg.norm(l + v, axis=1, keepdims=True)
    f = 0.3 + 0.7 * (1.0 - np.sum(h * v, -1)) ** 5
    assert np.allclose(s, f * l[:, 2] / 4.0, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("r", [0.01, 0.2, 1.0])
def test_the_distribution_is_normalised(r):
    """``integral Z(t) t dw = pi`` over the hemisphere of facet normals (midpoint rule in t)."""
    t = (np.arange(200000) + 0.5) / 200000
    z = r / (1.0 + (r - 1.0) * t * t) ** 2
    assert abs(2.0 * np.pi * np.mean(z * t) - np.pi) < 1e-6


def test_reciprocal_and_zero_below_the_horizons():
    n, l, v = _directions(3000, upper=False)
    p = {"roughness": 0.05, "f0": 0.9}
    _, s_lv = Schlick.evaluate(n, l, v, p)
    _, s_vl = Schlick.evaluate(n, v, l, p)
    cl, cv = l[:, 2], v[:, 2]
    lit = (cl > 0) & (cv > 0)
    assert np.allclose(s_lv[lit] / cl[lit], s_vl[lit] / cv[lit], rtol=1e-12)
    assert (s_lv[~lit] == 0).all() and (~lit).mean() > 0.5


def test_bounded_equals_the_textbook_formula_above_the_fade():
    err = bounded_error(Schlick)
    assert err["max_abs_bulk"] < 1e-12 and err["max_abs"] > 0  # the fade differs, only there


def test_peak_on_the_gpu_at_low_roughness(vislight_gpu):
    """The sharp lobe (``Z(1) = 1 / r``) and grazing views: GPU within 1e-3 relative."""
    n, l, v = _directions(4096, seed=2)
    v[:512] = l[:512] * [-1.0, -1.0, 1.0]  # mirror directions: n.h = 1, the peak
    v[512:1024, 2] = 1e-3  # grazing view
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    n, l, v = (a.astype(np.float32).astype(np.float64) for a in (n, l, v))
    for r in (0.01, 0.5):
        p = {"roughness": r, "f0": 0.5}
        _, s_gpu = vislight_gpu.evaluate(Schlick, n, l, v, p)
        _, s_np = Schlick.evaluate(n, l, v, p)
        assert np.allclose(s_gpu, s_np, rtol=1e-3, atol=1e-5)
        if r == 0.01:
            assert s_np[:512].max() > 10.0  # the peak was reached: F Z G / 4(...) with Z = 100


def test_renders_a_highlight_towards_the_light(vislight_renderer):
    """On a sphere lit from the camera, the brightest pixel is at the centre; registered by
    the fixture (this module names Schlick), no entry point needed."""
    scene = Scene.single(
        mesh="sphere",
        model="schlick",
        params={"roughness": 0.05, "f0": 1.0},
        lights=[Light("directional", direction=(0.0, 0.0, 1.0))],
        ambient=0.0,
        projection="ortho",
    )
    vislight_renderer.load(scene)
    img = vislight_renderer.render().linear
    assert np.isfinite(img).all()
    y, x = np.unravel_index(np.argmax(img[..., 0]), img.shape[:2])
    h, w = img.shape[:2]
    assert abs(y - h / 2) < 0.1 * h and abs(x - w / 2) < 0.1 * w
