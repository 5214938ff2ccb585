"""The pytest plugin of :mod:`vislight.testing`: fixtures for model plugin authors.

Registered through the entry-point group ``pytest11`` (name ``vislight``), so the fixtures
are available in every test run where vislight is installed (``-p no:vislight`` turns them
off); nothing to import or list in a ``conftest.py``. The OpenGL contexts are made on first
use and kept for the session; they need OpenGL (EGL, or a display such as Xvfb).

``vislight_check_model``
    :func:`vislight.testing.check_model` on the session's GPU evaluator and scene renderer:
    ``vislight_check_model(MyModel)``, the same keywords (``kinds=``, ``discontinuous=``...).
``vislight_gpu``
    A :class:`vislight.render.gpu_eval.GPUEvaluator` (128 x 128 samples per render):
    ``vislight_gpu.evaluate(MyModel, n, l, v, values) -> (D, S)``; needs no registration.
``vislight_renderer``
    A 160 x 160 :class:`vislight.render.offscreen.OffscreenRenderer` on the process-wide
    registry, with the test's models registered (see below):
    ``vislight_renderer.load(Scene.single(mesh="sphere", model="my-model"))``, then
    ``vislight_renderer.render()``.
``vislight_scene_renderer``
    The 48 x 48 renderer of ``check_model``'s scene cases, on a registry of its own that
    holds only the test's models (see below); for scene tests at ``check_model``'s size.

The test's models
-----------------
``vislight_renderer`` and ``vislight_scene_renderer`` register, for the duration of one
test, every model the test names: the classes of the marker
``@pytest.mark.vislight_models([MyModel, ...])`` (a list: pytest takes a marker's single
class argument for the class it decorates; on the test, its class or its module's
``pytestmark``), and every model class the test's module holds as a global (``from
my_models import MyModel`` is enough). A model of the same name already registered is
replaced for the test (the test's class is the code under test). After the test the
registry is exactly as the fixture found it: the same names, classes, sources and errors,
so a model registered in one test (by the fixture or by the test calling
:func:`vislight.models.register`) is not visible in the next. A scene may also name the
class itself (``Scene.single(model=MyModel)``), which needs no registration at all.

Examples
--------
A test module of a plugin package (``pytest`` finds the fixtures by their names)::

    from my_models import Glossy
    from vislight.scene import Light, Scene

    def test_glossy_passes_the_checks(vislight_check_model):
        vislight_check_model(Glossy)

    def test_glossy_on_the_gpu(vislight_gpu):
        d, s = vislight_gpu.evaluate(Glossy, n, l, v, {"roughness": 0.3})

    def test_glossy_renders(vislight_renderer):      # Glossy is registered for this test
        vislight_renderer.load(Scene.single(mesh="sphere", model="glossy",
                                            lights=[Light("directional")]))
        assert vislight_renderer.render().linear.max() > 0
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Iterator
from contextlib import contextmanager

import pytest

from vislight.models import LightingModel, Registry
from vislight.render.gpu_eval import GPUEvaluator
from vislight.render.offscreen import OffscreenRenderer
from vislight.testing.kit import GPU_SIZE, KINDS, SCENE_SIZE, check_model

__all__ = [
    "RENDERER_SIZE",
    "MARKER",
    "models_of_test",
    "registry_kept",
    "vislight_check_model",
    "vislight_gpu",
    "vislight_renderer",
    "vislight_scene_renderer",
]

#: Size of :func:`vislight_renderer`'s images.
RENDERER_SIZE = (160, 160)
#: The marker naming the models a test registers: ``@pytest.mark.vislight_models([MyModel])``.
MARKER = "vislight_models"


def pytest_configure(config: pytest.Config) -> None:
    """Declare the marker :data:`MARKER` (``pytest --markers`` lists it)."""
    config.addinivalue_line(
        "markers",
        f"{MARKER}(*models): model classes vislight_renderer and vislight_scene_renderer "
        "register for the test (besides the model classes of the test's module)",
    )


def _is_model(obj: object) -> bool:
    """Whether ``obj`` is a concrete model class (one that declares its own ``name``)."""
    return (
        isinstance(obj, type)
        and issubclass(obj, LightingModel)
        and isinstance(vars(obj).get("name"), str)
    )


def models_of_test(request: pytest.FixtureRequest) -> list[type[LightingModel]]:
    """The model classes a test names: its :data:`MARKER` markers' arguments, then its module's.

    Parameters
    ----------
    request : pytest.FixtureRequest
        The requesting test's ``request``. A marker's arguments are model classes or lists
        of them: ``@pytest.mark.vislight_models([Glossy])``, ``(Glossy, Matte)``.

    Returns
    -------
    list of LightingModel subclasses
        Each class once, markers first (closest first), then the module's globals in
        definition order. A marker argument that is not a model class raises ``TypeError``.
    """
    out: list[type[LightingModel]] = []
    for mark in request.node.iter_markers(MARKER):
        for arg in mark.args:
            for m in arg if isinstance(arg, (list, tuple)) else (arg,):
                if not _is_model(m):
                    raise TypeError(f"@pytest.mark.{MARKER}: {m!r} is not a LightingModel class")
                out.append(m)
    module = getattr(request, "module", None)
    out += [m for m in vars(module).values() if _is_model(m)] if module is not None else []
    return list(dict.fromkeys(out))


@contextmanager
def registry_kept(
    registry: Registry, models: Iterable[type[LightingModel]] = (), source: str = ""
) -> Iterator[Registry]:
    """``registry`` with ``models`` registered in the block, and exactly as it was after it.

    Parameters
    ----------
    registry : Registry
        The registry to change (e.g. :func:`vislight.models.default_registry`).
    models : iterable of LightingModel subclasses
        Registered on entry; one whose name is taken by another class replaces it.
    source : str, optional
        Where the models came from, as :meth:`Registry.source` reports it (default:
        ``"vislight.testing fixture (<class name>)"``).

    Yields
    ------
    Registry
        ``registry`` itself. On exit every name, class, source and error it held on entry
        is put back, and everything added in the block (by this or by anyone) is removed.
    """
    before = {name: (registry.get(name), registry.source(name)) for name in registry.names()}
    errors = list(registry.errors)
    try:
        for m in models:
            if m.name in registry and registry.get(m.name) is not m:
                registry.unregister(m.name)
            if m.name not in registry:
                registry.register(m, source or f"vislight.testing fixture ({m.__qualname__})")
        yield registry
    finally:
        for name in registry.names():
            if name not in before:
                registry.unregister(name)
        for name, (model, src) in before.items():
            if (
                name not in registry
                or registry.get(name) is not model
                or (registry.source(name) != src)
            ):
                registry.unregister(name)
                registry.register(model, src)
        registry.errors[:] = errors


@pytest.fixture(scope="session")
def vislight_gpu() -> Iterator[GPUEvaluator]:
    """A GPU evaluator of composed model GLSL on exact inputs, for the session.

    ``vislight_gpu.evaluate(Model, n, l, v, values)`` returns ``(D, S)``: the model's
    ``vl_diffuse``/``vl_specular`` on the GPU (float32) for float32-rounded inputs
    ``(..., 3)`` (zeros for a term the model lacks); ``vislight_gpu.run(Model, n, l, v,
    exprs=[...])`` evaluates up to three GLSL expressions. The model needs no registration.

    Examples
    --------
    ::

        def test_on_the_gpu(vislight_gpu):
            d, s = vislight_gpu.evaluate(Glossy, n, l, v, {"roughness": 0.3})
            assert np.allclose(s, Glossy.evaluate(n, l, v, {"roughness": 0.3})[1], atol=1e-4)
    """
    with GPUEvaluator(GPU_SIZE) as gpu:
        yield gpu


@pytest.fixture(scope="session")
def _vislight_offscreen() -> Iterator[OffscreenRenderer]:
    """The session's 160 x 160 renderer behind :func:`vislight_renderer`."""
    with OffscreenRenderer(RENDERER_SIZE) as renderer:
        yield renderer


@pytest.fixture(scope="session")
def _vislight_scene_offscreen() -> Iterator[OffscreenRenderer]:
    """The session's small renderer (own registry) behind :func:`vislight_scene_renderer`."""
    with OffscreenRenderer(SCENE_SIZE, Registry()) as renderer:
        yield renderer


@pytest.fixture
def vislight_renderer(request, _vislight_offscreen) -> Iterator[OffscreenRenderer]:
    """An off-screen renderer (160 x 160, float read-back) with the test's models registered.

    The renderer is the session's; its registry is the process-wide one
    (:func:`vislight.models.default_registry`: entry points, :func:`vislight.models.register`)
    with the test's models (:func:`models_of_test`) added for this test, and left exactly as
    it was found afterwards (:func:`registry_kept`).

    Examples
    --------
    ::

        from my_models import Glossy                    # registered for each test here

        def test_glossy_renders(vislight_renderer):
            vislight_renderer.load(Scene.single(mesh="sphere", model="glossy"))
            img = vislight_renderer.render().linear     # float32 (160, 160, 3), linear
    """
    source = f"vislight_renderer fixture ({request.node.nodeid})"
    with registry_kept(_vislight_offscreen.registry, models_of_test(request), source):
        yield _vislight_offscreen


@pytest.fixture
def vislight_scene_renderer(request, _vislight_scene_offscreen) -> Iterator[OffscreenRenderer]:
    """The small renderer (48 x 48) of ``check_model``'s scene cases, for the session.

    Its registry is its own (not the process-wide one): it holds the test's models
    (:func:`models_of_test`) during the test and nothing afterwards. ``check_model(...,
    renderer=vislight_scene_renderer)`` registers the checked model there itself.

    Examples
    --------
    ::

        def test_scenes_only(vislight_scene_renderer):
            check_model(Glossy, kinds=("geometry", "light"), renderer=vislight_scene_renderer)
    """
    source = f"vislight_scene_renderer fixture ({request.node.nodeid})"
    with registry_kept(_vislight_scene_offscreen.registry, models_of_test(request), source):
        yield _vislight_scene_offscreen


@pytest.fixture
def vislight_check_model(request):
    """:func:`vislight.testing.check_model` on the session's GPU evaluator and scene renderer.

    The GPU evaluator and renderer are made only for the kinds that need them; the checked
    model needs no registration (``check_model`` registers it in the scene renderer's own
    registry for the scene cases and removes it afterwards). Returns ``check_model``'s rows.

    Examples
    --------
    ::

        def test_glossy(vislight_check_model):
            rows = vislight_check_model(Glossy)            # fails with a table of what failed
            vislight_check_model(Glossy, kinds=("numpy", "direction"))
    """

    @functools.wraps(check_model)
    def check(model, **kwargs):
        __tracebackhide__ = True
        kinds = tuple(kwargs.get("kinds", KINDS))
        if kwargs.get("gpu") is None and ("direction" in kinds or "parameter" in kinds):
            kwargs["gpu"] = request.getfixturevalue("vislight_gpu")
        if kwargs.get("renderer") is None and ("geometry" in kinds or "light" in kinds):
            kwargs["renderer"] = request.getfixturevalue("_vislight_scene_offscreen")
        return check_model(model, **kwargs)

    return check
