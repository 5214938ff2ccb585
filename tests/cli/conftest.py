"""Fixtures of the command-line tests."""

from __future__ import annotations

import subprocess

import pytest

from vislight import cli
from vislight.models import Registry, guard
from vislight.models import registry as registry_module


@pytest.fixture
def run_cli(capfd):
    """``run_cli(*args)``: ``vislight ARGS`` through :func:`vislight.cli.main` (what the console
    script calls) in this process; a ``CompletedProcess`` of its exit status and of what it
    wrote on the standard output and error (file descriptors: VTK's messages too). The real
    process's own behaviour (exit status, closed outputs) is tests/reliability/test_quiet_ends.py
    and tests/cli/test_cli_startup.py."""

    def run(*args):
        capfd.readouterr()
        try:
            rc = cli.main([str(a) for a in args])
        except SystemExit as exc:  # argparse (--help, a bad option)
            rc = exc.code
        out, err = capfd.readouterr()
        return subprocess.CompletedProcess(args, rc, out, err)

    return run


@pytest.fixture
def run_cli_own_registry(run_cli, monkeypatch):
    """``run_cli_own_registry(*args, cwd=None)``: :func:`run_cli` in ``cwd`` with a process-wide
    registry of its own (the built-in models only), so that what ``--plugins`` registers is gone
    after it."""

    def run(*args, cwd=None):
        with monkeypatch.context() as m:
            m.setattr(registry_module, "_default", Registry().load_entry_points())
            if cwd is not None:
                m.chdir(cwd)
            try:
                return run_cli(*args)
            finally:
                guard.set_timeout(None)  # what --plugin-timeout set

    return run
