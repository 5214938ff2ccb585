"""The vislight main window: two linked views, the scene panel, menus, sessions."""

from __future__ import annotations

import copy
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from vislight import __version__
from vislight.models import default_registry
from vislight.models.plugins import PluginFolders, user_plugin_dir
from vislight.models.registry import UnknownModelError
from vislight.models.schema import ParamValueError
from vislight.render.imageio import write_png
from vislight.render.link import CameraLink
from vislight.render.meshes import MESH_SUFFIXES, MeshData, MeshError, get_mesh
from vislight.render.offscreen import configure_vtk
from vislight.render.sceneview import apply_camera, camera_state
from vislight.render.shading import ShaderCompileError
from vislight.scene.lights import Light, shadow_flags
from vislight.scene.session import Session, SessionError
from vislight.ui.cost_panel import QtCostPanel
from vislight.ui.difference import QtDifferenceView
from vislight.ui.model_view import QtModelView
from vislight.ui.scene_panel import MESH_FILTER, QtScenePanel

__all__ = ["QtMainWindow"]

SESSION_FILTER = "vislight sessions and scene files (*.toml);;All files (*)"
PNG_FILTER = "PNG images (*.png)"
MAX_RECENT = 8
AUTOSAVE_DELAY_MS = 1000
#: Errors a user's input can cause; reported, never fatal.
USER_ERRORS = (
    MeshError,
    SessionError,
    ShaderCompileError,
    ParamValueError,
    UnknownModelError,
    FileNotFoundError,
    OSError,
    ValueError,
    KeyError,
)


class QtMainWindow(QtWidgets.QMainWindow):
    """Two views side by side (one camera), each shading the scene with its own model.

    Parameters
    ----------
    registry : Registry, optional
        Models to offer (default: the process-wide registry).
    session : Session, optional
        What to show first (default: torus, Lambert left, Oren-Nayar right).
    plugin_dirs : sequence of paths
        Folders of ``.py`` model plugins, besides the per-user folder.
    settings : QSettings, optional
        Where window layout, recent files and the last session are kept.
    autosave_path : path, optional
        Where the session is autosaved after every change.
    """

    sessionChanged = QtCore.Signal()

    def __init__(
        self,
        registry=None,
        session: Session | None = None,
        plugin_dirs: Sequence = (),
        settings: QtCore.QSettings | None = None,
        autosave_path: str | Path | None = None,
        user_plugins: bool = True,
        plugin_folders: PluginFolders | None = None,
        parent=None,
    ) -> None:
        configure_vtk()
        super().__init__(parent)
        self.setWindowTitle(f"vislight {__version__}")
        self.registry = registry if registry is not None else default_registry()
        if plugin_folders is None:
            folders = ([user_plugin_dir()] if user_plugins else []) + [Path(p) for p in plugin_dirs]
            plugin_folders = PluginFolders(self.registry, folders)
            plugin_folders.load()
        self.plugins = plugin_folders
        self.settings = (
            settings if settings is not None else QtCore.QSettings("vislight", "vislight")
        )
        if autosave_path is None:
            base = QtCore.QStandardPaths.writableLocation(QtCore.QStandardPaths.AppDataLocation)
            autosave_path = Path(base or Path.home() / ".vislight") / "autosave.toml"
        self.autosave_path = Path(autosave_path)
        self.session = Session()
        self.session_path: Path | None = None
        self.mesh: MeshData | None = None
        self.last_error: str | None = None
        self.startup_failed = False
        self.errors: list[str] = []
        self._error_box: QtWidgets.QMessageBox | None = None
        self.projection = "perspective"

        # Views ---------------------------------------------------------
        self.left = QtModelView("left", self.registry)
        self.right = QtModelView("right", self.registry)
        self.views = {"left": self.left, "right": self.right}
        self.difference = QtDifferenceView(self.registry)
        self.right.stack.addWidget(self.difference)
        self.splitter = QtWidgets.QSplitter(QtCore.Qt.Horizontal)
        self.splitter.setObjectName("views_splitter")
        self.splitter.addWidget(self.left)
        self.splitter.addWidget(self.right)
        self.splitter.setStretchFactor(0, 1)
        self.splitter.setStretchFactor(1, 1)
        self.splitter.setChildrenCollapsible(False)
        self.setCentralWidget(self.splitter)
        for v in self.views.values():
            v.interactor.setAcceptDrops(False)  # drops go to the window (see dropEvent)
        self.link = CameraLink([self.left.renderer, self.right.renderer])

        # Scene panel -----------------------------------------------------
        self.scene_panel = QtScenePanel()
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(self.scene_panel)
        scroll.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAlwaysOff)
        scroll.setMinimumWidth(self.scene_panel.sizeHint().width() + 24)
        self.scene_dock = QtWidgets.QDockWidget("Scene", self)
        self.scene_dock.setObjectName("scene_dock")
        self.scene_dock.setWidget(scroll)
        self.addDockWidget(QtCore.Qt.RightDockWidgetArea, self.scene_dock)
        self.cost_panel = QtCostPanel(self)
        self.cost_dock = QtWidgets.QDockWidget("Cost and accuracy", self)
        self.cost_dock.setObjectName("cost_dock")
        self.cost_dock.setWidget(self.cost_panel)
        self.addDockWidget(QtCore.Qt.BottomDockWidgetArea, self.cost_dock)
        self.cost_dock.hide()
        self.cost_panel.applyRequested.connect(lambda *a: self._guard(self.apply_fitted, *a))
        self.setAcceptDrops(True)

        self.statusBar()  # from the start, so that a first message does not shrink the views
        self._build_menus()
        self._connect()
        self._autosave_timer = QtCore.QTimer(self)
        self._autosave_timer.setSingleShot(True)
        self._autosave_timer.timeout.connect(self.autosave)
        self._difference_timer = QtCore.QTimer(self)
        self._difference_timer.setSingleShot(True)
        self._difference_timer.timeout.connect(self._refresh_difference)

        self.apply_session(session or Session())
        self._restore_settings()
        for e in self.registry.errors:
            self.report(str(e), dialog=False)

    # ------------------------------------------------------------------
    # Building
    def _build_menus(self) -> None:
        mb = self.menuBar()
        f = mb.addMenu("&File")
        self.action_open_mesh = self._action(f, "Open &mesh\u2026", self.open_mesh_dialog, "Ctrl+M")
        f.addSeparator()
        self._action(f, "&Open session\u2026", self.open_session_dialog, QtGui.QKeySequence.Open)
        self.recent_menu = f.addMenu("Open &recent")
        self._action(f, "&Save session", self.save_session_action, QtGui.QKeySequence.Save)
        self._action(
            f, "Save session &as\u2026", self.save_session_as_dialog, QtGui.QKeySequence.SaveAs
        )
        self._action(f, "Recover &autosaved session", self.recover_autosave)
        f.addSeparator()
        shots = f.addMenu("&Export screenshot")
        self._action(shots, "&Left view\u2026", lambda: self.export_screenshot_dialog("left"))
        self._action(shots, "&Right view\u2026", lambda: self.export_screenshot_dialog("right"))
        self._action(shots, "&Both views\u2026", lambda: self.export_screenshot_dialog("both"))
        self._action(shots, "&Window\u2026", lambda: self.export_screenshot_dialog("window"))
        f.addSeparator()
        self._action(f, "&Quit", self.close, QtGui.QKeySequence.Quit)

        m = mb.addMenu("&Models")
        self.action_reload = self._action(m, "&Reload models", self.reload_models, "F5")
        self._action(m, "Open plugin &folder", self.open_plugin_folder)
        m.addSeparator()
        self.action_cost = self.cost_dock.toggleViewAction()
        self.action_cost.setText("&Cost and accuracy…")
        self.action_cost.setShortcut(QtGui.QKeySequence("Ctrl+K"))
        m.addAction(self.action_cost)

        v = mb.addMenu("&View")
        for preset, key in (("front", "1"), ("side", "2"), ("top", "3"), ("iso", "4")):
            self._action(v, preset.capitalize(), lambda p=preset: self.set_view(p), key)
        self._action(v, "&Reset camera", lambda: self.set_view(self.left.preset), "R")
        self.action_ortho = self._action(
            v, "&Orthographic projection", self.set_orthographic, checkable=True
        )
        v.addSeparator()
        self.action_link = self._action(
            v, "&Link cameras", self.set_linked, "L", checkable=True, checked=True
        )
        self.action_difference = self._action(
            v, "&Difference mode (right view)", self.set_difference_mode, "D", checkable=True
        )
        self.action_markers = self._action(
            v, "Light &markers", self.set_markers, checkable=True, checked=True
        )
        self._refresh_recent_menu()

    def _action(
        self,
        menu,
        text: str,
        slot: Callable,
        shortcut=None,
        checkable: bool = False,
        checked: bool = False,
    ) -> QtWidgets.QAction:
        a = QtWidgets.QAction(text, self)
        if shortcut is not None:
            a.setShortcut(QtGui.QKeySequence(shortcut))
        a.setCheckable(checkable)
        if checkable:
            a.setChecked(checked)
            a.toggled.connect(lambda on: self._guard(slot, on))
        else:
            a.triggered.connect(lambda _=False: self._guard(slot))
        menu.addAction(a)
        return a

    def _connect(self) -> None:
        for side, v in self.views.items():
            v.modelChosen.connect(lambda name, s=side: self._guard(self.set_model, s, name))
            v.paramChanged.connect(lambda n, val, s=side: self._param_changed(s, n, val))
            v.lightMoved.connect(self._light_dragged)
            v.resetRequested.connect(lambda: self.set_view(self.left.preset))
            v.error.connect(lambda msg: self.report(msg, dialog=False))
            v.window.AddObserver("EndEvent", lambda *_: self._view_rendered())
        sp = self.scene_panel
        sp.meshRequested.connect(lambda path: self._guard(self.set_mesh, path))
        sp.materialChanged.connect(lambda n, val: self._guard(self.set_material, n, val))
        sp.ambientChanged.connect(lambda a: self._guard(self.set_ambient, a))
        sp.texturesChanged.connect(lambda d, s, n: self._guard(self.set_textures, d, s, n))
        sp.lightsChanged.connect(lambda lights: self._guard(self.set_lights, lights))
        sp.shadowsChanged.connect(lambda flags: self._guard(self.set_shadows, flags))
        sp.subjectRequested.connect(lambda name: self._guard(self.set_subject, name))
        sp.objectAddRequested.connect(lambda mesh: self._guard(self.add_object, mesh))
        sp.objectRemoveRequested.connect(lambda: self._guard(self.remove_object))
        sp.transformChanged.connect(lambda t: self._guard(self.set_transform, t))
        sp.backgroundChanged.connect(lambda rgb: self._guard(self.set_background, rgb))
        sp.error.connect(lambda msg: self.report(msg, dialog=False))

    # ------------------------------------------------------------------
    # Errors
    def _guard(self, fn: Callable, *args: Any) -> Any:
        """Run a user action; report errors instead of raising (the window keeps running)."""
        try:
            return fn(*args)
        except ShaderCompileError as exc:
            self.report(str(exc).splitlines()[0], details="\n".join(exc.entries) + "\n\n" + exc.log)
        except USER_ERRORS as exc:
            self.report(str(exc))
        except Exception as exc:  # noqa: BLE001 - never let a bug kill the window
            self.report(
                f"unexpected error: {type(exc).__name__}: {exc}", details=traceback.format_exc()
            )
        return None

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
    # Session state -> views
    def apply_session(self, s: Session) -> None:
        """Show a whole session; on any error the previous state is kept."""
        mesh = get_mesh(s.mesh)  # may raise: nothing changed yet
        for side in ("left", "right"):
            self.registry.get(s.view(side).model)
        old_session, old_mesh = copy.deepcopy(self.session), self.mesh
        try:
            for side, v in self.views.items():
                v.setup(s, s.view(side), mesh)
                v.render_checked()
        except Exception:
            if old_mesh is not None:
                for side, v in self.views.items():
                    v.setup(old_session, old_session.view(side), old_mesh)
                    v.render_now()
            raise
        self.session, self.mesh = s, mesh
        for side, v in self.views.items():
            s.view(side).params = dict(v.shader.params)
        self.scene_panel.set_session(s)
        self.scene_panel.lights.set_resolved(self.left.scene_view.resolved_lights())
        self.action_link.blockSignals(True)
        self.action_link.setChecked(s.linked)
        self.action_link.blockSignals(False)
        self.link.set_linked(s.linked)
        if s.camera and "position" in s.camera:
            self.set_camera(s.camera)
        else:  # a preset (scene files may name one) or none: front
            preset = dict(s.camera or {})
            self._set_projection(preset.get("projection", "perspective"))
            self.set_view(preset.get("view", "front"))
        self._changed(autosave=False)

    def apply_session_or_report(self, s: Session) -> bool:
        """:meth:`apply_session`, reporting a failure (the window keeps what it had)."""
        ok = self._guard(lambda: self.apply_session(s) or True) is True
        self.startup_failed = not ok
        return ok

    def set_model(self, side: str, name: str) -> None:
        view = self.views[side]
        model = self.registry.get(name)
        view.apply_model(model)  # keeps values that still exist; raises on a GLSL error
        self.session.view(side).model = model.name
        self.session.view(side).params = dict(view.shader.params)
        self.statusBar().showMessage(f"{side} view: {model.label}", 4000)
        self._changed()

    def set_params(self, side: str, **values: Any) -> None:
        view = self.views[side]
        view.scene_view.set_params(**values)
        for name, _value in values.items():
            view.params.set_value(name, view.shader.params[name], emit=False)
        self._param_changed(side, None, None)
        view.render_now()

    def apply_fitted(self, side: str, model: str, params: dict, material: dict) -> None:
        """Put a model's fitted values into a view (and, if given, the fitted kd, ks into the material)."""
        if self.views[side].model.name != model:
            self.set_model(side, model)
        if params:
            self.set_params(side, **params)
        for name, value in material.items():
            self.set_material(name, tuple(value))
            self.scene_panel.material.set_value(name, tuple(value), emit=False)
        self.statusBar().showMessage(f"{side} view: fitted {model} applied", 5000)

    def _param_changed(self, side: str, _name, _value) -> None:
        self.session.view(side).params = dict(self.views[side].shader.params)
        self._changed()

    def set_mesh(self, path_or_name: str) -> None:
        """Show another object (a built-in name or a mesh file); the scene is kept on error."""
        mesh = get_mesh(path_or_name)
        for v in self.views.values():
            v.scene_view.set_mesh(
                mesh,
                self.session.diffuse_texture,
                self.session.specular_texture,
                self.session.normal_texture,
            )
            v.update_light_widgets()
        self.mesh = mesh
        self.session.mesh = str(path_or_name)
        self.scene_panel.set_mesh(self.session.mesh)
        self.scene_panel.lights.set_resolved(self.left.scene_view.resolved_lights())
        self.set_view(self.left.preset)
        self.statusBar().showMessage(f"{mesh.name}: {mesh.n_triangles} triangles", 5000)
        self._changed()

    def set_material(self, name: str, value: Any) -> None:
        for v in self.views.values():
            v.scene_view.set_material(**{name: value})
        self.session.material[name] = value
        self._render_all()
        self._changed()

    def set_ambient(self, value: float) -> None:
        amb = (float(value),) * 3
        for v in self.views.values():
            v.scene_view.set_ambient(amb)
        self.session.ambient = amb
        self._render_all()
        self._changed()

    def set_textures(self, diffuse, specular, normal=None) -> None:
        """Diffuse texture, specular map and normal map of the object (paths, ``"auto"`` or None)."""
        s = self.session
        try:
            for v in self.views.values():
                v.scene_view.set_textures(diffuse, specular, normal)
        except Exception:
            for v in self.views.values():
                v.scene_view.set_textures(s.diffuse_texture, s.specular_texture, s.normal_texture)
            self.scene_panel.diffuse_texture.set_value(s.diffuse_texture)
            self.scene_panel.specular_texture.set_value(s.specular_texture)
            self.scene_panel.normal_texture.set_value(s.normal_texture)
            raise
        s.diffuse_texture, s.specular_texture, s.normal_texture = diffuse, specular, normal
        for chooser, value in (
            (self.scene_panel.diffuse_texture, diffuse),
            (self.scene_panel.specular_texture, specular),
            (self.scene_panel.normal_texture, normal),
        ):
            if chooser.value() != value:
                chooser.set_value(value)
        for v in self.views.values():
            v.render_checked()
        self._changed()

    def set_lights(self, lights: Sequence[Light], shadows: Sequence[bool] | None = None) -> None:
        """New lights; ``shadows`` (one flag per light) defaults to the lights panel's."""
        lights = list(lights)
        if shadows is None:
            shadows = self.scene_panel.lights.shadows()
        shadows = shadow_flags(shadows, len(lights))
        for v in self.views.values():
            v.scene_view.set_lights(lights, shadows)
            v.update_light_widgets()
        self.session.lights, self.session.shadows = lights, shadows
        for v in self.views.values():
            v.render_checked()  # the number or kind of lights may have changed the program
        self._report_shadow_warnings()
        self._changed()

    def set_shadows(self, shadows: Sequence[bool]) -> None:
        """Which lights cast shadows (one flag per light). Only the variants that change recompile:
        shadows are compiled in only where a light casts them and some object can shade another."""
        shadows = shadow_flags(shadows, len(self.session.lights))
        for v in self.views.values():
            v.scene_view.set_shadows(shadows)
        self.session.shadows = shadows
        self.scene_panel.lights.set_shadows(shadows)
        for v in self.views.values():
            v.render_checked()
        if any(shadows) and not self.session.others:
            self.statusBar().showMessage(
                "shadows need a second object to fall on: this scene has one object, "
                "so none are simulated",
                8000,
            )
        self._report_shadow_warnings()
        self._changed()

    def _report_shadow_warnings(self) -> None:
        for message in self.left.scene_view.shadow_warnings:
            self.report(message, dialog=False)

    def set_transform(self, transform: tuple) -> None:
        """Place the compared object: (translate, rotate about x, y, z in degrees, scale); values only."""
        for v in self.views.values():
            v.scene_view.set_transform(*transform)
            v.update_light_widgets()
        self.session.transform = tuple(tuple(float(c) for c in part) for part in transform)
        self.scene_panel.lights.set_resolved(self.left.scene_view.resolved_lights())
        self._render_all()
        self._changed()

    def set_subject(self, name: str) -> None:
        """Compare the models on another object of the scene. The views keep their models and
        values; the object compared so far keeps the left view's model."""
        if name == self.session.name:
            return
        scene = self.current_session().to_scene_file()
        if name not in [o.name for o in scene.objects]:
            raise ValueError(f"no object named {name!r} in this scene")
        scene.views.object = name
        self.apply_session(scene.to_session())
        self.statusBar().showMessage(f"comparing the models on {name!r}", 5000)

    def add_object(self, mesh: str) -> None:
        """Add an object (a built-in name or a mesh file) with its own model (Lambert), placed by
        :meth:`vislight.view.SceneView.new_object`; comparing models on it edits its placement."""
        sv = self.left.scene_view
        base = "floor" if mesh == "plane" else Path(mesh).stem
        names = {self.session.name} | {o.name for o in self.session.others}
        name = (
            base
            if base not in names
            else next(f"{base}{k}" for k in range(2, 10000) if f"{base}{k}" not in names)
        )
        obj = sv.new_object(mesh, name)  # a bad file fails here, before anything changes
        others = list(self.session.others) + [obj]
        for v in self.views.values():
            v.scene_view.set_others(others, self.registry)
            v.update_light_widgets()
        self.session.others = others
        self.scene_panel.set_session(self.session)
        self.scene_panel.lights.set_resolved(sv.resolved_lights())
        for v in self.views.values():
            v.render_checked()
        self.statusBar().showMessage(
            f"added {name!r} ({mesh}); compare models on it to place it", 6000
        )
        self._changed()

    def remove_object(self) -> None:
        """Remove the compared object; the views then compare the first object left."""
        if not self.session.others:
            raise ValueError("a scene needs at least one object")
        scene = self.current_session().to_scene_file()
        gone = self.session.name
        scene.objects = [o for o in scene.objects if o.name != gone]
        scene.views.object = scene.objects[0].name
        self.apply_session(scene.to_session())
        self.statusBar().showMessage(f"removed {gone!r}", 5000)

    def set_background(self, rgb: Sequence[float]) -> None:
        rgb = tuple(float(c) for c in rgb)
        for v in self.views.values():
            v.scene_view.set_background(rgb)
        self.session.background = rgb
        self._render_all()
        self._changed()

    def _light_dragged(self, index: int, position: tuple) -> None:
        lights = list(self.session.lights)
        lights[index] = lights[index].with_(position=position)
        self.session.lights = lights
        for v in self.views.values():
            v.scene_view.set_lights(lights)  # uniforms only: same kinds, count and shadows
            v.move_light_widget(index, position)
        self.scene_panel.lights.set_lights(
            lights, self.left.scene_view.resolved_lights(), self.session.light_shadows()
        )
        self._render_all()
        self._changed()

    def _render_all(self) -> None:
        for v in self.views.values():
            v.request_render()

    # ------------------------------------------------------------------
    # Camera
    def set_view(self, preset: str) -> None:
        for v in self.views.values():
            v.set_view(preset, self.projection)
        self._render_now_all()

    def set_orthographic(self, on: bool) -> None:
        self.projection = "ortho" if on else "perspective"
        self.set_view(self.left.preset)

    def _set_projection(self, projection: str) -> None:
        self.projection = "ortho" if projection == "ortho" else "perspective"
        self.action_ortho.blockSignals(True)
        self.action_ortho.setChecked(self.projection == "ortho")
        self.action_ortho.blockSignals(False)

    def set_camera(self, cam: dict[str, Any]) -> None:
        for v in self.views.values() if not self.link.linked else [self.left]:
            apply_camera(v.renderer.GetActiveCamera(), cam)
            v.renderer.ResetCameraClippingRange()
        self._set_projection("ortho" if cam.get("parallel") else "perspective")
        self._render_now_all()

    def camera_dict(self) -> dict[str, Any]:
        return camera_state(self.left.renderer.GetActiveCamera())

    def set_linked(self, on: bool) -> None:
        self.link.set_linked(on)
        self.session.linked = bool(on)
        self._render_now_all()
        self._changed()

    def _render_now_all(self) -> None:
        for v in self.views.values():
            v.render_now()

    # ------------------------------------------------------------------
    # Difference mode
    def set_difference_mode(self, on: bool) -> None:
        self.right.stack.setCurrentIndex(1 if on else 0)
        if on:
            self._refresh_difference()

    @property
    def difference_mode(self) -> bool:
        return self.right.stack.currentIndex() == 1

    def _view_rendered(self) -> None:
        if self.difference_mode:
            self._difference_timer.start(30)

    def _refresh_difference(self) -> None:
        if self.difference_mode:
            self._guard(
                self.difference.update_difference,
                self.session,
                self.left.renderer.GetActiveCamera(),
            )

    def set_markers(self, on: bool) -> None:
        for v in self.views.values():
            if on:
                v.update_light_widgets()
            else:
                v.interactor.clear_sphere_widgets()
                v._widgets = []
        self._render_now_all()

    # ------------------------------------------------------------------
    # Models
    def reload_models(self) -> None:
        """Re-import plugin files and recompile both views, keeping values that still exist."""
        errors = self.plugins.reload()
        for side, v in self.views.items():
            name = self.session.view(side).model
            v.refresh_models()
            if name not in self.registry:
                self.report(
                    f"{side} view: model {name!r} is gone after reloading; showing Lambert",
                    dialog=False,
                )
                name = "lambert"
            try:
                v.apply_model(self.registry.get(name), dict(v.shader.params))
            except ShaderCompileError as exc:
                self.report(str(exc).splitlines()[0], details="\n".join(exc.entries))
            self.session.view(side).model = v.model.name
            self.session.view(side).params = dict(v.shader.params)
        if errors:
            self.report("; ".join(str(e) for e in errors))
        else:
            self.statusBar().showMessage(f"models reloaded ({len(self.registry)} models)", 5000)

    def open_plugin_folder(self) -> None:
        folder = user_plugin_dir()
        folder.mkdir(parents=True, exist_ok=True)
        QtGui.QDesktopServices.openUrl(QtCore.QUrl.fromLocalFile(str(folder)))

    # ------------------------------------------------------------------
    # Files
    def open_mesh_dialog(self) -> None:
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Open mesh", "", MESH_FILTER)
        if path:
            self.set_mesh(path)

    def current_session(self) -> Session:
        s = copy.deepcopy(self.session)
        s.camera = self.camera_dict()
        return s

    def save_session(self, path: str | Path) -> Path:
        path = self.current_session().save(path)
        self.session_path = Path(path)
        self._add_recent(path)
        self.statusBar().showMessage(f"saved {path}", 5000)
        return Path(path)

    def open_session(self, path: str | Path) -> None:
        s = Session.load(path, self.registry)
        self.apply_session(s)
        self.session_path = Path(path)
        self._add_recent(path)
        self.statusBar().showMessage(f"opened {path}", 5000)

    def open_session_dialog(self) -> None:
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Open session", "", SESSION_FILTER)
        if path:
            self.open_session(path)

    def save_session_action(self) -> None:
        if self.session_path is None:
            self.save_session_as_dialog()
        else:
            self.save_session(self.session_path)

    def save_session_as_dialog(self) -> None:
        path, _ = QtWidgets.QFileDialog.getSaveFileName(
            self, "Save session", "session.toml", SESSION_FILTER
        )
        if path:
            self.save_session(path)

    def _add_recent(self, path: str | Path) -> None:
        path = str(Path(path).resolve())
        recent = [p for p in self.recent_files() if p != path]
        self.settings.setValue("recent_sessions", [path] + recent[: MAX_RECENT - 1])
        self.settings.setValue("last_session", path)
        self._refresh_recent_menu()

    def recent_files(self) -> list[str]:
        value = self.settings.value("recent_sessions", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def _refresh_recent_menu(self) -> None:
        self.recent_menu.clear()
        files = self.recent_files()
        for path in files:
            a = self.recent_menu.addAction(Path(path).name)
            a.setToolTip(path)
            a.triggered.connect(lambda _=False, p=path: self._guard(self.open_session, p))
        self.recent_menu.setEnabled(bool(files))

    def autosave(self) -> Path | None:
        """Write the session to the autosave file (atomically)."""
        try:
            return self.current_session().save(self.autosave_path)
        except OSError as exc:
            self.report(f"autosave failed: {exc}", dialog=False)
            return None

    def recover_autosave(self) -> None:
        if not self.autosave_path.is_file():
            raise FileNotFoundError(f"no autosaved session at {self.autosave_path}")
        self.apply_session(Session.load(self.autosave_path, self.registry))
        self.statusBar().showMessage(f"recovered {self.autosave_path}", 5000)

    def _changed(self, autosave: bool = True) -> None:
        if autosave:
            self._autosave_timer.start(AUTOSAVE_DELAY_MS)
        self.sessionChanged.emit()

    # ------------------------------------------------------------------
    # Screenshots
    def view_image(self, which: str) -> np.ndarray:
        """``left``, ``right`` or ``both`` (side by side) as H x W x 3 uint8."""
        if which == "both":
            a, b = self.left.screenshot(), self.right.screenshot()
            h = max(a.shape[0], b.shape[0])
            pad = lambda x: np.pad(x, ((0, h - x.shape[0]), (0, 0), (0, 0)))  # noqa: E731
            return np.concatenate([pad(a), np.full((h, 4, 3), 40, np.uint8), pad(b)], axis=1)
        return self.views[which].screenshot()

    def window_image(self) -> QtGui.QImage:
        """The whole window, with both render views painted in from their framebuffers."""
        QtWidgets.QApplication.processEvents()
        img = self.grab().toImage().convertToFormat(QtGui.QImage.Format_RGB888)
        painter = QtGui.QPainter(img)
        ratio = img.devicePixelRatio() or 1.0
        targets = [self.left.interactor]
        targets.append(self.difference if self.difference_mode else self.right.interactor)
        for widget in targets:
            if widget is self.difference:
                sub = widget.grab().toImage()
            else:
                arr = np.ascontiguousarray(
                    self.views["left" if widget is self.left.interactor else "right"].screenshot()
                )
                h, w, _ = arr.shape
                sub = QtGui.QImage(arr.data, w, h, 3 * w, QtGui.QImage.Format_RGB888).copy()
            top_left = widget.mapTo(self, QtCore.QPoint(0, 0))
            painter.drawImage(
                QtCore.QRectF(top_left.x(), top_left.y(), widget.width(), widget.height()), sub
            )
        painter.end()
        img.setDevicePixelRatio(ratio)
        return img

    def save_window_image(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if not self.window_image().save(str(path), "PNG"):
            raise OSError(f"cannot write {path}")
        return path

    def export_screenshot(self, which: str, path: str | Path) -> Path:
        if which == "window":
            return self.save_window_image(path)
        return write_png(path, self.view_image(which))

    def export_screenshot_dialog(self, which: str) -> None:
        path, _ = QtWidgets.QFileDialog.getSaveFileName(
            self, "Export screenshot", f"vislight-{which}.png", PNG_FILTER
        )
        if path:
            out = self.export_screenshot(which, path)
            self.statusBar().showMessage(f"wrote {out}", 5000)

    # ------------------------------------------------------------------
    # Drag and drop of mesh files
    def dragEnterEvent(self, event) -> None:  # noqa: N802 - Qt API
        urls = event.mimeData().urls() if event.mimeData().hasUrls() else []
        if any(Path(u.toLocalFile()).suffix.lower() in MESH_SUFFIXES + (".toml",) for u in urls):
            event.acceptProposedAction()
        else:
            event.ignore()

    def dropEvent(self, event) -> None:  # noqa: N802 - Qt API
        for u in event.mimeData().urls():
            path = u.toLocalFile()
            if path.lower().endswith(".toml"):
                self._guard(self.open_session, path)
            else:
                self._guard(self.set_mesh, path)
            event.acceptProposedAction()
            return

    # ------------------------------------------------------------------
    # Settings
    def _restore_settings(self) -> None:
        geom = self.settings.value("geometry")
        if geom is not None:
            self.restoreGeometry(geom)
        else:
            self.resize(1400, 820)
        state = self.settings.value("window_state")
        if state is not None:
            self.restoreState(state)
        split = self.settings.value("splitter")
        if split is not None:
            self.splitter.restoreState(split)
        else:
            self.splitter.setSizes([10000, 10000])
        self.crashed_last_time = (
            str(self.settings.value("clean_exit", "true")).lower() == "false"
            and self.autosave_path.is_file()
        )
        if self.crashed_last_time:
            self.statusBar().showMessage(
                "vislight did not exit cleanly last time: File \u25b8 Recover autosaved session",
                20000,
            )
        self.settings.setValue("clean_exit", "false")

    def closeEvent(self, event) -> None:  # noqa: N802 - Qt API
        self.autosave()
        self.settings.setValue("geometry", self.saveGeometry())
        self.settings.setValue("window_state", self.saveState())
        self.settings.setValue("splitter", self.splitter.saveState())
        self.settings.setValue("clean_exit", "true")
        self.settings.sync()
        self._autosave_timer.stop()
        self._difference_timer.stop()
        if self._error_box is not None:
            self._error_box.close()
        if self.cost_panel.worker is not None:
            self.cost_panel.cancel()
            self.cost_panel.wait(60000)
        self.link.close()
        self.difference.close_renderers()
        for v in self.views.values():
            v.close_view()
        super().closeEvent(event)
