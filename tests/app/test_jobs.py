"""Jobs without Qt: progress, cancel, the result or the error as events (vislight.app.jobs)."""

from __future__ import annotations

import threading

import pytest

from vislight.app.events import JOB_ENDS, Event, EventKind
from vislight.app.jobs import Job, JobActions


class Listeners(JobActions):
    """The smallest host of jobs: an ``emit`` that records, as AppModel's listeners would."""

    def __init__(self, post=None) -> None:
        self.events: list[Event] = []
        self.threads: list[int] = []
        self.post = post

    def _emit_event(self, event: Event) -> None:
        self.events.append(event)
        self.threads.append(threading.get_ident())

    def kinds(self):
        return [e.kind for e in self.events]


def _run(host, work, name="work"):
    job = host.start_job(name, work)
    assert job.wait(10)
    return job


def test_progress_then_the_result():
    host = Listeners()

    def work(progress, cancel):
        for i in range(4):
            progress(i / 4, f"step {i}")
        return 42

    job = _run(host, work)
    assert host.kinds() == [EventKind.JOB_STARTED] + [EventKind.JOB_PROGRESS] * 4 + [
        EventKind.JOB_DONE
    ]
    progress = [e for e in host.events if e.kind is EventKind.JOB_PROGRESS]
    assert [e.fraction for e in progress] == [0.0, 0.25, 0.5, 0.75]
    assert [e.message for e in progress] == [f"step {i}" for i in range(4)]
    done = host.events[-1]
    assert done.result == 42 and done.job is job and done.error is None
    assert job.state == "done" and job.result == 42 and not job.running
    assert all(e.job is job for e in host.events)
    assert host.jobs == []


def test_progress_is_clamped_to_0_1():
    host = Listeners()
    _run(host, lambda progress, cancel: [progress(-1, ""), progress(2.5, "")])
    assert [e.fraction for e in host.events if e.kind == "job_progress"] == [0.0, 1.0]


def test_an_error_is_an_event_not_an_exception():
    host = Listeners()

    def work(progress, cancel):
        raise ValueError("no such preset 'x'")

    job = _run(host, work)
    assert host.kinds() == [EventKind.JOB_STARTED, EventKind.JOB_FAILED]
    failed = host.events[-1]
    assert isinstance(failed.error, ValueError) and failed.result is None
    assert failed.message == "ValueError: no such preset 'x'"
    assert job.state == "failed" and job.error is failed.error and job.result is None


def test_a_cancelled_job_delivers_no_result():
    host = Listeners()
    started, release = threading.Event(), threading.Event()

    def work(progress, cancel):
        started.set()
        release.wait(10)
        progress(0.5, "after the cancel")  # dropped: the job is cancelled
        return "a result nobody asked for any more"  # the work ignored the cancel

    job = host.start_job("slow", work)
    assert started.wait(10)
    assert host.jobs == [job] and job.running
    job.cancel()
    release.set()
    assert job.wait(10)
    assert host.kinds() == [EventKind.JOB_STARTED, EventKind.JOB_CANCELLED]
    assert job.state == "cancelled" and job.result is None
    assert all(e.result is None for e in host.events)


def test_cancel_reaches_the_work_and_its_exception_is_no_failure():
    host = Listeners()
    seen = threading.Event()

    def work(progress, cancel):
        assert cancel.wait(10)
        seen.set()
        raise RuntimeError("stopped")  # as run_study raises StudyCancelled

    job = host.start_job("study", work)
    assert host.cancel_jobs(wait=10)
    assert seen.is_set()
    assert host.kinds()[-1] is EventKind.JOB_CANCELLED and job.error is None
    assert sum(k in JOB_ENDS for k in host.kinds()) == 1


def test_events_come_back_through_post():
    """The host's ``post`` decides where events are delivered (the Qt window: its GUI
    thread); here a queue drained by this thread."""
    queue: list = []
    lock = threading.Lock()

    def post(fn):
        with lock:
            queue.append(fn)

    host = Listeners(post=post)
    job = _run(host, lambda progress, cancel: progress(1.0, "done") or "r")
    assert host.kinds() == [EventKind.JOB_STARTED]  # started: on the starting thread
    assert job.running  # its end is not delivered yet
    for fn in queue:
        fn()
    assert host.kinds() == [EventKind.JOB_STARTED, EventKind.JOB_PROGRESS, EventKind.JOB_DONE]
    assert set(host.threads) == {threading.get_ident()}
    assert job.result == "r"


def test_a_job_cancelled_before_its_end_is_delivered_has_no_result():
    queue: list = []
    host = Listeners(post=queue.append)
    job = _run(host, lambda progress, cancel: "late")
    job.cancel()  # the work returned, its end still queued
    for fn in queue:
        fn()
    assert host.kinds() == [EventKind.JOB_STARTED, EventKind.JOB_CANCELLED]
    assert job.result is None


def test_a_job_starts_once():
    job = Job("once", lambda progress, cancel: None, lambda event: None)
    job.start()
    with pytest.raises(RuntimeError, match="started already"):
        job.start()
    assert job.wait(10)


def test_event_kinds_are_declared():
    assert Event("changed").kind is EventKind.CHANGED
    assert EventKind.CHANGED == "changed"  # the old string comparisons hold
    with pytest.raises(ValueError):
        Event("no such kind")
