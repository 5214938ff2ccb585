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

from vislight.app.display import BAD_PIXEL_RGB, CLIPPED_PIXEL_RGB, DISPLAY_TITLES, display_encode
from vislight.models.material_use import material_note
from vislight.render import vtkerrors
from vislight.render.sceneview import SceneView
from vislight.ui.params import QtParamPanel

__all__ = ["QtModelView"]

#: The header's frame time is updated at most this often (ms) while frames come.
STATUS_EVERY_MS = 250
#: Frames whose times make up the median shown in the status line.
TIMING_WINDOW = 15


class FitScrollArea(QtWidgets.QScrollArea):
    """A scroll area as tall as its content needs, scrolling only beyond ``fraction`` of the
    height of ``owner`` (the parameter panels: every row shown where there is room)."""

    def __init__(self, owner: QtWidgets.QWidget, fraction: float = 0.4) -> None:
        super().__init__()
        self.owner = owner
        self.fraction = fraction
        self.setWidgetResizable(True)
        self.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAlwaysOff)

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt API
        w = self.widget()
        need = (w.sizeHint().height() if w is not None else 0) + 2 * self.frameWidth()
        room = max(80, int(self.owner.height() * self.fraction))
        return QtCore.QSize(super().sizeHint().width(), min(need, room))

    def minimumSizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt API
        return QtCore.QSize(0, max(self.minimumHeight(), min(self.sizeHint().height(), 80)))

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        # The content laid out anew (another model's rows): this area's size hint follows it,
        # the box grows instead of showing a scroll bar.
        if obj is self.widget() and event.type() == QtCore.QEvent.LayoutRequest:
            self.updateGeometry()
        return super().eventFilter(obj, event)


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
    resized()
        The render view changed size.
    probed(int, tuple, tuple)
        With the probe on, the mouse rests on object ``index`` at a world point with a normal.
    """

    modelChosen = QtCore.Signal(str)
    paramChanged = QtCore.Signal(str, object)
    lightMoved = QtCore.Signal(int, tuple)
    resetRequested = QtCore.Signal()
    resized = QtCore.Signal()
    probed = QtCore.Signal(int, tuple, tuple)
    interacting = QtCore.Signal(bool)

    def __init__(self, side: str, registry, parent=None) -> None:
        from pyvistaqt import QtInteractor

        super().__init__(parent)
        self.side = side
        self.registry = registry
        lay = QtWidgets.QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        lay.addLayout(self._build_header(side))
        self.effects = QtWidgets.QLabel("")
        self.effects.setObjectName(f"{side}_effects")
        # One line whatever its text (the tooltip has it all): the view's size never changes.
        self.effects.setWordWrap(False)
        self.effects.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Fixed)
        font = self.effects.font()  # 0.85 of the window's (no <small> on top: 6 px letters)
        if font.pointSizeF() > 0:
            font.setPointSizeF(max(7.0, font.pointSizeF() * 0.85))
        else:  # a font sized in pixels
            font.setPixelSize(max(9, round(font.pixelSize() * 0.85)))
        self.effects.setFont(font)
        self.effects.setFixedHeight(QtGui.QFontMetrics(font).lineSpacing() + 2)
        lay.addWidget(self.effects)
        self._effects_key = None

        self.stack = QtWidgets.QStackedWidget()
        self.interactor = QtInteractor(self, auto_update=False, multi_samples=0)
        self.interactor.set_background((0.0, 0.0, 0.0))
        self.interactor.enable_trackball_style()
        self.interactor.setMinimumSize(200, 200)
        self.stack.addWidget(self.interactor)
        lay.addWidget(self.stack, 1)
        self.scene_view = SceneView(self.interactor, registry=registry, display=True)
        self.window = self.interactor.GetRenderWindow()
        self.renderer = self.interactor.renderer

        box = QtWidgets.QGroupBox("Parameters")
        bl = QtWidgets.QVBoxLayout(box)
        self.params = QtParamPanel()
        self.params.setObjectName(f"{side}_params")
        box.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Preferred)
        self.params_scroll = FitScrollArea(self)
        self.params_scroll.setWidget(self.params)
        bl.addWidget(self.params_scroll)
        lay.addWidget(box)

        self.frame_ms: collections.deque[float] = collections.deque(maxlen=TIMING_WINDOW)
        self.render_count = 0
        #: Camera modification time of each recent frame: which camera state it showed.
        self.frame_cameras: collections.deque[int] = collections.deque(maxlen=200)
        self._t0 = 0.0
        self._compiles_seen = -1  # shader compiles when the last frame ended
        self.window.AddObserver("StartEvent", self._on_start)
        self.window.AddObserver("EndEvent", self._on_end)
        self.interactor.installEventFilter(self)
        self.status.installEventFilter(self)  # its width: the words that fit
        self._drag: tuple[int, float] | None = None  # (light, marker depth) while dragged
        self._camera_drag = False  # a mouse drag moving the camera (interacting emitted)
        self.probe_enabled = False
        self._probe_at: tuple[float, float] | None = None
        self._probe_timer = QtCore.QTimer(self)
        self._probe_timer.setSingleShot(True)
        self._probe_timer.timeout.connect(self._probe)
        self._count_timer = QtCore.QTimer(self)
        self._count_timer.setSingleShot(True)
        self._count_timer.timeout.connect(self.count_warnings)
        self._interactive = False  # a camera drag in either view: counts wait for its end
        self._timed_key = None  # what the frame times in frame_ms are of (the variants)
        self._retimed = None  # the variants a frame was asked for to time them
        # The frame time in the header: at most every STATUS_EVERY_MS while frames come (a label
        # repainted per frame of a drag costs the window's composition), the last one after.
        self._status_timer = QtCore.QTimer(self)
        self._status_timer.setSingleShot(True)
        self._status_timer.timeout.connect(self._status_due)
        self._status_pending = False
        #: Pixels of the last frame a model made NaN, infinite or negative; share of the
        #: objects' pixels clipped on screen.
        self.bad_pixels = 0
        self.clipped = 0.0
        self._render_queued = False
        self._shown_model = None

        self.refresh_models()
        self.chooser.activated.connect(lambda i: self.modelChosen.emit(self.chooser.itemData(i)))
        self.params.valueChanged.connect(self.paramChanged)

    def _build_header(self, side: str) -> QtWidgets.QHBoxLayout:
        """The header: the side, the model chooser, the display transform's name, the badges
        and the frame time."""
        head = QtWidgets.QHBoxLayout()
        head.addWidget(QtWidgets.QLabel(f"<b>{side.capitalize()}</b>"))
        self.chooser = QtWidgets.QComboBox()
        self.chooser.setObjectName(f"{side}_model")
        self.chooser.setToolTip("lighting model of this view")
        self.chooser.setSizeAdjustPolicy(QtWidgets.QComboBox.AdjustToMinimumContentsLengthWithIcon)
        self.chooser.setMinimumContentsLength(14)
        head.addWidget(self.chooser)
        #: The display transform the view shows its linear image through (View > Display).
        self.display_label = QtWidgets.QLabel("")
        self.display_label.setObjectName(f"{side}_display")
        self.display_label.setToolTip(
            "the display transform: the linear image, times the exposure, as shown on screen "
            "(View \u25b8 Display; what is measured stays linear)"
        )
        head.addWidget(self.display_label)
        self.status = QtWidgets.QLabel("")
        self.status.setObjectName(f"{side}_status")
        self.status.setToolTip("model and median frame time of the last frames")
        # Changing text must not resize the view (the two views stay the same size).
        self.status.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Preferred)
        # ... but the frame time always fits (the badges before it may be cut).
        widest = self.status.fontMetrics().horizontalAdvance("8888.8 ms/frame")
        self.status.setMinimumWidth(widest + 6)
        self.status.setAlignment(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter)
        head.addWidget(self.status)
        head.setStretch(3, 1)
        return head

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
            self.params.set_params(m.all_params(), values, note=material_note(m))
            self._shown_model = m
            self.params_scroll.updateGeometry()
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

    @property
    def dragging(self) -> bool:
        """Whether a camera drag lasts (in either view)."""
        return self._interactive

    def set_interactive(self, on: bool) -> None:
        """A camera drag in either view (both views follow it): big meshes drawn as their
        decimated stand-ins while it lasts, the meshes themselves on the frame after
        (:meth:`~vislight.render.sceneview.SceneView.set_interactive`)."""
        self._interactive = bool(on)
        if self.scene_view.set_interactive(on) and not on:
            self.request_render()  # its frame is counted
        elif not on:
            self.count_warnings()  # the drag's last frame

    # ------------------------------------------------------------------
    # Light markers: drag one to move its light (the view's LightMarkers find it)
    def _display(self, event) -> tuple[float, float]:
        """VTK display coordinates (device pixels, origin at the bottom left) of a mouse event."""
        pos = event.position() if hasattr(event, "position") else event.pos()
        r = self.interactor.devicePixelRatioF()
        return pos.x() * r, (self.interactor.height() - pos.y()) * r

    def _mouse(self, event) -> bool:
        """Start, follow or end a marker drag; True where the event was the drag's."""
        kind = event.type()
        markers = self.scene_view.markers
        if kind == QtCore.QEvent.MouseButtonPress and event.button() == QtCore.Qt.LeftButton:
            x, y = self._display(event)
            hit = markers.hit(x, y)
            if hit is None:
                return False
            self._drag = (hit, markers.depth_of(hit))
            self.interactor.setCursor(QtCore.Qt.ClosedHandCursor)
            return True
        if kind == QtCore.QEvent.MouseMove and self._drag is not None:
            index, depth = self._drag
            position = markers.world_at(*self._display(event), depth)
            markers.move(index, position)
            self.lightMoved.emit(index, tuple(float(c) for c in position))
            return True
        if kind == QtCore.QEvent.MouseButtonRelease and self._drag is not None:
            self._drag = None
            self.interactor.unsetCursor()
            return True
        if kind == QtCore.QEvent.MouseMove and event.buttons() and not self._camera_drag:
            self._camera_drag = True  # before VTK's frame of this move
            self.interacting.emit(True)
        if kind == QtCore.QEvent.MouseButtonRelease and self._camera_drag:
            self._camera_drag = False  # before VTK's last frame of the drag
            self.interacting.emit(False)
        if kind == QtCore.QEvent.MouseMove and not event.buttons():
            over = markers.hit(*self._display(event)) is not None
            if over:
                self.interactor.setCursor(QtCore.Qt.OpenHandCursor)
            else:
                self.interactor.unsetCursor()
            if self.probe_enabled and not over:
                self._probe_at = self._display(event)
                if not self._probe_timer.isActive():
                    self._probe_timer.start(40)
        return False

    # ------------------------------------------------------------------
    # The pixel probe and the warning counts
    def _probe(self) -> None:
        from vtkmodules.vtkRenderingCore import vtkCellPicker

        if self._probe_at is None:
            return
        picker = vtkCellPicker()
        picker.SetTolerance(0.0005)
        if not picker.Pick(*self._probe_at, 0.0, self.renderer):
            return
        actor = picker.GetActor()
        for i, ov in enumerate(self.scene_view.objects):
            if ov.actor is actor:
                self.probed.emit(i, tuple(picker.GetPickPosition()), tuple(picker.GetPickNormal()))
                return

    def frame_pixels(self) -> np.ndarray:
        """The last frame as drawn (H x W x 3 uint8, row 0 at the top), without rendering."""
        from vtkmodules.util.numpy_support import vtk_to_numpy
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter

        f = vtkWindowToImageFilter()
        f.SetInput(self.window)
        f.ShouldRerenderOff()
        f.ReadFrontBufferOff()
        f.Update()
        img = f.GetOutput()
        w, h, _ = img.GetDimensions()
        arr = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
        return np.ascontiguousarray(arr)

    def count_warnings(self, show: bool = True) -> bool:
        """Count the warning-coloured (NaN, infinite, negative) and the clipped pixels of the
        last frame (``show``: and show them in the header); True where a figure changed.

        Clipped is over 1 after the exposure, before the display transform: the marked pixels
        where they are marked, otherwise the pixels whose shown value is at least the
        transform's of 1 (255 for sRGB and linear; filmic rolls 1 off to 232), as a share of
        the pixels drawn over the background."""
        if not self.interactor.isVisible() or self.shader is None:
            return False  # (a hidden view's window has no pixels to read: difference mode's right)
        before = (self.bad_pixels, self.clipped)
        img = self.frame_pixels().astype(np.int16)
        bg = np.round(np.asarray(self.renderer.GetBackground()) * 255).astype(np.int16)
        drawn = np.any(img != bg, axis=-1)
        self.bad_pixels = int(np.all(img == BAD_PIXEL_RGB, axis=-1).sum())
        if self.scene_view.mark_clipped:
            clipped = np.all(img == CLIPPED_PIXEL_RGB, axis=-1)
        else:
            one = float(display_encode(np.float32(1.0), self.scene_view.transform))
            clipped = np.any(img >= round(255 * one), axis=-1) & drawn
        self.clipped = float(clipped.sum()) / max(int(drawn.sum()), 1)
        changed = (self.bad_pixels, self.clipped) != before
        if show:  # during a drag (counted every 150 ms) no more often than the frame time
            self._status_soon(now=changed and not self._interactive)
        return changed

    # ------------------------------------------------------------------
    # Keyboard
    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        if obj is self.interactor and event.type() == QtCore.QEvent.KeyPress:
            return self._key(event.key())
        if obj is self.interactor and event.type() == QtCore.QEvent.Resize:
            self.resized.emit()
        if obj is self.status and event.type() == QtCore.QEvent.Resize:
            self._update_status()  # the words that fit the new width
        if obj is self.interactor and event.type() in (
            QtCore.QEvent.MouseButtonPress, QtCore.QEvent.MouseMove,
            QtCore.QEvent.MouseButtonRelease,
        ):  # fmt: skip
            return self._mouse(event)
        return super().eventFilter(obj, event)

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().resizeEvent(event)
        self.params_scroll.updateGeometry()  # its room is a share of the view's height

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
        """A frame ended: its time, and the header's figures of this very frame (the warning
        counts, the frame time of this variant); only during a camera drag are the counts left
        to a timer (and the drag's end)."""
        self._render_queued = False  # any frame answers a pending request
        self.window.WaitForCompletion()
        ms = (time.perf_counter() - self._t0) * 1000.0
        compiles = self._compile_total()
        key = self._variant_key()
        fresh = key != self._timed_key  # another variant: the old frame times are not its
        if fresh:
            self.frame_ms.clear()
            self._timed_key = key
        if compiles == self._compiles_seen:  # a frame that compiled is not a frame's cost
            self.frame_ms.append(ms)
        elif not self.frame_ms and self._retimed != key:
            QtCore.QTimer.singleShot(0, self._retime)  # once the app has checked the frame
        self._compiles_seen = compiles
        self.render_count += 1
        if self._interactive:
            if not self._count_timer.isActive():  # not postponed by every frame of the drag
                self._count_timer.start(150)
        else:
            fresh |= self.count_warnings(show=False)
        self._status_soon(now=fresh)
        self._update_effects()

    def _status_soon(self, now: bool = False) -> None:
        """Update the header now where ``now`` or none was shown in the last
        STATUS_EVERY_MS, else once that period ends: at most one repaint per period while
        frames (and the drag's pixel counts) come."""
        if now or not self._status_timer.isActive():
            self._status_pending = False
            self._update_status()
            self._status_timer.start(STATUS_EVERY_MS)
        else:
            self._status_pending = True

    def _retime(self) -> None:
        """One frame more after a frame that compiled a checked, good variant: its time is
        this variant's cost (a variant that failed is not rendered again here)."""
        key = self._variant_key()
        shaders = [o.shader for o in self.scene_view.objects if o.shader is not None]
        good = all(sh.shader is not None and sh.good_key == sh.shader.key for sh in shaders)
        if self.frame_ms or key == self._retimed or not good:
            return
        self._retimed = key
        self.request_render()

    def _variant_key(self) -> tuple:
        """The shader variants of every object (what a frame's time is the cost of)."""
        return tuple(
            (o.shader.model.name, o.shader.shader.key if o.shader.shader is not None else None)
            for o in self.scene_view.objects
            if o.shader is not None
        )

    def _status_due(self) -> None:
        if self._status_pending:
            self._status_pending = False
            self._update_status()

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
        self.effects.setText("simulating: " + ", ".join(items))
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

    def _compile_total(self) -> int:
        """Shader compiles of all objects in this view so far."""
        return sum(o.shader.compile_count for o in self.scene_view.objects if o.shader is not None)

    def median_frame_ms(self) -> float | None:
        return statistics.median(self.frame_ms) if self.frame_ms else None

    def _status_html(self, level: int) -> str:
        """The header's figures at a level of detail: 0 in words, 1 the badges shortened,
        2 the clipped share as its figure only; the frame time always whole (it is the view's
        cost, the badges have the tooltip)."""
        ms = self.median_frame_ms()
        text = f"{ms:.1f} ms/frame" if ms is not None else ""  # the chooser names the model
        if self.clipped >= 0.001:
            word = ("% clipped", "% clip", "%")[level]
            text = f"<span style='color:#c60'>{100 * self.clipped:.1f} {word}</span>  " + text
        if self.bad_pixels:
            word = (" NaN, infinite or negative", " NaN/inf/neg", " NaN/inf/neg")[level]
            text = (f"<span style='color:white;background:#c00'>&nbsp;{self.bad_pixels}{word}"
                    "&nbsp;</span>  " + text)  # fmt: skip
        return text

    def _status_width(self, html: str) -> float:
        """The width the label would draw ``html`` in (its font, no wrapping)."""
        doc = QtGui.QTextDocument()
        doc.setDefaultFont(self.status.font())
        doc.setDocumentMargin(0)
        doc.setHtml(html)
        return doc.idealWidth()

    def _update_status(self) -> None:
        title = DISPLAY_TITLES.get(self.scene_view.transform, self.scene_view.transform)
        if self.display_label.text() != title:
            self.display_label.setText(title)
        # The most words that fit: a label cuts rich text at its right end, the frame time
        # first (a 1366 px window with a side tab open showed "1.4 % clipped 34.1 ms/fram")
        room = self.status.contentsRect().width() - 2
        text = self._status_html(2)
        for level in (0, 1):
            full = self._status_html(level)
            if self._status_width(full) <= room:
                text = full
                break
        self.status.setText(text)
        self.status.setToolTip(
            "median frame time of the last frames (frames that compiled a shader not counted)"
            + (f"; {100 * self.clipped:.1f} % clipped: pixels over 1 after the exposure, before "
               "the display transform (View ▸ Mark clipped pixels, or lower the exposure)"
               if self.clipped >= 0.001 else "")
            + (f"; {self.bad_pixels} NaN, infinite or negative: the model's value there is not "
               "a colour (shown in green)" if self.bad_pixels else "")
        )  # fmt: skip

    # ------------------------------------------------------------------
    def screenshot(self) -> np.ndarray:
        """The view's current image, H x W x 3 uint8."""
        self.render_now()
        return np.asarray(self.interactor.screenshot(return_img=True))[..., :3]

    def close_view(self) -> None:
        self.scene_view.close()
        self.interactor.close()
