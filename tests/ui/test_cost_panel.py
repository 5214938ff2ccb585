"""The Cost and accuracy panel: the study as the app's job, its results, one-click apply."""

from __future__ import annotations

import gc
import threading

import pytest
from qtpy import QtCore

from vislight.app.events import EventKind

pytest.importorskip("mitsuba")


def _tiny(panel, models="lambert,phong"):
    panel.models.setText(models)
    panel.size.setValue(48)
    panel.spp.setValue(4)
    panel.budget.setValue(0)
    panel.frames.setValue(2)


def _run_to_the_end(win, panel, qtbot, seen):
    assert panel.job is not None and not panel.run_button.isEnabled()
    assert win.model.jobs == [panel.job]  # the study runs as the app's job
    assert not gc.isenabled()  # (the GUI thread's timer collects meanwhile)
    on_gui_thread = threading.get_ident()

    def progressed(event):
        if event.kind is EventKind.JOB_PROGRESS and event.job is panel.job:
            assert threading.get_ident() == on_gui_thread  # the relay's queued delivery
            seen.append(event.fraction)

    win.model.subscribe(progressed)
    # The window stays responsive while the study runs: the views still render.
    win.model.set_view("side")
    qtbot.waitUntil(lambda: panel.result is not None, timeout=300000)
    qtbot.waitUntil(lambda: panel.job is None, timeout=10000)
    assert win.model.jobs == []


def test_study_runs_in_the_background_and_applies_fitted_values(make_main_window, qtbot):
    win = make_main_window()
    win.action_cost.trigger()
    assert win.cost_dock.isVisible()
    panel = win.cost_panel
    _tiny(panel)
    seen = []
    # Garbage is collected on the GUI thread only: a cycle of Qt objects collected in the
    # worker deadlocked the suite (QObject's destructor waiting for the GIL, the GUI thread
    # for Qt's lock).
    collected_on = []
    watch = lambda phase, info: collected_on.append(threading.get_ident())  # noqa: E731
    gc.callbacks.append(watch)
    try:
        qtbot.mouseClick(panel.run_button, QtCore.Qt.LeftButton)
        _run_to_the_end(win, panel, qtbot, seen)
    finally:
        gc.callbacks.remove(watch)
    assert collected_on and set(collected_on) == {threading.get_ident()}
    assert gc.isenabled()
    assert panel.progress.value() == 1000 and seen and max(seen) <= 1.0
    assert panel.table.rowCount() == 2
    names = [panel.table.item(r, 0).data(QtCore.Qt.UserRole) for r in range(2)]
    assert names == ["lambert", "phong"]
    assert not panel.plot.pixmap().isNull() and not panel.reference.pixmap().isNull()
    assert panel.result.device in panel.status.text()
    assert "sampling ended: it reached its samples-per-pixel cap" in panel.status.text()
    # the instruction counts (a column), Lambert's fewer than Phong's, and the net error
    heads = [panel.table.horizontalHeaderItem(c).text() for c in range(panel.table.columnCount())]
    ops = heads.index("ops (FMA equiv.)")
    counts = [float(panel.table.item(r, ops).text()) for r in range(2)]
    assert 0 < counts[0] < counts[1]
    net = panel.table.item(0, heads.index("net of ref. noise [95 %]")).text()
    assert "%" in net and "[" in net
    phong = panel.result.model("phong")
    panel.table.selectRow(1)
    qtbot.mouseClick(panel.apply_right, QtCore.Qt.LeftButton)
    assert win.right.model.name == "phong"
    assert win.model.scene.view("right").params["shininess"] == pytest.approx(
        phong.params["shininess"]
    )
    assert win.model.scene.subject.material["kd"] == pytest.approx(phong.material["kd"])
    assert win.scene_panel.material.value("kd") == pytest.approx(phong.material["kd"])


def test_study_can_be_cancelled(make_main_window, qtbot):
    win = make_main_window()
    panel = win.cost_panel
    _tiny(panel, models="lambert")
    panel.spp.setValue(4096)  # long enough to be cancelled while the reference renders
    panel.size.setValue(256)
    qtbot.mouseClick(panel.run_button, QtCore.Qt.LeftButton)
    qtbot.waitUntil(
        lambda: panel.progress.value() > 0 or "reference" in panel.status.text().lower(),
        timeout=60000,
    )
    qtbot.mouseClick(panel.cancel_button, QtCore.Qt.LeftButton)
    job = panel.job
    qtbot.waitUntil(lambda: panel.job is None, timeout=60000)
    assert panel.result is None and "cancelled" in panel.status.text()
    assert job.state == "cancelled" and job.result is None
    assert panel.run_button.isEnabled()


def test_unknown_model_is_reported_before_starting(make_main_window):
    win = make_main_window()
    win.cost_panel.models.setText("lambert,nope")
    win.cost_panel.start()
    assert win.cost_panel.job is None and "nope" in win.cost_panel.status.text()
    assert win.model.jobs == []


def test_measured_materials_are_references_and_the_study_shows_both_fits(make_main_window, qtbot):
    win = make_main_window()
    win.action_cost.trigger()
    panel = win.cost_panel
    i = panel.preset.findData("merl:white-diffuse-bball")
    assert i >= 0 and panel.preset.findData("nielsen:notebook") >= 0
    panel.preset.setCurrentIndex(i)
    _tiny(panel, "lambert")
    qtbot.mouseClick(panel.run_button, QtCore.Qt.LeftButton)
    qtbot.waitUntil(lambda: panel.result is not None, timeout=300000)
    qtbot.waitUntil(lambda: panel.job is None, timeout=10000)
    assert panel.result.reference.variant == "exact"
    assert panel.table.rowCount() == 2
    assert [panel.table.item(r, 0).text() for r in range(2)] == [
        "Lambert (brdf fit)",
        "Lambert (image fit)",
    ]
