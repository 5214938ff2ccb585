"""The old name of :mod:`vislight.testing.fixtures` (kept for imports written against it).

The fixtures moved to :mod:`vislight.testing.fixtures`, which is the pytest plugin (entry
point ``pytest11``, name ``vislight``). This module re-exports its public names and is not
registered as a plugin, so the fixtures are registered once. Only where pytest loads it as
a plugin anyway (an installation whose metadata still names it, or a ``conftest.py`` with
``pytest_plugins = ["vislight.testing.plugin"]``), :func:`pytest_configure` registers
:mod:`vislight.testing.fixtures` if it is not registered yet.
"""

import pytest

from vislight.testing import fixtures
from vislight.testing.fixtures import (
    MARKER,
    RENDERER_SIZE,
    models_of_test,
    registry_kept,
    vislight_check_model,
    vislight_gpu,
    vislight_renderer,
    vislight_scene_renderer,
)

__all__ = [
    "MARKER",
    "RENDERER_SIZE",
    "models_of_test",
    "registry_kept",
    "vislight_check_model",
    "vislight_gpu",
    "vislight_renderer",
    "vislight_scene_renderer",
]


def pytest_configure(config: pytest.Config) -> None:
    """Register :mod:`vislight.testing.fixtures` where this module was loaded as the plugin.

    Parameters
    ----------
    config : pytest.Config
        The run's configuration; nothing happens if the fixtures module is registered.
    """
    if not config.pluginmanager.is_registered(fixtures):
        config.pluginmanager.register(fixtures, "vislight.testing.fixtures")
