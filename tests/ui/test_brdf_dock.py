"""The BRDF dock (vislight.ui.brdf_dock) in the real window, driven through its widgets."""

from __future__ import annotations

import math

import numpy as np
import pytest
from qt_helpers import choose, drag_mouse, send_mouse
from qtpy import QtCore, QtGui

from vislight.analysis.brdf_albedo import ALBEDO_ANGLES, albedo
from vislight.analysis.brdf_plots import VIEW_COLOURS, Brdf, polar, shown
from vislight.app.events import EventKind
from vislight.models import default_registry
from vislight.ui.brdf_dock import FULL_SAMPLES, LIVE_SAMPLES, TABS

REG = default_registry()


@pytest.fixture
def dock(make_main_window, qtbot):
    win = make_main_window(size=(1100, 900))
    win.action_brdf.trigger()  # View > BRDF plots
    panel = win.brdf_panel
    assert win.brdf_dock.isVisible()
    qtbot.waitUntil(lambda: panel.draws["polar"] >= 1)
    qtbot.wait(100)  # the layout of the panel, built as the dock opened, settles
    return win, panel


def polar_data(panel, k):
    x, y = panel.polar.curves[k].getData()
    return np.hypot(x, y)


def expected_polar(win, side, theta_in):
    view = win.model.scene.view(side)
    b = Brdf.of(REG.get(view.model), view.params, win.model.scene.subject.material)
    return shown(polar(b, theta_in).values)


def colour_pixels(widget, hex_colour, tolerance=30):
    img = widget.grab().toImage().convertToFormat(QtGui.QImage.Format_RGB888)
    w, h = img.width(), img.height()
    a = np.frombuffer(img.constBits(), np.uint8, count=img.bytesPerLine() * h)
    a = a.reshape(h, img.bytesPerLine())[:, : 3 * w].reshape(h, w, 3).astype(int)
    want = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)])
    return int(np.sum(np.all(np.abs(a - want) < tolerance, axis=-1)))


def test_both_views_models_are_drawn_in_their_colours(dock, qtbot):
    win, panel = dock
    for k, side in enumerate(("left", "right")):
        np.testing.assert_allclose(polar_data(panel, k), expected_polar(win, side, 45.0), rtol=1e-9)
        assert panel.polar.curves[k].opts["pen"].color().name() == VIEW_COLOURS[side]
        assert panel.shown["polar"][k].label == REG.get(win.model.scene.view(side).model).label
        assert VIEW_COLOURS[side] in panel.legend[side].text()
    qtbot.wait(50)
    assert colour_pixels(panel.polar, VIEW_COLOURS["left"]) > 100
    assert colour_pixels(panel.polar, VIEW_COLOURS["right"]) > 100


@pytest.mark.parametrize("tab", TABS[1:])
def test_every_tab_draws_both_models(dock, qtbot, tab):
    win, panel = dock
    win.model.set_model("left", "phong")
    panel.tabs.setCurrentIndex(TABS.index(tab))
    qtbot.waitUntil(lambda: panel.draws[tab] >= 1 and tab not in panel._dirty)
    left, right = panel.shown[tab]
    assert (left.label, right.label) == ("Phong", "Oren-Nayar")
    if tab == "lobe":
        meshes = panel.lobe.meshes
        assert len(meshes) == 2
        for actor, lb in zip(panel.lobe.actors, (left, right)):
            drawn = actor.GetMapper().GetInput()  # what the view draws
            pts = np.array([drawn.GetPoint(i) for i in range(drawn.GetNumberOfPoints())])
            r = np.linalg.norm(pts, axis=1)
            np.testing.assert_allclose(r, shown(lb.values), rtol=1e-6, atol=1e-9)
        colours = [a.GetProperty().GetColor() for a in panel.lobe.actors]
        assert colours[0] != colours[1]
        # a new value moves the drawn vertices (updated in place)
        n = panel.draws["lobe"]
        win.model.set_params("left", shininess=4.0)
        qtbot.waitUntil(lambda: panel.draws["lobe"] > n)
        drawn = panel.lobe.actors[0].GetMapper().GetInput()
        pts = np.array([drawn.GetPoint(i) for i in range(drawn.GetNumberOfPoints())])
        want = shown(panel.shown["lobe"][0].values)
        np.testing.assert_allclose(np.linalg.norm(pts, axis=1), want, rtol=1e-6, atol=1e-9)
        assert np.abs(want - shown(left.values)).max() > 0.01
    elif tab == "slice":
        np.testing.assert_allclose(panel.slice.images[0].image, shown(left.values))
        np.testing.assert_allclose(panel.slice.images[1].image, shown(right.values))
        np.testing.assert_allclose(
            panel.slice.images[2].image, shown(right.values) - shown(left.values)
        )
    elif tab == "albedo":
        for curve, a in zip(panel.albedo.curves, (left, right)):
            x, y = curve.getData()
            np.testing.assert_allclose(y, shown(a.albedo))
            assert x[0] == 0 and x[-1] == 89
        assert left.samples == FULL_SAMPLES
    else:
        for curve, c in zip(panel.theta_h.curves, (left, right)):
            np.testing.assert_allclose(curve.getData()[1], shown(c.values))


def test_redrawn_when_a_slider_moves(dock, qtbot):
    win, panel = dock
    before = polar_data(panel, 1).copy()
    n = panel.draws["polar"]
    editor = win.right.params.editors["sigma"]
    editor.slider.setFocus()
    qtbot.keyClick(editor.slider, QtCore.Qt.Key_Home)  # sigma -> 0: Oren-Nayar becomes Lambert
    qtbot.waitUntil(lambda: panel.draws["polar"] > n)
    qtbot.waitUntil(lambda: win.model.scene.view("right").params["sigma"] == 0.0)
    qtbot.waitUntil(lambda: "polar" not in panel._dirty)
    after = polar_data(panel, 1)
    assert np.abs(after - before).max() > 0.01
    np.testing.assert_allclose(after, 0.8 / math.pi, rtol=1e-9)  # Lambert with kd = 0.8
    # The albedo while values change: a quick estimate, then the full one at rest.
    panel.tabs.setCurrentIndex(TABS.index("albedo"))
    qtbot.waitUntil(lambda: panel.draws["albedo"] >= 1)
    n = panel.draws["albedo"]
    win.model.set_params("right", sigma=0.5)
    qtbot.waitUntil(lambda: panel.draws["albedo"] > n)
    assert panel.shown["albedo"][1].samples == LIVE_SAMPLES
    qtbot.waitUntil(lambda: panel.shown["albedo"][1].samples == FULL_SAMPLES, timeout=5000)


def test_redrawn_when_a_views_model_changes(dock, qtbot):
    win, panel = dock
    n = panel.draws["polar"]
    choose(win.left.chooser, qtbot, "blinn-phong")
    qtbot.waitUntil(lambda: panel.draws["polar"] > n and "polar" not in panel._dirty)
    np.testing.assert_allclose(polar_data(panel, 0), expected_polar(win, "left", 45.0), rtol=1e-9)
    assert "Blinn-Phong" in panel.legend["left"].text()
    r = polar_data(panel, 0)
    assert abs(panel.shown["polar"][0].x_deg[np.argmax(r)] - 45.0) < 1e-9  # the highlight


def test_the_light_at_a_picked_point_sets_the_incident_direction(dock, qtbot):
    win, panel = dock
    win.model.set_mesh("sphere")
    win.model.set_view("front")
    qtbot.wait(50)
    view = win.left.interactor
    w, h = view.width(), view.height()
    send_mouse(view, "press", (w / 2, h / 2))  # a click, no drag: picks, does not turn
    send_mouse(view, "release", (w / 2, h / 2))
    qtbot.waitUntil(lambda: panel.point is not None)
    p, n, _ = panel.point
    assert n @ [0, 0, 1] > 0.95 and abs(np.linalg.norm(p) - 1) < 0.02  # the sphere's front
    assert panel.light.currentData() == 0

    def incident(light):
        to = np.asarray(light.position) - p
        return math.degrees(math.acos(to @ n / np.linalg.norm(to)))

    light = win.left.scene_view.resolved_lights()[0]
    assert panel.theta_in == pytest.approx(incident(light), abs=1e-6)
    qtbot.waitUntil(lambda: "polar" not in panel._dirty)
    before = polar_data(panel, 1).copy()  # Oren-Nayar's depends on the incident angle
    n_draws = panel.draws["polar"]
    # drag the light's marker with the mouse, as a user does
    win.model.set_view(lights=True)  # frame all: the marker in the view
    qtbot.wait(30)
    markers = win.left.scene_view.markers
    x, y, _ = markers.display_position(0)
    r = view.devicePixelRatioF()
    start = (x / r, view.height() - y / r)
    theta = panel.theta_in
    drag_mouse(view, start, (start[0] + 60, start[1] + 40))
    qtbot.waitUntil(lambda: panel.draws["polar"] > n_draws and "polar" not in panel._dirty)
    moved = win.left.scene_view.resolved_lights()[0]
    assert moved.position != light.position and panel.point is not None
    assert panel.theta_in == pytest.approx(incident(moved), abs=1e-6)
    assert abs(panel.theta_in - theta) > 1.0
    after = polar_data(panel, 1)
    assert np.abs(after - before).max() > 1e-3
    np.testing.assert_allclose(after, expected_polar(win, "right", panel.theta_in), rtol=1e-9)


def test_dragging_on_the_polar_plot_sets_the_angle_by_hand(dock, qtbot):
    win, panel = dock
    panel.set_surface_point((0, 0, 1), (0, 0, 1))
    assert panel.light.currentData() == 0
    box = panel.polar.box
    vp = panel.polar.viewport()

    def at(theta):  # the widget position of the direction theta on the light's side
        r = 0.6 * box.viewRange()[1][1]
        scene = box.mapViewToScene(QtCore.QPointF(-r * math.sin(math.radians(theta)),
                                                  r * math.cos(math.radians(theta))))  # fmt: skip
        pt = panel.polar.mapFromScene(scene)
        return (pt.x(), pt.y())

    start, end = at(45.0), at(20.0)
    send_mouse(vp, "press", start)
    for t in np.linspace(0, 1, 6)[1:]:
        send_mouse(
            vp, "move", (start[0] + (end[0] - start[0]) * t, start[1] + (end[1] - start[1]) * t)
        )
    send_mouse(vp, "release", end)
    assert panel.theta_in == pytest.approx(20.0, abs=1.0)
    assert panel.light.currentData() == -1  # by hand now
    qtbot.waitUntil(lambda: "polar" not in panel._dirty)
    np.testing.assert_allclose(
        polar_data(panel, 0), expected_polar(win, "left", panel.theta_in), rtol=1e-9
    )


def test_log_cos_and_channel_options(dock, qtbot):
    win, panel = dock
    win.model.set_material("kd", (0.9, 0.1, 0.1))
    panel.log.setChecked(True)
    panel.times_cos.setChecked(True)
    panel.channel.setCurrentText("g")
    qtbot.waitUntil(lambda: "polar" not in panel._dirty)
    c = panel.shown["polar"][0]
    want = np.log10(c.values[:, 1] * math.cos(math.radians(45.0)) + 1)
    np.testing.assert_allclose(polar_data(panel, 0), want, rtol=1e-9)


def test_the_dock_is_built_when_opened_at_its_height_or_the_saved_one(make_main_window, qtbot,
                                                                      tmp_path):  # fmt: skip
    """No plots nor lobe view at start-up (half a second); opened, the dock is as tall as its
    panel asks (it was laid out empty), and a dock the saved layout shows keeps its height."""
    from qtpy import QtCore

    path = str(tmp_path / "keep.ini")

    def settings():
        return QtCore.QSettings(path, QtCore.QSettings.IniFormat)

    win = make_main_window(size=(1100, 900), settings=settings())
    assert win.brdf_panel is None and win.brdf_dock.widget() is None
    win.action_brdf.trigger()
    qtbot.waitUntil(lambda: win.brdf_panel is not None and win.brdf_panel.draws["polar"] >= 1)
    assert win.brdf_panel.polar.height() > 200  # the plots have room (70 px laid out empty)
    win.resizeDocks([win.brdf_dock], [300], QtCore.Qt.Vertical)
    qtbot.wait(50)
    saved = win.brdf_dock.height()
    win.close()
    again = make_main_window(size=(1100, 900), settings=settings())
    qtbot.waitUntil(lambda: again.brdf_panel is not None)
    qtbot.wait(50)
    assert again.brdf_dock.isVisible() and abs(again.brdf_dock.height() - saved) <= 2


def test_the_albedo_at_rest_is_the_apps_job_and_a_change_cancels_it(dock, qtbot):
    """The full albedo (a third of a second for a measured material) is computed off the GUI
    thread as the app's job; a change while it runs cancels it and draws the new one."""
    win, panel = dock
    started = []
    win.model.subscribe(
        lambda e: started.append(e.job) if e.kind is EventKind.JOB_STARTED else None
    )
    win.model.set_model("left", "measured")
    panel.tabs.setCurrentIndex(TABS.index("albedo"))
    qtbot.waitUntil(lambda: len(started) > 0)
    first = started[0]
    assert first.name == "BRDF albedo" and panel._albedo_job is first
    win.model.set_material("kd", (0.5, 0.5, 0.5))  # while it runs
    qtbot.waitUntil(lambda: not first.running, timeout=20000)
    assert first.state == "cancelled" and first.result is None
    assert panel.shown["albedo"][0].samples == LIVE_SAMPLES  # the preview, drawn at once

    def at_rest():
        return panel._albedo_job is None and panel.shown["albedo"][0].samples == FULL_SAMPLES

    qtbot.waitUntil(at_rest, timeout=20000)
    last = started[-1]
    assert last is not first and last.state == "done"
    assert panel.shown["albedo"] is last.result
    assert [a.samples for a in last.result] == [FULL_SAMPLES, FULL_SAMPLES]
    want = albedo(win.model.brdfs()[0], ALBEDO_ANGLES, samples=FULL_SAMPLES)
    np.testing.assert_allclose(panel.shown["albedo"][0].albedo, want.albedo, rtol=1e-12)


def cli_slices(win, tmp_path):
    """``vislight plot --kind slice`` of the two views' models and values, as H x W arrays
    indexed [theta_d cell, theta_h cell] (a grey material: one number per sample)."""
    import json
    import os
    import subprocess
    import sys

    def sets(values):
        out = []
        for k, v in values.items():
            out += ["--set", f"{k}={','.join(map(str, v)) if isinstance(v, tuple | list) else v}"]
        return out

    left, right = win.model.scene.view("left"), win.model.scene.view("right")
    material = dict(win.model.scene.subject.material)
    out = tmp_path / "slice.json"
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    proc = subprocess.run(
        [exe, "plot", "--kind", "slice", "--model", left.model, *sets({**material, **left.params}),
         "--compare", right.model, *sets(right.params), "--json", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    arrays = []
    for samples in (doc["samples"], doc["compare"]["samples"]):
        a = np.full((90, 90), np.nan)
        for s in samples:
            a[int(s["theta_d_deg"]), int(s["theta_h_deg"])] = s["brdf"]
        assert np.isfinite(a).all()
        arrays.append(a)
    return arrays


@pytest.fixture
def wide_dock(make_main_window, qtbot):
    """The dock in a window wide enough that one degree of a slice panel is several pixels (a
    cell of two or three pixels is blended with its neighbours where the image is scaled)."""
    win = make_main_window(size=(1800, 1000))
    win.action_brdf.trigger()
    panel = win.brdf_panel
    # floated off its tab beside the scene panel (its title bar's button) and made wide
    win.brdf_dock.setFloating(True)
    win.brdf_dock.resize(1800, 700)
    qtbot.waitUntil(lambda: panel.draws["polar"] >= 1)
    qtbot.wait(100)
    assert panel.width() >= 1700
    yield win, panel
    win.brdf_dock.setFloating(False)


def test_the_slice_panels_show_the_clis_values_over_0_to_90_degrees_with_colour_bars(
    wide_dock, qtbot, tmp_path
):
    """On the screen: each panel's plot area is its image from 0 to 90 degrees on both axes,
    coloured as the CLI's values on the shared (models) or symmetric (difference) scale, and
    each panel has its colour bar, low colours at the bottom."""
    import pyqtgraph as pg

    # The CLI's colour maps (matplotlib's magma is pyqtgraph's own), not the panel's.
    cmaps = [pg.colormap.get("magma")] * 2 + [pg.colormap.getFromMatplotlib("RdBu_r")]
    win, panel = wide_dock
    win.model.set_model("left", "phong")
    panel.tabs.setCurrentIndex(TABS.index("slice"))
    qtbot.waitUntil(lambda: panel.draws["slice"] >= 1 and "slice" not in panel._dirty)
    qtbot.wait(100)
    grab = panel.slice.grab()
    grab.save(str(tmp_path / "slice.png"))
    img = grab.toImage().convertToFormat(QtGui.QImage.Format_RGB888)
    w, h = img.width(), img.height()
    px = np.frombuffer(img.constBits(), np.uint8, count=img.bytesPerLine() * h)
    px = px.reshape(h, img.bytesPerLine())[:, : 3 * w].reshape(h, w, 3).astype(int)
    ratio = grab.devicePixelRatio()

    def screen(scene_point):  # a scene point to the grab's pixel (row, column)
        p = panel.slice.mapFromScene(scene_point)
        return int(p.y() * ratio), int(p.x() * ratio)

    left, right = cli_slices(win, tmp_path)
    top = max(np.percentile(left, 95), np.percentile(right, 95)) or 1.0
    lim = np.percentile(np.abs(right - left), 99) or 1.0
    shown_values = [(left, 0.0, top), (right, 0.0, top), (right - left, -lim, lim)]
    # Three points inside, and the four corner cells: the image fills 0-90 on both axes.
    cells = [(10, 80), (45, 45), (85, 20), (0, 0), (89, 0), (0, 89), (89, 89)]
    for k, (values, lo, hi) in enumerate(shown_values):
        cmap = cmaps[k]
        box = panel.slice.plots[k].vb
        for th, td in cells:
            want = cmap.map(np.clip((values[td, th] - lo) / (hi - lo), 0, 1), mode="byte")[:3]
            at = box.mapViewToScene(QtCore.QPointF(th + 0.5, td + 0.5))
            got = px[screen(at)]
            assert np.abs(got - want).max() <= 8, (k, (th, td), got, want)
        # The colour bar beside the panel: its colour map from low (bottom) to high (top).
        bar = panel.slice.bars[k]
        assert bar.levels() == pytest.approx((lo, hi), rel=1e-9)
        rect = bar.bar.sceneBoundingRect()
        for t in (0.1, 0.5, 0.9):
            r, c = screen(QtCore.QPointF(rect.center().x(), rect.bottom() - t * rect.height()))
            want = cmap.map(t, mode="byte")[:3]
            assert np.abs(px[r, c] - want).max() <= 12, (k, t, px[r, c], want)
