"""Jobs: long work run off the app's thread, with progress, cancel and its end as events.

A :class:`Job` runs ``work(progress, cancel)`` in a worker thread. ``progress(fraction,
message)`` reports how far it is; ``cancel`` is a :class:`threading.Event` the work polls (or
hands on, as :func:`vislight.analysis.cost.run_study` takes one). Each job delivers
:data:`~vislight.app.events.EventKind.JOB_STARTED`, any number of ``JOB_PROGRESS`` and then
exactly one of ``JOB_DONE`` (with its result), ``JOB_FAILED`` (with its error) or
``JOB_CANCELLED`` to the app's listeners. A job cancelled before its end is delivered
delivers no result, whatever its work returned or raised.

A thread, not a process: the work needs this process's models (a plugin file's classes do
not pickle) and, for the cost study, its render windows; its long parts run outside the GIL
(the Mitsuba reference in its own child process, VTK's frames, NumPy's array loops), so the
app's thread stays responsive.

Where events are delivered is the host's choice: ``post(fn)`` is called from the worker
thread with a function to run where the listeners live. The Qt window posts to its GUI
thread (a queued signal, :mod:`vislight.ui.jobs`); the default runs ``fn`` at once, in the
worker thread (scripts and tests, whose listeners must then be thread-safe).
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable
from typing import Any

from vislight.app.events import Event, EventKind

__all__ = ["Job", "JobActions", "Post", "Progress", "Work"]

#: ``progress(fraction, message)``: how far a job is (0 to 1) and what it does now.
Progress = Callable[[float, str], None]
#: ``work(progress, cancel)``: a job's work; its return value is the job's result.
Work = Callable[[Progress, threading.Event], Any]
#: ``post(fn)``: run ``fn()`` where the app's listeners live.
Post = Callable[[Callable[[], None]], None]

_ids = itertools.count(1)


def _at_once(fn: Callable[[], None]) -> None:
    fn()


class Job:
    """One piece of long work in a worker thread (see the module docstring).

    Parameters
    ----------
    name : str
        What the job does, for the user (``"cost study"``).
    work : callable
        ``work(progress, cancel)``, run in the worker thread; its return value is the result.
    emit : callable
        ``emit(event)``: tells the app's listeners (called through ``post``).
    post : callable, optional
        ``post(fn)``: runs ``fn`` where the listeners live (default: at once).

    Attributes
    ----------
    state : str
        ``"new"``, ``"running"``, then ``"done"``, ``"failed"`` or ``"cancelled"`` once its end
        is delivered.
    result : object
        The result, once ``state == "done"`` (None otherwise).
    error : BaseException or None
        What the work raised, once ``state == "failed"``.
    """

    def __init__(
        self, name: str, work: Work, emit: Callable[[Event], None], post: Post | None = None
    ) -> None:
        self.id = next(_ids)
        self.name = name
        self._work = work
        self._emit = emit
        self._post = post or _at_once
        self._cancel = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"vislight job {self.id}",
                                        daemon=True)  # fmt: skip
        self.state = "new"
        self.result: Any = None
        self.error: BaseException | None = None

    def __repr__(self) -> str:
        return f"<Job {self.id} {self.name!r} {self.state}>"

    # ------------------------------------------------------------------
    def start(self) -> Job:
        """Start the work; ``JOB_STARTED`` is delivered now, on the calling thread."""
        if self.state != "new":
            raise RuntimeError(f"{self!r} was started already")
        self.state = "running"
        self._emit(Event(EventKind.JOB_STARTED, job=self, message=self.name))
        self._thread.start()
        return self

    def cancel(self) -> None:
        """Ask the work to stop; the job then ends with ``JOB_CANCELLED`` (never a result)."""
        self._cancel.set()

    @property
    def cancelled(self) -> bool:
        """Whether :meth:`cancel` was called."""
        return self._cancel.is_set()

    @property
    def running(self) -> bool:
        """Whether the job started and its end is not delivered yet."""
        return self.state == "running"

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the work has returned (True) or ``timeout`` seconds passed (False).
        With a queued ``post`` its end event may still be on its way."""
        if self.state == "new":
            return True
        self._thread.join(timeout)
        return not self._thread.is_alive()

    # ------------------------------------------------------------------
    # The worker thread
    def _progress(self, fraction: float, message: str = "") -> None:
        if self.cancelled:
            return
        event = Event(EventKind.JOB_PROGRESS, job=self, message=str(message),
                      fraction=float(min(max(fraction, 0.0), 1.0)))  # fmt: skip
        self._post(lambda: self._deliver_progress(event))

    def _deliver_progress(self, event: Event) -> None:
        if self.running and not self.cancelled:
            self._emit(event)

    def _run(self) -> None:
        try:
            result = self._work(self._progress, self._cancel)
        except BaseException as exc:  # noqa: BLE001 - delivered as JOB_FAILED, never lost
            error = exc
            self._post(lambda: self._finish(None, error))
        else:
            self._post(lambda: self._finish(result, None))

    def _finish(self, result: Any, error: BaseException | None) -> None:
        """Deliver the end: cancelled wins over a result or an error that came after it."""
        if self.cancelled:
            self.state = "cancelled"
            event = Event(EventKind.JOB_CANCELLED, job=self, message=f"{self.name} cancelled")
        elif error is not None:
            self.state, self.error = "failed", error
            event = Event(EventKind.JOB_FAILED, job=self, error=error,
                          message=f"{type(error).__name__}: {error}")  # fmt: skip
        else:
            self.state, self.result = "done", result
            event = Event(EventKind.JOB_DONE, job=self, result=result, message=self.name)
        self._emit(event)


class JobActions:
    """Starting and stopping jobs (mixed into :class:`vislight.app.state.AppModel`, which has
    ``emit`` and sets ``post``)."""

    post: Post | None = None

    def start_job(self, name: str, work: Work) -> Job:
        """Run ``work(progress, cancel)`` as a :class:`Job` whose events go to this app's
        listeners; returns the started job."""
        if not hasattr(self, "_jobs"):
            self._jobs: list[Job] = []
        job = Job(name, work, self._emit_event, self.post)
        self._jobs = [j for j in self._jobs if j.running]
        self._jobs.append(job)
        return job.start()

    @property
    def jobs(self) -> list[Job]:
        """The jobs started and not ended yet."""
        return [j for j in getattr(self, "_jobs", []) if j.running]

    def cancel_jobs(self, wait: float | None = None) -> bool:
        """Cancel every running job; with ``wait``, block up to that many seconds for each
        one's work to return. True if none is left working."""
        jobs = self.jobs
        for job in jobs:
            job.cancel()
        if wait is None:
            return not jobs
        return all(job.wait(wait) for job in jobs)
