"""The command line's errors and exit statuses.

A :class:`CliError` is a user error: :func:`vislight.cli.main` prints it as one
``vislight: error:`` line and exits with :data:`EXIT_ERROR`; argparse's usage errors exit
with :data:`EXIT_USAGE`.
"""

from __future__ import annotations

__all__ = ["EXIT_ERROR", "EXIT_USAGE", "CliError"]

EXIT_ERROR = 1
EXIT_USAGE = 2


class CliError(Exception):
    """A user error: printed as one line, exit status 1."""
