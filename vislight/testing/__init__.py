"""A kit for model plugin authors: vislight's checks as a test, and pytest fixtures.

:func:`check_model` runs, for one model class, what ``vislight check`` runs
plus the NumPy contract of the base class, and raises an ``AssertionError``
with a table of what failed::

    from vislight.testing import check_model
    from my_models import Glossy

    def test_glossy():
        check_model(Glossy)                      # NumPy, claims, GPU hard cases, scenes

    def test_glossy_without_a_gpu():
        check_model(Glossy, kinds=("numpy", "claims"))

A model that is discontinuous by design (cel shading) passes
``discontinuous=True``. vislight ships a pytest plugin (entry-point group
``pytest11``, :mod:`vislight.testing.fixtures`) with the fixtures
``vislight_check_model`` (``check_model`` on OpenGL contexts shared by the
session), ``vislight_gpu`` (a :class:`~vislight.render.gpu_eval.GPUEvaluator`),
``vislight_renderer`` (an :class:`~vislight.render.offscreen.OffscreenRenderer`
with the test's models registered for the test) and ``vislight_scene_renderer``
(``check_model``'s small scene renderer). ``examples/vislight-toon/tests/test_toon.py``
and ``examples/vislight-schlick/tests/test_schlick.py`` use them.

Layering: ``vislight.testing`` is a top layer, beside ``cli`` and ``ui``.
"""

from vislight.testing.kit import KINDS, check_model

__all__ = ["KINDS", "check_model"]
