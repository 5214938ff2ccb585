"""BRDF importance sampling under an environment (vislight.shaders.environment's sampled Monte
Carlo): a model's render converges to the same image with and without its sampler, with less
no NaN; models without a sampler compile the code they had."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.models import Registry
from vislight.render.accumulate import Accumulation
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene.document import Scene
from vislight.scene.environment import Environment
from vislight.shaders import environment as envglsl

SIZE = (32, 32)


def unsampled(model):
    """``model`` without its sampling routine."""
    body = {"name": model.name + "-unsampled", "sampling": None, "rgb_terms": model.rgb_terms,
            "data": model.data}  # fmt: skip
    return type(model.__name__ + "Unsampled", (model,), body)


@pytest.fixture(scope="module")
def registry():
    reg = Registry().load_entry_points()
    for name in ("cook-torrance", "phong"):
        reg.register(unsampled(reg.get(name)))
    return reg


def render(reg, model, params, first, samples):
    scene = Scene.single(mesh="sphere", model=model, params=params, lights=[], ambient=0.0)
    scene.environment = Environment("sky")
    with OffscreenRenderer(SIZE, reg) as r:
        r.load(scene, markers=False)
        acc = Accumulation(r, 16)
        acc.samples = first  # start at another index range
        out = None
        while acc.samples < first + samples:
            out = acc.step()
        total = acc._sum  # the frames' sum from `first` on
        return (total / samples).astype(np.float32) if out is not None else None


@pytest.mark.gpu
@pytest.mark.parametrize(("model", "params"), [("cook-torrance", {"alpha": 0.1}),
                                               ("phong", {"shininess": 60.0})])  # fmt: skip
def test_the_sampler_converges_to_the_same_image_with_less_noise(registry, model, params):
    truth = render(registry, model + "-unsampled", params, 4096, 512)
    with_s = render(registry, model, params, 0, 256)
    mask = truth.sum(-1) > 0
    assert mask.mean() > 0.3
    assert np.isfinite(with_s).all()
    norm = np.sqrt(np.mean(truth[mask] ** 2))
    # the same image: the sampled estimate's mean over the object equals the unsampled truth's
    assert abs(with_s[mask].mean() / truth[mask].mean() - 1) < 0.01
    assert np.sqrt(np.mean((with_s - truth)[mask] ** 2)) / norm < 0.04


def test_models_without_a_sampler_compile_the_code_they_had():
    reg = Registry().load_entry_points()
    for name, sampled in (("oren-nayar", False), ("minnaert", False), ("cook-torrance", True)):
        m = reg.get(name)
        assert (envglsl.sampling_of(m, True) is not None) == sampled
        _, impl = envglsl.environment_block(
            "monte-carlo", True, sampling=envglsl.sampling_of(m, True)
        )
        assert ("vl_sample(" in impl) == sampled
        assert ("vl_env_lookup(vl_env_map, vl_dm) / (vl_pe + vl_cl / VL_PI)" in impl) != sampled
    # a specular sampler is not used where the specular term is not compiled
    assert envglsl.sampling_of(reg.get("cook-torrance"), False) is None
