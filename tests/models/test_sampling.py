"""vislight.models.sampling: every built-in sampler's density integrates to (at most) 1, matches
the histogram of its draws (chi-square, as Mitsuba 3's test suite), never gives NaN (and the
checks fail samplers that do not), and the GPU draws what NumPy draws; the declaration is
checked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.models import get_model
from vislight.models.lambert import Lambert
from vislight.models.sampling import Sampling, check_sampler
from vislight.models.schema import SchemaError

#: (model, parameters): every built-in sampler, narrow and wide lobes.
SAMPLERS = [
    ("phong", {"shininess": 30.0}),
    ("phong", {"shininess": 0.0}),
    ("blinn-phong", {"shininess": 40.0}),
    ("blinn-phong-normalized", {"shininess": 200.0}),
    ("ward", {"alpha": 0.15}),
    ("cook-torrance", {"alpha": 0.1}),
    ("cook-torrance", {"alpha": 0.6}),
    ("cook-torrance", {"alpha": 0.2, "distribution": "beckmann"}),
    ("measured", {"material": "gold-metallic-paint"}),
    ("measured", {"material": "alum-bronze"}),
]
IDS = [f"{m}-{'-'.join(str(x) for x in p.values())}" for m, p in SAMPLERS]
N = np.array([0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def gpu_evaluator():
    from vislight.render.gpu_eval import GPUEvaluator

    with GPUEvaluator((16, 16)) as ev:
        yield ev


def view(theta: float) -> np.ndarray:
    return np.array([math.sin(theta), 0.0, math.cos(theta)])


@pytest.mark.parametrize(("name", "params"), SAMPLERS, ids=IDS)
def test_every_builtin_sampler_passes_the_checks(name, params):
    """Its density integrates to the share of draws that are directions (1 at normal
    incidence), matches the histogram of its draws (chi-square), and nothing is NaN
    (:func:`vislight.models.sampling.check_sampler`)."""
    assert check_sampler(get_model(name), params, draws=100_000) == []


def test_the_checks_fail_a_wrong_density_and_a_wrong_sampler():
    ct = get_model("cook-torrance")

    class Scaled(ct):
        name = "scaled-density"

        def sample_pdf(self, n, v, l, p):
            return 1.5 * super().sample_pdf(n, v, l, p)

    assert any("integrates to" in x for x in check_sampler(Scaled, {"alpha": 0.3}))

    class Mismatched(ct):
        name = "mismatched-sampler"

        def sample(self, n, v, xi, p):  # draws a rougher lobe than its density says
            return super().sample(n, v, xi, {**p, "alpha": 1.3 * p["alpha"]})

    assert any("histogram" in x for x in check_sampler(Mismatched, {"alpha": 0.3}))

    class Nan(ct):
        name = "nan-density"

        def sample_pdf(self, n, v, l, p):
            out = super().sample_pdf(n, v, l, p)
            return np.where(out > 0, out, np.nan)

    assert check_sampler(Nan, {"alpha": 0.3})


@pytest.mark.gpu
@pytest.mark.parametrize(
    ("name", "params"),
    [SAMPLERS[0], SAMPLERS[2], SAMPLERS[4], SAMPLERS[5], SAMPLERS[7], SAMPLERS[8]],
    ids=["phong", "blinn-phong", "ward", "ggx", "beckmann", "measured"],
)
def test_the_glsl_sampler_draws_what_numpy_draws(gpu_evaluator, name, params):
    m = get_model(name)
    p = m.resolve(params)
    rng = np.random.default_rng(3)
    xi = np.concatenate([rng.random((60, 2)), [[0.0, 0.0], [0.999, 0.5], [0.5, 0.999]]])
    theta = rng.uniform(0.0, 1.45, len(xi))
    phi = rng.uniform(0, 2 * math.pi, len(xi))
    v = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
    n = np.broadcast_to(N, v.shape)
    v32 = v.astype(np.float32).astype(np.float64)
    x32 = xi.astype(np.float32).astype(np.float64)
    lxi = np.concatenate([xi, np.zeros((len(xi), 1))], -1)
    gpu = gpu_evaluator.run(m, n, lxi, v32, params,
                            ["vl_sample(n, v, l.xy).x", "vl_sample(n, v, l.xy).y",
                             "vl_sample(n, v, l.xy).z"])  # fmt: skip
    want = m().sample(n, v32, x32, p)
    assert np.abs(gpu - want).max() < 2e-3
    pdf_gpu = gpu_evaluator.run(m, n, want, v32, params, ["vl_sample_pdf(n, v, l)"])[..., 0]
    pdf = m().sample_pdf(n, v32, want, p)
    assert np.allclose(pdf_gpu, pdf, rtol=2e-3, atol=1e-4)


def test_a_bad_declaration_is_refused_with_the_model_named():
    glsl = "vec3 vl_sample(vec3 n, vec3 v, vec2 xi) { return n; }\n"
    with pytest.raises(SchemaError, match="'bad-sampler'.*vl_sample_pdf"):

        class Bad(Lambert):  # noqa: F841
            name = "bad-sampler"
            sampling = Sampling("diffuse", glsl)

    with pytest.raises(SchemaError, match="'bad-term'.*sampling.term"):

        class BadTerm(Lambert):  # noqa: F841
            name = "bad-term"
            sampling = Sampling("specular", glsl)

    ok = glsl + "float vl_sample_pdf(vec3 n, vec3 v, vec3 l) { return 0.0; }\n"
    with pytest.raises(SchemaError, match="no NumPy method 'sample'"):

        class NoTwin(Lambert):  # noqa: F841
            name = "no-twin"
            sampling = Sampling("diffuse", ok)

    with pytest.raises(SchemaError, match="share"):

        class BadShare(Lambert):  # noqa: F841
            name = "bad-share"
            sampling = Sampling("diffuse", ok, share=0.0)
