"""The GLSL prelude's helpers equal their NumPy twins on the GPU, everywhere.

Each helper of :data:`vislight.models.glsl.PRELUDE` is evaluated on the GPU
(:class:`~vislight.render.gpu_eval.GPUEvaluator`, exact float32 inputs) and by
its NumPy twin of the same name in :mod:`vislight.models.glsl` on the same
inputs: cosines below, at and above 0, grazing light, ``l + v = 0``, zero
vectors and normals along the tangent axis. No region is left out.
"""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models import default_registry, glsl


@pytest.fixture(scope="module")
def evaluator():
    from vislight.render.gpu_eval import GPUEvaluator

    with GPUEvaluator((64, 64)) as ev:
        yield ev


def _unit(a):
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _inputs(k=800, seed=5):
    """``(n, l, v)`` float32-exact: random, and the edge cases of the helpers."""
    rng = np.random.default_rng(seed)
    n, l, v = (_unit(rng.normal(size=(k, 3))) for _ in range(3))
    l[:100] = _unit(
        l[:100] - n[:100] * ((l[:100] * n[:100]).sum(-1, keepdims=True) - 1e-3)
    )  # grazing light, n.l about 1e-3 (inside the horizon fade)
    v[100:150] = -l[100:150]  # l + v = 0: the half vector's fallback
    n[150:160] = (0.0, 1.0, 0.0)  # along the tangent axis: vl_tangent's fallback
    n[160:170] = (1.0, 0.0, 0.0)  # along the tangent's first fallback axis
    n[170:190], l[170:180], v[180:190] = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    v[190:200] = l[190:200]  # l = v: h = l
    l[200:210] = n[200:210]  # l = n
    v[210:260] = _unit(v[210:260] - n[210:260] * ((v[210:260] * n[210:260]).sum(-1)[:, None]))
    v[210:260] = _unit(v[210:260] - 1e-3 * n[210:260])  # grazing view from just below
    n, l, v = (a.astype(np.float32).astype(np.float64) for a in (n, l, v))
    cl, cv = glsl.dot(n, l), glsl.dot(n, v)
    # every branch is exercised: cosines < 0, = 0, in the fade, > the fade
    for c in (cl, cv):
        assert (c < 0).mean() > 0.2 and (c == 0).sum() >= 10 and (c > glsl.HORIZON).mean() > 0.2
    assert ((0 < cl) & (cl < glsl.HORIZON)).sum() >= 50
    return n, l, v


_A = np.array([0.3, -0.5, 0.8])

#: name -> (GLSL expressions, their NumPy twins as one function of (n, l, v) -> (..., k), tol)
CASES = {
    "vl_half.cl-cv-w": (
        ["vl_half(n, l, v).cl", "vl_half(n, l, v).cv", "vl_half(n, l, v).w"],
        lambda n, l, v: np.stack(glsl.vl_half(n, l, v)[:3], -1),
        1e-5,
    ),
    "vl_half.h": (
        [f"vl_half(n, l, v).h.{c}" for c in "xyz"],
        lambda n, l, v: glsl.vl_half(n, l, v).h,
        1e-5,
    ),
    "vl_safe_normalize": (
        [
            "dot(vl_safe_normalize(l + v, n), vec3(0.3, -0.5, 0.8))",
            "dot(vl_safe_normalize(n - n, l), vec3(0.3, -0.5, 0.8))",  # the zero vector
            "vl_safe_normalize(3.0 * v, n).z",
        ],
        lambda n, l, v: np.stack(
            [
                glsl.dot(glsl.vl_safe_normalize(l + v, n), _A),
                glsl.dot(glsl.vl_safe_normalize(n - n, l), _A),
                glsl.vl_safe_normalize(3.0 * v, n)[..., 2],
            ],
            -1,
        ),
        1e-5,
    ),
    "vl_horizon": (
        ["vl_horizon(dot(n, l))", "vl_horizon(dot(n, v))", "vl_horizon(-dot(n, l))"],
        lambda n, l, v: np.stack(
            [
                glsl.vl_horizon(glsl.dot(n, l)),
                glsl.vl_horizon(glsl.dot(n, v)),
                glsl.vl_horizon(-glsl.dot(n, l)),
            ],
            -1,
        ),
        1e-5,
    ),
    "vl_lobe": (
        ["vl_lobe(dot(n, l), 0.4)", "vl_lobe(dot(n, v), 30.0)", "vl_lobe(dot(n, l), 0.0)"],
        lambda n, l, v: np.stack(
            [
                glsl.vl_lobe(glsl.dot(n, l), 0.4),
                glsl.vl_lobe(glsl.dot(n, v), 30.0),
                glsl.vl_lobe(glsl.dot(n, l), 0.0),
            ],
            -1,
        ),
        1e-5,
    ),
    "vl_pow": (
        ["vl_pow(dot(n, l), 0.0)", "vl_pow(dot(n, v), 0.5)", "vl_pow(dot(n, l), 3.0)"],
        lambda n, l, v: np.stack(
            [
                glsl.vl_pow(glsl.dot(n, l), 0.0),
                glsl.vl_pow(glsl.dot(n, v), 0.5),
                glsl.vl_pow(glsl.dot(n, l), 3.0),
            ],
            -1,
        ),
        1e-5,
    ),
    "vl_tangent": (
        [f"vl_tangent(n, vec3(0.0, 1.0, 0.0)).{c}" for c in "xyz"],
        lambda n, l, v: glsl.vl_tangent(n, (0.0, 1.0, 0.0)),
        1e-5,
    ),
    "vl_tangent-along-l": (
        [f"vl_tangent(n, l).{c}" for c in "xyz"],
        lambda n, l, v: glsl.vl_tangent(n, l),
        1e-4,  # the rounding of axis - n (n.axis) is relative to a short remainder at l ~ n
    ),
    "reflect-dot": (
        [f"reflect(-l, n).{c}" for c in "xyz"],
        lambda n, l, v: glsl.reflect(-l, n),
        1e-5,
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_helper_equals_its_numpy_twin_everywhere(evaluator, case):
    exprs, twin, tol = CASES[case]
    n, l, v = _inputs()
    got = evaluator.run(default_registry().get("lambert"), n, l, v, exprs=exprs)
    want = twin(n, l, v)
    err = np.abs(got - want)
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() < tol, (
        f"{case}: GPU {got[worst]:.7g} against NumPy {want[worst]:.7g} for {exprs[worst[1]]} "
        f"at n={n[worst[0]]}, l={l[worst[0]]}, v={v[worst[0]]}"
    )


def test_vl_pow_at_zero(evaluator):
    """``0^0 = 1`` and ``0^e = 0`` for ``e > 0`` and ``e < 0``, on both sides."""
    n, l, v = _inputs()
    got = evaluator.run(
        "lambert", n, l, v, exprs=["vl_pow(0.0, 0.0)", "vl_pow(0.0, 2.0)", "vl_pow(0.0, -1.0)"]
    )
    assert (got == [1.0, 0.0, 0.0]).all()
    assert glsl.vl_pow(0.0, np.array([0.0, 2.0, -1.0])).tolist() == [1.0, 0.0, 0.0]


def test_old_names_are_the_twins():
    """Plugins written against the names without ``vl_`` keep working."""
    assert glsl.half is glsl.vl_half and glsl.horizon is glsl.vl_horizon
    assert glsl.lobe is glsl.vl_lobe and glsl.safe_normalize is glsl.vl_safe_normalize
    assert glsl.tangent is glsl.vl_tangent
    cl, cv, w, h = glsl.half(np.array([0.0, 0.0, 1.0]), _unit(np.array([1.0, 0, 1])), _A / 1.0)
    assert h.shape == (3,) and float(w) == 1.0
