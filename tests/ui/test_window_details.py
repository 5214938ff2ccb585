"""The window's smaller promises, in the real window: Recover says what it recovered, Open
recent lists opened meshes, Help lists each shortcut once, a parameter box grows for its rows,
the "simulating:" line is as tall as its text."""

from __future__ import annotations

import numpy as np
import trimesh
from qtpy import QtGui, QtWidgets

from vislight.scene import Scene
from vislight.scene.writing import scene_to_toml
from vislight.ui import menus


def test_recover_says_what_it_recovered(make_main_window, qtbot, tmp_path):
    folder = tmp_path / "autosave"
    folder.mkdir()
    crashed = Scene().with_views()
    crashed.subject.mesh, crashed.subject.model = "cube", "phong"
    # An autosave whose lock nobody holds: an instance that crashed.
    (folder / "session-1-1.toml").write_text(scene_to_toml(crashed))
    win = make_main_window(autosave_dir=folder)
    assert len(win.crashed) == 1
    menus.recover(win, 0)
    assert win.model.scene.subject.mesh == "cube"
    message = win.statusBar().currentMessage()
    assert message.startswith("recovered the session autosaved ")
    assert "unreadable" not in message and "No such file" not in message
    assert "cube" in message and "phong" in message


def ply(path) -> str:
    trimesh.creation.icosphere(subdivisions=2).export(path)
    return str(path)


def test_open_recent_lists_the_meshes_opened(make_main_window, qtbot, tmp_path, monkeypatch):
    win = make_main_window()
    assert not win.recent_menu.isEnabled()  # a fresh user: nothing opened yet
    first, second = ply(tmp_path / "first.ply"), ply(tmp_path / "second.ply")
    monkeypatch.setattr(QtWidgets.QFileDialog, "getOpenFileName", lambda *a, **k: (first, ""))
    win.action_open_mesh.trigger()  # File > Open mesh
    assert win.model.scene.subject.mesh == first
    win.scene_panel.meshRequested.emit(second)  # the scene panel's "Open mesh..."
    assert win.model.scene.subject.mesh == second
    win.scene_panel.meshRequested.emit("sphere")  # a built-in is no file to reopen
    assert win.recent_menu.isEnabled()
    assert [a.text() for a in win.recent_menu.actions()] == ["second.ply", "first.ply"]
    win.recent_menu.actions()[1].trigger()
    assert win.model.scene.subject.mesh == first  # opened again, as a mesh


def test_help_lists_each_shortcut_once(make_main_window, qtbot):
    win = make_main_window()
    (help_action,) = [a for a in win.findChildren(QtGui.QAction)
                      if a.text().replace("&", "") == "Keyboard shortcuts"]  # fmt: skip
    help_action.trigger()
    text = win.dialog.text()
    win.dialog.close()
    for key in ("Ctrl+K", "Ctrl+B", "Ctrl+M", "F5"):
        assert text.count(f"<b>{key}</b>") == 1, key
    keys = [k for k, _ in menus.shortcut_rows(win)]
    assert len(keys) == len(set(keys)), keys


def test_a_parameter_box_grows_for_the_rows_of_a_new_model(make_main_window, qtbot):
    win = make_main_window(size=(1366, 768))
    view = win.right
    one_row = view.params_scroll.height()
    win.model.set_model("right", "ward")  # two rows where Oren-Nayar had one
    qtbot.wait(100)
    scroll = view.params_scroll
    need = scroll.widget().sizeHint().height()
    qtbot.waitUntil(lambda: scroll.height() >= need, timeout=3000)
    assert scroll.height() > one_row
    assert not scroll.verticalScrollBar().isVisible()


def ink_rows(image: QtGui.QImage) -> int:
    """How many rows of ``image`` hold text (pixels darker than the background's)."""
    img = image.convertToFormat(QtGui.QImage.Format_Grayscale8)
    w, h = img.width(), img.height()
    a = np.frombuffer(img.constBits(), np.uint8, img.bytesPerLine() * h)
    a = a.reshape(h, img.bytesPerLine())[:, :w].astype(int)
    background = np.median(a)
    return int(((a < background - 60).any(axis=1)).sum())


def test_the_simulating_line_is_as_tall_as_its_text(make_main_window, qtbot):
    win = make_main_window(size=(1366, 768))
    label = win.left.effects
    assert "simulating:" in label.text()
    metrics = QtGui.QFontMetrics(label.font())
    assert label.height() >= metrics.height()
    # The line as drawn holds the text as drawn alone in the same font: not smaller, not cut.
    alone = QtWidgets.QLabel(QtGui.QTextDocumentFragment.fromHtml(label.text()).toPlainText())
    alone.setFont(label.font())
    alone.adjustSize()
    shown, reference = ink_rows(label.grab().toImage()), ink_rows(alone.grab().toImage())
    assert reference >= 0.6 * metrics.height()
    assert shown >= reference, (shown, reference)


def test_an_stl_file_opens_smooth_and_the_scene_panel_turns_it_faceted(
    make_main_window, qtbot, tmp_path
):
    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(subdivisions=3).export(path)
    win = make_main_window()
    panel = win.scene_panel
    assert not panel.normals_row.isEnabled()  # a built-in object: its own exact normals
    win.model.set_mesh(str(path))
    assert panel.normals_row.isEnabled() and panel.smooth.isChecked()
    assert panel.crease.value() == 30.0
    assert win.left.scene_view.mesh.poly.n_points == 642  # welded, smooth
    panel.smooth.click()  # off: the file's facets
    assert win.model.scene.subject.smooth_normals is False
    assert win.left.scene_view.mesh.poly.n_points == 3 * 1280
    assert win.right.scene_view.mesh.poly.n_points == 3 * 1280
    assert not panel.crease.isEnabled()
    win.save_session(tmp_path / "s.toml")
    assert "smooth_normals = false" in (tmp_path / "s.toml").read_text()
    win.model.undo()
    assert win.model.scene.subject.smooth_normals is None and panel.smooth.isChecked()
    assert win.left.scene_view.mesh.poly.n_points == 642
