"""Unsaved work is kept, without Qt: what a close does to the autosave (decide_close), an
autosave folder that cannot be written, a recovered session unsaved until saved."""

from __future__ import annotations

import pytest

from vislight.app.autosave import (
    Autosave,
    CloseAnswer,
    crashed_sessions,
    decide_close,
    unwritable,
)
from vislight.app.history import History
from vislight.scene import Scene, load_scene


@pytest.fixture
def autosave(tmp_path):
    a = Autosave(tmp_path / "autosave")
    yield a
    a.close()


def test_an_unmodified_close_proceeds_and_removes_the_autosave(autosave):
    for answer in (None, CloseAnswer.CANCEL):  # nothing to ask: the answer does not matter
        d = decide_close(False, answer, autosave)
        assert d.proceed and not d.keep_autosave and d.note == ""


def test_cancel_keeps_the_window_and_the_autosave(autosave):
    d = decide_close(True, CloseAnswer.CANCEL, autosave)
    assert not d.proceed and d.keep_autosave


def test_discard_and_a_save_that_succeeded_remove_the_autosave(autosave):
    for d in (decide_close(True, "discard", autosave),
              decide_close(True, CloseAnswer.SAVE, autosave, saved=True)):  # fmt: skip
        assert d.proceed and not d.keep_autosave and d.note == ""


def test_a_save_that_did_not_happen_cancels_the_close(autosave):
    d = decide_close(True, CloseAnswer.SAVE, autosave, saved=False)  # dialog cancelled, or failed
    assert not d.proceed and d.keep_autosave


def test_nobody_to_ask_closes_and_keeps_the_autosave_saying_where(autosave):
    d = decide_close(True, None, autosave)
    assert d.proceed and d.keep_autosave
    assert str(autosave.path) in d.note and "Recover" in d.note


def test_nobody_to_ask_without_an_autosave_says_the_changes_are_lost(tmp_path):
    (tmp_path / "file").write_text("")
    a = Autosave(tmp_path / "file" / "sub")
    d = decide_close(True, None, a)
    assert d.proceed and not d.keep_autosave
    assert d.note.startswith("unsaved changes lost") and str(tmp_path / "file") in d.note


def test_a_bad_answer_is_refused(autosave):
    with pytest.raises(ValueError):
        decide_close(True, "maybe", autosave)


@pytest.mark.parametrize("where", ["file", "under_a_file"])
def test_an_autosave_folder_that_cannot_be_written_is_unavailable_never_raising(tmp_path, where):
    # A regular file where the folder should be (root is not stopped by permission bits).
    (tmp_path / "file").write_text("keep me")
    folder = tmp_path / "file" if where == "file" else tmp_path / "file" / "sub"
    a = Autosave(folder)
    assert not a.available
    reason = a.unavailable
    assert "\n" not in reason and str(tmp_path / "file") in reason
    assert ("not a folder" in reason) if where == "file" else ("Not a directory" in reason)
    assert a.write(Scene.single(mesh="cube")) is None  # nothing written, nothing raised
    assert (tmp_path / "file").read_text() == "keep me"
    assert crashed_sessions(folder) == []
    a.close(clean=True)  # no lock to release: nothing raised
    a.close(clean=False)


def test_unwritable_names_the_path_and_the_reason(tmp_path):
    assert unwritable(tmp_path / "new" / "folder") is None  # created
    assert (tmp_path / "new" / "folder").is_dir()
    assert list((tmp_path / "new" / "folder").iterdir()) == []  # its probe removed
    (tmp_path / "f").write_text("")
    assert unwritable(tmp_path / "f") == f"{tmp_path / 'f'} is a file, not a folder"
    assert unwritable(tmp_path / "f" / "x") == f"{tmp_path / 'f' / 'x'}: Not a directory"


def test_an_available_autosave_writes_and_a_kept_one_is_recoverable(tmp_path):
    a = Autosave(tmp_path)
    assert a.available and a.unavailable is None
    a.write(Scene.single(mesh="cube"))
    a.close(clean=False)  # what a close that keeps the autosave does
    (found,) = crashed_sessions(tmp_path)
    assert load_scene(found.path).subject.mesh == "cube"


def test_a_history_cleared_unsaved_is_modified_until_saved():
    h = History()
    h.clear(saved=False)
    assert not h.clean
    h.set_clean()
    assert h.clean


def test_a_recovered_session_counts_as_unsaved_until_saved(make_app, tmp_path):
    app = make_app()
    assert not app.modified
    app.open(Scene.single(mesh="cube"), saved=False)  # what File > Recover opens
    assert app.modified
    app.set_params("right", sigma=0.4)
    app.undo()
    assert app.modified  # undoing every later change does not make it saved
    app.save(tmp_path / "s.toml")
    assert not app.modified
    app.open(Scene.single(mesh="cube"))  # a file opened: as saved
    assert not app.modified
