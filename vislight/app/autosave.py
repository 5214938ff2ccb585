"""Autosave that survives crashes and second instances (no Qt).

Every running app writes its own file, ``session-<pid>-<start>.toml``, in the
autosave folder, atomically (:func:`vislight.files.atomic_write`), and holds an
exclusive lock (``flock``) on a lock file of the same name for as long as it
runs. The kernel drops the lock when the process dies, however it dies: a
session whose lock nobody holds is a crashed one, kept until the user
recovers or discards it (:func:`crashed_sessions`). A clean exit removes the
instance's own file. No instance ever writes another's file.
"""

from __future__ import annotations

import fcntl
import os
import time
from dataclasses import dataclass
from pathlib import Path

from vislight.files import atomic_write
from vislight.scene.document import Scene
from vislight.scene.reading import load_scene
from vislight.scene.writing import scene_to_toml

__all__ = ["Autosave", "CrashedSession", "crashed_sessions", "default_folder"]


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
    """Autosaves whose instance is gone without a clean exit, newest first."""
    folder = Path(folder) if folder is not None else default_folder()
    out = []
    for path in folder.glob("session-*.toml"):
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
        Default :func:`default_folder`.
    """

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_folder()
        self.folder.mkdir(parents=True, exist_ok=True)
        stem = f"session-{os.getpid()}-{time.time_ns()}"
        self.path = self.folder / f"{stem}.toml"
        self.lock_path = self.folder / f"{stem}.lock"
        self._lock_fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o600)
        fcntl.flock(self._lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        self.last_error: str | None = None

    def write(self, scene: Scene) -> Path:
        """Write ``scene`` (atomically). Raises OSError, or ValueError for a document that
        cannot be written (a value TOML has no word for)."""
        return atomic_write(self.path, scene_to_toml(scene))

    def close(self, clean: bool = True) -> None:
        """Release the lock; a clean exit also removes this instance's autosave."""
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
