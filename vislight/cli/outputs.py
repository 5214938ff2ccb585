"""What the commands write: output files and folders checked before any work, atomic writes
with their error as one line, a render's PNG and ``.npy``, a study's JSON and plot, warnings
about bad pixels, and the progress bar on stderr.

A command names its outputs first (:func:`output_file`, :func:`output_folder`: a folder, a
device, a FIFO, a socket or an unwritable folder refused before any work; a symlink checked
as its target), does its work, then hands what it writes to :class:`PendingOutputs`, which
writes them all or none (:func:`vislight.files.all_or_none`) and only then says ``wrote
...`` for each: a failing command changes no file.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vislight.cli.errors import CliError
from vislight.files import NotAFileError, Writer, all_or_none, atomic_write, check_writable
from vislight.render.imageio import png_bytes
from vislight.render.offscreen import RenderResult

__all__ = [
    "PendingOutputs",
    "json_text",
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
    problem: a folder, a device, a FIFO or a socket (also behind a symlink: a link is
    written through to its target), a missing or read-only folder above it.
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
    except IsADirectoryError:
        raise CliError(f"{option}: {p} is a folder, not a file") from None
    except NotAFileError as exc:
        raise CliError(f"{option}: {p} {_reason(exc)}") from None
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


def json_text(doc: Any, option: str, **kw: Any) -> str:
    """``doc`` as JSON (``json.dumps(doc, **kw)``), refusing NaN and infinities: JSON has none
    (Python would write ``NaN``, which no other JSON reader takes). A report states an
    undefined value as ``null`` with a reason; one that slips through is this error."""
    try:
        return json.dumps(doc, allow_nan=False, **kw)
    except ValueError as exc:
        raise CliError(f"{option}: the report holds a NaN or infinite number ({exc})") from None


class PendingOutputs:
    """A command's outputs, written all or none once its work is done.

    :meth:`add` (content) and :meth:`add_call` (a function that writes the file with
    :func:`~vislight.files.atomic_write`, like the plot writers) only remember;
    :meth:`commit` writes every file inside :func:`vislight.files.all_or_none` (each
    atomic, the renames at the end: an error in any leaves every file as it was, as one
    :class:`CliError` line naming its option) and then prints each one's ``wrote`` line.
    """

    def __init__(self) -> None:
        self._items: list[tuple[str, Path, Callable[[Path], Any], str | None, Any]] = []

    def __len__(self) -> int:
        return len(self._items)

    def add(
        self,
        path: str | Path,
        data: bytes | str | Writer,
        option: str,
        message: str | None = "",
        stream: Any = None,
    ) -> None:
        """Write ``data`` to ``path`` (for ``option``) at :meth:`commit`.

        ``message`` is printed after the commit (``""``: ``wrote PATH``; None: nothing) on
        ``stream`` (default: stderr).
        """
        self.add_call(path, lambda p: atomic_write(p, data), option, message, stream)

    def add_call(
        self,
        path: str | Path,
        write: Callable[[Path], Any],
        option: str,
        message: str | None = "",
        stream: Any = None,
    ) -> None:
        """Call ``write(path)`` at :meth:`commit` (it writes with ``atomic_write``)."""
        self._items.append((option, Path(path), write, message, stream))

    def commit(self) -> list[Path]:
        """Write every output, all or none; then say what was written. Returns the paths."""
        with all_or_none():
            for option, path, write, _, _ in self._items:
                try:
                    write(path)
                except OSError as exc:
                    raise CliError(f"{option}: cannot write {path}: {_reason(exc)}") from None
        for _, path, _, message, stream in self._items:
            if message is not None:
                print(message or f"wrote {path}", file=stream or sys.stderr)
        written = [path for _, path, _, _, _ in self._items]
        self._items = []
        return written


def write_json_and_plot(
    doc: dict,
    json_path: Path | None,
    plot_path: Path | None,
    plot: Callable[[Path], Any],
    pending: PendingOutputs | None = None,
) -> None:
    """``--json`` (``doc``) and ``--plot`` (``plot(path)``, which writes atomically) of a study
    (paths from :func:`output_file`), both or neither; an error is one :class:`CliError`
    naming the option. With ``pending`` they join it (the caller commits)."""
    outputs = PendingOutputs() if pending is None else pending
    if json_path:
        outputs.add(json_path, json_text(doc, "--json", indent=2) + "\n", "--json", None)
    if plot_path:

        def draw(path: Path) -> Any:
            try:
                return plot(path)
            except ValueError as exc:  # matplotlib's "Axis limits cannot be NaN or Inf"
                raise CliError(f"--plot: cannot draw {path}: {exc} (nothing written)") from None

        outputs.add_call(plot_path, draw, "--plot", None)
    if pending is None:
        outputs.commit()


def write_outputs(
    result: RenderResult,
    out: Path | None,
    raw: Path | None,
    pending: PendingOutputs | None = None,
    display: str = "srgb",
) -> None:
    """``--out`` (8-bit PNG through the display transform ``display``, sRGB by default) and
    ``--raw`` (float32 .npy, linear) of a render (paths from :func:`output_file`), each
    written atomically, both or neither, and reported on stderr. With ``pending`` they join
    it (the caller commits)."""
    outputs = PendingOutputs() if pending is None else pending
    if out:
        outputs.add(out, png_bytes(result.rgb8(display)), "--out")
    if raw:
        linear = np.ascontiguousarray(result.linear, dtype=np.float32)
        outputs.add(raw, lambda f: np.save(f, linear), "--raw")
    if pending is None:
        outputs.commit()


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
