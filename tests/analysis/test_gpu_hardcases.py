"""The hard-case catalogue on the GPU: exact inputs through the composed GLSL, and whole scenes.

* :class:`vislight.gpu_eval.GPUEvaluator` runs each model's composed
  ``vl_diffuse``/``vl_specular`` on float32 inputs chosen here; the NumPy
  reference is evaluated on the same rounded values.
* Geometry and light cases are rendered through VTK and compared per pixel.
* Hypothesis draws random unit vectors (mixed with the singular
  configurations) and parameter values from each model's schema.

Each built-in model's whole catalogue on the GPU (every direction case x every
parameter setting, the geometry and light cases) runs through
``vislight.testing.check_model`` in its own module, tests/models/test_<model>.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vislight.analysis import hardcases as hc
from vislight.analysis.check import check_directions
from vislight.models import FloatParam, LightingModel, default_registry
from vislight.models.glsl import dot, reflect, vl_pow
from vislight.models.lambert import Lambert

BUILTINS = [
    "lambert",
    "wrap",
    "oren-nayar",
    "minnaert",
    "phong",
    "blinn-phong",
    "ward",
    "cook-torrance",
    "blinn-phong-normalized",
]

pytestmark = pytest.mark.gpu


@pytest.fixture(scope="module")
def gpu():
    from vislight.render.gpu_eval import GPUEvaluator

    g = GPUEvaluator((128, 128))
    yield g
    g.close()


def test_inputs_reach_the_shader_exactly(gpu):
    rng = np.random.default_rng(0)
    n, l, v = (rng.normal(size=(20000, 3)).astype(np.float32) for _ in range(3))
    out = gpu.run("lambert", n, l, v, exprs=("n.x", "l.y", "v.z"))
    assert out.shape == (20000, 3)  # two renders of 128 x 128
    assert np.array_equal(out[:, 0], n[:, 0]) and np.array_equal(out[:, 1], l[:, 1])
    assert np.array_equal(out[:, 2], v[:, 2])


def test_compile_errors_are_reported(gpu):
    from vislight.render.shading import ShaderCompileError

    class Broken(LightingModel):
        name = "broken-gpu-eval-test"
        terms = ("diffuse",)
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) {\n  return undeclared_thing;\n}\n"

        def diffuse(self, n, l, v, p):
            return np.zeros(np.shape(n)[:-1])

    with pytest.raises(ShaderCompileError) as err:
        gpu.evaluate(Broken, [0, 0, 1], [0, 0, 1], [0, 0, 1])
    assert any("broken-gpu-eval-test line 2" in e for e in err.value.entries)


class CutOffPhong(LightingModel):
    """The pre-hardening Phong (hard n.l > 0 cut-off), GLSL and NumPy."""

    name = "cut-off-phong-gpu-test"
    terms = ("specular",)
    diffuse_model = Lambert
    params = (FloatParam("shininess", 1.0, 0.0, 10000.0),)
    glsl = """\
float vl_specular(vec3 n, vec3 l, vec3 v) {
  if (dot(n, l) <= 0.0) return 0.0;
  return vl_pow(max(dot(v, reflect(-l, n)), 0.0), u_shininess);
}
"""

    def specular(self, n, l, v, p):
        s = vl_pow(np.maximum(dot(v, reflect(-l, n)), 0.0), p["shininess"])
        return np.where(dot(n, l) > 0.0, s, 0.0)


def test_terminator_sweep_on_the_gpu(gpu):
    """The unguarded Phong jumps at the terminator on the GPU; the built-in one does not."""
    t = np.linspace(-0.01, 0.01, 2001)
    n = np.array([0.0, 0.0, 1.0])
    l = np.stack([np.cos(t), np.zeros_like(t), np.sin(t)], axis=-1)
    v = np.array([-1.0, 0.0, 1.0]) / np.sqrt(2.0)
    _, old = gpu.evaluate(CutOffPhong, n, l, v)
    _, new = gpu.evaluate("phong", n, l, v, {"shininess": 1.0})
    assert np.max(np.abs(np.diff(old))) > 0.5
    assert np.max(np.abs(np.diff(new))) < 0.01
    assert new[t <= 0].max() == 0.0 and new[-1] == pytest.approx(old[-1], rel=1e-3)
    with pytest.raises(AssertionError):  # and the catalogue check says so
        rows, _ = check_directions(
            CutOffPhong, gpu, settings=[("defaults", {})], cases=["grazing-light"]
        )
        assert all(r.ok for r in rows)


# ----------------------------------------------------------------------
# Property-based: random directions and parameter values, float32 as the GPU computes
def _param_values(model):
    strategies = {}
    for p in model.all_params():
        if p.type == "float":
            strategies[p.name] = st.floats(p.min, p.max, allow_nan=False)
        elif p.type == "int":
            strategies[p.name] = st.integers(int(p.min), int(p.max))
        elif p.type == "bool":
            strategies[p.name] = st.booleans()
        elif p.type == "choice":
            strategies[p.name] = st.sampled_from(p.choices)
        elif p.type == "color":
            hi = p.max if p.max is not None else 100.0
            strategies[p.name] = st.tuples(*[st.floats(0.0, hi, allow_nan=False)] * 3)
    return st.fixed_dictionaries(strategies)


_SPECIAL = ("random", "l=-v", "l=v", "l=n", "v=n", "grazing-l", "grazing-v", "below")


@st.composite
def _directions(draw):
    """256 triples: random unit vectors, each tied to one singular configuration by a drawn rule."""
    seed = draw(st.integers(0, 2**32 - 1))
    rules = draw(st.lists(st.sampled_from(_SPECIAL), min_size=1, max_size=4))
    tiny = draw(st.sampled_from([0.0, 1e-7, -1e-7, 1e-4, 0.01]))
    rng = np.random.default_rng(seed)
    n, l, v = (rng.normal(size=(256, 3)) for _ in range(3))
    n, l, v = (a / np.linalg.norm(a, axis=1, keepdims=True) for a in (n, l, v))
    k = len(rules)
    for i in range(256):
        rule = rules[i % k]
        if rule == "l=-v":
            l[i] = -v[i]
        elif rule == "l=v":
            l[i] = v[i]
        elif rule == "l=n":
            l[i] = n[i]
        elif rule == "v=n":
            v[i] = n[i]
        elif rule in ("grazing-l", "grazing-v"):
            a = l if rule == "grazing-l" else v
            t = a[i] - dot(a[i], n[i]) * n[i]
            t /= np.linalg.norm(t)
            a[i] = t + tiny * n[i]
            a[i] /= np.linalg.norm(a[i])
        elif rule == "below":
            l[i] = l[i] - 2 * max(dot(l[i], n[i]), 0.0) * n[i]
    return tuple(a.astype(np.float32) for a in (n, l, v))


@pytest.mark.parametrize("name", BUILTINS)
def test_property_random_directions_and_values(gpu, name):
    model = default_registry().get(name)

    @settings(
        max_examples=12,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )
    @given(dirs=_directions(), values=_param_values(model))
    def prop(dirs, values):
        n, l, v = (a.astype(np.float64) for a in dirs)
        ref = model.evaluate(n, l, v, values)
        sens = hc.perturbation_sensitivity(model, n, l, v, values)
        got = gpu.evaluate(model, *dirs, values)
        for r, g, s in zip(ref, got, sens):
            assert np.isfinite(r).all() and np.isfinite(g).all()
            assert (r >= 0).all() and (g >= 0).all()
            bad = np.abs(g - r) > hc.allowed_difference(r, s)
            assert not bad.any(), (values, g[bad][:3], r[bad][:3])

    prop()
