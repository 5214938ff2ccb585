"""Closing the main window without losing work, and saying once what cannot be kept on disk.

Closing with unsaved changes asks **Save / Discard / Cancel** where a user is there to answer;
what the close then does to the autosave is the app's decision
(:func:`vislight.app.autosave.decide_close`, Qt-free). Whether to ask is the window's
``ask_on_close`` attribute: True or False decide it; None (the default) asks only while the
application's event loop runs (``app.exec()``), so a close from a script, a ``--screenshot``
run or a test never asks: it keeps the autosave of a modified session and says so on
standard error.

An autosave folder or a settings file that cannot be written (HOME read-only, a file where a
folder should be) is said once at start, in the status bar and on standard error, one line
each naming the path and the reason; the window runs without it.
"""

from __future__ import annotations

import sys
from pathlib import Path

from qtpy import QtCore, QtWidgets

from vislight.app.autosave import CloseAnswer, Closing, decide_close, unwritable
from vislight.ui.menus import SESSION_FILTER

__all__ = [
    "ask_unsaved",
    "asks",
    "autosave",
    "decide",
    "finish",
    "say_storage_problems",
    "storage_problems",
]

SETTINGS_OFF = "window layout and recent files are not kept"


def storage_problems(win) -> list[str]:
    """What ``win`` (a :class:`~vislight.ui.main_window.QtMainWindow`) cannot keep on disk,
    one line each (the path and the reason)."""
    out = []
    if not win.autosave_file.available:
        out.append("autosave off, the session is kept in memory only (save it to keep it): "
                   + win.autosave_file.unavailable)  # fmt: skip
    name = win.settings.fileName()
    why = None
    if win.settings.status() != QtCore.QSettings.NoError:
        why = f"{name}: cannot be read"
    elif name and Path(name).is_dir():
        why = f"{name} is a folder, not a file"
    elif name:
        why = unwritable(Path(name).parent)
    if why:
        out.append(f"{SETTINGS_OFF}: {why}")
    return out


def say_storage_problems(win) -> None:
    """Say :func:`storage_problems` once: standard error and the status bar (``win.errors``
    too); kept in ``win.storage_problems``."""
    win.storage_problems = storage_problems(win)
    for problem in win.storage_problems:
        print(f"vislight: warning: {problem}", file=sys.stderr)
        win.report(problem, dialog=False)
    if win.storage_problems:
        win.statusBar().showMessage("; ".join(win.storage_problems), 30000)


def autosave(win) -> Path | None:
    """Write ``win``'s autosave (atomically); None where it failed (shown in the status bar,
    never swallowed) or the autosave is unavailable (said once, at start)."""
    try:
        return win.autosave_file.write(win.model.current_scene())
    except (OSError, ValueError, TypeError) as exc:
        win.report(f"autosave failed: {exc}", dialog=False)
        return None


def asks(win) -> bool:
    """Whether a close of ``win`` with unsaved changes asks now (see the module's text)."""
    if win.ask_on_close is not None:
        return win.ask_on_close
    return QtCore.QThread.currentThread().loopLevel() > 0  # app.exec() runs: a user is there


def ask_unsaved(win) -> CloseAnswer:
    """Save / Discard / Cancel for the unsaved changes (a modal message box; Escape cancels)."""
    b = QtWidgets.QMessageBox
    answers = {
        b.Save: CloseAnswer.SAVE,
        b.Discard: CloseAnswer.DISCARD,
        b.Cancel: CloseAnswer.CANCEL,
    }
    name = win.model.path.name if win.model.path else "untitled"
    box = b(b.Warning, "vislight", f"Save the changes to {name} before closing?",
            b.Save | b.Discard | b.Cancel, win)  # fmt: skip
    box.setObjectName("unsaved_changes")
    box.setInformativeText("Your changes are lost if you don't save them.")
    box.setDefaultButton(b.Save)
    box.setEscapeButton(b.Cancel)
    box.exec()
    return answers.get(box.standardButton(box.clickedButton()), CloseAnswer.CANCEL)


def _save(win) -> bool:
    """Save (asking where if the session has no file yet); False if cancelled or failed."""
    path = win.model.path
    if path is None:
        path, _ = QtWidgets.QFileDialog.getSaveFileName(
            win, "Save session", "session.toml", SESSION_FILTER
        )
        if not path:
            return False
    return win.guard(win.save_session, path)


def decide(win) -> Closing:
    """Ask where there is someone to ask, and decide what closing ``win`` does (a window
    already closed closes again without asking)."""
    if win.close_decision is not None:
        return win.close_decision
    modified = win.model.scene is not None and win.model.modified
    answer = ask_unsaved(win) if modified and asks(win) else None
    saved = answer is CloseAnswer.SAVE and _save(win)
    return decide_close(modified, answer, win.autosave_file, saved)


def finish(win, decision: Closing) -> None:
    """The close's end for the files: the settings' failure said (unless said at start), the
    autosave written once more and kept, or removed, as ``decision`` says, and its note."""
    if win.close_decision is not None:
        return
    win.close_decision = decision
    said = any(p.startswith(SETTINGS_OFF) for p in getattr(win, "storage_problems", []))
    if win.settings.status() != QtCore.QSettings.NoError and not said:
        print(f"vislight: warning: {SETTINGS_OFF}: {win.settings.fileName()}: cannot be "
              "written", file=sys.stderr)  # fmt: skip
    note = decision.note
    if decision.keep_autosave and win.autosave() is None:
        note = f"unsaved changes lost: {win.last_error}"
    if note:
        print(f"vislight: warning: {note}", file=sys.stderr)
    win.autosave_file.close(clean=not decision.keep_autosave)
