"""Work that must hold the GUI thread, announced: a busy cursor and a status message while a
shader compiles (an OpenGL compile blocks the context it runs in, the GUI thread's, and a
measured material's takes seconds on llvmpipe). Everything else heavy is sliced
(:mod:`vislight.ui.progressive`) or a job off the GUI thread (:mod:`vislight.ui.jobs`)."""

from __future__ import annotations

from contextlib import contextmanager

from qtpy import QtCore, QtGui, QtWidgets

__all__ = ["COMPILING", "busy", "announce_compiles"]

#: The status bar's message while a shader compiles.
COMPILING = "compiling shaders\u2026 (the window waits for OpenGL)"


@contextmanager
def busy(window, message: str = COMPILING):
    """The wait cursor over the whole application and ``message`` in ``window``'s status bar
    while the block runs, both shown before it starts (the block holds the event loop)."""
    QtWidgets.QApplication.setOverrideCursor(QtGui.QCursor(QtCore.Qt.WaitCursor))
    bar = window.statusBar()
    before = bar.currentMessage()
    bar.showMessage(message)
    # Painted now (the event loop will not run until the block ends). Only the status bar: no
    # posted events are processed here, for this runs inside a view's render (a deferred
    # delete or a resize delivered there crashed VTK mid-frame).
    bar.repaint()
    try:
        yield
    finally:
        QtWidgets.QApplication.restoreOverrideCursor()
        if bar.currentMessage() == message:
            bar.showMessage(before, 4000) if before else bar.clearMessage()


def announce_compiles(window) -> None:
    """Announce (:func:`busy`) every frame of ``window``'s views that compiles a shader, however
    it is asked for (a queued render, a repaint): from the render window's ``StartEvent``
    (before the shaders' own observers mark the variant drawn) to its ``EndEvent``."""
    for view in window.views.values():
        held = []

        def start(*_, view=view, held=held):
            if not held and view.scene_view.will_compile:
                held.append(busy(window))
                held[0].__enter__()

        def end(*_, held=held):
            if held:
                held.pop().__exit__(None, None, None)

        view.window.AddObserver("StartEvent", start, 100.0)
        view.window.AddObserver("EndEvent", end)
