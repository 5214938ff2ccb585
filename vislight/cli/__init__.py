"""The ``vislight`` command line (no Qt).

``vislight models [--json] [--check]``
    List every registered model with its terms and parameter schema.
``vislight render [options]``
    Render one image off screen (PNG, raw float32 ``.npy``, frame timings).
``vislight compare --left MODEL --right MODEL [options]``
    Render the same scene with two models, side by side.
``vislight [--left MODEL] [--right MODEL] [--mesh NAME|PATH] [--session FILE] [--screenshot PNG]``
    Open the desktop app (:mod:`vislight.cli.app`: Qt is imported only when it runs);
    ``--script FILE.py`` runs a Python file in its window (:mod:`vislight.ui.scripting`).
``vislight check``, ``vislight cost``, ``vislight scene info|render``
    The hard-case table, the cost study, scene files (see each ``--help``).
``vislight materials``, ``vislight study``
    The measured materials; the study of every model fitted to them (:mod:`vislight.cli.study`).
``vislight plot --model M --kind polar|albedo|lobe|slice|theta-h [options]``
    BRDF plots of a model, as JSON and PNG (:mod:`vislight.cli.plot`).

Errors (unknown model, bad value, unreadable mesh, GLSL that does not
compile) exit non-zero with one clear line on stderr; a bad option gives argparse's error
line after a one-line usage (exit status 2). A standard output that is closed or whose
reader went away (``vislight materials --json | head -1``) ends nothing: what is printed
after that is dropped, the command's files are still written, and it exits as it would
have, without a traceback.

One module per command (:mod:`vislight.cli.models`, :mod:`~vislight.cli.render`
(``render``, ``compare``), :mod:`~vislight.cli.check`, :mod:`~vislight.cli.cost`,
:mod:`~vislight.cli.scene`, :mod:`~vislight.cli.app`) and what they share: errors and exit
statuses (:mod:`vislight.cli.errors`), value parsing (:mod:`~vislight.cli.values`), option
groups (:mod:`~vislight.cli.options`) and outputs (:mod:`~vislight.cli.outputs`); this module
builds the parser and dispatches.
"""

from __future__ import annotations

import argparse
import errno
import io
import os
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

from vislight import __version__
from vislight.cli import app, check, cost, materials, models, plot, render, scene, study
from vislight.cli.errors import EXIT_ERROR, EXIT_USAGE, CliError
from vislight.cli.options import add_plugins_option
from vislight.cli.values import join_negative_values
from vislight.models.guard import PluginCallError, exit_now
from vislight.models.registry import DuplicateModelError, UnknownModelError
from vislight.models.schema import ParamValueError
from vislight.render.meshes import MeshError
from vislight.render.shading import ShaderCompileError
from vislight.scene.lights import LightError
from vislight.scene.reading import SessionError

__all__ = ["main", "build_parser"]

#: The errors a command reports as one line (exit status 1) rather than a traceback.
USER_ERRORS = (
    CliError,
    ParamValueError,
    UnknownModelError,
    DuplicateModelError,
    MeshError,
    LightError,
    SessionError,
    FileNotFoundError,
    ValueError,
    PluginCallError,
)

COMMANDS = {
    "models": models.run,
    "render": render.run_render,
    "compare": render.run_compare,
    "check": check.run,
    "cost": cost.run,
    "scene": scene.run,
    "materials": materials.run,
    "study": study.run,
    "plot": plot.run,
    None: app.run,
}


class Parser(argparse.ArgumentParser):
    """argparse's parser whose error shows a one-line usage, not every option (7 to 19
    lines for most commands); ``--help`` is as argparse writes it. Its sub-parsers are of
    this class too."""

    def error(self, message: str) -> NoReturn:
        self.exit(
            EXIT_USAGE,
            f"usage: {self.prog} [options] (see {self.prog} --help)\n"
            f"{self.prog}: error: {message}\n",
        )


#: What a write to a standard output that is gone raises: its reader closed it (EPIPE), or
#: it is not open for writing (EBADF).
_GONE = (errno.EPIPE, errno.EBADF)


class QuietStdout(io.TextIOBase):
    """Standard output that drops what it cannot write once its reader is gone (EPIPE) or it
    was never writable (EBADF), instead of raising in the middle of a command."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        #: Whether the output went away (and everything since was dropped).
        self.gone = False

    def _lose(self) -> None:
        self.gone = True
        try:  # what the stream still buffers goes nowhere, quietly, at exit too
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, self.stream.fileno())
            os.close(null)
        except (OSError, ValueError, AttributeError):
            pass

    def _do(self, call, default):
        if self.gone:
            return default
        try:
            return call()
        except OSError as exc:
            if exc.errno not in _GONE:
                raise
            self._lose()
            return default

    def write(self, text: str) -> int:
        return self._do(lambda: self.stream.write(text), len(text))

    def flush(self) -> None:
        self._do(self.stream.flush, None)

    def writable(self) -> bool:
        return True

    def isatty(self) -> bool:
        return self._do(self.stream.isatty, False)

    def fileno(self) -> int:
        return self.stream.fileno()

    @property
    def encoding(self) -> str:  # type: ignore[override]
        return getattr(self.stream, "encoding", "utf-8")

    def __getattr__(self, name: str) -> Any:  # buffer, errors, ... of the stream
        return getattr(self.stream, name)


def build_parser() -> argparse.ArgumentParser:
    """The ``vislight`` parser with every command."""
    parser = Parser(
        prog="vislight",
        description="Analyse meshes under local lighting models and compare the models "
        "side by side.",
    )
    parser.add_argument("--version", action="version", version=f"vislight {__version__}")
    add_plugins_option(parser, default=[])
    app.add_options(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    models.add_parser(sub)
    render.add_parsers(sub)
    check.add_parser(sub)
    cost.add_parser(sub)
    scene.add_parser(sub)
    materials.add_parser(sub)
    study.add_parser(sub)
    plot.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``vislight`` with ``argv`` (default: ``sys.argv[1:]``); returns the exit status.

    As the console script (no ``argv``), a process that ran plugin code ends with
    :func:`vislight.models.guard.exit_now` once the command is done: a plugin's thread or
    ``atexit`` handler cannot keep it alive.
    """
    stdout = sys.stdout
    if stdout is None:  # closed before we started: print() writes nothing, as it should
        rc = _main(argv)
    else:
        quiet = QuietStdout(stdout)
        sys.stdout = quiet
        try:
            rc = _main(argv)
            quiet.flush()
        finally:
            sys.stdout = stdout
    return exit_now(rc) if argv is None else rc


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    argv = join_negative_values(sys.argv[1:] if argv is None else argv, parser)
    args = parser.parse_args(argv)
    args.argv = list(argv)
    try:
        return COMMANDS[args.command](args)
    except ShaderCompileError as exc:
        print(
            f"vislight: error: {exc.args[0].splitlines()[0]} {'; '.join(exc.entries)}",
            file=sys.stderr,
        )
        return EXIT_ERROR
    except USER_ERRORS as exc:
        print(f"vislight: error: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
