"""Capture VTK's error output instead of letting it print (or vanish).

VTK reports GLSL compile errors through its output window and keeps drawing.
:func:`install` routes VTK's messages into a buffer (and silences its own
stderr logger); :func:`collect` is a context manager that yields the list of
messages emitted inside it, and shader failures still pending from a frame
drawn before it (a paint event). Other messages nobody collects are passed on
to Python's :mod:`logging` (logger ``vislight.vtk``): their first line as a
warning, the full text at debug level.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator

__all__ = ["install", "collect", "drain", "is_shader_error"]

_log = logging.getLogger("vislight.vtk")
_window = None
_buffer: list[str] = []


def install() -> None:
    """Route VTK's output window into vislight (idempotent).

    Importing pyvista installs pyvista's own output window; this takes it
    back whenever it was replaced.
    """
    global _window
    if _window is not None:
        from vtkmodules.vtkCommonCore import vtkOutputWindow

        current = vtkOutputWindow.GetInstance()
        if current is None or current.GetAddressAsString("vtkObject") != _window.GetAddressAsString(
            "vtkObject"
        ):
            vtkOutputWindow.SetInstance(_window)
        return
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand, vtkLogger, vtkOutputWindow

    @calldata_type(VTK_STRING)
    def on_message(_obj, _event, text):
        _buffer.append(str(text))

    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    _window = vtkOutputWindow()
    _window.SetDisplayModeToNever()
    for event in (vtkCommand.ErrorEvent, vtkCommand.WarningEvent):
        _window.AddObserver(event, on_message)
    vtkOutputWindow.SetInstance(_window)


def drain() -> list[str]:
    """The messages emitted since the last call, split one per VTK message."""
    install()
    out = [m.strip() for m in _buffer if m.strip()]
    _buffer.clear()
    return out


@contextlib.contextmanager
def collect() -> Iterator[list[str]]:
    """Collect VTK's messages emitted inside the ``with`` block."""
    out: list[str] = []
    for m in drain():
        if is_shader_error(m):
            # A frame drawn before this block (a paint event) failed to build
            # its shader: that failure belongs to what is checked here.
            out.append(m)
        else:
            _log_uncollected(m)
    try:
        yield out
    finally:
        out.extend(drain())


def _log_uncollected(message: str) -> None:
    """Log a message nobody collected: one line, the full text at debug level."""
    lines = [ln for ln in message.splitlines() if ln.strip()]
    # VTK's text starts "ERROR: In file.cxx, line N"; the news is the next line.
    said = lines[1] if len(lines) > 1 and lines[0].startswith(("ERROR:", "Warning:")) else ""
    _log.warning("VTK: %s", said or (lines[0] if lines else message))
    _log.debug("%s", message)


def is_shader_error(message: str) -> bool:
    """Whether a VTK message reports a shader compile or link failure.

    A mapper that "could not set shader program" is the same failure seen
    from the draw call.
    """
    if "Could not set shader program" in message:
        return True
    return "vtkShaderProgram" in message and ("error" in message.lower())
