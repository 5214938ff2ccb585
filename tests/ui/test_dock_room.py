"""The BRDF dock and the cost panel on a laptop screen (issue 23): a 1366 x 768 window, each
one opened as a person opens it, leaves both views their room and has its own."""

from __future__ import annotations

import pytest
from qtpy import QtCore, QtWidgets

pytestmark = pytest.mark.gpu

#: A 1366 x 768 screen, the window maximised on it (less a title bar and a panel).
LAPTOP = (1366, 720)


def on_window(win, widget) -> QtCore.QRect:
    """``widget``'s rectangle in the window's coordinates, cut to what its parents show
    (empty where it is hidden)."""
    if not widget.isVisible():
        return QtCore.QRect()
    r = QtCore.QRect(widget.mapTo(win, QtCore.QPoint(0, 0)), widget.geometry().size())
    parent = widget.parentWidget()
    while parent is not None and parent is not win:
        r &= QtCore.QRect(parent.mapTo(win, QtCore.QPoint(0, 0)), parent.geometry().size())
        parent = parent.parentWidget()
    return r & win.rect()


def settle(qtbot, win) -> None:
    """Wait for the layout to settle (docks resized, views framed)."""
    for _ in range(4):
        qtbot.wait(60)
        QtWidgets.QApplication.processEvents()
    win.grab()  # lays out what is still pending, as painting would


def shot(win, name) -> None:
    win.grab().save(f"/tmp/vislight-dock-room-{name}.png")


def assert_views_have_room(win) -> None:
    for side, view in win.views.items():
        r = on_window(win, view.interactor)
        assert r.height() >= 300 and r.width() >= 300, f"{side} view {r.width()}x{r.height()}"
        assert win.rect().contains(r), f"{side} view outside the window: {r}"


@pytest.fixture
def laptop(make_main_window, qtbot):
    win = make_main_window(size=LAPTOP)
    settle(qtbot, win)
    assert_views_have_room(win)
    return win


def test_the_brdf_dock_leaves_the_views_their_room_and_has_its_own(laptop, qtbot):
    win = laptop
    win.action_brdf.trigger()  # View > BRDF plots
    panel = win.brdf_panel
    qtbot.waitUntil(lambda: panel is not None and panel.draws["polar"] >= 1, timeout=20000)
    settle(qtbot, win)
    shot(win, "brdf-polar")
    assert_views_have_room(win)
    polar = on_window(win, panel.polar)
    assert polar.height() >= 250 and polar.width() >= 250, f"polar plot {polar}"
    assert win.rect().contains(polar)
    # The "rings" label: shown whole, clear of the rings and the curves (their boxes).
    scene = panel.polar.scene()
    texts = [i for i in scene.items() if isinstance(i, QtWidgets.QGraphicsTextItem)]
    rings = [i for i in texts if "rings" in i.toPlainText() and i.isVisible()]
    assert len(rings) == 1, [i.toPlainText() for i in texts]
    label = rings[0].sceneBoundingRect()
    assert label.width() > 0 and panel.polar.sceneRect().contains(label), "the label is cut"
    for curve in (*panel.polar.curves, panel.polar.grid, panel.polar.light):
        box = curve.curve.sceneBoundingRect()  # (the PlotDataItem's drawn curve)
        assert not label.intersects(box), f"the rings label {label} over a curve {box}"
    panel.tabs.setCurrentWidget(panel.lobe)
    qtbot.waitUntil(lambda: panel.draws["lobe"] >= 1, timeout=20000)
    settle(qtbot, win)
    shot(win, "brdf-lobe")
    lobe = on_window(win, panel.lobe.plotter)
    assert lobe.height() >= 250 and lobe.width() >= 250, f"3D lobe {lobe}"
    assert win.rect().contains(lobe)
    assert_views_have_room(win)
    # The slices: each of the three panels (both models, their difference) whole on screen and
    # wide enough for its axis labels (three in a row of a 480 px tab were 150 px, the third cut)
    panel.tabs.setCurrentWidget(panel.slice)
    qtbot.waitUntil(lambda: panel.draws["slice"] >= 1, timeout=20000)
    settle(qtbot, win)
    shot(win, "brdf-slice")
    shown = on_window(win, panel.slice)
    for k, p in enumerate(panel.slice.plots):
        box = panel.slice.mapFromScene(p.sceneBoundingRect()).boundingRect()
        box.translate(panel.slice.mapTo(win, QtCore.QPoint(0, 0)))
        assert shown.contains(box), f"slice panel {k} {box} cut (the tab shows {shown})"
        assert box.width() >= 200 and box.height() >= 200, f"slice panel {k} {box}"


def test_the_cost_panel_leaves_the_views_their_room_and_shows_its_table_and_plot(laptop, qtbot):
    pytest.importorskip("mitsuba")
    win = laptop
    win.action_cost.trigger()  # Models > Cost and accuracy
    panel = win.cost_panel
    settle(qtbot, win)
    assert win.cost_dock.isVisible() and panel.isVisible()
    assert_views_have_room(win)
    panel.models.setText("lambert,phong")
    panel.size.setValue(48)
    panel.spp.setValue(4)
    panel.frames.setValue(2)
    qtbot.mouseClick(panel.run_button, QtCore.Qt.LeftButton)
    qtbot.waitUntil(lambda: panel.result is not None and panel.job is None, timeout=300000)
    settle(qtbot, win)
    shot(win, "cost-table")
    table = panel.table
    rows = on_window(win, table.viewport()).height() / table.verticalHeader().defaultSectionSize()
    header = on_window(win, table.horizontalHeader())
    assert header.height() > 0 and rows >= 5, f"the table shows {rows:.1f} rows"
    assert_views_have_room(win)
    panel.results.setCurrentWidget(panel.plot)
    settle(qtbot, win)
    shot(win, "cost-plot")
    plot = on_window(win, panel.plot)
    assert plot.height() >= 300, f"the plot tab shows {plot.height()} px"
    # The whole picture (title, axes' labels, legend) drawn where the window shows it, >= 300 px
    # tall: the label draws its pixmap centred.
    pix = panel.plot.pixmap().size()
    drawn = QtCore.QRect(QtCore.QPoint(0, 0), pix)
    drawn.moveCenter(panel.plot.rect().center())
    drawn.moveTopLeft(panel.plot.mapTo(win, drawn.topLeft()))
    assert pix.height() >= 300, f"the plot is drawn {pix.width()}x{pix.height()}"
    assert plot.contains(drawn), f"the plot drawn at {drawn}, shown {plot}"
    assert_views_have_room(win)
