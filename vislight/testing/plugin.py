"""The pytest plugin of :mod:`vislight.testing`: fixtures for model plugin authors.

Registered through the entry-point group ``pytest11`` (name ``vislight``), so
the fixtures are available in every test run where vislight is installed
(``-p no:vislight`` turns them off). The OpenGL contexts are made on first
use and kept for the session.

``vislight_check_model``
    :func:`vislight.testing.check_model` using the session's GPU evaluator
    and scene renderer: ``vislight_check_model(MyModel)``.
``vislight_gpu``
    A :class:`vislight.render.gpu_eval.GPUEvaluator` (128 x 128 samples per
    render): ``vislight_gpu.evaluate(MyModel, n, l, v, values) -> (D, S)``.
``vislight_renderer``
    A 160 x 160 :class:`vislight.render.offscreen.OffscreenRenderer` on the
    process-wide registry (entry points and :func:`vislight.models.register`):
    ``vislight_renderer.load(Scene.single(mesh="sphere", model="toon"))``, then
    ``vislight_renderer.render()``.
"""

from __future__ import annotations

import functools

import pytest

from vislight.models import Registry
from vislight.render.gpu_eval import GPUEvaluator
from vislight.render.offscreen import OffscreenRenderer
from vislight.testing.kit import GPU_SIZE, KINDS, SCENE_SIZE, check_model

#: Size of :func:`vislight_renderer`'s images.
RENDERER_SIZE = (160, 160)


@pytest.fixture(scope="session")
def vislight_gpu():
    """A GPU evaluator of composed model GLSL on exact inputs, for the session."""
    with GPUEvaluator(GPU_SIZE) as gpu:
        yield gpu


@pytest.fixture(scope="session")
def vislight_renderer():
    """An off-screen renderer (160 x 160, float read-back) of registered models, for the session."""
    with OffscreenRenderer(RENDERER_SIZE) as renderer:
        yield renderer


@pytest.fixture(scope="session")
def vislight_scene_renderer():
    """The small renderer of ``check_model``'s scene cases (own registry), for the session."""
    with OffscreenRenderer(SCENE_SIZE, Registry()) as renderer:
        yield renderer


@pytest.fixture
def vislight_check_model(request):
    """:func:`vislight.testing.check_model` on the session's GPU evaluator and scene renderer.

    The GPU evaluator and renderer are made only for the kinds that need them.
    """

    @functools.wraps(check_model)
    def check(model, **kwargs):
        __tracebackhide__ = True
        kinds = tuple(kwargs.get("kinds", KINDS))
        if kwargs.get("gpu") is None and ("direction" in kinds or "parameter" in kinds):
            kwargs["gpu"] = request.getfixturevalue("vislight_gpu")
        if kwargs.get("renderer") is None and ("geometry" in kinds or "light" in kinds):
            kwargs["renderer"] = request.getfixturevalue("vislight_scene_renderer")
        return check_model(model, **kwargs)

    return check
