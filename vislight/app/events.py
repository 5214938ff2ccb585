"""What the app tells its listeners: :class:`EventKind` and :class:`Event`.

Every event an :class:`~vislight.app.state.AppModel` emits is an :class:`Event` whose
``kind`` is one of :class:`EventKind`; the kind is a :class:`~enum.StrEnum`, so ``event.kind ==
"changed"`` holds as it did when kinds were strings. The job kinds (``job_*``) come from
:mod:`vislight.app.jobs`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from vislight.app.history import Change

__all__ = ["JOB_ENDS", "Event", "EventKind"]


class EventKind(StrEnum):
    """The kinds of :class:`Event`, one per thing that can happen.

    Attributes
    ----------
    CHANGED
        The document changed (``event.change`` says what).
    OPENED
        A new document (``event.change`` touches everything).
    SAVED
        The document was saved (``event.message`` names the file).
    CAMERA
        A camera preset or camera was applied.
    DISPLAY
        How the views show their pictures changed (exposure, clipped-pixel marks, the display
        transform).
    COMPARE
        What the right view shows changed (``AppModel.comparison``: difference, wipe,
        flicker, the difference's overlays).
    STATUS
        A message for the status bar (``event.message``).
    WARNING
        A message the user should see once (``event.message``).
    JOB_STARTED
        A job started (delivered at once, on the thread that started it).
    JOB_PROGRESS
        A job went on: ``event.fraction`` (0 to 1) and ``event.message``.
    JOB_DONE
        A job ended with ``event.result``.
    JOB_FAILED
        A job raised ``event.error`` (``event.message``: its type and text).
    JOB_CANCELLED
        A job was cancelled; it delivers no result.
    """

    CHANGED = "changed"
    OPENED = "opened"
    SAVED = "saved"
    CAMERA = "camera"
    DISPLAY = "display"
    COMPARE = "compare"
    STATUS = "status"
    WARNING = "warning"
    JOB_STARTED = "job_started"
    JOB_PROGRESS = "job_progress"
    JOB_DONE = "job_done"
    JOB_FAILED = "job_failed"
    JOB_CANCELLED = "job_cancelled"


#: The kinds that end a job: exactly one of them is delivered per job.
JOB_ENDS = frozenset({EventKind.JOB_DONE, EventKind.JOB_FAILED, EventKind.JOB_CANCELLED})


@dataclass(frozen=True)
class Event:
    """What happened, for the listeners of an :class:`~vislight.app.state.AppModel`.

    Parameters
    ----------
    kind : EventKind
        What happened (a plain string is converted; an undeclared one is a ``ValueError``).
    change : Change, optional
        The document's change (``CHANGED``, ``OPENED``).
    message : str
        A message for the user (``SAVED``, ``STATUS``, ``WARNING``, ``JOB_PROGRESS``,
        ``JOB_FAILED``).
    job : Job, optional
        The job that the event is about (the ``JOB_*`` kinds).
    fraction : float, optional
        How far the job is, 0 to 1 (``JOB_PROGRESS``).
    result : object
        The job's result (``JOB_DONE``).
    error : BaseException, optional
        What the job raised (``JOB_FAILED``).
    """

    kind: EventKind
    change: Change | None = None
    message: str = ""
    job: Any = None  # a vislight.app.jobs.Job (which imports this module)
    fraction: float | None = None
    result: Any = None
    error: BaseException | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", EventKind(self.kind))
