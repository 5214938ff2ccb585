"""Any command run inside the test process (``vislight.cli.main``), for the cases that change
something in the process first: a full disk (a monkeypatched write), a model registered for
the test. The catalogue's ``cli`` fixture runs only some commands in process; :func:`run_main` runs
``plot`` and ``study`` too (no plugins, no window). A test file's fixture::

    @pytest.fixture
    def inproc(ws, tmp_path, monkeypatch, capfd):
        return lambda argv: run_main(argv, ws, tmp_path, monkeypatch, capfd)
"""

from __future__ import annotations

import re
import subprocess
from collections.abc import Sequence
from pathlib import Path

import pytest

from reliability.catalogue import child_env
from vislight.cli import main
from vislight.models import Registry, default_registry, guard
from vislight.models import registry as registry_module


def run_main(
    argv: Sequence[str], ws: Path, tmp: Path, monkeypatch: pytest.MonkeyPatch, capfd
) -> subprocess.CompletedProcess:
    """``vislight ARGV`` in ``ws`` through :func:`vislight.cli.main`, caches under ``tmp``; a
    ``CompletedProcess`` (exit status, stdout, stderr) as the ``cli`` fixture returns."""
    argv = [str(a) for a in argv]
    env = child_env(tmp)
    with monkeypatch.context() as m:
        m.chdir(ws)
        for key in ("VISLIGHT_PLUGINS", "VISLIGHT_CACHE", "VISLIGHT_AUTOSAVE", "XDG_DATA_HOME"):
            m.setenv(key, env[key])
        m.setattr(default_registry(), "errors", [])  # other tests' broken plugins
        capfd.readouterr()
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse
            rc = exc.code
        out, err = capfd.readouterr()
    return subprocess.CompletedProcess(argv, rc, out, err)


def run_main_with_plugins(
    argv: Sequence[str], ws: Path, tmp: Path, monkeypatch: pytest.MonkeyPatch, capfd, **env: str
) -> subprocess.CompletedProcess:
    """:func:`run_main` with a process-wide registry of its own (the built-in models only), so
    that the models a ``--plugins`` folder registers are gone after it; ``env``: more
    environment variables (``VISLIGHT_PLUGIN_TIMEOUT``). For a plugin that fails or
    misbehaves in a way the process survives; a plugin that ends or hangs the process, or
    whose thread outlives the command, is a child's case (``run_cli``)."""
    with monkeypatch.context() as m:
        m.setattr(registry_module, "_default", Registry().load_entry_points())
        for key, value in env.items():
            m.setenv(key, value)
        try:
            return run_main(argv, ws, tmp, monkeypatch, capfd)
        finally:
            guard.set_timeout(None)  # what --plugin-timeout set


def without_progress(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    """``proc`` without the progress bar's line on stderr (``cost``, ``study``)."""
    lines = [l for l in proc.stderr.splitlines(True) if not PROGRESS.match(l)]
    return subprocess.CompletedProcess(proc.args, proc.returncode, proc.stdout, "".join(lines))


PROGRESS = re.compile(r"\r?\[[#.]{30}\] ")
