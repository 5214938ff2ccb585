"""The measured-material browser: every material as a lit-sphere thumbnail, filtered by name
and source; shown in either view or used as the cost panel's reference.

Opened from Models > Measured materials (:func:`open_for`). The thumbnails are the
model's NumPy twin on a sphere (:func:`vislight.app.materials.thumbnail`), drawn a few at
a time while the window is open; until then each material shows its representative
colour (its directional albedo).
"""

from __future__ import annotations

from qtpy import QtCore, QtGui, QtWidgets

from vislight.app.materials import available_materials, show_measured, thumbnail
from vislight.models import measured_data

__all__ = ["QtMaterialBrowser", "open_for", "ICON", "PER_TICK"]

#: Thumbnail size in pixels.
ICON = 48
#: Thumbnails drawn per timer tick (about 50 ms each on llvmpipe's CPU).
PER_TICK = 2
SOURCES = ("all", *measured_data.SOURCES)


def _disc(colour: str) -> QtGui.QIcon:
    """A disc of the material's representative colour (shown until its thumbnail is drawn)."""
    pm = QtGui.QPixmap(ICON, ICON)
    pm.fill(QtCore.Qt.transparent)
    p = QtGui.QPainter(pm)
    p.setRenderHint(QtGui.QPainter.Antialiasing)
    p.setPen(QtCore.Qt.NoPen)
    p.setBrush(QtGui.QColor(colour))
    p.drawEllipse(0, 0, ICON - 1, ICON - 1)
    p.end()
    return QtGui.QIcon(pm)


def _icon(rgba) -> QtGui.QIcon:
    h, w = rgba.shape[:2]
    img = QtGui.QImage(rgba.tobytes(), w, h, 4 * w, QtGui.QImage.Format_RGBA8888).copy()
    return QtGui.QIcon(QtGui.QPixmap.fromImage(img))


class QtMaterialBrowser(QtWidgets.QDialog):
    """The browser for a main window ``win`` (its ``model``, ``cost_panel``, ``cost_dock``)."""

    def __init__(self, win, parent=None) -> None:
        super().__init__(parent if parent is not None else win)
        self.win = win
        self.setObjectName("material_browser")
        self.setWindowTitle("Measured materials")
        self.setModal(False)
        lay = QtWidgets.QVBoxLayout(self)
        top = QtWidgets.QHBoxLayout()
        self.filter = QtWidgets.QLineEdit()
        self.filter.setObjectName("material_filter")
        self.filter.setPlaceholderText("filter by name (e.g. metallic, paper, bball)")
        self.filter.setClearButtonEnabled(True)
        self.source = QtWidgets.QComboBox()
        self.source.setObjectName("material_source")
        self.source.addItems(list(SOURCES))
        top.addWidget(self.filter, 1)
        top.addWidget(self.source)
        lay.addLayout(top)
        self.list = QtWidgets.QListWidget()
        self.list.setObjectName("material_list")
        self.list.setViewMode(QtWidgets.QListView.IconMode)
        self.list.setIconSize(QtCore.QSize(ICON, ICON))
        self.list.setGridSize(QtCore.QSize(ICON + 84, ICON + 44))
        self.list.setResizeMode(QtWidgets.QListView.Adjust)
        self.list.setMovement(QtWidgets.QListView.Static)
        self.list.setWordWrap(True)
        self.list.setTextElideMode(QtCore.Qt.ElideMiddle)
        self.items: dict[str, QtWidgets.QListWidgetItem] = {}
        self.sources: dict[str, str] = {}
        for m in available_materials():  # the user's MERL tables too
            # Breakable after '-' and '_' (a zero-width space): long names wrap, not cut.
            label = m.name.replace("-", "-\u200b").replace("_", "_\u200b")
            item = QtWidgets.QListWidgetItem(_disc(m.colour), label)
            item.setData(QtCore.Qt.UserRole, m.name)
            rgb = ", ".join(f"{c:.3f}" for c in m.albedo)
            item.setToolTip(f"{m.name} ({m.source})\nalbedo at the normal: {rgb}")
            self.list.addItem(item)
            self.items[m.name] = item
            self.sources[m.name] = m.source
        lay.addWidget(self.list, 1)
        buttons = QtWidgets.QHBoxLayout()
        self.count = QtWidgets.QLabel()
        self.count.setObjectName("material_count")
        buttons.addWidget(self.count, 1)
        self.left_button = self._button("Left view", "material_left", lambda: self.show_in("left"))
        self.right_button = self._button(
            "Right view", "material_right", lambda: self.show_in("right")
        )
        self.reference_button = self._button(
            "Cost reference", "material_reference", self.use_as_reference
        )
        for b in (self.left_button, self.right_button, self.reference_button):
            buttons.addWidget(b)
        lay.addLayout(buttons)
        self.pending = list(self.items)  # materials whose thumbnail is not drawn yet
        self.display = win.model.display_transform  # the views' transform, as they show it
        self._unsubscribe = win.model.subscribe(self._on_event)
        self.timer = QtCore.QTimer(self)
        self.timer.setInterval(0)
        self.timer.timeout.connect(self.draw_some)
        self.filter.textChanged.connect(self.apply_filter)
        self.source.currentTextChanged.connect(self.apply_filter)
        self.list.itemSelectionChanged.connect(self._selection_changed)
        self.list.itemDoubleClicked.connect(lambda _item: self.show_in("left"))
        self.apply_filter()
        self._selection_changed()
        self.resize(720, 520)
        win.installEventFilter(self)  # closed with the window

    def _on_event(self, event) -> None:
        """The views' display transform changed: every thumbnail is drawn again through it."""
        if event.kind == "display" and self.win.model.display_transform != self.display:
            self.display = self.win.model.display_transform
            self.pending = self.visible_names() + [
                n for n in self.items if n not in set(self.visible_names())
            ]
            if self.isVisible():
                self.timer.start()

    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        if obj is self.win and event.type() == QtCore.QEvent.Close:
            self._unsubscribe()
            self.close()
        return False

    def _button(self, text: str, name: str, slot) -> QtWidgets.QPushButton:
        b = QtWidgets.QPushButton(text)
        b.setObjectName(name)
        b.clicked.connect(slot)
        return b

    # ------------------------------------------------------------------
    def visible_names(self) -> list[str]:
        """The materials the filter shows, in the list's order."""
        return [n for n, item in self.items.items() if not item.isHidden()]

    def selected(self) -> str | None:
        items = self.list.selectedItems()
        return items[0].data(QtCore.Qt.UserRole) if items else None

    def select(self, name: str) -> None:
        self.list.setCurrentItem(self.items[name])

    def apply_filter(self, *_args) -> None:
        words = self.filter.text().strip().lower().split()
        source = self.source.currentText()
        for name, item in self.items.items():
            ok = all(w in name.lower() for w in words) and source in ("all", self.sources[name])
            item.setHidden(not ok)
        shown = len(self.visible_names())
        self.count.setText(f"{shown} of {len(self.items)} materials")
        # Thumbnails of what is shown first.
        visible = set(self.visible_names())
        self.pending.sort(key=lambda n: n not in visible)

    def _selection_changed(self) -> None:
        on = self.selected() is not None
        for b in (self.left_button, self.right_button, self.reference_button):
            b.setEnabled(on)

    # ------------------------------------------------------------------
    def draw_some(self) -> None:
        """Draw the next :data:`PER_TICK` thumbnails (stops when all are drawn)."""
        for _ in range(PER_TICK):
            if not self.pending:
                self.timer.stop()
                return
            name = self.pending.pop(0)
            self.items[name].setIcon(_icon(thumbnail(name, ICON, self.display)))
        if not self.pending:
            self.timer.stop()

    def showEvent(self, event) -> None:  # noqa: N802 - Qt API
        super().showEvent(event)
        if self.pending:
            self.timer.start()

    def hideEvent(self, event) -> None:  # noqa: N802 - Qt API
        self.timer.stop()
        super().hideEvent(event)

    # ------------------------------------------------------------------
    def show_in(self, side: str) -> None:
        """Show the selected material in ``side``'s view (the measured model)."""
        name = self.selected()
        if name is not None and self.win.guard(show_measured, self.win.model, side, name):
            self.win.statusBar().showMessage(f"{side} view: measured {name}", 4000)

    def use_as_reference(self) -> None:
        """Make the selected material the cost panel's reference, and show the panel."""
        name = self.selected()
        if name is None:
            return
        panel = self.win.cost_panel
        i = panel.preset.findData(f"{self.sources[name]}:{name}")
        if i >= 0:
            panel.preset.setCurrentIndex(i)
        self.win.cost_dock.show()
        self.win.cost_dock.raise_()


def open_for(win) -> QtMaterialBrowser:
    """Show ``win``'s material browser (made on first use, ``win.material_browser``)."""
    browser = getattr(win, "material_browser", None)
    if browser is None:
        browser = win.material_browser = QtMaterialBrowser(win)
    browser.show()
    browser.raise_()
    browser.activateWindow()
    return browser
