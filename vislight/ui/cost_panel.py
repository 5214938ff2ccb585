"""The "Cost and accuracy" panel: each model's render time against its error versus Mitsuba.

Starts the app's cost study (:meth:`vislight.app.state.AppModel.start_cost_study`, a job
off the GUI thread) for the current scene with a progress bar and a Cancel button, follows
its events, then shows the Pareto plot, the table, and the reference image, and puts any
model's fitted parameters into a view with one click.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import Any

from qtpy import QtCore, QtGui, QtWidgets

from vislight.app.cost import (
    DEFAULT_PRESET,
    PRESETS,
    ended_by_line,
    format_net,
    format_ns,
    format_ops,
    to_uint8,
    write_plot,
)
from vislight.app.events import EventKind
from vislight.models.measured_data import materials as measured_materials
from vislight.ui.jobs import MainThreadCollector
from vislight.ui.shots import qimage

__all__ = ["MainThreadCollector", "QtCostPanel"]

COLUMNS = (
    "model",
    "fitted parameters",
    "ms/frame [95 %]",
    "ns/pixel [95 %]",
    "ratio to Lambert",
    "ops (FMA equiv.)",
    "image rel. RMSE",
    "net of ref. noise [95 %]",
    "BRDF L2",
)


#: The least height of the plot and the table, so that every point and label is readable.
PLOT_HEIGHT = 300


class _Picture(QtWidgets.QLabel):
    """A picture scaled to fit (aspect kept), as large as the room allows."""

    def __init__(self, tip: str) -> None:
        super().__init__()
        self.setToolTip(tip)
        self.setAlignment(QtCore.Qt.AlignCenter)
        self.setSizePolicy(QtWidgets.QSizePolicy.Ignored, QtWidgets.QSizePolicy.Ignored)
        self._full: QtGui.QPixmap | None = None

    def set_pixmap(self, pix: QtGui.QPixmap) -> None:
        self._full = pix
        self._fit()

    def full_pixmap(self) -> QtGui.QPixmap | None:
        return self._full

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt API
        return QtCore.QSize(PLOT_HEIGHT, PLOT_HEIGHT)

    def minimumSizeHint(self) -> QtCore.QSize:  # noqa: N802 - Qt API
        # not the scaled pixmap's size (QLabel's): that held the picture at its largest size
        return QtCore.QSize(1, 1)

    def resizeEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().resizeEvent(event)
        self._fit()

    def _fit(self) -> None:
        if self._full is not None and not self._full.isNull():
            self.setPixmap(
                self._full.scaled(
                    self.size(), QtCore.Qt.KeepAspectRatio, QtCore.Qt.SmoothTransformation
                )
            )


class QtCostPanel(QtWidgets.QWidget):
    """Run the cost/accuracy study for the main window's scene and show it.

    Signals
    -------
    applyRequested(str side, str model, dict params, dict material)
    """

    applyRequested = QtCore.Signal(str, str, dict, dict)

    def __init__(self, window, parent=None) -> None:
        super().__init__(parent)
        self.window = window
        #: The running study's job (:class:`vislight.app.jobs.Job`), None when none runs.
        self.job = None
        self.result = None
        lay = QtWidgets.QVBoxLayout(self)
        lay.addLayout(self._settings())
        lay.addLayout(self._run_row())
        self.progress = QtWidgets.QProgressBar()
        self.progress.setRange(0, 1000)
        self.status = QtWidgets.QLabel("")
        self.status.setWordWrap(True)
        lay.addWidget(self.progress)
        lay.addWidget(self.status)
        lay.addWidget(self._results(), 1)
        lay.addLayout(self._apply_row())
        self.run_button.clicked.connect(self.start)
        self.cancel_button.clicked.connect(self.cancel)
        self.apply_left.clicked.connect(lambda: self._apply("left"))
        self.apply_right.clicked.connect(lambda: self._apply("right"))
        self.table.itemSelectionChanged.connect(self._selection_changed)
        self._unsubscribe = window.model.subscribe(self._on_event)

    # ------------------------------------------------------------------
    # Building
    def _settings(self) -> QtWidgets.QFormLayout:
        """The study's settings: reference, models, image size, samples, frames, integrator."""
        form = QtWidgets.QFormLayout()
        self.preset = QtWidgets.QComboBox()
        self.preset.setObjectName("cost_preset")
        for name, p in PRESETS.items():
            self.preset.addItem(name, name)
            self.preset.setItemData(self.preset.count() - 1, p.description, QtCore.Qt.ToolTipRole)
        # The measured materials: exact references (their network at every pixel).
        self.preset.insertSeparator(self.preset.count())
        for m in measured_materials():
            self.preset.addItem(f"{m.source}:{m.name}", f"{m.source}:{m.name}")
            self.preset.setItemData(
                self.preset.count() - 1,
                f"measured material ({m.source}): exact reference, fitted in BRDF and image space",
                QtCore.Qt.ToolTipRole,
            )
        self.preset.setCurrentIndex(self.preset.findData(DEFAULT_PRESET))
        form.addRow("reference", self.preset)
        self.models = QtWidgets.QLineEdit()
        self.models.setObjectName("cost_models")
        self.models.setPlaceholderText("all registered models")
        self.models.setToolTip("comma-separated model names; empty: every registered model")
        form.addRow("models", self.models)
        self.size = _spin(32, 1024, 128, " px")
        self.spp = _spin(1, 4096, 64)
        self.spp.setToolTip("samples per pixel of the reference (it renders exactly this many)")
        self.budget = _spin(0, 3600, 60, " s")
        self.budget.setObjectName("cost_reference_budget")
        self.budget.setToolTip(
            "refine the reference until its noise is below a quarter of the smallest model "
            "error, or for this many seconds of rendering in all (0: stop at the spp above)"
        )
        self.frames = _spin(1, 200, 11)
        self.integrator = QtWidgets.QComboBox()
        self.integrator.addItems(["direct", "path"])
        pairs = QtWidgets.QGridLayout()  # two a row: the panel fits beside the views on a laptop
        for k, (label, w) in enumerate((("image size", self.size), ("reference spp", self.spp),
                                        ("timed frames", self.frames),
                                        ("integrator", self.integrator),
                                        ("reference budget", self.budget))):  # fmt: skip
            pairs.addWidget(QtWidgets.QLabel(label), k // 2, 2 * (k % 2))
            pairs.addWidget(w, k // 2, 2 * (k % 2) + 1)
        pairs.setColumnStretch(1, 1)
        pairs.setColumnStretch(3, 1)
        form.addRow(pairs)
        return form

    def _run_row(self) -> QtWidgets.QHBoxLayout:
        row = QtWidgets.QHBoxLayout()
        self.run_button = QtWidgets.QPushButton("Run study")
        self.run_button.setObjectName("cost_run")
        self.cancel_button = QtWidgets.QPushButton("Cancel")
        self.cancel_button.setObjectName("cost_cancel")
        self.cancel_button.setEnabled(False)
        row.addWidget(self.run_button)
        row.addWidget(self.cancel_button)
        return row

    def _results(self) -> QtWidgets.QTabWidget:
        """The tabs of the results: the table, the plot, the reference picture."""
        self.results = QtWidgets.QTabWidget()
        self.results.setObjectName("cost_results")
        self.plot = _Picture("the study's plot: each model's time against its error")
        self.plot.setObjectName("cost_plot")
        self.plot.setMinimumHeight(PLOT_HEIGHT)
        self.reference = _Picture("the Mitsuba reference image")
        self.reference.setObjectName("cost_reference")
        self.table = QtWidgets.QTableWidget(0, len(COLUMNS))
        self.table.setObjectName("cost_table")
        self.table.setHorizontalHeaderLabels(list(COLUMNS))
        self.table.setSelectionBehavior(QtWidgets.QAbstractItemView.SelectRows)
        self.table.setSelectionMode(QtWidgets.QAbstractItemView.SingleSelection)
        self.table.setEditTriggers(QtWidgets.QAbstractItemView.NoEditTriggers)
        self.table.horizontalHeader().setStretchLastSection(True)
        self.table.setMinimumHeight(PLOT_HEIGHT)
        self.results.addTab(self.table, "Table")
        self.results.addTab(self.plot, "Plot")
        self.results.addTab(self.reference, "Reference")
        return self.results

    def _apply_row(self) -> QtWidgets.QHBoxLayout:
        row = QtWidgets.QHBoxLayout()
        self.apply_material = QtWidgets.QCheckBox("also the fitted kd, ks (both views)")
        self.apply_material.setChecked(True)
        self.apply_left = QtWidgets.QPushButton("Apply to left")
        self.apply_left.setObjectName("cost_apply_left")
        self.apply_right = QtWidgets.QPushButton("Apply to right")
        self.apply_right.setObjectName("cost_apply_right")
        for b in (self.apply_left, self.apply_right):
            b.setEnabled(False)
        row.addWidget(self.apply_material)
        row.addStretch(1)
        row.addWidget(self.apply_left)
        row.addWidget(self.apply_right)
        return row

    # ------------------------------------------------------------------
    # The study
    def config(self):
        """The study of the main window's current scene with the panel's settings
        (:meth:`vislight.app.state.AppModel.cost_config`)."""
        text = self.models.text().strip()
        return self.window.model.cost_config(
            preset=self.preset.currentData(),
            models=[m.strip() for m in text.split(",") if m.strip()] or None,
            size=self.size.value(),
            frames=self.frames.value(),
            integrator=self.integrator.currentText(),
            max_spp=self.spp.value(),
            reference_budget=float(self.budget.value()),
        )

    def start(self) -> None:
        """Start the study through the app (nothing if one runs); a bad setting is shown."""
        if self.job is not None:
            return
        try:
            config = self.config()
        except (KeyError, ValueError) as exc:
            self.status.setText(str(exc))
            return
        self.run_button.setEnabled(False)
        self.cancel_button.setEnabled(True)
        self.progress.setValue(0)
        self.status.setText("starting\u2026")
        self.job = self.window.model.start_cost_study(config)

    def cancel(self) -> None:
        """Cancel the running study (it ends soon, with no result)."""
        if self.job is not None:
            self.job.cancel()
            self.status.setText("cancelling\u2026")

    def wait(self, ms: int = 600000) -> bool:
        """Block until the running study's work ends (for scripts and tests); its end event
        then comes with the GUI thread's next events."""
        return self.job is None or self.job.wait(ms / 1000)

    def _on_event(self, event) -> None:
        if event.job is None or event.job is not self.job:
            return
        if event.kind is EventKind.JOB_PROGRESS:
            self._progress(event.fraction, event.message)
        elif event.kind is EventKind.JOB_DONE:
            self._done(event.result)
        elif event.kind in (EventKind.JOB_FAILED, EventKind.JOB_CANCELLED):
            self._failed("study cancelled" if event.kind is EventKind.JOB_CANCELLED
                         else event.message)  # fmt: skip
        if not self.job.running:
            self._finished()

    def _progress(self, fraction: float, message: str) -> None:
        self.progress.setValue(int(round(1000 * max(0.0, min(1.0, fraction)))))
        self.status.setText(message)

    def _failed(self, message: str) -> None:
        self.status.setText(message)

    def _finished(self) -> None:
        self.job = None
        self.run_button.setEnabled(True)
        self.cancel_button.setEnabled(False)

    def _done(self, result) -> None:
        self.result = result
        self.progress.setValue(1000)
        ref = result.reference
        self.status.setText(
            f"{result.device}; reference {result.preset}, {ref.spp} spp, "
            f"estimated error {ref.estimated_error:.2g}; {ended_by_line(result)}"
        )
        with tempfile.TemporaryDirectory() as tmp:
            path = write_plot(result, Path(tmp) / "pareto.png")
            self.plot.set_pixmap(QtGui.QPixmap(str(path)))
        self.reference.set_pixmap(QtGui.QPixmap.fromImage(qimage(to_uint8(ref.image))))
        self.table.setRowCount(len(result.models))
        for r, m in enumerate(result.models):
            params = ", ".join(f"{k}={_fmt(v)}" for k, v in {**m.params, **m.material}.items())
            both = any(x.fit != "brdf" for x in result.models)
            cells = (
                f"{m.label} ({m.fit} fit)" if both else m.label,
                params,
                f"{m.ms_per_frame:.2f} [{m.ms_per_frame_ci[0]:.2f}, {m.ms_per_frame_ci[1]:.2f}]",
                format_ns(m),
                _ratio(m),
                format_ops(m.ops),
                f"{m.rel_rmse:.4f}",
                format_net(m),
                f"{m.brdf_l2:.4f}",
            )
            for c, text in enumerate(cells):
                item = QtWidgets.QTableWidgetItem(text)
                item.setData(QtCore.Qt.UserRole, m.name)
                self.table.setItem(r, c, item)
        self.table.resizeColumnsToContents()
        if result.models:
            self.table.selectRow(0)

    def _selection_changed(self) -> None:
        ok = self.selected() is not None
        self.apply_left.setEnabled(ok)
        self.apply_right.setEnabled(ok)

    def selected(self):
        rows = self.table.selectionModel().selectedRows() if self.table.selectionModel() else []
        if not rows or self.result is None:
            return None
        return self.result.models[rows[0].row()]

    def _apply(self, side: str) -> None:
        m = self.selected()
        if m is None:
            return
        material = dict(m.material) if self.apply_material.isChecked() else {}
        self.applyRequested.emit(side, m.name, dict(m.params), material)


def _ratio(m) -> str:
    """The ratio column: the number and its 95 % interval, or why there is none."""
    if m.ratio_to_lambert is None:
        return "within noise of Lambert"
    lo, hi = m.ratio_to_lambert_ci
    if m.name == "lambert" or not math.isfinite(lo):
        return f"{m.ratio_to_lambert:.2f}"
    top = f"{hi:.2f}" if math.isfinite(hi) else "\u221e"
    return f"{m.ratio_to_lambert:.2f} [{lo:.2f}, {top}]"


def _fmt(v: Any) -> str:
    if isinstance(v, (tuple, list)):
        return "(" + ",".join(f"{c:.3g}" for c in v) + ")"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _spin(lo: int, hi: int, value: int, suffix: str = "") -> QtWidgets.QSpinBox:
    s = QtWidgets.QSpinBox()
    s.setRange(lo, hi)
    s.setValue(value)
    if suffix:
        s.setSuffix(suffix)
    return s
