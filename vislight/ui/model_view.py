"""One of the two views: a model chooser, a PyVista render view, its frame time, its parameters.

The view shows what the app's document says (:meth:`QtModelView.show_view`)
and forwards what the user does as signals; the shading itself is the
:class:`~vislight.render.sceneview.SceneView` the app model drives.
"""

from __future__ import annotations

import collections
import statistics
import time
from typing import Any

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from vislight.render import vtkerrors
from vislight.render.sceneview import SceneView
from vislight.render.shadows import MARKER_OPACITY
from vislight.ui.params import QtParamPanel

__all__ = ["QtModelView"]

#: Frames whose times make up the median shown in the status line.
TIMING_WINDOW = 15


class QtModelView(QtWidgets.QWidget):
    """A model chooser, a render view, its frame time and its parameter panel.

    Signals
    -------
    modelChosen(str)
        The user picked another model in the chooser.
    paramChanged(str, object)
        The user changed a parameter value.
    lightMoved(int, tuple)
        A light marker was dragged to a new world position.
    resetRequested()
        The user pressed R in the view.
    """

    modelChosen = QtCore.Signal(str)
    paramChanged = QtCore.Signal(str, object)
    lightMoved = QtCore.Signal(int, tuple)
    resetRequested = QtCore.Signal()

    def __init__(self, side: str, registry, parent=None) -> None:
        from pyvistaqt import QtInteractor

        super().__init__(parent)
        self.side = side
        self.registry = registry
        lay = QtWidgets.QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        head = QtWidgets.QHBoxLayout()
        head.addWidget(QtWidgets.QLabel(f"<b>{side.capitalize()}</b>"))
        self.chooser = QtWidgets.QComboBox()
        self.chooser.setObjectName(f"{side}_model")
        self.chooser.setToolTip("lighting model of this view")
        self.chooser.setSizeAdjustPolicy(QtWidgets.QComboBox.AdjustToMinimumContentsLengthWithIcon)
        self.chooser.setMinimumContentsLength(14)
        head.addWidget(self.chooser)
        self.status = QtWidgets.QLabel("")
        self.status.setObjectName(f"{side}_status")
        self.status.setToolTip("model and median frame time of the last frames")
        # Changing text must not resize the view (the two views stay the same size).
        self.status.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Preferred)
        self.status.setMinimumWidth(150)
        self.status.setAlignment(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter)
        head.addWidget(self.status)
        head.setStretch(2, 1)
        lay.addLayout(head)
        self.effects = QtWidgets.QLabel("")
        self.effects.setObjectName(f"{side}_effects")
        # One line whatever its text (the tooltip has it all): the view's size never changes.
        self.effects.setWordWrap(False)
        self.effects.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Fixed)
        font = self.effects.font()
        font.setPointSizeF(max(6.0, font.pointSizeF() * 0.85))
        self.effects.setFont(font)
        self.effects.setFixedHeight(QtGui.QFontMetrics(font).height() + 2)
        lay.addWidget(self.effects)
        self._effects_key = None

        self.stack = QtWidgets.QStackedWidget()
        self.interactor = QtInteractor(self, auto_update=False, multi_samples=0)
        self.interactor.set_background((0.0, 0.0, 0.0))
        self.interactor.enable_trackball_style()
        self.interactor.setMinimumSize(200, 200)
        self.stack.addWidget(self.interactor)
        lay.addWidget(self.stack, 1)
        self.scene_view = SceneView(self.interactor, registry=registry)
        self.scene_view.set_markers(False)  # markers are draggable widgets here
        self.window = self.interactor.GetRenderWindow()
        self.renderer = self.interactor.renderer

        box = QtWidgets.QGroupBox("Parameters")
        bl = QtWidgets.QVBoxLayout(box)
        self.params = QtParamPanel()
        self.params.setObjectName(f"{side}_params")
        box.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Preferred)
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setWidget(self.params)
        scroll.setMaximumHeight(170)
        bl.addWidget(scroll)
        lay.addWidget(box)

        self.frame_ms: collections.deque[float] = collections.deque(maxlen=TIMING_WINDOW)
        self.render_count = 0
        #: Camera modification time of each recent frame: which camera state it showed.
        self.frame_cameras: collections.deque[int] = collections.deque(maxlen=200)
        self._t0 = 0.0
        self.window.AddObserver("StartEvent", self._on_start)
        self.window.AddObserver("EndEvent", self._on_end)
        self.interactor.installEventFilter(self)
        self.light_widgets: list = []
        self._render_queued = False
        self._shown_model = None

        self.refresh_models()
        self.chooser.activated.connect(lambda i: self.modelChosen.emit(self.chooser.itemData(i)))
        self.params.valueChanged.connect(self.paramChanged)

    # ------------------------------------------------------------------
    @property
    def shader(self):
        """The compared object's shader in this view."""
        return self.scene_view.shader

    @property
    def model(self):
        sh = self.shader
        return sh.model if sh is not None else None

    def refresh_models(self) -> None:
        """List every registered model (third-party ones included)."""
        current = self.model.name if self.model else None
        self.chooser.blockSignals(True)
        self.chooser.clear()
        for m in self.registry.models():
            self.chooser.addItem(m.label, m.name)
            tip = (m.__doc__ or m.label).strip().split("\n")[0]
            self.chooser.setItemData(self.chooser.count() - 1, tip, QtCore.Qt.ToolTipRole)
        if current:
            self.chooser.setCurrentIndex(max(0, self.chooser.findData(current)))
        self.chooser.blockSignals(False)

    def show_view(self, force: bool = False) -> None:
        """Show the shown model in the chooser and its values in the panel (no signals); the
        panel is rebuilt only for another model (``force``: always)."""
        m = self.model
        if m is None:
            return
        self.chooser.blockSignals(True)
        self.chooser.setCurrentIndex(max(0, self.chooser.findData(m.name)))
        self.chooser.blockSignals(False)
        values = self.shader.params
        if force or m is not self._shown_model:
            self.params.set_params(m.all_params(), values)
            self._shown_model = m
        else:
            for name, value in values.items():
                if name in self.params.editors:
                    self.params.set_value(name, value, emit=False)
        self._update_status()

    # ------------------------------------------------------------------
    def render_now(self) -> list[str]:
        """Render synchronously; returns VTK's messages of that frame."""
        self._render_queued = False
        with vtkerrors.collect() as msgs:
            self.window.Render()
        return msgs

    def request_render(self) -> None:
        """Render once at the next event-loop turn (several changes, one frame)."""
        if not self._render_queued:
            self._render_queued = True
            QtCore.QTimer.singleShot(0, self._queued_render)

    def _queued_render(self) -> None:
        if self._render_queued:
            self.render_now()

    # ------------------------------------------------------------------
    # Light markers: draggable spheres for point and spot lights
    def update_light_widgets(self) -> None:
        self.interactor.clear_sphere_widgets()
        self.light_widgets = []
        for i, light in enumerate(self.scene_view.resolved_lights()):
            if not light.positional:
                continue
            colour = np.asarray(light.color, dtype=float)
            colour = colour / colour.max() if colour.max() > 0 else np.array([0.3, 0.3, 0.3])

            def moved(centre, i=i) -> None:
                self.lightMoved.emit(i, tuple(float(c) for c in centre))

            w = self.interactor.add_sphere_widget(
                moved,
                center=light.position,
                radius=self.scene_view.marker_radius,
                color=tuple(colour),
                selected_color="white",
                interaction_event="always",
                test_callback=False,
            )
            for prop in (w.GetSphereProperty(), w.GetSelectedSphereProperty()):
                prop.SetOpacity(MARKER_OPACITY)  # translucent: casts no shadow
            self.light_widgets.append((i, w))

    def clear_light_widgets(self) -> None:
        self.interactor.clear_sphere_widgets()
        self.light_widgets = []

    def move_light_widget(self, index: int, position) -> None:
        for i, w in self.light_widgets:
            if i == index:
                w.SetCenter(*position)

    # ------------------------------------------------------------------
    # Keyboard
    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        if obj is self.interactor and event.type() == QtCore.QEvent.KeyPress:
            return self._key(event.key())
        return super().eventFilter(obj, event)

    def _key(self, key: int) -> bool:
        cam = self.renderer.GetActiveCamera()
        if key in (QtCore.Qt.Key_Up, QtCore.Qt.Key_Down):
            factor = 1.1 if key == QtCore.Qt.Key_Up else 1 / 1.1
            if cam.GetParallelProjection():
                cam.SetParallelScale(cam.GetParallelScale() / factor)
            else:
                cam.Dolly(factor)
        elif key in (QtCore.Qt.Key_Left, QtCore.Qt.Key_Right):
            pos, foc = np.array(cam.GetPosition()), np.array(cam.GetFocalPoint())
            up = np.array(cam.GetViewUp())
            right = np.cross(foc - pos, up)
            right /= np.linalg.norm(right) or 1.0
            step = 0.05 * self.scene_view.radius * (1 if key == QtCore.Qt.Key_Right else -1)
            cam.SetPosition(*(pos - right * step))
            cam.SetFocalPoint(*(foc - right * step))
        elif key == QtCore.Qt.Key_R:
            self.resetRequested.emit()
            return True
        else:
            return False
        self.renderer.ResetCameraClippingRange()
        self.render_now()
        return True

    # ------------------------------------------------------------------
    # Frame timing
    def _on_start(self, *_: Any) -> None:
        self._t0 = time.perf_counter()
        self.frame_cameras.append(self.renderer.GetActiveCamera().GetMTime())

    def _on_end(self, *_: Any) -> None:
        self._render_queued = False  # any frame answers a pending request
        self.window.WaitForCompletion()
        self.frame_ms.append((time.perf_counter() - self._t0) * 1000.0)
        self.render_count += 1
        self._update_status()
        self._update_effects()

    def effect_names(self) -> tuple[str, ...]:
        """The effects the view's shader simulates (compiled in)."""
        sh = self.shader.shader if self.shader is not None else None
        return sh.key.effects if sh is not None else ()

    def _update_effects(self) -> None:
        """Show the effects this view simulates (the variant's effect set), with the reasons."""
        sh = self.shader.shader if self.shader is not None else None
        if sh is None or sh.key == self._effects_key:
            return
        self._effects_key = sh.key
        es = sh.effects
        items, tips = [], []
        for e in es.effects if es is not None else ():
            compiled = e.name in sh.key.effects or (sh.key.all_effects and e.compiled)
            items.append(
                e.name if compiled else f"<span style='color:gray'>{e.name} (not compiled)</span>"
            )
            tips.append(f"{e.name}: {e.reason}" + ("" if compiled else " (not compiled)"))
        kind = "all-effects uber-shader" if sh.key.all_effects else "specialised shader"
        self.effects.setText("<small>simulating: " + ", ".join(items) + "</small>")
        subject = self.scene_view.subject
        others = [
            f"{o.obj.name} ({o.shader.model.name}): {', '.join(o.shader.shader.key.effects)}"
            for o in self.scene_view.objects
            if o is not subject and o.shader is not None and o.shader.shader is not None
        ]
        self.effects.setToolTip(
            f"{kind}, {sh.glsl_lines} GLSL lines, compiled {self.shader.compile_count} "
            "times in this view\n"
            + "\n".join(tips)
            + ("\n\nother objects:\n" + "\n".join(others) if others else "")
        )

    def median_frame_ms(self) -> float | None:
        return statistics.median(self.frame_ms) if self.frame_ms else None

    def _update_status(self) -> None:
        m = self.model
        ms = self.median_frame_ms()
        text = m.label if m else ""
        if ms is not None:
            text += f"  {ms:.1f} ms/frame"
        self.status.setText(text)

    # ------------------------------------------------------------------
    def screenshot(self) -> np.ndarray:
        """The view's current image, H x W x 3 uint8."""
        self.render_now()
        return np.asarray(self.interactor.screenshot(return_img=True))[..., :3]

    def close_view(self) -> None:
        self.interactor.clear_sphere_widgets()
        self.scene_view.close()
        self.interactor.close()
