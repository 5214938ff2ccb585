"""The GLSL prelude's helpers equal their NumPy twins on the GPU (exact float32 inputs)."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models import default_registry, glsl


@pytest.fixture(scope="module")
def evaluator():
    from vislight.render.gpu_eval import GPUEvaluator

    with GPUEvaluator((64, 64)) as ev:
        yield ev


def _inputs(k=600, seed=5):
    rng = np.random.default_rng(seed)

    def unit(a):
        return a / np.linalg.norm(a, axis=-1, keepdims=True)

    n, l, v = (unit(rng.normal(size=(k, 3))) for _ in range(3))
    l[:100] = unit(
        l[:100] - n[:100] * ((l[:100] * n[:100]).sum(-1, keepdims=True) - 1e-3)
    )  # grazing
    v[100:150] = -l[100:150]  # l + v = 0
    n[150:160] = (0.0, 1.0, 0.0)  # along the tangent axis
    return tuple(a.astype(np.float32).astype(np.float64) for a in (n, l, v))


def test_half_vector_frame(evaluator):
    n, l, v = _inputs()
    lam = default_registry().get("lambert")
    got = evaluator.run(
        lam,
        n,
        l,
        v,
        exprs=[
            "vl_half(n, l, v).w",
            "vl_half(n, l, v).cl",
            "dot(vl_half(n, l, v).h, vec3(0.3, -0.5, 0.8))",
        ],
    )
    cl, cv, w, h = glsl.half(n, l, v)
    assert (w > 0).mean() > 0.2 and (w == 0).mean() > 0.2  # both branches are exercised
    assert np.abs(got[..., 0] - w).max() < 1e-5 and np.abs(got[..., 1] - cl).max() < 1e-6
    lit = (
        w > 0
    )  # h where the lobe is evaluated (elsewhere the GPU gives n, NumPy l + v normalised or n)
    assert np.abs(got[lit, 2] - h[lit] @ np.array([0.3, -0.5, 0.8])).max() < 1e-5


def test_tangent(evaluator):
    n, l, v = _inputs()
    lam = default_registry().get("lambert")
    got = evaluator.run(
        lam, n, l, v, exprs=[f"vl_tangent(n, vec3(0.0, 1.0, 0.0)).{c}" for c in "xyz"]
    )
    assert np.abs(got - glsl.tangent(n, (0.0, 1.0, 0.0))).max() < 1e-5


def test_horizon_and_lobe(evaluator):
    n, l, v = _inputs()
    lam = default_registry().get("lambert")
    got = evaluator.run(
        lam,
        n,
        l,
        v,
        exprs=["vl_horizon(dot(n, l))", "vl_lobe(dot(n, l), 0.4)", "vl_lobe(dot(n, v), 30.0)"],
    )
    cl, cv = glsl.dot(n, l), glsl.dot(n, v)
    assert np.abs(got[..., 0] - glsl.horizon(cl)).max() < 1e-5
    assert np.abs(got[..., 1] - glsl.lobe(cl, 0.4)).max() < 1e-5
    assert np.abs(got[..., 2] - glsl.lobe(cv, 30.0)).max() < 1e-5
