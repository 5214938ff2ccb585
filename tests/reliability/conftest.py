"""The catalogue's marker (``bad_input``: one case each, so that ``-m bad_input`` counts them),
its working folder, the way a case runs vislight, and the app's fixtures (tests/qt_helpers.py)."""

from __future__ import annotations

import pytest
from qt_helpers import make_main_window  # noqa: F401 - the fixture

from reliability.catalogue import child_env, in_process, make_workspace, run_cli
from reliability.in_process import run_main, run_main_with_plugins


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "bad_input: one case of the bad-input catalogue (tests/reliability)"
    )


@pytest.fixture
def ws(tmp_path):
    """The folder a case runs in (:func:`reliability.catalogue.make_workspace`)."""
    return make_workspace(tmp_path)


@pytest.fixture
def cli(ws, tmp_path, capfd, monkeypatch):
    """``cli(argv)``: vislight run in ``ws`` as a user runs it; a ``CompletedProcess``.

    Commands that load no plugins and open no window run in this process through
    ``vislight.cli.main`` (what the console script calls; an exception escaping it fails
    the test, as a traceback would), the others as a child process. Seconds instead of
    minutes for the catalogue; the child runs are the same checks.
    """
    env = child_env(tmp_path)

    def run(argv):
        argv = [str(a) for a in argv]
        if not in_process(argv):
            return run_cli(argv, ws, env)
        return run_main(argv, ws, tmp_path, monkeypatch, capfd)

    return run


@pytest.fixture
def plugin_cli(ws, tmp_path, capfd, monkeypatch):
    """``plugin_cli(argv, **env)``: vislight run in ``ws`` inside this process with a registry
    of its own (:func:`reliability.in_process.run_main_with_plugins`), for the ``--plugins``
    cases whose plugin fails in a way the process survives; a ``CompletedProcess``."""
    return lambda argv, **env: run_main_with_plugins(argv, ws, tmp_path, monkeypatch, capfd, **env)
