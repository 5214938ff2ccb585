"""The toon model's tests, written with vislight's kit for plugin authors (vislight.testing).

``pip install ./examples/vislight-toon`` (or put it on ``PYTHONPATH`` with its
entry point), then ``pytest examples/vislight-toon``. The fixtures
``vislight_check_model``, ``vislight_gpu`` and ``vislight_renderer`` come from
vislight's pytest plugin; they need OpenGL (EGL or a display).
"""

from __future__ import annotations

import numpy as np
import pytest
from vislight_toon import Toon

from vislight.models import default_registry
from vislight.scene import Light, Scene
from vislight.testing import check_model


def test_toon_passes_vislight_checks(vislight_check_model):
    """The NumPy contract, the GPU hard cases and the scene cases, all parameter extremes.

    Cel shading is discontinuous by design: the checks report its steps but do
    not fail them.
    """
    rows = vislight_check_model(Toon, discontinuous=True)
    assert {r.kind for r in rows} == {"numpy", "direction", "parameter", "geometry", "light"}


def test_numpy_contract_without_a_gpu():
    check_model(Toon, kinds=("numpy", "claims"))


def test_found_through_its_entry_point():
    reg = default_registry()
    assert reg.get("toon") is Toon
    assert "toon = vislight_toon:Toon" in reg.source("toon")


def _directions(count, seed=1):
    rng = np.random.default_rng(seed)
    n = np.array([0.0, 0.0, 1.0])
    l, v = (rng.normal(size=(count, 3)) for _ in range(2))
    l, v = (a / np.linalg.norm(a, axis=1, keepdims=True) for a in (l, v))
    return n, l, v


@pytest.mark.parametrize("bands", [1, 2, 3, 16])
def test_diffuse_takes_only_band_values(bands):
    n, l, v = _directions(5000)
    d, _ = Toon.evaluate(n, l, v, {"bands": bands})
    k = d * bands
    assert np.allclose(k, np.round(k)) and set(np.round(k).astype(int)) == set(range(bands + 1))


def test_highlight_on_the_gpu(vislight_gpu):
    """The hard highlight on the GPU equals the NumPy one, and there is none at spot_size = 0."""
    n, l, v = _directions(4096, seed=2)
    for spot in (0.0, 0.02, 0.5):
        _, s_gpu = vislight_gpu.evaluate(Toon, n, l, v, {"spot_size": spot})
        _, s_np = Toon.evaluate(n, l, v, {"spot_size": spot})
        assert np.mean(s_gpu != s_np) < 1e-3
        assert (spot == 0.0) == (s_gpu.max() == 0.0)


def test_renders_flat_tones(vislight_renderer):
    scene = Scene.single(
        mesh="sphere",
        model="toon",
        params={"bands": 2, "spot_size": 0.0},
        lights=[Light("directional", direction=(0.3, 0.4, 0.87))],
        ambient=0.0,
        projection="ortho",
    )
    vislight_renderer.load(scene)
    img = vislight_renderer.render().linear
    lit = img[img.max(axis=2) > 0][:, 0]
    assert np.isfinite(img).all() and lit.size > 1000
    # two bands of kd = 0.8: 0.4 and 0.8, a few pixels in between along the band edge
    assert np.mean(np.isclose(lit, 0.4, atol=1e-3) | np.isclose(lit, 0.8, atol=1e-3)) > 0.97
