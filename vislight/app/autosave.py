"""Autosave that survives crashes and second instances (no Qt).

Every running app writes its own file, ``session-<pid>-<start>.toml``, in the
autosave folder, atomically (:func:`vislight.files.atomic_write`), and holds an
exclusive lock (``flock``) on a lock file of the same name for as long as it
runs. The kernel drops the lock when the process dies, however it dies: a
session whose lock nobody holds is a crashed one, kept until the user
recovers or discards it (:func:`crashed_sessions`). No instance ever writes another's
file.

Closing keeps unsaved work (:func:`decide_close`): the instance's own file is removed only
when nothing is unsaved, after a save, or after the user's explicit Discard; a close nobody
is there to answer (a screenshot run, a script, a test) never asks and keeps the autosave of
a modified session, saying so in one line. A recovered session counts as unsaved until it is
saved (``AppModel.open(..., saved=False)``).

Where the folder cannot be written (HOME or ``$VISLIGHT_AUTOSAVE`` read-only, a file where a
folder should be), :class:`Autosave` is *unavailable*: :attr:`Autosave.unavailable` says
why in one line, :meth:`Autosave.write` writes nothing, and the app keeps the session in
memory only (said once, at start).
"""

from __future__ import annotations

import fcntl
import os
import tempfile
import time
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from vislight.files import atomic_write
from vislight.scene.document import Scene
from vislight.scene.reading import load_scene
from vislight.scene.writing import scene_to_toml

__all__ = [
    "Autosave",
    "CloseAnswer",
    "Closing",
    "CrashedSession",
    "crashed_sessions",
    "decide_close",
    "default_folder",
    "unwritable",
]


def default_folder() -> Path:
    """``$VISLIGHT_AUTOSAVE``, else ``$XDG_STATE_HOME/vislight/autosave``
    (``~/.local/state/vislight/autosave``)."""
    env = os.environ.get("VISLIGHT_AUTOSAVE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(
        os.path.expanduser("~"), ".local", "state"
    )
    return Path(base) / "vislight" / "autosave"


def _reason(exc: OSError, folder: Path) -> str:
    """An OSError as the user's words: what stood in the way, and why."""
    if isinstance(exc, FileExistsError) and not folder.is_dir():
        return f"{folder} is a file, not a folder"
    where = exc.filename if exc.filename is not None else folder
    return f"{where}: {exc.strerror or exc}"


def unwritable(folder: str | Path) -> str | None:
    """Why no file can be written in ``folder`` (created if missing), or None where it can.

    The folder is created and a temporary file made in it and removed: the check that also
    holds for root (whom permission bits do not stop, unlike a read-only file system or a
    regular file where a folder should be).

    Parameters
    ----------
    folder : path

    Returns
    -------
    str or None
        One line naming the path and the reason, e.g. ``"/x/file is a file, not a folder"``.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        return _reason(exc, folder)
    return None


def _locked_by_someone(lock: Path) -> bool:
    """Whether a live process holds ``lock`` (False if the file is gone)."""
    try:
        fd = os.open(lock, os.O_RDWR)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return True
    else:
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    finally:
        os.close(fd)


@dataclass(frozen=True)
class CrashedSession:
    """An autosave left by an instance that did not exit cleanly."""

    path: Path
    saved: float  # modification time, seconds since the epoch

    def summary(self, registry=None) -> str:
        """When it was saved and what it holds (objects and the two views' models)."""
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(self.saved))
        try:
            s = load_scene(self.path, registry, sessions=True).with_views()
        except Exception as exc:  # noqa: BLE001 - shown as it is: the file may be damaged
            return f"{when}: unreadable ({exc})"
        names = ", ".join(f"{o.name} ({o.mesh})" for o in s.objects)
        return f"{when}: {names}; {s.subject.model} | {s.views.right.model}"

    def discard(self) -> None:
        """Delete the file (and its lock file)."""
        for p in (self.path, self.path.with_suffix(".lock")):
            try:
                p.unlink()
            except FileNotFoundError:
                pass


def crashed_sessions(folder: Path | None = None) -> list[CrashedSession]:
    """Autosaves whose instance is gone without a clean exit, newest first (none where the
    folder cannot be read: a file, a path under a file, no permission)."""
    folder = Path(folder) if folder is not None else default_folder()
    out = []
    try:
        paths = list(folder.glob("session-*.toml")) if folder.is_dir() else []
    except OSError:
        paths = []
    for path in paths:
        if not _locked_by_someone(path.with_suffix(".lock")):
            try:
                out.append(CrashedSession(path, path.stat().st_mtime))
            except FileNotFoundError:  # discarded meanwhile
                continue
    return sorted(out, key=lambda c: c.saved, reverse=True)


class Autosave:
    """This instance's autosave file, locked while the instance runs.

    Parameters
    ----------
    folder : Path, optional
        Default :func:`default_folder`. Where it cannot be written, the autosave is
        :attr:`unavailable` (never an exception): the session is then kept in memory only.
    """

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_folder()
        stem = f"session-{os.getpid()}-{time.time_ns()}"
        self.path = self.folder / f"{stem}.toml"
        self.lock_path = self.folder / f"{stem}.lock"
        self.last_error: str | None = None
        self._lock_fd: int | None = None
        #: Why this instance cannot autosave (one line naming the path), or None.
        self.unavailable: str | None = unwritable(self.folder)
        if self.unavailable is None:
            try:
                self._lock_fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o600)
                fcntl.flock(self._lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                if self._lock_fd is not None:
                    os.close(self._lock_fd)
                    self._lock_fd = None
                self.unavailable = _reason(exc, self.folder)

    @property
    def available(self) -> bool:
        """Whether this instance autosaves (its folder could be written at start)."""
        return self.unavailable is None

    def write(self, scene: Scene) -> Path | None:
        """Write ``scene`` (atomically); None, writing nothing, where the autosave is
        :attr:`unavailable`. Raises OSError, or ValueError for a document that cannot be
        written (a value TOML has no word for)."""
        if not self.available:
            return None
        return atomic_write(self.path, scene_to_toml(scene))

    def close(self, clean: bool = True) -> None:
        """Release the lock; ``clean`` also removes this instance's autosave (``False``: it
        stays, a crashed session for the next start's File > Recover)."""
        if self._lock_fd is None:
            return
        if clean:
            for p in (self.path, self.lock_path):
                try:
                    p.unlink()
                except FileNotFoundError:
                    pass
        fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
        os.close(self._lock_fd)
        self._lock_fd = None


# ----------------------------------------------------------------------
# Closing with unsaved work
RECOVER_HINT = "File \u25b8 Recover autosaved session at the next start"


class CloseAnswer(StrEnum):
    """The user's answer to "save the changes before closing?"."""

    SAVE = "save"
    DISCARD = "discard"
    CANCEL = "cancel"


@dataclass(frozen=True)
class Closing:
    """What a close does (:func:`decide_close`).

    Attributes
    ----------
    proceed : bool
        The window closes (False: it stays open, the document and its autosave intact).
    keep_autosave : bool
        This instance's autosave stays on disk when it closes, written once more as the
        session is now (File > Recover of a later start offers it).
    note : str
        One line for the user (standard error) where unsaved work is kept or lost without
        being asked; empty otherwise.
    """

    proceed: bool
    keep_autosave: bool
    note: str = ""


def decide_close(
    modified: bool,
    answer: CloseAnswer | str | None,
    autosave: Autosave | None = None,
    saved: bool = False,
) -> Closing:
    """May a close proceed, and what happens to the autosave.

    Parameters
    ----------
    modified : bool
        Whether the document has unsaved changes (``AppModel.modified``; a recovered
        session has until saved).
    answer : CloseAnswer, str or None
        The user's answer to Save / Discard / Cancel; None where nobody was asked: an
        unmodified document, or a close without a user to answer (a screenshot run, a
        script, a test), which never prompts.
    autosave : Autosave, optional
        This instance's autosave (for the note of an unanswered close).
    saved : bool
        After :attr:`CloseAnswer.SAVE`: whether the save succeeded (False: its dialog was
        cancelled or the write failed; the close is then cancelled too).

    Returns
    -------
    Closing
        Unmodified: close and remove the autosave. Save (succeeded) or Discard: close and
        remove it. Cancel, or a save that did not happen: stay open. Nobody asked: close and
        keep the autosave, with a note naming it (or saying the changes are lost where the
        autosave is unavailable).
    """
    if not modified:
        return Closing(proceed=True, keep_autosave=False)
    if answer is None:
        if autosave is not None and not autosave.available:
            return Closing(
                True, False, f"unsaved changes lost: no autosave ({autosave.unavailable})"
            )
        where = f" in {autosave.path}" if autosave is not None else ""
        note = f"unsaved changes kept in the autosave{where}: {RECOVER_HINT}"
        return Closing(proceed=True, keep_autosave=True, note=note)
    answer = CloseAnswer(answer)
    if answer is CloseAnswer.DISCARD:
        return Closing(proceed=True, keep_autosave=False)
    if answer is CloseAnswer.SAVE and saved:
        return Closing(proceed=True, keep_autosave=False)
    return Closing(proceed=False, keep_autosave=True)  # Cancel, or no save
