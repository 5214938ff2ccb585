"""The BRDF dock: both views' models as BRDF Explorer plots, following the app live.

Tabs: polar (in the plane of incidence), 3D lobe (PyVista), theta_h/theta_d slice (both
models and their difference), albedo (against the incident angle), theta_h (cartesian).
Each view's model is drawn with its current values and the compared object's material,
in its view's colour (:data:`vislight.app.brdf.VIEW_COLOURS`).

The dock follows the Qt-free app model (:class:`vislight.app.state.AppModel`), which
computes what it draws (:mod:`vislight.app.brdf`): it subscribes to its events and redraws
when a change touches a view's model or values, the material or the lights -- once per
turn of the event loop however many events came, and only the tab on show (the others when
they are shown). While a slider moves the albedo
is a preview (:data:`LIVE_SAMPLES` directions at every 10 degrees), then the full estimate
(:data:`FULL_SAMPLES` directions every 5 degrees) once the document rests for
:data:`REFINE_MS` -- a job of the app, off the GUI thread (a measured material's takes
a third of a second), drawn when its result comes.

The incident direction is set by hand (the spin boxes, or a click or drag on the polar
plot) or taken from a light: click a point of the compared object in either view (a click
that does not move the camera; the dock picks it itself through an observer on the
views' interactors) and choose the light; the direction from that point to the light, in
the frame of the surface's normal and tangent there, follows the light as it moves.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from qtpy import QtCore, QtWidgets

from vislight.app.brdf import ALBEDO_ANGLES, BRDF_TABS, CHANNELS, VIEW_COLOURS, Brdf, BrdfError
from vislight.app.events import EventKind
from vislight.scene.document import SIDES

__all__ = ["QtBrdfDock", "add_to", "TABS", "LIVE_SAMPLES", "FULL_SAMPLES", "REFINE_MS"]

TABS = BRDF_TABS
TAB_TITLES = ("Polar", "3D lobe", "\u03b8h/\u03b8d slice", "Albedo", "\u03b8h")
#: The albedo while values change (a preview: every 10 degrees, fewer directions) and at rest.
LIVE_SAMPLES = 600
LIVE_ANGLES = (*range(0, 90, 10), 89)
FULL_SAMPLES = 2500
REFINE_MS = 300
#: Changes that redraw the plots, and those that move the picked point off the surface.
REDRAW = {"model:left", "model:right", "params:left", "params:right", "material", "lights",
          "objects", "mesh", "transform"}  # fmt: skip
REPICK = {"objects", "mesh", "transform"}
#: A click that moves the mouse less than this (pixels) picks a point.
CLICK_PX = 4


class QtBrdfDock(QtWidgets.QWidget):
    """The dock's widget. ``app`` is the window's :class:`~vislight.app.state.AppModel`,
    ``views`` its ``{"left": QtModelView, "right": QtModelView}``.

    Signals
    -------
    redrawn(str)
        A tab was redrawn (its name, from :data:`TABS`).
    """

    redrawn = QtCore.Signal(str)

    def __init__(self, app, views: Mapping, parent=None) -> None:
        super().__init__(parent)
        self.app = app
        self.views = dict(views)
        self.theta_in, self.phi_in = 45.0, 0.0
        #: The picked surface point: (world position, unit normal, object's y axis) or None.
        self.point: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.draws = dict.fromkeys(TABS, 0)
        self.shown: dict[str, list] = {}
        self._dirty = set(TABS)
        self._live = False
        self._albedo_job = None  # the albedo at rest being computed (the app's job)
        self._albedo_brdfs: list[Brdf] = []
        self._build()
        self._timer = self._single_shot(0, self._scheduled)
        self._refine = self._single_shot(REFINE_MS, self._refine_albedo)
        self._unsubscribe = app.subscribe(self._on_event)
        self._observers = []
        self._press: dict[str, tuple[int, int]] = {}
        for side, view in self.views.items():
            iren = view.interactor.GetRenderWindow().GetInteractor()
            # The camera style grabs the mouse while the button is down: the release reaches
            # the interactor's observers as the style's EndInteractionEvent.
            for event in ("LeftButtonPressEvent", "LeftButtonReleaseEvent", "EndInteractionEvent"):
                tag = iren.AddObserver(
                    event, lambda obj, ev, s=side: self._mouse(s, obj, ev), 100.0
                )
                self._observers.append((iren, tag))

    # ------------------------------------------------------------------
    def _single_shot(self, ms: int, slot) -> QtCore.QTimer:
        t = QtCore.QTimer(self)
        t.setSingleShot(True)
        t.setInterval(ms)
        t.timeout.connect(slot)
        return t

    def _build(self) -> None:
        lay = QtWidgets.QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        legend = QtWidgets.QHBoxLayout()
        self.legend = {s: QtWidgets.QLabel() for s in SIDES}
        for s in SIDES:
            legend.addWidget(self.legend[s])
        legend.addStretch(1)
        lay.addLayout(legend)
        self.channel = QtWidgets.QComboBox()
        self.channel.addItems(CHANNELS)
        self.channel.setToolTip("what the plots show of the RGB BRDF")
        self.log = QtWidgets.QCheckBox("log")
        self.log.setToolTip("plot log10(x + 1)")
        self.times_cos = QtWidgets.QCheckBox("\u00d7 cos \u03b8\u1d62")
        self.times_cos.setToolTip("plot f cos(theta_i): what a view renders, over pi, per light")
        self.light = QtWidgets.QComboBox()
        self.light.setToolTip("the incident direction: by hand, or from a light to the point "
                              "picked on the object (click it in a view)")  # fmt: skip
        self.theta = self._spin(0.0, 89.0, "\u03b8\u1d62 ", "incident angle")
        self.phi = self._spin(-180.0, 180.0, "\u03c6\u1d62 ", "azimuth of the plane of incidence")
        # Two rows of controls: the panel fits the dock area beside the scene panel.
        for widgets in (
            (self.channel, self.log, self.times_cos),
            (self.light, self.theta, self.phi),
        ):
            row = QtWidgets.QHBoxLayout()
            for w in widgets:
                row.addWidget(w)
            row.addStretch(1)
            lay.addLayout(row)
        self.status = QtWidgets.QLabel("")
        self.status.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Preferred)
        lay.addWidget(self.status)
        self.tabs = QtWidgets.QTabWidget()
        # pyqtgraph (a quarter of a second to import) only once the dock is opened.
        from vislight.ui.brdf_plots import AlbedoPlot, LobeView, PolarPlot, SlicePlot, ThetaHPlot

        self.polar = PolarPlot()
        self.lobe = LobeView()
        self.slice = SlicePlot()
        self.albedo = AlbedoPlot()
        self.theta_h = ThetaHPlot()
        self.plots = dict(zip(TABS, (self.polar, self.lobe, self.slice, self.albedo, self.theta_h)))
        for name, title in zip(TABS, TAB_TITLES):
            self.tabs.addTab(self.plots[name], title)
        lay.addWidget(self.tabs, 1)
        self.theta.setValue(self.theta_in)
        self._fill_lights()
        self.channel.currentTextChanged.connect(lambda _t: self._rescale())
        self.log.toggled.connect(lambda _on: self._rescale())
        self.times_cos.toggled.connect(lambda _on: self._rescale())
        self.theta.valueChanged.connect(lambda v: self.set_incident(v, self.phi.value()))
        self.phi.valueChanged.connect(lambda v: self.set_incident(self.theta.value(), v))
        self.polar.angleDragged.connect(lambda a: self.set_incident(a, self.phi_in))
        self.light.activated.connect(lambda _i: self._follow_light())
        self.tabs.currentChanged.connect(lambda _i: self.schedule())

    def _spin(self, lo, hi, prefix, tip) -> QtWidgets.QDoubleSpinBox:
        s = QtWidgets.QDoubleSpinBox()
        s.setRange(lo, hi)
        s.setDecimals(1)
        s.setSingleStep(1.0)
        s.setPrefix(prefix)
        s.setSuffix("\u00b0")
        s.setToolTip(tip)
        s.setKeyboardTracking(False)
        return s

    def _fill_lights(self) -> None:
        scene = self.app.scene
        n = len(scene.lights) if scene is not None else 0
        current = self.light.currentIndex()
        self.light.blockSignals(True)
        self.light.clear()
        self.light.addItem("by hand", -1)
        for i in range(n):
            self.light.addItem(f"light {i + 1}", i)
        self.light.setCurrentIndex(current if 0 <= current < self.light.count() else 0)
        self.light.blockSignals(False)

    # ------------------------------------------------------------------
    # What is drawn
    @property
    def current(self) -> str:
        return TABS[self.tabs.currentIndex()]

    @property
    def which(self) -> str:
        return self.channel.currentText()

    def brdfs(self) -> list[Brdf]:
        """Both views' models with their current values and the compared object's material
        (:meth:`vislight.app.state.AppModel.brdfs`)."""
        return self.app.brdfs()

    def invalidate(self) -> None:
        """Every tab needs drawing again; draw the one on show soon (an albedo being
        computed is out of date: cancelled)."""
        self._dirty = set(TABS)
        self._cancel_albedo()
        self.schedule()

    def _cancel_albedo(self) -> None:
        if self._albedo_job is not None:
            self._albedo_job.cancel()
            self._albedo_job = None

    def _rescale(self) -> None:
        self.polar.reset_scale()
        self.invalidate()

    def schedule(self) -> None:
        self._timer.start()

    def _scheduled(self) -> None:
        if self.isVisible() and self.current in self._dirty:
            if self.current == "albedo" and self._albedo_job is not None:
                return  # on its way
            self.redraw()

    def redraw(self, tab: str | None = None, samples: int | None = None) -> None:
        """Draw ``tab`` (default: the one on show) now; the albedo at rest (``samples``
        None, values not changing) is started as the app's job and drawn when it ends."""
        tab = tab or self.current
        if self.app.scene is None:
            return
        try:
            brdfs = self.brdfs()
            if tab == "albedo" and samples is None and not self._live:
                self._cancel_albedo()
                self._albedo_job = self.app.start_brdf_albedo(self.phi_in, FULL_SAMPLES,
                                                              ALBEDO_ANGLES, brdfs)  # fmt: skip
                self._albedo_brdfs = brdfs
                return
            results = self._compute(tab, brdfs, samples)
        except (BrdfError, ValueError) as exc:
            self._error(exc)
            return
        self._show_results(tab, brdfs, results)

    def _error(self, exc: BaseException) -> None:
        self.status.setText(f"<span style='color:#b00'>{exc}</span>")

    def _show_results(self, tab: str, brdfs: list[Brdf], results: list) -> None:
        self._draw(tab, results)
        self.shown[tab] = results
        self._dirty.discard(tab)
        self.draws[tab] += 1
        for side, b in zip(SIDES, brdfs):
            text = f"<b style='color:{VIEW_COLOURS[side]}'>\u25a0 {side}: {b.label}</b>"
            if self.legend[side].text() != text:
                self.legend[side].setText(text)
        self.redrawn.emit(tab)

    def _compute(self, tab: str, brdfs: list[Brdf], samples: int | None) -> list:
        if tab == "albedo":
            if samples is None:
                samples = LIVE_SAMPLES  # (at rest: a job, see redraw)
                self._refine.start()
            angles = LIVE_ANGLES if samples == LIVE_SAMPLES else ALBEDO_ANGLES
            return self.app.brdf_plot(tab, self.theta_in, self.phi_in, samples, angles, brdfs)
        return self.app.brdf_plot(tab, self.theta_in, self.phi_in, brdfs=brdfs)

    def _albedo_ended(self, event) -> None:
        if event.job is not self._albedo_job:
            return  # a cancelled one
        self._albedo_job = None
        if event.kind is EventKind.JOB_DONE:
            self._show_results("albedo", self._albedo_brdfs, event.result)
        elif event.kind is EventKind.JOB_FAILED:
            self._error(event.error)

    def _draw(self, tab: str, results: list) -> None:
        args = (self.which, self.log.isChecked(), self.times_cos.isChecked())
        if tab == "polar":
            self.polar.show_results(results, self.theta_in, *args)
        elif tab == "lobe":
            self.lobe.show_results(results, *args)
        elif tab == "slice":
            self.slice.show_results(results, *args)
        elif tab == "albedo":
            self.albedo.show_results(results, self.which)
        else:
            self.theta_h.show_results(results, self.theta_in, *args)

    def _refine_albedo(self) -> None:
        self._live = False
        if self.current == "albedo" and self.isVisible():
            self.redraw("albedo")

    # ------------------------------------------------------------------
    # Following the app
    def _on_event(self, event) -> None:
        if event.kind in (EventKind.JOB_DONE, EventKind.JOB_FAILED, EventKind.JOB_CANCELLED):
            self._albedo_ended(event)
            return
        if event.kind not in (EventKind.CHANGED, EventKind.OPENED) or event.change is None:
            return
        aspects = event.change.aspects
        if not REDRAW & aspects:
            return
        if "lights" in aspects or event.kind is EventKind.OPENED:
            self._fill_lights()
        if event.kind is EventKind.OPENED or REPICK & aspects:
            self.point = None
        # values changing one after another (a slider): the albedo live, refined at rest
        values = {"params:left", "params:right", "material"}
        self._live = event.kind is EventKind.CHANGED and not (aspects - values)
        self._follow_light()
        self.invalidate()

    def showEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().showEvent(event)
        if self.current in self._dirty:
            self.schedule()

    # ------------------------------------------------------------------
    # The incident direction
    def set_incident(self, theta_in: float, phi_in: float | None = None, by_hand=True) -> None:
        """Set the incident angle (degrees, clamped to [0, 89]) and azimuth; by hand: the
        light no longer sets it."""
        self.theta_in = float(min(max(theta_in, 0.0), 89.0))
        if phi_in is not None:
            self.phi_in = float((phi_in + 180.0) % 360.0 - 180.0)
        if by_hand and self.light.currentIndex() != 0:
            self.light.setCurrentIndex(0)
            self.status.setText("incident direction set by hand")
        for spin, value in ((self.theta, self.theta_in), (self.phi, self.phi_in)):
            spin.blockSignals(True)
            spin.setValue(value)
            spin.blockSignals(False)
        self.invalidate()

    def set_surface_point(self, position, normal, axis=(0.0, 1.0, 0.0), light: int | None = 0):
        """Take the incident direction from ``light`` (index; None: the one chosen) at a
        surface point (world position and normal, and the direction of the tangent: the
        mesh's own there or the object's y axis, ``ObjectView.tangent_axis``)."""
        n = np.asarray(normal, dtype=float)
        self.point = (np.asarray(position, dtype=float), n / np.linalg.norm(n),
                      np.asarray(axis, dtype=float))  # fmt: skip
        if light is not None and self.light.count() > 1 + light:
            self.light.setCurrentIndex(1 + light)
        self._follow_light()

    def _follow_light(self) -> None:
        index = self.light.currentData()
        if index is None or index < 0:
            return
        if self.point is None:
            self.status.setText("click a point of the object in a view: the incident direction "
                                "is then the light's there")  # fmt: skip
            return
        p, n, axis = self.point
        found = self.app.incident_from_light(index, p, n, axis)
        if found is None:
            return
        theta, phi = found
        where = ", ".join(f"{c:.3g}" for c in p)
        if theta > 89.0:
            self.status.setText(f"light {index + 1} is below the surface's horizon at ({where}): "
                                f"\u03b8 = {theta:.1f}\u00b0; showing 89\u00b0")  # fmt: skip
        else:
            self.status.setText(f"light {index + 1} at the picked point ({where}): "
                                f"\u03b8\u1d62 = {theta:.1f}\u00b0")  # fmt: skip
        self.set_incident(theta, phi, by_hand=False)

    # ------------------------------------------------------------------
    # Picking a point on the compared object
    def _mouse(self, side: str, iren, event: str) -> None:
        pos = iren.GetEventPosition()
        if event == "LeftButtonPressEvent":
            self._press[side] = pos
            return
        start = self._press.pop(side, None)
        if start is not None and max(abs(pos[0] - start[0]), abs(pos[1] - start[1])) < CLICK_PX:
            self.pick(side, pos[0], pos[1])

    def pick(self, side: str, x: int, y: int) -> bool:
        """Pick the compared object at display position ``(x, y)`` of ``side``'s view (VTK's
        pixels, origin at the bottom left); True if it was hit."""
        from vtkmodules.vtkRenderingCore import vtkCellPicker

        sv = self.views[side].scene_view
        subject = sv.subject
        if subject is None:
            return False
        picker = vtkCellPicker()
        picker.SetTolerance(1e-4)
        picker.InitializePickList()
        picker.AddPickList(subject.actor)
        picker.PickFromListOn()
        if not picker.Pick(x, y, 0, sv.renderer) or picker.GetActor() is None:
            return False
        axis = subject.tangent_axis(picker.GetPickPosition())  # the mesh's tangent there
        self.set_surface_point(picker.GetPickPosition(), picker.GetPickNormal(), axis,
                               light=max(0, self.light.currentIndex() - 1))  # fmt: skip
        return True

    def close_dock(self) -> None:
        """Stop following the app (the window closes)."""
        self._timer.stop()
        self._refine.stop()
        self._cancel_albedo()
        self._unsubscribe()
        for iren, tag in self._observers:
            iren.RemoveObserver(tag)
        self._observers = []
        self.lobe.close_view()


class _CloseWatcher(QtCore.QObject):
    def __init__(self, panel: QtBrdfDock, parent) -> None:
        super().__init__(parent)
        self.panel = panel

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        if event.type() == QtCore.QEvent.Close:
            self.panel.close_dock()
        return False


def add_to(win) -> QtWidgets.QDockWidget:
    """Add the BRDF dock (hidden, on the right: a tab beside the scene panel, see
    :mod:`vislight.ui.side_docks`) to a main window with ``model`` and
    ``views``. Its panel (``win.brdf_panel``, None until then) is built the first time the dock
    is shown -- its plots and 3-D lobe view cost the start-up half a second otherwise -- and
    stops following the app when the window closes. Returns the dock."""
    dock = QtWidgets.QDockWidget("BRDF", win)
    dock.setObjectName("brdf_dock")
    win.addDockWidget(QtCore.Qt.RightDockWidgetArea, dock)  # (a tab: vislight.ui.side_docks)
    dock.hide()
    win.brdf_panel = None

    def build(visible: bool) -> None:
        if visible and win.brdf_panel is None:
            win.brdf_panel = QtBrdfDock(win.model, win.views)
            dock.setWidget(win.brdf_panel)
            win.installEventFilter(_CloseWatcher(win.brdf_panel, win))

    dock.visibilityChanged.connect(build)
    return dock
