"""The Cost and accuracy panel: the study as the app's job, its results, one-click apply."""

from __future__ import annotations

import gc
import threading
from dataclasses import replace

import pytest
from qtpy import QtCore

from vislight.analysis.cost import cost_ratio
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


def _watch_progress(win, panel):
    seen = []

    def on(event):
        if event.kind is EventKind.JOB_PROGRESS and event.job is panel.job:
            seen.append((event.fraction, event.message, panel.progress.value()))

    win.model.subscribe(on)
    return seen


def test_the_reference_renders_the_spp_chosen_and_says_so(
    make_main_window, qtbot, monkeypatch, tmp_path
):
    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path / "cache"))  # rendered, not cached
    win = make_main_window()
    panel = win.cost_panel
    _tiny(panel, models="lambert")
    panel.spp.setValue(6)  # neither a multiple of the 4 spp chunks nor the old least 8
    seen = _watch_progress(win, panel)
    qtbot.mouseClick(panel.run_button, QtCore.Qt.LeftButton)
    qtbot.waitUntil(lambda: panel.result is not None, timeout=300000)
    qtbot.waitUntil(lambda: panel.job is None, timeout=10000)
    assert panel.result.reference.spp == 6
    assert "6 spp" in panel.status.text()
    # the reference's samples as they come: as soon as it is loaded, and after each pass
    messages = [m for _, m, _ in seen]
    assert "reference: 0 of 6 spp" in messages
    assert any(m.startswith("reference: 3 of 6 spp") for m in messages), messages
    # the ratio column: a number wherever the interval excludes 1 (issue 23: 71 ms/frame
    # against Lambert's 13 read "below noise", Lambert's own cost within noise of 0)
    ratio, ci = cost_ratio(58.1, (57.0, 59.0), 0.1, (-0.2, 0.4))
    dear = replace(panel.result.models[0], name="dear", label="Dear", ratio_to_lambert=ratio,
                   ratio_to_lambert_ci=ci)  # fmt: skip
    panel.result.models.append(dear)
    panel._done(panel.result)
    column = [panel.table.horizontalHeaderItem(c).text() for c in range(7)].index(
        "ratio to Lambert"
    )
    assert panel.table.item(1, column).text() == "581.00 [142.50, \u221e]"
    assert panel.table.item(0, column).text() == "1.00"


def test_the_progress_moves_with_the_first_samples(make_main_window, qtbot):
    win = make_main_window()
    panel = win.cost_panel
    _tiny(panel, models="lambert")
    panel.spp.setValue(4096)  # a reference of many 4-spp chunks
    panel.size.setValue(256)
    seen = _watch_progress(win, panel)
    qtbot.mouseClick(panel.run_button, QtCore.Qt.LeftButton)
    # Mitsuba's blocks of the first chunk, forwarded: the bar moves within the first chunk, or
    # at its end where the chunk is too short for Mitsuba to report within it (a few reports a
    # second); the old code moved it first at 8 spp, after its minimum of two chunks
    within = lambda: [m for _, m, bar in seen if bar > 0 and m.startswith("reference: ")]  # noqa: E731
    qtbot.waitUntil(lambda: bool(within()), timeout=120000)
    first = within()[0]
    spp = float(first.split()[1])
    assert 0 < spp <= 4, first
    qtbot.mouseClick(panel.cancel_button, QtCore.Qt.LeftButton)
    qtbot.waitUntil(lambda: panel.job is None, timeout=60000)
