"""The main window's menus, file dialogs, recent files and window settings."""

from __future__ import annotations

import platform
from collections.abc import Callable
from pathlib import Path

import vtkmodules
from qtpy import QT_VERSION, QtCore, QtGui, QtWidgets

from vislight import __version__
from vislight.app.autosave import crashed_sessions
from vislight.app.cost import mitsuba_version
from vislight.models.plugins import user_plugin_dir
from vislight.scene.assets import BUILTIN_MESHES, MESH_SUFFIXES
from vislight.scene.reading import load_scene
from vislight.ui import display, material_browser, shots, wipe
from vislight.ui.scene_panel import MESH_FILTER

__all__ = ["build", "refresh_edit", "add_recent", "recent_files", "restore_settings",
           "save_settings", "open_mesh", "shortcut_rows"]  # fmt: skip

SESSION_FILTER = "vislight sessions and scene files (*.toml);;All files (*)"
PNG_FILTER = "PNG images (*.png)"
MAX_RECENT = 8


def _action(win, menu, text: str, slot: Callable, shortcut=None, checkable: bool = False,
            checked: bool = False) -> QtWidgets.QAction:  # fmt: skip
    a = QtWidgets.QAction(text, win)
    if shortcut is not None:
        a.setShortcut(QtGui.QKeySequence(shortcut))
    a.setCheckable(checkable)
    if checkable:
        a.setChecked(checked)
        a.toggled.connect(lambda on: win.guard(slot, on))
    else:
        a.triggered.connect(lambda _=False: win.guard(slot))
    menu.addAction(a)
    return a


def build(win) -> None:
    """The File, Edit, Models and View menus of ``win`` (a :class:`QtMainWindow`)."""
    m = win.model
    mb = win.menuBar()
    f = mb.addMenu("&File")
    win.action_open_mesh = _action(win, f, "Open &mesh\u2026", lambda: _open_mesh(win), "Ctrl+M")
    f.addSeparator()
    _action(win, f, "&Open session\u2026", lambda: _open_session(win), QtGui.QKeySequence.Open)
    win.recent_menu = f.addMenu("Open &recent")
    _action(win, f, "&Save session", lambda: _save(win), QtGui.QKeySequence.Save)
    _action(win, f, "Save session &as\u2026", lambda: _save_as(win), QtGui.QKeySequence.SaveAs)
    _action(win, f, "Recover &autosaved session\u2026", lambda: recover(win))
    f.addSeparator()
    exports = f.addMenu("&Export screenshot")
    for which, text in (("left", "&Left view"), ("right", "&Right view"), ("both", "&Both views"),
                        ("window", "&Window")):  # fmt: skip
        _action(win, exports, text + "\u2026", lambda w=which: _export(win, w))
    f.addSeparator()
    _action(win, f, "&Quit", win.close, QtGui.QKeySequence.Quit)

    e = mb.addMenu("&Edit")
    win.action_undo = _action(win, e, "&Undo", m.undo, QtGui.QKeySequence.Undo)
    win.action_redo = _action(win, e, "&Redo", m.redo, QtGui.QKeySequence.Redo)

    mm = mb.addMenu("&Models")
    win.action_reload = _action(win, mm, "&Reload models", win.reload_models, "F5")
    _action(win, mm, "Open plugin &folder", open_plugin_folder)
    mm.addSeparator()
    win.action_cost = win.cost_dock.toggleViewAction()
    win.action_cost.setText("&Cost and accuracy\u2026")
    win.action_cost.setShortcut(QtGui.QKeySequence("Ctrl+K"))
    mm.addAction(win.action_cost)
    win.action_materials = _action(
        win, mm, "Measured &materials\u2026", lambda: material_browser.open_for(win), "Ctrl+Shift+M"
    )

    v = mb.addMenu("&View")
    for preset, key in (("front", "1"), ("side", "2"), ("top", "3"), ("iso", "4")):
        _action(win, v, preset.capitalize(), lambda p=preset: m.set_view(p), key)
    _action(win, v, "&Reset camera", m.set_view, "R")
    win.action_ortho = _action(win, v, "&Orthographic projection",
                               lambda on: m.set_view(None, "ortho" if on else "perspective"),
                               checkable=True)  # fmt: skip
    v.addSeparator()
    win.action_link = _action(win, v, "&Link cameras", m.set_linked, "L", checkable=True,
                              checked=True)  # fmt: skip
    win.action_difference = _action(win, v, "&Difference mode (right view)",
                                    win.set_difference_mode, "D", checkable=True)  # fmt: skip
    win.action_overlay = _action(win, v, "Difference &overlay (scale, readout, metrics)",
                                 lambda on: m.set_comparison(overlay=on), "O", checkable=True,
                                 checked=True)  # fmt: skip
    win.action_wipe = _action(win, v, "&Wipe (left | right, drag the divider)",
                              lambda on: m.set_comparison(mode="wipe" if on else "views"), "W",
                              checkable=True)  # fmt: skip
    win.action_flicker = _action(win, v, "Flic&ker (left and right in turn)",
                                 lambda on: m.set_comparison(mode="flicker" if on else "views"),
                                 "K", checkable=True)  # fmt: skip
    win.flicker_rates = _flicker_rates(win, v.addMenu("Flicker &rate"))
    win.action_markers = _action(win, v, "Light &markers", win.set_markers, checkable=True,
                                 checked=True)  # fmt: skip
    _action(win, v, "&Frame all (objects and lights)", lambda: m.set_view(lights=True), "F")
    v.addSeparator()
    win.action_mark_clipped = _action(win, v, "Mark &clipped pixels",
                                      lambda on: display.set_mark_clipped(win, on), "C",
                                      checkable=True)  # fmt: skip
    display.build_menu(win, v)
    win.action_probe = _action(
        win, v, "Pixel &probe (hover)", lambda on: display.set_probe(win, on), "P", checkable=True
    )
    win.action_brdf = win.brdf_dock.toggleViewAction()
    win.action_brdf.setText("&BRDF plots")
    win.action_brdf.setShortcut(QtGui.QKeySequence("Ctrl+B"))
    v.addAction(win.action_brdf)
    v.addSeparator()
    docks = v.addMenu("&Panels")
    for dock in win.findChildren(QtWidgets.QDockWidget):
        docks.addAction(dock.toggleViewAction())

    h = mb.addMenu("&Help")
    _action(win, h, "&Keyboard shortcuts", lambda: shortcuts(win), QtGui.QKeySequence.HelpContents)
    _action(win, h, "&Documentation", lambda: open_docs(win))
    _action(win, h, "&About vislight", lambda: about(win))
    refresh_recent(win)


def _flicker_rates(win, menu) -> QtWidgets.QActionGroup:
    """The flicker's rates, one checkable entry each (the app's ``flicker_hz``)."""
    group = QtWidgets.QActionGroup(win)
    for hz in wipe.FLICKER_RATES:
        a = _action(win, menu, f"{hz:g} per second",
                    lambda on, r=hz: on and win.model.set_comparison(flicker_hz=r),
                    checkable=True, checked=hz == win.model.comparison.flicker_hz)  # fmt: skip
        a.setData(hz)
        group.addAction(a)
    return group


#: The shortcuts the Help menu lists (menu shortcuts are listed from the menus themselves).
VIEW_KEYS = (
    ("left drag", "rotate"),
    ("right drag, wheel, Up/Down", "zoom"),
    ("middle drag, Left/Right", "pan"),
    ("drag a light's marker", "move the light"),
    ("drag the wipe's divider", "move it (Wipe, W)"),
    ("hold Space", "the right view shows the left view's pixels (a flicker by hand)"),
)


def shortcut_rows(win) -> list[tuple[str, str]]:
    """(key, what it does) of every menu shortcut, each once (an action in two menus, as the
    docks' in View \u25b8 Panels, is one row), then the mouse controls."""
    rows, seen = [], set()
    for menu in win.menuBar().findChildren(QtWidgets.QMenu):
        for a in menu.actions():
            key = a.shortcut().toString(QtGui.QKeySequence.NativeText)
            row = (key, a.text().replace("&", "").rstrip("\u2026"))
            if key and a not in seen and row not in rows:
                seen.add(a)
                rows.append(row)
    return rows + list(VIEW_KEYS)


def shortcuts(win) -> None:
    """A dialog of every keyboard shortcut (from the menus) and the mouse controls."""
    rows = shortcut_rows(win)
    html = "<table>" + "".join(f"<tr><td><b>{k}</b></td><td>&nbsp;&nbsp;{v}</td></tr>"
                               for k, v in rows) + "</table>"  # fmt: skip
    box = QtWidgets.QMessageBox(QtWidgets.QMessageBox.NoIcon, "Keyboard shortcuts", html,
                                QtWidgets.QMessageBox.Ok, win)  # fmt: skip
    box.setObjectName("shortcuts_dialog")
    box.setModal(False)
    box.show()
    win.dialog = box


def versions(win) -> dict[str, str]:
    """vislight's, Python's, VTK's, Qt's, Mitsuba's versions and the OpenGL renderer."""
    caps = win.left.window.ReportCapabilities() or ""
    renderer = next((line.split(":", 1)[1].strip() for line in caps.splitlines()
                     if "OpenGL renderer string" in line), "unknown")  # fmt: skip
    return {
        "vislight": __version__,
        "Python": platform.python_version(),
        "VTK": vtkmodules.__version__,
        "Qt": QT_VERSION,
        "Mitsuba": mitsuba_version(),
        "OpenGL renderer": renderer,
    }


def about(win) -> None:
    html = (
        "<h3>vislight</h3><p>Lighting models compared side by side.</p><table>"
        + "".join(
            f"<tr><td>{k}</td><td>&nbsp;&nbsp;{v}</td></tr>" for k, v in versions(win).items()
        )
        + f"</table><p>Documentation: {DOCS}</p>"
    )
    box = QtWidgets.QMessageBox(QtWidgets.QMessageBox.Information, "About vislight", html,
                                QtWidgets.QMessageBox.Ok, win)  # fmt: skip
    box.setObjectName("about_dialog")
    box.setModal(False)
    box.show()
    win.dialog = box


#: The documentation: the README and docs/ beside the package.
DOCS = Path(__file__).resolve().parents[2] / "README.md"


def open_docs(win) -> None:
    QtGui.QDesktopServices.openUrl(QtCore.QUrl.fromLocalFile(str(DOCS)))
    win.statusBar().showMessage(f"documentation: {DOCS}", 8000)


def refresh_edit(win) -> None:
    """Undo/Redo texts and availability from the history."""
    h = win.model.history
    win.action_undo.setEnabled(h.can_undo)
    win.action_redo.setEnabled(h.can_redo)
    win.action_undo.setText(f"&Undo {h.undo_text()}" if h.can_undo else "&Undo")
    win.action_redo.setText(f"&Redo {h.redo_text()}" if h.can_redo else "&Redo")


# ----------------------------------------------------------------------
# Files
def _open_mesh(win) -> None:
    path, _ = QtWidgets.QFileDialog.getOpenFileName(win, "Open mesh", "", MESH_FILTER)
    if path:
        open_mesh(win, path)


def open_mesh(win, mesh: str | Path) -> None:
    """Show ``mesh`` (a built-in name or a mesh file) as the compared object; a file goes to
    File \u25b8 Open recent, as an opened session does."""
    win.model.set_mesh(mesh)
    if str(mesh) not in BUILTIN_MESHES and Path(mesh).is_file():
        add_recent(win, mesh)


def _open_session(win) -> None:
    path, _ = QtWidgets.QFileDialog.getOpenFileName(win, "Open session", "", SESSION_FILTER)
    if path:
        win.open_session(path)


def _save(win) -> None:
    if win.model.path is None:
        _save_as(win)
    else:
        win.save_session(win.model.path)


def _save_as(win) -> None:
    path, _ = QtWidgets.QFileDialog.getSaveFileName(
        win, "Save session", "session.toml", SESSION_FILTER
    )
    if path:
        win.save_session(path)


def _export(win, which: str) -> None:
    path, _ = QtWidgets.QFileDialog.getSaveFileName(
        win, "Export screenshot", f"vislight-{which}.png", PNG_FILTER
    )
    if path:
        out = shots.export_screenshot(win, which, path)
        win.statusBar().showMessage(f"wrote {out}", 5000)


def recover(win, index: int | None = None) -> None:
    """Open a crashed instance's autosave (``index`` into :func:`crashed_sessions`; None: ask)."""
    found = crashed_sessions(win.autosave_file.folder)
    if not found:
        raise FileNotFoundError(f"no autosaved session to recover in {win.autosave_file.folder}")
    if index is None:
        items = [c.summary(win.registry) for c in found]
        text, ok = QtWidgets.QInputDialog.getItem(
            win, "Recover autosaved session", "Sessions of instances that did not exit cleanly:",
            items, 0, False,
        )  # fmt: skip
        if not ok:
            return
        index = items.index(text)
    crashed = found[index]
    # Unsaved until saved (the title shows *; closing asks): its work is in no file of the user's.
    win.model.open(load_scene(crashed.path, win.registry, sessions=True), saved=False)
    summary = crashed.summary(win.registry)  # before the file goes
    if win.autosave() is not None:
        crashed.discard()  # now the running instance's own autosave holds it
    win.statusBar().showMessage(f"recovered the session autosaved {summary}", 8000)


def recent_files(win) -> list[str]:
    """The sessions and mesh files opened last, newest first (kept in the window's settings)."""
    value = win.settings.value("recent_sessions", [])
    if isinstance(value, str):
        value = [value]
    return [str(v) for v in (value or [])]


def add_recent(win, path) -> None:
    path = str(Path(path).resolve())
    recent = [p for p in recent_files(win) if p != path]
    win.settings.setValue("recent_sessions", [path] + recent[: MAX_RECENT - 1])
    refresh_recent(win)


def refresh_recent(win) -> None:
    win.recent_menu.clear()
    files = recent_files(win)
    for path in files:
        a = win.recent_menu.addAction(Path(path).name)
        a.setToolTip(path)
        if Path(path).suffix.lower() == ".toml":
            a.triggered.connect(lambda _=False, p=path: win.guard(win.open_session, p))
        else:  # a mesh file
            a.triggered.connect(lambda _=False, p=path: win.guard(open_mesh, win, p))
    win.recent_menu.setEnabled(bool(files))


# ----------------------------------------------------------------------
# Settings
#: The window's size where there is room for it (and no saved layout).
DEFAULT_SIZE = (1400, 820)


def fit_to_screen(win) -> None:
    """Keep the window inside its screen's available area: at most the default size, at most
    the area (less a margin), and moved back onto it where a restored geometry left it off."""
    screen = win.screen() or QtWidgets.QApplication.primaryScreen()
    if screen is None:
        return
    avail = screen.availableGeometry()
    g = win.frameGeometry() if win.isVisible() else win.geometry()
    w = min(g.width(), avail.width())
    h = min(g.height(), avail.height())
    if (w, h) != (g.width(), g.height()):
        win.resize(w - (g.width() - win.width()), h - (g.height() - win.height()))
    x = min(max(g.x(), avail.x()), avail.x() + avail.width() - w)
    y = min(max(g.y(), avail.y()), avail.y() + avail.height() - h)
    if (x, y) != (g.x(), g.y()):
        win.move(x, y)


def default_size(win) -> tuple[int, int]:
    """:data:`DEFAULT_SIZE`, or less on a smaller screen (the window then fills most of it)."""
    screen = win.screen() or QtWidgets.QApplication.primaryScreen()
    if screen is None:
        return DEFAULT_SIZE
    avail = screen.availableGeometry()
    return (min(DEFAULT_SIZE[0], int(avail.width() * 0.96)),
            min(DEFAULT_SIZE[1], int(avail.height() * 0.94)))  # fmt: skip


def _screen_key(win) -> str:
    """The available area of the window's screen, as the layout it was saved for."""
    screen = win.screen() or QtWidgets.QApplication.primaryScreen()
    if screen is None:
        return ""
    a = screen.availableGeometry()
    return f"{a.width()}x{a.height()}"


def restore_settings(win) -> None:
    s = win.settings
    geom = s.value("geometry")
    if geom is not None and s.value("screen") == _screen_key(win):
        win.restoreGeometry(geom)
    else:  # first start, or another screen: Qt would squeeze the old geometry onto it
        win.resize(*default_size(win))
    fit_to_screen(win)
    state = s.value("window_state")
    if state is not None:
        win.restoreState(state)
    else:  # the scene panel's own width, where the window leaves the views room
        want = win.scene_dock.widget().widget().sizeHint().width() + 24
        width = min(want, int(0.32 * win.width()))
        win.resizeDocks([win.scene_dock], [width], QtCore.Qt.Horizontal)
    split = s.value("splitter")
    if split is not None:
        win.splitter.restoreState(split)
    else:
        win.splitter.setSizes([10000, 10000])
    win.crashed = crashed_sessions(win.autosave_file.folder)
    if win.crashed:
        win.statusBar().showMessage(
            f"{len(win.crashed)} session(s) did not exit cleanly: "
            "File \u25b8 Recover autosaved session", 20000,
        )  # fmt: skip


def save_settings(win) -> None:
    s = win.settings
    s.setValue("geometry", win.saveGeometry())
    s.setValue("screen", _screen_key(win))
    s.setValue("window_state", win.saveState())
    s.setValue("splitter", win.splitter.saveState())
    s.sync()


def open_plugin_folder() -> None:
    """Models > Open plugin folder: the per-user plugin folder in the file manager."""
    folder = user_plugin_dir()
    folder.mkdir(parents=True, exist_ok=True)
    QtGui.QDesktopServices.openUrl(QtCore.QUrl.fromLocalFile(str(folder)))


def _dropped(event) -> list[Path]:
    urls = event.mimeData().urls() if event.mimeData().hasUrls() else []
    return [Path(u.toLocalFile()) for u in urls]


def drag_enter(win, event) -> None:
    """Accept a drag that holds a mesh or a scene file."""
    if any(p.suffix.lower() in MESH_SUFFIXES + (".toml",) for p in _dropped(event)):
        event.acceptProposedAction()
    else:
        event.ignore()


def drop(win, event) -> None:
    """Open the first dropped file: a ``.toml`` as a session, anything else as the mesh."""
    for path in _dropped(event):
        if path.suffix.lower() == ".toml":
            win.guard(win.open_session, str(path))
        else:
            win.guard(open_mesh, win, str(path))
        event.acceptProposedAction()
        return
