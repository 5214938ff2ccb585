"""The BRDF dock's plots: pyqtgraph curves and images, a PyVista view of the 3D lobe.

Each plot draws a list of results (:mod:`vislight.app.brdf`, one per view, in
the views' colours :data:`~vislight.app.brdf.VIEW_COLOURS`) with
``show(results, ...)``, replacing the data of items made once (``setData``, ``setImage``):
nothing is rebuilt while a slider moves. pyqtgraph draws with Qt's raster painter, so an
update costs about a millisecond beside the NumPy evaluation (docs/brdf-plots.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pyqtgraph as pg
from qtpy import QtCore, QtWidgets

from vislight.app.brdf import VIEW_COLOURS, channel, lobe_points, shown, slice_levels

__all__ = ["COLOURS", "PolarPlot", "AlbedoPlot", "ThetaHPlot", "SlicePlot", "LobeView"]

COLOURS = (VIEW_COLOURS["left"], VIEW_COLOURS["right"])
_GREY = (140, 140, 140)


def _label(which: str, log: bool, times_cos: bool) -> str:
    x = "f cos \u03b8\u1d62" if times_cos else "f"
    return (f"log\u2081\u2080({x} + 1)" if log else f"{x} (1/sr)") + f", {which}"


class _PolarBox(pg.ViewBox):
    """A view box on which a left click or drag sets the incident angle (the direction from
    the origin to the mouse); the wheel still zooms."""

    def __init__(self, on_angle: Callable[[float], None]) -> None:
        super().__init__(lockAspect=True, enableMenu=False)
        self._on_angle = on_angle
        self.setMouseEnabled(False, False)

    def _angle_at(self, scene_pos) -> None:
        p = self.mapSceneToView(scene_pos)
        self._on_angle(min(89.0, math.degrees(math.atan2(abs(p.x()), max(p.y(), 1e-9)))))

    def mouseDragEvent(self, ev, axis=None) -> None:  # noqa: N802 - pyqtgraph API
        if ev.button() == QtCore.Qt.LeftButton:
            ev.accept()
            self._angle_at(ev.scenePos())
        else:
            super().mouseDragEvent(ev, axis)

    def mouseClickEvent(self, ev) -> None:  # noqa: N802 - pyqtgraph API
        if ev.button() == QtCore.Qt.LeftButton:
            ev.accept()
            self._angle_at(ev.scenePos())
        else:
            super().mouseClickEvent(ev)


class PolarPlot(pg.PlotWidget):
    """The BRDF in the plane of incidence: ``theta_o`` from the normal (up), the light on the
    left (grey line), the mirror direction dashed, the rings' step and what is plotted in the
    title above. Dragging sets the incident angle (``angleDragged``).

    The scale (rings, range) changes only when the curves outgrow it or shrink below 60 % of
    it, so that a slider step replaces just the curves' data."""

    angleDragged = QtCore.Signal(float)

    def __init__(self, parent=None) -> None:
        self.box = _PolarBox(lambda a: self.angleDragged.emit(a))
        super().__init__(parent, viewBox=self.box)
        self.setBackground("w")
        self.hideAxis("left")
        self.hideAxis("bottom")
        self.grid = self.plot(pen=pg.mkPen(215, 215, 215), connect="finite")
        self.spokes = self.plot(pen=pg.mkPen(225, 225, 225), connect="pairs")
        self.light = self.plot(pen=pg.mkPen(_GREY, width=2))
        self.mirror = self.plot(pen=pg.mkPen(_GREY, style=QtCore.Qt.DashLine))
        self.curves = [self.plot(pen=pg.mkPen(c, width=2)) for c in COLOURS]
        self.top: float | None = None
        self._theta: float | None = None
        self._text = ""

    def _set_scale(self, top: float) -> None:
        self.top = top * 1.1
        top = self.top
        step = 10.0 ** math.floor(math.log10(top / 2))
        step *= 5 if top / step > 10 else 2 if top / step > 4 else 1
        a = np.append(np.linspace(-math.pi / 2, math.pi / 2, 91), np.nan)
        rings = np.arange(1, int(top / step) + 1) * step
        self.grid.setData(
            np.ravel(rings[:, None] * np.sin(a)), np.ravel(rings[:, None] * np.cos(a))
        )
        s = np.radians(np.arange(-90, 91, 30))
        self.spokes.setData(np.ravel(np.c_[0 * s, top * np.sin(s)]),
                            np.ravel(np.c_[0 * s, top * np.cos(s)]))  # fmt: skip
        self.step = step
        self.setXRange(-top, top, padding=0.04)
        self.setYRange(0, top, padding=0.04)
        self._theta = None

    def show_results(self, curves: Sequence, theta_in: float, which="luminance", log=False,
                     times_cos=False) -> None:  # fmt: skip
        rs = [shown(c.values, which, log, c.cos_in if times_cos else None) for c in curves]
        top = max([float(np.max(r)) for r in rs] + [0.0]) or 1.0
        if self.top is None or top > self.top or top < 0.6 * self.top:
            self._set_scale(top)
        for item, c, r in zip(self.curves, curves, rs):
            t = np.radians(c.x_deg)
            item.setData(r * np.sin(t), r * np.cos(t))
        for item in self.curves[len(curves) :]:
            item.setData([], [])
        if theta_in != self._theta:
            self._theta = theta_in
            t, top = math.radians(theta_in), self.top
            self.light.setData([0, -top * math.sin(t)], [0, top * math.cos(t)])
            self.mirror.setData([0, top * math.sin(t)], [0, top * math.cos(t)])
        text = f"rings: {self.step:g}  {_label(which, log, times_cos)}"
        if text != self._text:
            self._text = text
            self.setTitle(text, size="9pt", color=(110, 110, 110))

    def reset_scale(self) -> None:
        """Fit the scale to the next curves (another channel, log, x cos)."""
        self.top = None


def _sticky_y(plot, lo: float, hi: float) -> None:
    """Set ``plot``'s y range to hold [lo, hi], changing it only when the data leave it or
    fill less than 60 % of it (no axis relayout while a slider moves)."""
    cur = getattr(plot, "_y", None)
    if cur is None or lo < cur[0] or hi > cur[1] or (hi - lo) < 0.6 * (cur[1] - cur[0]):
        pad = 0.08 * ((hi - lo) or 1.0)
        plot._y = (lo - pad, hi + pad)
        plot.disableAutoRange(axis="y")
        plot.setYRange(*plot._y, padding=0)


class AlbedoPlot(pg.PlotWidget):
    """Albedo against the incident angle, 2-standard-error bars, 1 dotted."""

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.setBackground("w")
        self.setLabel("bottom", "\u03b8\u1d62 (degrees)")
        self.setLabel("left", "albedo \u222b f cos \u03b8\u2092 d\u03c9")
        self.getAxis("left").enableAutoSIPrefix(False)
        self.addLine(y=1.0, pen=pg.mkPen(_GREY, style=QtCore.Qt.DotLine))
        self.curves = [self.plot(pen=pg.mkPen(c, width=2)) for c in COLOURS]
        self.bars = [pg.ErrorBarItem(pen=pg.mkPen(c), beam=1.0) for c in COLOURS]
        for b in self.bars:
            self.addItem(b)
        self.setXRange(0, 90, padding=0.02)

    def show_results(self, results: Sequence, which="luminance") -> None:
        for curve, bars, a in zip(self.curves, self.bars, results):
            y = channel(a.albedo, which)
            e = 2.0 * channel(a.stderr, which)
            curve.setData(a.theta_in_deg, y)
            bars.setData(x=a.theta_in_deg, y=y, height=2 * e)
        for curve, bars in zip(self.curves[len(results) :], self.bars[len(results) :]):
            curve.setData([], [])
            bars.setData(x=np.zeros(0), y=np.zeros(0), height=np.zeros(0))
        if results:
            lo = min(float(np.min(channel(a.albedo - 2 * a.stderr, which))) for a in results)
            hi = max(float(np.max(channel(a.albedo + 2 * a.stderr, which))) for a in results)
            _sticky_y(self, min(lo, 0.0), max(hi, 1.0))


class ThetaHPlot(pg.PlotWidget):
    """The BRDF against ``theta_h`` at fixed ``theta_d`` (``phi_d = 90`` degrees)."""

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.setBackground("w")
        self.setLabel("bottom", "\u03b8\u2095 (degrees)")
        self.getAxis("left").enableAutoSIPrefix(False)
        self.curves = [self.plot(pen=pg.mkPen(c, width=2)) for c in COLOURS]
        self.setXRange(0, 90, padding=0.02)

    def show_results(self, curves: Sequence, theta_d: float, which="luminance", log=False,
                     times_cos=False) -> None:  # fmt: skip
        ys = [shown(c.values, which, log, c.cos_in if times_cos else None) for c in curves]
        for item, c, y in zip(self.curves, curves, ys):
            item.setData(c.x_deg, y)
        for item in self.curves[len(curves) :]:
            item.setData([], [])
        if ys:
            _sticky_y(self, 0.0, max(float(np.max(y)) for y in ys))
        text = (_label(which, log, times_cos), f"\u03b8d = {theta_d:.1f}\u00b0, \u03c6d = 90\u00b0")
        if text != getattr(self, "_text", None):
            self._text = text
            self.setLabel("left", text[0])
            self.setTitle(text[1], size="9pt")


#: The slice's extent: theta_h on x, theta_d on y, 0-90 degrees each.
SLICE_RECT = (0.0, 0.0, 90.0, 90.0)
#: The slice panels' colour maps: both models on one scale, their difference diverging
#: (those of ``vislight plot --kind slice``: magma, and matplotlib's RdBu_r).
SLICE_CMAPS = ("magma", "magma", "RdBu_r")


def slice_colormap(k: int) -> pg.ColorMap:
    """The colour map of slice panel ``k`` (0, 1: the models; 2: their difference)."""
    name = SLICE_CMAPS[k]
    return pg.colormap.get(name) if name == "magma" else pg.colormap.getFromMatplotlib(name)


#: Narrower than this, the slice panels go two to a row (a side tab of 480 px gave each of three
#: in a row 150 px, its axis labels overlapping, the difference cut at the tab's edge).
SLICE_ROW_WIDTH = 780


class SlicePlot(pg.GraphicsLayoutWidget):
    """The theta_h/theta_d slices of both models and their difference, right minus left.

    Each panel shows its image at its true extent, theta_h and theta_d from 0 to 90 degrees
    (the view held to it: zoom in, never out), with a colour bar: the two models on one
    scale, the difference on a symmetric one (:func:`slice_levels`); the same values and
    colour maps as ``vislight plot --kind slice``."""

    def __init__(self, parent=None) -> None:
        self.plots, self.images, self.bars = [], [], []
        self._columns = 3  # (before the base class: it may resize the widget)
        super().__init__(parent)
        self.setBackground("w")
        rect = QtCore.QRectF(*SLICE_RECT)
        for k in range(3):
            p = self.addPlot(row=0, col=k)
            p.setLabel("bottom", "\u03b8\u2095 (degrees)")
            p.setLabel("left", "\u03b8d (degrees)")
            img = pg.ImageItem(axisOrder="row-major")
            img.setImage(np.zeros((2, 2)), autoLevels=False, levels=(0.0, 1.0), rect=rect)
            p.addItem(img)
            p.vb.setLimits(xMin=0.0, xMax=90.0, yMin=0.0, yMax=90.0)
            p.setRange(xRange=(0.0, 90.0), yRange=(0.0, 90.0), padding=0)
            bar = pg.ColorBarItem(values=(-1.0, 1.0) if k == 2 else (0.0, 1.0), width=14,
                                  colorMap=slice_colormap(k), interactive=False,
                                  colorMapMenu=False, pen=_GREY)  # fmt: skip
            bar.setImageItem(img, insert_in=p)
            if k == 2:
                bar.setLabel("right", "right \u2212 left")
            self.plots.append(p)
            self.images.append(img)
            self.bars.append(bar)
        self.values: list[np.ndarray] = []

    def resizeEvent(self, ev) -> None:  # noqa: N802 - Qt's name
        """Three panels in a row where they are wide enough (:data:`SLICE_ROW_WIDTH`), else the
        two models above their difference: a panel never narrower than its labels."""
        columns = 3 if self.width() >= SLICE_ROW_WIDTH else 2
        if columns != self._columns and self.plots:
            self._columns = columns
            for p in self.plots:
                self.ci.removeItem(p)
            for k, p in enumerate(self.plots):
                self.ci.addItem(p, row=k // columns, col=k % columns)
        super().resizeEvent(ev)

    def show_results(self, slices: Sequence, which="luminance", log=False, times_cos=False):
        self.values = [shown(s.values, which, log, s.cos_in if times_cos else None) for s in slices]
        top, lim = slice_levels(self.values)
        rect = QtCore.QRectF(*SLICE_RECT)
        for k, (img, p) in enumerate(zip(self.images[:2], self.plots[:2])):
            if k < len(slices):
                img.setImage(self.values[k], autoLevels=False, rect=rect)
                p.setTitle(f"<span style='color:{COLOURS[k]}'>{slices[k].label}</span>", size="9pt")
            else:
                img.clear()
            self.bars[k].setLevels((0.0, top))
        label = _label(which, log, times_cos)
        if label != getattr(self, "_label", None):  # beside the two models' shared scale
            self._label = label
            self.bars[1].setLabel("right", label)
        if lim is not None:
            self.images[2].setImage(self.values[1] - self.values[0], autoLevels=False, rect=rect)
            self.bars[2].setLevels((-lim, lim))
            self.plots[2].setTitle(f"right \u2212 left (\u00b1{lim:.3g})", size="9pt")
        else:
            self.images[2].clear()


class LobeView(QtWidgets.QWidget):
    """The 3D lobes in a PyVista view: each view's model on a geodesic hemisphere, its
    vertices moved outward by the BRDF, translucent, in its view's colour; the light's
    direction a grey line. The render window is made when first shown."""

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.layout_ = QtWidgets.QVBoxLayout(self)
        self.layout_.setContentsMargins(0, 0, 0, 0)
        self.plotter = None
        self.meshes: list = []
        self.actors: list = []
        self.light_line = None

    def ensure(self) -> None:
        if self.plotter is not None:
            return
        import pyvista as pv
        from pyvistaqt import QtInteractor

        self.plotter = QtInteractor(self, auto_update=False, multi_samples=0)
        self.plotter.set_background("white")
        self.layout_.addWidget(self.plotter)
        self._pv = pv
        self.disc = pv.Disc(inner=0.0, outer=1.0, r_res=4, c_res=48)
        self._disc_points = np.array(self.disc.points)
        self.plotter.add_mesh(self.disc, color="lightgrey", style="wireframe", line_width=1,
                              pickable=False)  # fmt: skip

    def show_results(self, lobes: Sequence, which="luminance", log=False, times_cos=False):
        self.ensure()
        pv = self._pv
        for k, lb in enumerate(lobes):
            pts = lobe_points(lb, which, log, times_cos)
            if k >= len(self.meshes) or self.meshes[k].n_points != len(pts):
                faces = np.hstack([np.full((len(lb.triangles), 1), 3), lb.triangles]).ravel()
                mesh = pv.PolyData(pts, faces)
                if k < len(self.actors):
                    self.plotter.remove_actor(self.actors[k])
                    self.meshes[k] = mesh
                else:
                    self.meshes.append(mesh)
                    self.actors.append(None)
                self.actors[k] = self.plotter.add_mesh(
                    mesh, color=COLOURS[k], opacity=0.55, pickable=False, reset_camera=False,
                    show_edges=True, edge_color=COLOURS[k], line_width=0.5,
                )  # fmt: skip
            else:
                self.meshes[k].points = pts  # the actor draws this very mesh: no copy
            self.actors[k].SetVisibility(True)
        for actor in self.actors[len(lobes) :]:
            actor.SetVisibility(False)
        top = max([float(np.max(np.linalg.norm(m.points, axis=1))) for m in self.meshes] + [1e-9])
        self.disc.points = self._disc_points * top
        if lobes:
            end = lobes[0].l * top * 1.1
            if self.light_line is None:
                self.light_mesh = pv.Line((0, 0, 0), tuple(end))
                self.light_line = self.plotter.add_mesh(
                    self.light_mesh, color="dimgrey", line_width=3, pickable=False,
                    reset_camera=False,
                )  # fmt: skip
            else:
                self.light_mesh.points = np.array([[0.0, 0.0, 0.0], end])
        scale = getattr(self, "_scale", None)
        if scale is None or top > scale or top < 0.6 * scale:
            self._scale = top
            self.plotter.view_xz()
            self.plotter.camera.elevation = 20
            self.plotter.reset_camera()
        self.plotter.render()

    def close_view(self) -> None:
        if self.plotter is not None:
            self.plotter.close()
