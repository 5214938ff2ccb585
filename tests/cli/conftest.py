"""Fixtures of the command-line tests."""

from __future__ import annotations

import subprocess

import pytest

from vislight import cli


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
