"""vislight.models.sampling: every built-in sampler's density integrates to (at most) 1, matches
the histogram of its draws (chi-square, as Mitsuba 3's test suite), never gives NaN, and the GPU
draws what NumPy draws; the declaration is checked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vislight.models import get_model
from vislight.models.lambert import Lambert
from vislight.models.sampling import Sampling, mixture_pdf, mixture_sample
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


def sphere_grid(rows: int = 400):
    """Midpoint directions over the sphere (in cos theta, phi) and their solid angles."""
    c = 1.0 - (np.arange(2 * rows) + 0.5) / rows  # cos theta in (-1, 1), equal areas
    ph = (np.arange(2 * rows) + 0.5) / (2 * rows) * 2 * math.pi
    cc, pp = np.meshgrid(c, ph, indexing="ij")
    s = np.sqrt(1 - cc * cc)
    d = np.stack([s * np.cos(pp), s * np.sin(pp), cc], -1).reshape(-1, 3)
    return d, (1.0 / rows) * (2 * math.pi / (2 * rows))


def chi2_p(stat: float, dof: int) -> float:
    """Upper tail of the chi-square distribution (Wilson-Hilferty)."""
    z = ((stat / dof) ** (1 / 3) - (1 - 2 / (9 * dof))) / math.sqrt(2 / (9 * dof))
    return 0.5 * math.erfc(z / math.sqrt(2))


@pytest.mark.parametrize(("name", "params"), SAMPLERS, ids=IDS)
def test_the_density_integrates_to_the_share_of_draws_that_are_directions(name, params):
    m = get_model(name)
    p = m.resolve(params)
    d, dw = sphere_grid()
    rng = np.random.default_rng(1)
    for theta in (0.0, 0.7, 1.35):
        v = view(theta)
        pdf = m().sample_pdf(N, v, d, p)
        assert np.isfinite(pdf).all() and (pdf >= 0).all()
        total = float(pdf.sum() * dw)
        draws = m().sample(N, v, rng.random((40000, 2)), p)
        valid = float((np.linalg.norm(draws, axis=-1) > 0.5).mean())
        assert total == pytest.approx(valid, abs=0.02), (theta, total, valid)
        if theta == 0.0:  # at normal incidence every draw is a direction
            assert total == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize(("name", "params"), SAMPLERS, ids=IDS)
def test_the_histogram_of_draws_matches_the_density(name, params):
    """Chi-square over a 16 x 32 grid in (cos theta, phi) of the hemisphere above the normal
    (what the environment uses; below it, near ``l = -v``, the half-vector densities are
    too steep for the quadrature) (bins whose expected
    count is below 5 pooled), as Mitsuba 3's ``ChiSquareTest``; the density integrated per bin
    on a finer grid (32 x 12 points a bin)."""
    m = get_model(name)
    p = m.resolve(params)
    rows, cols, kr, kc = 16, 32, 32, 12
    rng = np.random.default_rng(2)
    for theta in (0.4, 1.2):
        v = view(theta)
        count = 200_000
        draws = m().sample(N, v, rng.random((count, 2)), p)
        ok = (np.linalg.norm(draws, axis=-1) > 0.5) & (draws[:, 2] > 0)
        dd = draws[ok]
        ci = np.clip(((1 - dd[:, 2]) * rows).astype(int), 0, rows - 1)
        pi = np.clip((np.arctan2(dd[:, 1], dd[:, 0]) % (2 * math.pi)) / (2 * math.pi) * cols, 0,
                     cols - 1).astype(int)  # fmt: skip
        observed = np.bincount(ci * cols + pi, minlength=rows * cols).astype(float)
        fr, fc = rows * kr, cols * kc
        c = 1 - (np.arange(fr) + 0.5) / fr
        ph = (np.arange(fc) + 0.5) / fc * 2 * math.pi
        cc, pp = np.meshgrid(c, ph, indexing="ij")
        s = np.sqrt(1 - cc * cc)
        d = np.stack([s * np.cos(pp), s * np.sin(pp), cc], -1)
        dens = (
            m().sample_pdf(N, v, d.reshape(-1, 3), p).reshape(fr, fc)
            * (1 / fr)
            * (2 * math.pi / fc)
        )
        expected = dens.reshape(rows, kr, cols, kc).sum(axis=(1, 3)).reshape(-1) * count
        order = np.argsort(expected)
        small = np.cumsum(expected[order]) < 5 * 5
        pool = order[small]
        keep = order[~small]
        keep = keep[expected[keep] >= 5]
        stat = float(((observed[keep] - expected[keep]) ** 2 / expected[keep]).sum())
        e_pool, o_pool = expected[pool].sum(), observed[pool].sum()
        if e_pool > 0:
            stat += (o_pool - e_pool) ** 2 / e_pool
        # draws where the density has no mass are a failure by themselves
        assert observed[expected < 1e-9 * count].sum() <= 1e-4 * count
        dof = len(keep)
        assert chi2_p(stat, dof) > 1e-3, (theta, stat, dof)


@pytest.mark.parametrize(("name", "params"), SAMPLERS, ids=IDS)
def test_no_nan_anywhere(name, params):
    """Grazing and back-facing views, ``l = -v``, ``xi`` at its ends: finite directions and
    densities (0 where nothing is drawn), as the environment's mixture."""
    m = get_model(name)
    p = m.resolve(params)
    v = np.array([view(t) for t in (0.0, 1.5707, 1.5708, 2.0, math.pi)])
    xi = np.array([[0.0, 0.0], [1 - 1e-12, 0.5], [0.5, 1 - 1e-12], [1e-12, 0.25], [0.3, 0.7]])
    for x in xi:
        d = m().sample(N, v, np.broadcast_to(x, (len(v), 2)), p)
        assert np.isfinite(d).all()
        for l in (d, -v, v, np.broadcast_to(N, v.shape)):
            pdf = m().sample_pdf(N, v, l, p)
            assert np.isfinite(pdf).all() and (pdf >= 0).all()
            mix = mixture_pdf(m, N, v, l, p)
            assert np.isfinite(mix).all()
        assert np.isfinite(mixture_sample(m, N, v, np.broadcast_to(x, (len(v), 2)), p)).all()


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
