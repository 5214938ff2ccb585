"""The main window's display controls: exposure, the display transform, clipped-pixel marks,
the pixel probe."""

from __future__ import annotations

import math

from qtpy import QtWidgets

from vislight.app.display import DISPLAY_TITLES, DISPLAY_TRANSFORMS
from vislight.ui.difference import METRIC_COLUMNS, current_metrics, metric_text

__all__ = [
    "build_bar",
    "build_menu",
    "refresh",
    "set_mark_clipped",
    "set_probe",
    "set_transform",
    "show_probe",
]

#: What each display transform is, for the tooltips.
TRANSFORM_TIPS = {
    "srgb": "the sRGB curve (IEC 61966-2-1), as image viewers show linear renders",
    "linear": "the linear values clamped to [0, 1], as they are (mid-tones dark)",
    "filmic": "the ACES filmic curve (Narkowicz's fit), then sRGB: highlights roll off",
}


def build_bar(win) -> None:
    """The Display toolbar: exposure in stops, the display transform, marks of clipped
    pixels, the probe."""
    bar = win.addToolBar("Display")
    bar.setObjectName("display_toolbar")
    bar.addWidget(QtWidgets.QLabel(" exposure "))
    win.exposure = QtWidgets.QDoubleSpinBox()
    win.exposure.setObjectName("exposure")
    win.exposure.setRange(-8.0, 8.0)
    win.exposure.setSingleStep(0.5)
    win.exposure.setDecimals(1)
    win.exposure.setSuffix(" EV")
    win.exposure.setToolTip(
        "display exposure in stops: the colour shown is the colour x 2^EV "
        "(saved with the session; never what is measured or written to image files)"
    )
    win.exposure.valueChanged.connect(
        lambda ev: win.guard(lambda: win.model.set_display(exposure=2.0**ev))
    )
    bar.addWidget(win.exposure)
    win.display_transform = QtWidgets.QComboBox()
    win.display_transform.setObjectName("display_transform")
    for name in DISPLAY_TRANSFORMS:
        win.display_transform.addItem(DISPLAY_TITLES[name], name)
    win.display_transform.setToolTip(
        "display transform after the exposure: "
        + "; ".join(f"{DISPLAY_TITLES[n]}: {TRANSFORM_TIPS[n]}" for n in DISPLAY_TRANSFORMS)
        + " (saved with the session; what is measured, probed and saved as --raw stays linear)"
    )
    win.display_transform.activated.connect(
        lambda i: win.guard(set_transform, win, win.display_transform.itemData(i))
    )
    bar.addWidget(win.display_transform)
    bar.addAction(win.action_mark_clipped)
    bar.addAction(win.action_probe)


def build_menu(win, menu) -> None:
    """View > Display: one checkable entry per display transform (``win.display_actions``)."""
    sub = menu.addMenu("Displa&y")
    group = QtWidgets.QActionGroup(win)
    group.setExclusive(True)
    win.display_actions = {}
    for name in DISPLAY_TRANSFORMS:
        a = QtWidgets.QAction(DISPLAY_TITLES[name], win)
        a.setCheckable(True)
        a.setChecked(name == win.model.display_transform)
        a.setToolTip(TRANSFORM_TIPS[name])
        a.triggered.connect(lambda _=False, n=name: win.guard(set_transform, win, n))
        group.addAction(a)
        sub.addAction(a)
        win.display_actions[name] = a


def set_transform(win, name: str) -> None:
    if name != win.model.display_transform:
        win.model.set_display(transform=name)


def set_mark_clipped(win, on: bool) -> None:
    win.model.set_display(mark_clipped=on)


def refresh(win) -> None:
    """The exposure, the display transform and the clipped-pixel marks as the document has
    them (opened, undone)."""
    ev = math.log2(win.model.exposure)
    if abs(win.exposure.value() - ev) > 1e-9:
        win.exposure.blockSignals(True)
        win.exposure.setValue(ev)
        win.exposure.blockSignals(False)
    action = win.action_mark_clipped
    if action.isChecked() != win.model.mark_clipped:
        action.blockSignals(True)
        action.setChecked(win.model.mark_clipped)
        action.blockSignals(False)
    name = win.model.display_transform
    combo = win.display_transform
    if combo.currentData() != name:
        combo.blockSignals(True)
        combo.setCurrentIndex(combo.findData(name))
        combo.blockSignals(False)
    for n, a in getattr(win, "display_actions", {}).items():
        if a.isChecked() != (n == name):
            a.blockSignals(True)
            a.setChecked(n == name)
            a.blockSignals(False)


def set_probe(win, on: bool) -> None:
    for v in win.views.values():
        v.probe_enabled = bool(on)
    if not on:
        win.statusBar().clearMessage()


def show_probe(win, index: int, position: tuple, normal: tuple) -> None:
    """The probe's readout in the status bar: both models' values there, their difference,
    n.l, n.v, and the object's metrics of the two views' images."""
    r = win.model.probe(position, normal, index)
    m = current_metrics(win)["object"]

    def rgb(c) -> str:
        return " ".join(f"{x:.3f}" for x in c)

    nl = ", ".join(f"{x:.3f}" for x in r["n_dot_l"])
    diff = [abs(a - b) for a, b in zip(r["left"], r["right"])]
    metrics = "  ".join(f"{h} {metric_text(n, getattr(m, n))}" for n, h, _ in METRIC_COLUMNS)
    win.probe_text = (
        f"{r['object']}: left {rgb(r['left'])} | right {rgb(r['right'])} | "
        f"|L\u2212R| {rgb(diff)} | n\u00b7l {nl}  n\u00b7v {r['n_dot_v']:.3f} | "
        f"object {metrics}"
    )
    win.statusBar().showMessage(win.probe_text)
