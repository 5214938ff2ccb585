"""The vislight main window: two linked views, the scene panel, menus, files.

The window holds widgets only. What the user does goes to the
:class:`~vislight.app.state.AppModel` (``self.model``); what the model says
changed (:class:`~vislight.app.state.Event`) is redrawn here. Errors are
reported in the status bar and a dialog and never close the window.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from qtpy import QtCore, QtGui, QtWidgets

from vislight import __version__
from vislight.app.autosave import Autosave
from vislight.app.events import EventKind
from vislight.app.state import AppModel, Event
from vislight.models import default_registry
from vislight.models.guard import PluginCallError
from vislight.models.plugins import PluginFolders, load_plugins
from vislight.models.registry import UnknownModelError
from vislight.models.schema import ParamValueError
from vislight.render import vtkerrors
from vislight.render.meshes import MeshError
from vislight.render.offscreen import BESIDE_QT_ON_X, configure_vtk
from vislight.render.shading import ShaderCompileError
from vislight.scene.document import Scene
from vislight.scene.reading import SessionError, load_scene
from vislight.ui import brdf_dock, closing, difference, display, jobs, menus, progressive, wipe
from vislight.ui.cost_panel import QtCostPanel
from vislight.ui.model_view import QtModelView
from vislight.ui.scene_panel import QtScenePanel
from vislight.ui.side_docks import arrange as arrange_side_docks

__all__ = ["QtMainWindow", "USER_ERRORS"]

AUTOSAVE_DELAY_MS = 1000
#: The scene dock's least width (it scrolls sideways below its content's width).
SCENE_DOCK_MIN_WIDTH = 300
#: Errors a user's input can cause; reported, never fatal.
USER_ERRORS = (
    MeshError, SessionError, ShaderCompileError, ParamValueError, UnknownModelError,
    FileNotFoundError, OSError, ValueError, KeyError, PluginCallError,
)  # fmt: skip


class QtMainWindow(QtWidgets.QMainWindow):
    """Two views side by side (one camera), each shading the scene with its own model.

    Parameters
    ----------
    registry : Registry, optional
        Models to offer (default: the process-wide registry).
    scene : Scene, optional
        What to show first (default: torus, Lambert left, Oren-Nayar right).
    plugin_dirs : sequence of paths
        Folders of ``.py`` model plugins, besides the per-user folder.
    settings : QSettings, optional
        Where window layout and recent files are kept.
    autosave_dir : path, optional
        Where this instance autosaves (:class:`~vislight.app.autosave.Autosave`).
    """

    def __init__(
        self,
        registry=None,
        scene: Scene | None = None,
        plugin_dirs: Sequence = (),
        settings: QtCore.QSettings | None = None,
        autosave_dir: str | Path | None = None,
        user_plugins: bool = True,
        plugin_folders: PluginFolders | None = None,
        parent=None,
    ) -> None:
        on_x = QtGui.QGuiApplication.platformName() == "xcb"
        configure_vtk(BESIDE_QT_ON_X if on_x else None)
        super().__init__(parent)
        self.registry = registry if registry is not None else default_registry()
        if plugin_folders is None:
            plugin_folders = load_plugins(self.registry, plugin_dirs, user=user_plugins)
        self.settings = (
            settings if settings is not None else QtCore.QSettings("vislight", "vislight")
        )
        self.autosave_file = Autosave(autosave_dir)  # unavailable, never raising, if unwritable
        self.ask_on_close, self.close_decision = None, None  # see vislight.ui.closing
        self.last_error: str | None = None
        self.errors: list[str] = []
        self._error_box: QtWidgets.QMessageBox | None = None
        self.startup_failed = False

        self.left = QtModelView("left", self.registry)
        self.right = QtModelView("right", self.registry)
        self.views = {"left": self.left, "right": self.right}
        self.splitter = QtWidgets.QSplitter(QtCore.Qt.Horizontal)
        self.splitter.setObjectName("views_splitter")
        for v in self.views.values():
            self.splitter.addWidget(v)
            v.interactor.setAcceptDrops(False)  # drops go to the window (see dropEvent)
        self.splitter.setChildrenCollapsible(False)
        self.setCentralWidget(self.splitter)
        self.relay = jobs.EventRelay(self)  # the app's jobs' events, on this thread
        self.model = AppModel(
            {s: v.scene_view for s, v in self.views.items()},
            self.registry,
            plugin_folders,
            request_render=lambda side: self.views[side].request_render(),
            post=self.relay.post,
        )
        self.relay.watch(self.model)
        self.difference = difference.attach(self)
        self.wipe = wipe.attach(self)
        vtkerrors.install()  # again: creating the views put pyvista's output window in place
        self._shown_once = False
        self.scene_panel = QtScenePanel()
        self.scene_dock = self._dock(
            "Scene", "scene_dock", self.scene_panel, QtCore.Qt.RightDockWidgetArea
        )
        self.cost_panel = QtCostPanel(self)
        self.cost_dock = self._dock("Cost and accuracy", "cost_dock", self.cost_panel,
                                    QtCore.Qt.RightDockWidgetArea, min_width=0)  # fmt: skip
        self.brdf_dock = brdf_dock.add_to(self)
        arrange_side_docks(self)  # both in tabs beside the scene panel, hidden
        self.setAcceptDrops(True)
        self.statusBar()  # from the start, so that a first message does not shrink the views
        self._autosave_timer = self._timer(self.autosave)
        self._resize_timer = self._timer(self._resized)
        self._difference_timer = self._timer(self.refresh_difference)
        menus.build(self)
        display.build_bar(self)
        self._connect()
        self.model.subscribe(self._on_event)
        self.progressive = progressive.attach(self)
        if not self.guard(self.model.open, scene or Scene()):
            self.startup_failed = True
            self.guard(self.model.open, Scene())
        menus.restore_settings(self)
        for e in self.registry.errors:
            self.report(str(e), dialog=False)
        closing.say_storage_problems(self)  # once: an autosave or settings it cannot write

    # ------------------------------------------------------------------
    # Building
    def _dock(self, title, name, widget, area, min_width: int | None = None):
        """A dock holding ``widget`` in a scroll area: a dock scrolls, never grows the window."""
        box = QtWidgets.QScrollArea()
        box.setWidgetResizable(True)
        box.setWidget(widget)
        least = widget.minimumSizeHint().width() + box.verticalScrollBar().sizeHint().width() + 4
        box.setMinimumWidth(max(SCENE_DOCK_MIN_WIDTH, least) if min_width is None else min_width)
        box.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAlwaysOff)
        dock = QtWidgets.QDockWidget(title, self)
        dock.setObjectName(name)
        dock.setWidget(box)
        self.addDockWidget(area, dock)
        return dock

    def _timer(self, slot: Callable) -> QtCore.QTimer:
        t = QtCore.QTimer(self)
        t.setSingleShot(True)
        t.timeout.connect(slot)
        return t

    def _connect(self) -> None:
        m = self.model
        for side, v in self.views.items():
            v.modelChosen.connect(lambda name, s=side: self.guard(m.set_model, s, name))
            v.paramChanged.connect(lambda n, x, s=side: self.guard(m.set_params, s, **{n: x}))
            v.lightMoved.connect(lambda i, pos: self.guard(m.move_light, i, pos))
            v.resetRequested.connect(lambda: self.guard(m.set_view))
            v.resized.connect(lambda: self._resize_timer.start(0))
            v.probed.connect(lambda i, pos, nrm: self.guard(display.show_probe, self, i, pos, nrm))
            v.interacting.connect(lambda on: [w.set_interactive(on) for w in self.views.values()])
            v.window.AddObserver("EndEvent", lambda *_: self._view_rendered())
        sp = self.scene_panel
        sp.meshRequested.connect(lambda path: self.guard(menus.open_mesh, self, path))
        sp.materialChanged.connect(lambda n, val: self.guard(m.set_material, n, val))
        sp.ambientChanged.connect(lambda a: self.guard(m.set_ambient, a))
        sp.texturesChanged.connect(lambda d, s, n: self.guard(m.set_textures, d, s, n))
        sp.lightsChanged.connect(lambda lights: self.guard(m.set_lights, lights))
        sp.shadowsChanged.connect(lambda flags: self.guard(m.set_shadows, flags))
        sp.subjectRequested.connect(lambda name: self.guard(m.set_subject, name))
        sp.objectAddRequested.connect(lambda mesh: self.guard(m.add_object, mesh))
        sp.objectRemoveRequested.connect(lambda: self.guard(m.remove_object))
        sp.transformChanged.connect(lambda t: self.guard(m.set_transform, t))
        sp.smoothNormalsChanged.connect(lambda v: self.guard(m.set_smooth_normals, v))
        sp.backgroundChanged.connect(lambda rgb: self.guard(m.set_background, rgb))
        sp.environmentChanged.connect(lambda env: self.guard(m.set_environment, env))
        sp.error.connect(lambda msg: self.report(msg, dialog=False))
        self.cost_panel.applyRequested.connect(lambda *a: self.guard(m.apply_fitted, *a))

    # ------------------------------------------------------------------
    # Errors
    def guard(self, fn: Callable, *args: Any, **kwargs: Any) -> bool:
        """Run a user action; report an error instead of raising (the window keeps running).
        True if it succeeded."""
        try:
            fn(*args, **kwargs)
            return True
        except ShaderCompileError as exc:
            first = f"{str(exc).splitlines()[0]} {'; '.join(exc.entries)}".strip()
            self.report(first, details="\n".join(exc.entries) + "\n\n" + exc.log)
        except USER_ERRORS as exc:
            self.report(str(exc))
        except Exception as exc:  # noqa: BLE001 - never let a bug kill the window
            self.report(
                f"unexpected error: {type(exc).__name__}: {exc}", details=traceback.format_exc()
            )
        self.refresh()  # widgets back to the document's values
        return False

    def report(self, message: str, details: str | None = None, dialog: bool = True) -> None:
        """Show an error in the status bar and (non-modally) in a dialog."""
        self.last_error = message
        self.errors.append(message)
        self.statusBar().showMessage(message, 15000)
        if dialog and self.isVisible():
            box = QtWidgets.QMessageBox(
                QtWidgets.QMessageBox.Warning, "vislight", message, QtWidgets.QMessageBox.Ok, self
            )
            if details:
                box.setDetailedText(details)
            box.setModal(False)
            box.show()
            self._error_box = box

    # ------------------------------------------------------------------
    # The document -> the widgets
    def _on_event(self, event: Event) -> None:
        if event.kind in (EventKind.CHANGED, EventKind.OPENED):
            self.refresh(event.change.aspects)
            self._autosave_timer.start(AUTOSAVE_DELAY_MS)  # what is shown is recoverable
            if event.kind is EventKind.CHANGED:
                if event.change.touches("model:left", "model:right"):
                    side = "left" if event.change.touches("model:left") else "right"
                    label = self.views[side].model.label
                    self.statusBar().showMessage(f"{side} view: {label}", 4000)
        elif event.kind is EventKind.WARNING:
            self.report(event.message, dialog=False)
        elif event.kind in (EventKind.STATUS, EventKind.SAVED):
            self.statusBar().showMessage(event.message, 6000)
        if event.kind is EventKind.CAMERA:
            self._view_rendered()
        if event.kind is EventKind.COMPARE:
            difference.show_comparison(self)
        self._update_title()

    def refresh(self, aspects: frozenset[str] | None = None) -> None:
        """Show the document's state in the widgets (``aspects``: only what changed)."""
        m = self.model
        if m.scene is None:
            return
        every = aspects is None
        for side, v in self.views.items():
            if every or {f"model:{side}", f"params:{side}", "objects"} & aspects:
                v.show_view()
        self.even_views()
        if every or "display" in aspects:
            display.refresh(self)
        if every or not aspects <= {"params:left", "params:right", "model:left", "model:right"}:
            self.scene_panel.set_scene(m.scene, self.left.scene_view.resolved_lights())
        for action, on in ((self.action_link, m.scene.views.linked),
                           (self.action_ortho, m.projection == "ortho")):  # fmt: skip
            action.blockSignals(True)
            action.setChecked(on)
            action.blockSignals(False)
        menus.refresh_edit(self)

    def _resized(self) -> None:
        self.even_views()
        self.guard(self.model.viewports_resized)

    def even_views(self) -> None:
        """Both parameter panels as tall as the taller one needs: the two render views stay the
        same size, so that they frame and show the scene alike."""
        scrolls = [v.params_scroll for v in self.views.values()]
        need = max(s.sizeHint().height() for s in scrolls)  # (the hints ignore the minimum)
        for s in scrolls:
            if s.minimumHeight() != need:  # a change only: each one lays the window out again
                s.setMinimumHeight(need)

    def _update_title(self) -> None:
        name = self.model.path.name if self.model.path else "untitled"
        star = " *" if self.model.modified else ""
        self.setWindowTitle(f"{name}{star} \u2014 vislight {__version__}")

    # ------------------------------------------------------------------
    # Difference mode
    def set_difference_mode(self, on: bool) -> None:
        """The right view shows the difference (D) or its own model."""
        self.model.set_comparison(mode="difference" if on else "views")

    @property
    def difference_mode(self) -> bool:
        return self.model.comparison.mode == "difference"

    def _view_rendered(self) -> None:
        if self.difference_mode and not self._difference_timer.isActive():
            self._difference_timer.start(30)  # at most every 30 ms, and always after the last

    def refresh_difference(self) -> None:
        """Compute the difference as the views show it now (on the left view's pixels)."""
        if self.difference_mode:
            self.guard(difference.refresh, self)

    def set_markers(self, on: bool) -> None:
        for v in self.views.values():
            v.scene_view.set_markers(on)
        self.model.render_all()

    # ------------------------------------------------------------------
    # Models, files, autosave
    def reload_models(self) -> None:
        """Re-import plugin files and show every model's new code (F5)."""
        for v in self.views.values():
            v.refresh_models()
        problems = self.model.reload_models()
        for v in self.views.values():
            v.refresh_models()
            v.show_view(force=True)
        if problems:
            more = f" (and {len(problems) - 1} more: see the details)" if len(problems) > 1 else ""
            self.report(problems[0] + more, details="\n".join(problems))
            self.errors.extend(problems[1:])
        else:
            self.statusBar().showMessage(f"models reloaded ({len(self.registry)} models)", 5000)

    def open_session(self, path: str | Path) -> None:
        self.model.open(load_scene(path, self.registry, sessions=True), path)
        menus.add_recent(self, path)
        self.statusBar().showMessage(f"opened {path}", 5000)

    def save_session(self, path: str | Path) -> Path:
        out = self.model.save(path)
        menus.add_recent(self, out)
        return out

    def autosave(self) -> Path | None:
        """Write this instance's autosave (:func:`vislight.ui.closing.autosave`)."""
        return closing.autosave(self)

    # ------------------------------------------------------------------
    # Drag and drop of mesh and scene files (menus.drop), first frames, closing
    def dragEnterEvent(self, event) -> None:  # noqa: N802 - Qt API
        menus.drag_enter(self, event)

    def dropEvent(self, event) -> None:  # noqa: N802 - Qt API
        menus.drop(self, event)

    @property
    def shown_once(self) -> bool:
        """Whether the window has been shown (its views then draw); False until its first
        ``showEvent``."""
        return self._shown_once

    def setVisible(self, visible: bool) -> None:  # noqa: N802 - Qt API
        if visible and not self._shown_once:  # the views' first paint at their final size
            for w in reversed([self, *self.findChildren(QtWidgets.QWidget)]):
                if w.layout() is not None:
                    w.layout().activate()
        super().setVisible(visible)

    def showEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().showEvent(event)
        if not self._shown_once:  # only now do the views draw: check what was opened compiles
            self._shown_once = True
            QtCore.QTimer.singleShot(0, self._check_first_frames)

    def _check_first_frames(self) -> None:
        """The first frames of what was opened, each view drawn once for its shape (the resize of
        the showing with them): an error (GLSL above all) is reported as every error is, and the
        window falls back to the default scene."""
        self._resize_timer.stop()
        self.even_views()
        if not self.guard(self.model.first_frames):
            self.startup_failed = True
            self.guard(self.model.open, Scene())

    def closeEvent(self, event) -> None:  # noqa: N802 - Qt API
        if not (decision := closing.decide(self)).proceed:  # asks where a user can answer
            return event.ignore()  # Cancel: the window, its document and its autosave as they were
        menus.save_settings(self)
        self._autosave_timer.stop()
        self._difference_timer.stop()
        if self._error_box is not None:
            self._error_box.close()
        self.model.cancel_jobs(wait=60.0)
        self.relay.collector.stop()  # (the jobs' end events may never be delivered now)
        closing.finish(self, decision)  # the autosave kept or removed, as decided
        self.difference.close_renderers()
        self.wipe.close()
        self.progressive.close()
        self.model.close()
        for v in self.views.values():
            v.close_view()
        super().closeEvent(event)
