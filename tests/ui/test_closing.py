"""Closing the real window with unsaved changes: Save / Discard / Cancel, what each does to the
window, the file and the autosave; a recovered session is unsaved until saved."""

from __future__ import annotations

import pytest
from qtpy import QtCore, QtWidgets

from vislight.app.autosave import Autosave
from vislight.scene import Scene, load_scene
from vislight.ui import menus


def answer(button, seen: list, tries: int = 250) -> None:
    """Click ``button`` of the next modal message box (from within its own event loop)."""

    def click(left=tries):
        box = QtWidgets.QApplication.activeModalWidget()
        if not isinstance(box, QtWidgets.QMessageBox):
            if left:
                QtCore.QTimer.singleShot(20, lambda: click(left - 1))
            return
        seen.append(box.text())
        box.button(button).click()

    QtCore.QTimer.singleShot(0, click)


@pytest.fixture
def changed(make_main_window, qtbot):
    """A window that asks on close, with one change autosaved."""
    win = make_main_window()
    win.ask_on_close = True  # (as while app.exec() runs)
    win.model.set_params("right", sigma=0.45)
    assert win.autosave() == win.autosave_file.path
    assert win.windowTitle().startswith("untitled *")
    return win


def test_cancel_keeps_the_window_the_document_and_the_autosave(changed, qtbot):
    seen = []
    answer(QtWidgets.QMessageBox.Cancel, seen)
    assert not changed.close()
    assert seen == ["Save the changes to untitled before closing?"]
    assert changed.isVisible() and changed.model.modified
    assert changed.model.scene.view("right").params["sigma"] == 0.45
    assert changed.windowTitle().startswith("untitled *")
    assert changed.autosave_file.path.is_file()
    changed.model.set_params("right", sigma=0.5)  # the window still works
    assert changed.autosave() is not None
    changed.ask_on_close = False  # (the fixture's close: nobody to ask)


def test_discard_closes_and_removes_the_autosave(changed):
    seen = []
    answer(QtWidgets.QMessageBox.Discard, seen)
    assert changed.close()
    assert len(seen) == 1 and not changed.isVisible()
    assert not changed.autosave_file.path.exists()


def test_save_without_a_file_asks_where_writes_it_and_removes_the_autosave(
    changed, tmp_path, monkeypatch
):
    where = tmp_path / "kept.toml"
    asked = []

    def get_save_file_name(*args, **kwargs):
        asked.append(args)
        return str(where), ""

    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", get_save_file_name)
    answer(QtWidgets.QMessageBox.Save, [])
    assert changed.close()
    assert len(asked) == 1 and not changed.isVisible()
    assert load_scene(where, sessions=True).view("right").params["sigma"] == 0.45
    assert not changed.autosave_file.path.exists()


def test_save_to_the_sessions_own_file_asks_nothing_more(make_main_window, tmp_path, monkeypatch):
    win = make_main_window()
    win.ask_on_close = True
    win.save_session(tmp_path / "s.toml")
    win.model.set_params("right", sigma=0.3)
    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName",
                        lambda *a, **k: pytest.fail("asked where to save"))  # fmt: skip
    seen = []
    answer(QtWidgets.QMessageBox.Save, seen)
    assert win.close()
    assert seen == ["Save the changes to s.toml before closing?"]
    assert load_scene(tmp_path / "s.toml", sessions=True).view("right").params["sigma"] == 0.3


def test_a_cancelled_save_dialog_cancels_the_close(changed, monkeypatch):
    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", lambda *a, **k: ("", ""))
    answer(QtWidgets.QMessageBox.Save, [])
    assert not changed.close()
    assert changed.isVisible() and changed.model.modified
    assert changed.autosave_file.path.is_file()
    changed.ask_on_close = False


def test_an_unmodified_window_closes_without_asking(make_main_window, qtbot):
    win = make_main_window()
    win.ask_on_close = True
    win.model.set_params("right", sigma=0.45)
    win.model.undo()  # back to the document as opened
    assert not win.model.modified
    win.autosave()
    seen = []
    answer(QtWidgets.QMessageBox.Cancel, seen, tries=5)
    assert win.close()
    qtbot.wait(200)  # (the helper gives up)
    assert seen == [] and not win.autosave_file.path.exists()


def test_a_close_nobody_can_answer_keeps_the_autosave_and_says_so(make_main_window, capfd):
    win = make_main_window()  # ask_on_close None: no event loop runs here, so nobody is asked
    win.model.set_params("right", sigma=0.45)
    capfd.readouterr()
    assert win.close()
    err = capfd.readouterr().err
    assert (
        f"vislight: warning: unsaved changes kept in the autosave in {win.autosave_file.path}"
        in err
    )
    kept = load_scene(win.autosave_file.path, sessions=True)
    assert kept.view("right").params["sigma"] == 0.45  # written as it was at the close


def test_a_recovered_session_shows_a_star_and_asks_on_close(make_main_window, tmp_path):
    folder = tmp_path / "autosave"
    crashed = Autosave(folder)
    crashed.write(Scene.single(mesh="cube").with_views(right="phong"))
    crashed.close(clean=False)  # as a crash leaves it
    win = make_main_window(autosave_dir=folder)
    win.ask_on_close = True
    assert len(win.crashed) == 1 and not win.model.modified
    menus.recover(win, 0)
    assert win.model.scene.subject.mesh == "cube" and win.model.modified
    assert win.windowTitle().startswith("untitled *")
    assert not crashed.path.exists()  # its own autosave holds it now
    seen = []
    answer(QtWidgets.QMessageBox.Cancel, seen)
    assert not win.close()
    assert seen and win.isVisible() and win.autosave_file.path.is_file()
    assert load_scene(win.autosave_file.path, sessions=True).subject.mesh == "cube"
    answer(QtWidgets.QMessageBox.Discard, seen)
    assert win.close() and len(seen) == 2
    assert not win.autosave_file.path.exists()


def test_while_the_event_loop_runs_the_default_asks(make_main_window):
    win = make_main_window()  # ask_on_close None: asks only where a user is there (app.exec())
    win.model.set_params("right", sigma=0.45)
    seen, closed = [], []
    loop = QtCore.QEventLoop()

    def close():
        answer(QtWidgets.QMessageBox.Cancel, seen)
        closed.append(win.close())
        loop.quit()

    QtCore.QTimer.singleShot(0, close)
    loop.exec()
    assert seen and closed == [False] and win.isVisible()
