"""The scene panel shared by both views: object, material, textures, ambient light, lights."""

from __future__ import annotations

from pathlib import Path

from qtpy import QtCore, QtWidgets

from vislight.models.schema import FloatParam
from vislight.scene.assets import BUILTIN_MESHES, MESH_SUFFIXES
from vislight.scene.document import CREASE_ANGLE, Scene
from vislight.scene.material import MATERIAL_PARAMS
from vislight.ui.environment_panel import QtEnvironmentPanel
from vislight.ui.lights_panel import QtLightsPanel, Vec3Editor
from vislight.ui.params import QtColorButton, QtParamPanel

__all__ = ["QtScenePanel", "MESH_FILTER", "IMAGE_FILTER"]

MESH_FILTER = "Meshes (" + " ".join(f"*{s}" for s in MESH_SUFFIXES) + ");;All files (*)"
IMAGE_FILTER = "Images (*.png *.jpg *.jpeg *.bmp *.tif *.tiff);;All files (*)"
OPEN_MESH = "Open mesh\u2026"
AMBIENT = FloatParam("ambient", 0.1, 0.0, 2.0, 0.01, description="ambient light intensity Ia")


class _TextureChooser(QtWidgets.QComboBox):
    """auto (the object's own) / none / an image file."""

    chosen = QtCore.Signal(object)  # "auto", None or a path string

    def __init__(self, role: str, own: bool = True, parent=None) -> None:
        super().__init__(parent)
        self.role = role
        self.own = own  # whether "the object's own" is offered (built-ins have no normal maps)
        self.setObjectName(f"{role}_texture")
        self._fill(None)
        self.activated.connect(self._activated)

    def _fill(self, path: str | None) -> None:
        self.blockSignals(True)
        self.clear()
        if self.own:
            self.addItem("object's own", "auto")
        self.addItem("none", None)
        if path:
            self.addItem(Path(path).name, path)
        self.addItem("Load image\u2026", "__load__")
        self.blockSignals(False)

    def set_value(self, value) -> None:
        if value not in ("auto", None):
            self._fill(str(value))
            self.setCurrentIndex(self.count() - 2)  # the file, just before "Load image..."
        else:
            self._fill(None)
            self.setCurrentIndex(0 if value == "auto" or not self.own else 1)

    def value(self):
        return self.currentData()

    def _activated(self, index: int) -> None:
        data = self.itemData(index)
        if data == "__load__":
            path, _ = QtWidgets.QFileDialog.getOpenFileName(
                self, f"Load {self.role} texture", "", IMAGE_FILTER
            )
            if not path:
                self.set_value("auto" if self.own else None)
                return
            self.set_value(path)
            data = path
        self.chosen.emit(data)


class QtScenePanel(QtWidgets.QWidget):
    """The compared object (which, its mesh and placement), material colours, textures,
    background, ambient light and the lights."""

    meshRequested = QtCore.Signal(str)
    subjectRequested = QtCore.Signal(str)
    objectAddRequested = QtCore.Signal(str)
    objectRemoveRequested = QtCore.Signal()
    transformChanged = QtCore.Signal(tuple)
    smoothNormalsChanged = QtCore.Signal(object)
    backgroundChanged = QtCore.Signal(tuple)
    shadowsChanged = QtCore.Signal(list)
    materialChanged = QtCore.Signal(str, object)
    ambientChanged = QtCore.Signal(float)
    texturesChanged = QtCore.Signal(object, object, object)
    lightsChanged = QtCore.Signal(list)
    environmentChanged = QtCore.Signal(object)
    error = QtCore.Signal(str)

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        lay = QtWidgets.QVBoxLayout(self)
        lay.addWidget(self._object_box())
        lay.addWidget(self._material_box())
        lay.addWidget(self._lights_box())
        lay.addStretch(1)
        self._mesh_value = "torus"
        self._connect()

    # ------------------------------------------------------------------
    # Building
    def _object_box(self) -> QtWidgets.QGroupBox:
        """Which object the views compare, its mesh, adding and removing objects, placement."""
        obj = QtWidgets.QGroupBox("Object")
        ol = QtWidgets.QVBoxLayout(obj)
        self.mesh = QtWidgets.QComboBox()
        self.mesh.setObjectName("mesh_chooser")
        self.mesh.addItems(list(BUILTIN_MESHES))
        self.mesh.addItem(OPEN_MESH)
        self.mesh.setToolTip(
            "built-in object, or any OBJ/PLY/STL/OFF/GLB/glTF file (also by drag and drop)"
        )
        self.subject = QtWidgets.QComboBox()
        self.subject.setObjectName("subject_chooser")
        self.subject.setToolTip(
            "the object whose model the two views compare (the others keep their own "
            "models); the panel below edits it"
        )
        self.subject_row = QtWidgets.QWidget()
        sl = QtWidgets.QHBoxLayout(self.subject_row)
        sl.setContentsMargins(0, 0, 0, 0)
        sl.addWidget(QtWidgets.QLabel("compare models on"))
        sl.addWidget(self.subject, 1)
        ol.addWidget(self.subject_row)
        self.subject_row.setVisible(False)
        ol.addWidget(self.mesh)
        ol.addWidget(self._normals_row())
        ol.addLayout(self._object_buttons())
        ol.addLayout(self._placement())
        return obj

    def _normals_row(self) -> QtWidgets.QWidget:
        """Smooth normals (and their crease angle) for a mesh file without normals."""
        self.normals_row = QtWidgets.QWidget()
        row = QtWidgets.QHBoxLayout(self.normals_row)
        row.setContentsMargins(0, 0, 0, 0)
        self.smooth = QtWidgets.QCheckBox("smooth normals")
        self.smooth.setObjectName("smooth_normals")
        self.crease = QtWidgets.QDoubleSpinBox()
        self.crease.setObjectName("crease_angle")
        self.crease.setRange(1.0, 180.0)
        self.crease.setDecimals(0)
        self.crease.setSingleStep(5.0)
        self.crease.setSuffix("\N{DEGREE SIGN} crease")
        self.crease.setValue(CREASE_ANGLE)
        tip = (
            "a mesh file without normals of its own: smooth normals, kept sharp where faces meet "
            "at more than the crease angle (on for STL files unless turned off; off: each face's "
            "own normal, averaged where faces share a vertex); saved with the session"
        )
        for w in (self.normals_row, self.smooth, self.crease):
            w.setToolTip(tip)
        row.addWidget(self.smooth)
        row.addWidget(self.crease)
        row.addStretch(1)
        return self.normals_row

    def _smooth_edited(self) -> None:
        self.crease.setEnabled(self.smooth.isChecked())
        self.smoothNormalsChanged.emit(self.crease.value() if self.smooth.isChecked() else False)

    def _object_buttons(self) -> QtWidgets.QHBoxLayout:
        """Add object (a built-in or a mesh file) and Remove object."""
        buttons = QtWidgets.QHBoxLayout()
        self.add_object = QtWidgets.QToolButton()
        self.add_object.setText("Add object")
        self.add_object.setObjectName("add_object")
        self.add_object.setToolTip(
            "add another object to the scene (a plane goes under the objects as a floor); "
            "it keeps its own model, Lambert to start with"
        )
        self.add_object.setPopupMode(QtWidgets.QToolButton.InstantPopup)
        menu = QtWidgets.QMenu(self.add_object)
        for name in BUILTIN_MESHES:
            menu.addAction(name, lambda n=name: self.objectAddRequested.emit(n))
        menu.addAction(OPEN_MESH, self._add_mesh_file)
        self.add_object.setMenu(menu)
        self.remove_object = QtWidgets.QPushButton("Remove object")
        self.remove_object.setObjectName("remove_object")
        self.remove_object.setToolTip("remove the compared object from the scene")
        self.remove_object.clicked.connect(self.objectRemoveRequested)
        buttons.addWidget(self.add_object)
        buttons.addWidget(self.remove_object)
        buttons.addStretch(1)
        return buttons

    def _placement(self) -> QtWidgets.QFormLayout:
        """Translate, rotate and scale of the compared object."""
        place = QtWidgets.QFormLayout()
        self.translate = Vec3Editor(step=0.1)
        self.rotate = Vec3Editor(-3600.0, 3600.0, 5.0)
        self.scale = Vec3Editor(1e-6, 1e6, 0.1)
        for name, w in (
            ("translate", self.translate),
            ("rotate", self.rotate),
            ("scale", self.scale),
        ):
            w.setObjectName(f"{name}_editor")
            place.addRow(name, w)
        self.rotate.setToolTip("degrees about x, then y, then z")
        self.scale.set_value((1.0, 1.0, 1.0))
        return place

    def _material_box(self) -> QtWidgets.QGroupBox:
        """The material's colours and the textures."""
        mat = QtWidgets.QGroupBox("Material")
        ml = QtWidgets.QVBoxLayout(mat)
        self.material = QtParamPanel(MATERIAL_PARAMS)
        self.material.setObjectName("material_panel")
        ml.addWidget(self.material)
        tex = QtWidgets.QFormLayout()
        self.diffuse_texture = _TextureChooser("diffuse")
        self.specular_texture = _TextureChooser("specular")
        self.normal_texture = _TextureChooser("normal", own=False)
        self.normal_texture.setToolTip(
            "a tangent-space normal map (compiled in only when one is loaded)"
        )
        tex.addRow("diffuse texture", self.diffuse_texture)
        tex.addRow("specular map", self.specular_texture)
        tex.addRow("normal map", self.normal_texture)
        ml.addLayout(tex)
        return mat

    def _lights_box(self) -> QtWidgets.QGroupBox:
        """Ambient light, the lights, the background and the environment."""
        lights = QtWidgets.QGroupBox("Lights")
        ll = QtWidgets.QVBoxLayout(lights)
        self.ambient = QtParamPanel([AMBIENT])
        self.ambient.setObjectName("ambient_panel")
        ll.addWidget(self.ambient)
        self.lights = QtLightsPanel()
        ll.addWidget(self.lights)
        bg = QtWidgets.QHBoxLayout()
        bg.addWidget(QtWidgets.QLabel("background"))
        self.background = QtColorButton()
        self.background.setObjectName("background_color")
        bg.addWidget(self.background)
        bg.addStretch(1)
        ll.addLayout(bg)
        self.environment = QtEnvironmentPanel()
        ll.addWidget(self.environment)
        return lights

    def _connect(self) -> None:
        """The widgets' edits to the panel's signals."""
        self.mesh.activated.connect(self._mesh_activated)
        self.smooth.toggled.connect(lambda _on: self._smooth_edited())
        self.crease.valueChanged.connect(lambda _v: self._smooth_edited())
        self.material.valueChanged.connect(self.materialChanged)
        self.ambient.valueChanged.connect(lambda _n, v: self.ambientChanged.emit(float(v)))
        self.diffuse_texture.chosen.connect(lambda _v: self._textures())
        self.specular_texture.chosen.connect(lambda _v: self._textures())
        self.normal_texture.chosen.connect(lambda _v: self._textures())
        self.lights.lightsChanged.connect(self.lightsChanged)
        self.environment.environmentChanged.connect(self.environmentChanged)
        self.lights.shadowsChanged.connect(self.shadowsChanged)
        self.lights.error.connect(self.error)
        self.subject.activated.connect(
            lambda i: self.subjectRequested.emit(self.subject.itemText(i))
        )
        for w in (self.translate, self.rotate, self.scale):
            w.changed.connect(lambda: self.transformChanged.emit(self.transform()))
        self.background.colorChanged.connect(
            lambda c: self.backgroundChanged.emit(tuple(self.background.rgb()))
        )

    def _add_mesh_file(self) -> None:
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Add object", "", MESH_FILTER)
        if path:
            self.objectAddRequested.emit(path)

    def transform(self) -> tuple:
        """(translate, rotate, scale) of the compared object as edited."""
        return (self.translate.value(), self.rotate.value(), self.scale.value())

    def _textures(self) -> None:
        self.texturesChanged.emit(
            self.diffuse_texture.value(), self.specular_texture.value(), self.normal_texture.value()
        )

    def _mesh_activated(self, index: int) -> None:
        text = self.mesh.itemText(index)
        if text == OPEN_MESH:
            path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Open mesh", "", MESH_FILTER)
            self.set_mesh(self._mesh_value)  # until the main window accepts it
            if path:
                self.meshRequested.emit(path)
            return
        data = self.mesh.itemData(index)
        self.meshRequested.emit(data or text)

    def set_mesh(self, value: str) -> None:
        """Show ``value`` (a built-in name or a path) as the current object (no signal)."""
        self._mesh_value = value
        self.mesh.blockSignals(True)
        if value in BUILTIN_MESHES:
            self.mesh.setCurrentText(value)
        else:
            i = self.mesh.findData(value)
            if i < 0:
                self.mesh.insertItem(self.mesh.count() - 1, Path(value).name, value)
                i = self.mesh.findData(value)
            self.mesh.setCurrentIndex(i)
        self.mesh.blockSignals(False)

    def _show_normals(self, obj) -> None:
        """The object's smooth normals (no signal): for mesh files only."""
        angle = obj.crease_angle
        for w in (self.smooth, self.crease):
            w.blockSignals(True)
        self.smooth.setChecked(angle is not None)
        self.crease.setValue(angle if angle is not None else CREASE_ANGLE)
        for w in (self.smooth, self.crease):
            w.blockSignals(False)
        self.normals_row.setEnabled(not obj.builtin and isinstance(obj.mesh, str))
        self.crease.setEnabled(angle is not None)

    def set_scene(self, scene: Scene, resolved: list | None = None) -> None:
        """Show a document (no signals); ``resolved`` are its lights with automatic positions."""
        s = scene.subject
        self.set_mesh(str(s.mesh))
        self._show_normals(s)
        for p in MATERIAL_PARAMS:
            self.material.set_value(p.name, s.material.get(p.name, p.default), emit=False)
        self.ambient.set_value("ambient", float(max(scene.ambient)), emit=False)
        self.diffuse_texture.set_value(s.textures.get("diffuse"))
        self.specular_texture.set_value(s.textures.get("specular"))
        self.normal_texture.set_value(s.textures.get("normal"))
        self.lights.set_lights(scene.lights, resolved)
        names = [o.name for o in scene.objects]
        self.subject.blockSignals(True)
        self.subject.clear()
        self.subject.addItems(names)
        self.subject.setCurrentText(s.name)
        self.subject.blockSignals(False)
        self.subject_row.setVisible(len(names) > 1)
        self.remove_object.setEnabled(len(names) > 1)
        for w, v in zip((self.translate, self.rotate, self.scale), s.transform):
            w.set_value(v)
        self.environment.set_environment(scene.environment)
        self.background.blockSignals(True)
        self.background.set_rgb(scene.background)
        self.background.blockSignals(False)
