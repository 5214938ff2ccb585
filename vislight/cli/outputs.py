"""What the commands write: output files and folders checked before any work, atomic writes
with their error as one line, a render's PNG and ``.npy``, a study's JSON and plot, warnings
about bad pixels, and the progress bar on stderr.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vislight.cli.errors import CliError
from vislight.files import atomic_write, check_writable
from vislight.render.imageio import png_bytes
from vislight.render.offscreen import RenderResult

__all__ = [
    "output_file",
    "output_folder",
    "write_file",
    "write_json_and_plot",
    "write_outputs",
    "warn_bad_pixels",
    "ProgressBar",
]


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def output_file(path: str | None, option: str, suffix: str | None = None) -> Path | None:
    """The file an output option names, checked before any work is done.

    ``suffix`` is appended when the name lacks it (``--raw x`` writes ``x.npy``, as
    NumPy always has). Raises :class:`CliError` naming the option, the file and the
    problem: a folder, a missing or read-only folder above it.
    """
    if path is None:
        return None
    p = Path(path)
    if p.is_dir():
        raise CliError(f"{option}: {path} is a folder, not a file")
    if suffix and p.suffix != suffix:
        p = p.with_name(p.name + suffix)
    try:
        check_writable(p)
    except OSError as exc:
        raise CliError(f"{option}: cannot write {p}: {_reason(exc)}") from None
    return p


def output_folder(path: str, option: str) -> Path:
    """The folder an output option names (created when written), checked before any work."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise CliError(f"{option}: {path} is a file, not a folder")
    try:
        check_writable(p / "probe")
    except OSError as exc:
        raise CliError(f"{option}: cannot write into {p}: {_reason(exc)}") from None
    return p


def write_file(path: str | Path, data, option: str) -> Path:
    """:func:`vislight.files.atomic_write` with the error as one :class:`CliError` line."""
    try:
        return atomic_write(path, data)
    except OSError as exc:
        raise CliError(f"{option}: cannot write {path}: {_reason(exc)}") from None


def write_json_and_plot(
    doc: dict, json_path: Path | None, plot_path: Path | None, plot: Callable[[Path], Any]
) -> None:
    """``--json`` (``doc``) and ``--plot`` (``plot(path)``, which writes atomically) of a study
    (paths from :func:`output_file`); an error is one :class:`CliError` naming the option."""
    if json_path:
        write_file(json_path, json.dumps(doc, indent=2) + "\n", "--json")
    if plot_path:
        try:
            plot(plot_path)
        except OSError as exc:
            raise CliError(f"--plot: cannot write {plot_path}: {exc.strerror or exc}") from None


def write_outputs(
    result: RenderResult, out: Path | None, raw: Path | None, display: str = "srgb"
) -> None:
    """``--out`` (8-bit PNG through the display transform ``display``, sRGB by default) and
    ``--raw`` (float32 .npy, linear) of a render (paths from :func:`output_file`), each
    written atomically and reported on stderr."""
    if out:
        path = write_file(out, png_bytes(result.rgb8(display)), "--out")
        print(f"wrote {path}", file=sys.stderr)
    if raw:
        linear = np.ascontiguousarray(result.linear, dtype=np.float32)
        path = write_file(raw, lambda f: np.save(f, linear), "--raw")
        print(f"wrote {path}", file=sys.stderr)


def warn_bad_pixels(result: RenderResult) -> None:
    """One ``vislight: warning:`` line per model that produced NaN, Inf or negative pixels."""
    for bad in result.bad_pixels:
        print(f"vislight: warning: {bad}", file=sys.stderr)


class ProgressBar:
    """A one-line terminal progress bar on stderr (``vislight cost`` and ``study``): called
    with ``(fraction, message)``; :meth:`done` ends the line once, however often called, and
    so does leaving a ``with ProgressBar() as bar:`` block, whatever ends it."""

    def __init__(self, stream=None) -> None:
        self._stream = stream
        self.last = ""

    @property
    def stream(self):
        return self._stream if self._stream is not None else sys.stderr

    def __call__(self, fraction: float, message: str) -> None:
        n = int(round(30 * max(0.0, min(1.0, fraction))))
        line = f"\r[{'#' * n}{'.' * (30 - n)}] {fraction:4.0%} {message}"[:110]
        self.stream.write(line + " " * max(0, len(self.last) - len(line)))
        self.stream.flush()
        self.last = line

    def done(self) -> None:
        if self.last:
            self.stream.write("\n")
            self.stream.flush()
            self.last = ""

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.done()
