"""The app's jobs in the Qt window: their events on the GUI thread, garbage collected there.

:class:`EventRelay` is the window's ``post`` for :class:`vislight.app.state.AppModel`: a job's
worker thread hands it the delivery of an event and a queued signal runs it on the GUI thread,
so that every listener (the widgets) sees every event there (:mod:`vislight.app.jobs`).
:class:`MainThreadCollector` keeps Python's cyclic garbage collection on the GUI thread while
any job runs. The memory freed goes back to the system (:func:`vislight.app.memory.trim`)
once the document rests or the last job has ended (:data:`TRIM_AFTER_MS`).
"""

from __future__ import annotations

import gc
from collections.abc import Callable

from qtpy import QtCore

from vislight.app import memory
from vislight.app.events import JOB_ENDS, EventKind

__all__ = ["EventRelay", "MainThreadCollector", "TRIM_AFTER_MS"]

#: The freed memory is given back (:func:`vislight.app.memory.trim`) this long after the
#: last change of the document or the last job's end.
TRIM_AFTER_MS = 2000


class EventRelay(QtCore.QObject):
    """Runs functions posted from any thread on this object's (the GUI) thread, in order.

    ``post(fn)`` is the ``post`` of :class:`~vislight.app.state.AppModel`; with ``app``
    given (:meth:`watch`), it also collects garbage on the GUI thread while any of the app's
    jobs runs.
    """

    posted = QtCore.Signal(object)

    def __init__(self, parent: QtCore.QObject | None = None) -> None:
        super().__init__(parent)
        self.posted.connect(self._run, QtCore.Qt.QueuedConnection)
        self.collector = MainThreadCollector(self)
        self._app = None
        memory.limit_arenas()  # before the first job's thread (vislight.app.memory)
        self._trim = QtCore.QTimer(self)  # the memory freed, back once the document rests
        self._trim.setSingleShot(True)
        self._trim.setInterval(TRIM_AFTER_MS)
        self._trim.timeout.connect(memory.trim)

    def post(self, fn: Callable[[], None]) -> None:
        """Run ``fn()`` on the GUI thread soon (callable from any thread)."""
        self.posted.emit(fn)

    def _run(self, fn: Callable[[], None]) -> None:  # a method: runs on this object's thread
        fn()

    def watch(self, app) -> Callable[[], None]:
        """Collect garbage on the GUI thread only while ``app`` runs a job; returns the
        function that stops watching."""
        self._app = app
        return app.subscribe(self._on_event)

    def _on_event(self, event) -> None:
        if event.kind is EventKind.JOB_STARTED:
            self.collector.start()
        elif event.kind in JOB_ENDS and not self._app.jobs:
            self.collector.stop()
            self._trim.start()
        elif event.kind in (EventKind.CHANGED, EventKind.OPENED):
            self._trim.start()  # (again: later)


class MainThreadCollector:
    """Python's cyclic garbage collected on the GUI thread only, while a worker thread runs.

    The collector runs in whichever thread happens to allocate. Collected in the worker, a
    cycle holding Qt objects (a closed window's widgets) is destroyed there: its QObject
    destructor takes Qt's lock and then waits for the GIL, while the GUI thread holds the GIL
    and waits for that lock -- the app hangs (seen in the test suite). So while a worker runs,
    automatic collection is off and a timer collects on the GUI thread instead.
    """

    def __init__(self, parent: QtCore.QObject, interval_ms: int = 500) -> None:
        self._timer = QtCore.QTimer(parent)
        self._timer.setInterval(interval_ms)
        self._timer.timeout.connect(gc.collect)
        self._was_enabled = False

    def start(self) -> None:
        """Collection off, and on the GUI thread's timer (again: no effect)."""
        if self._timer.isActive():
            return
        self._was_enabled = gc.isenabled()
        gc.collect()  # what is garbage now goes here, on this thread
        gc.disable()
        self._timer.start()

    def stop(self) -> None:
        """Automatic collection back as it was."""
        if self._timer.isActive():
            self._timer.stop()
            if self._was_enabled:
                gc.enable()
