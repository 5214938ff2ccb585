"""Wipe and flicker: the right view shows the left view's pixels over its own, through one
camera.

*Wipe* (W): left of a divider the right view draws the left view's last frame, right of it
its own; drag the divider with the mouse. *Flicker* (K): the right view shows the left view's
frame and its own in turn, at the app's rate (View ▸ Flicker rate); or by hand: while Space is
held in either view, the right view shows the left view's frame (a momentary look, like a
drag: no state of the app's). Both are modes of the
app's :class:`~vislight.app.difference.Comparison` (``wipe``, ``flicker``; the divider's place
and the rate too): this module only draws what it says, with a
:class:`~vislight.render.wipe.ImageOverlay` on the right view's window, and forwards the
divider's drag to the app.
"""

from __future__ import annotations

from qtpy import QtCore

from vislight.render.wipe import ImageOverlay

__all__ = ["FLICKER_RATES", "Wipe", "attach"]

#: The rates the View menu offers (changes of side per second).
FLICKER_RATES = (1.0, 2.0, 4.0, 8.0)
#: How near the divider (logical pixels) a press grabs it.
GRAB_PX = 6
#: Held in either view: the right view shows the left view's pixels.
HOLD_KEY = QtCore.Qt.Key_Space


class Wipe(QtCore.QObject):
    """The wipe and the flicker of the main window ``win`` (see the module)."""

    def __init__(self, win) -> None:
        super().__init__(win)
        self.win = win
        self.overlay = ImageOverlay(win.right.window)
        self.timer = QtCore.QTimer(self)
        self.timer.timeout.connect(self._beat)
        self.left_shown = False  # the flicker's side: the left view's frame shown
        self._dragging = False
        self.held = False  # the hold key is down: the left view's pixels shown
        self._due = False
        win.left.window.AddObserver("EndEvent", lambda *_: self._left_rendered())
        for view in (win.left, win.right):
            view.interactor.installEventFilter(self)  # (before the view's own filter)

    @property
    def mode(self) -> str:
        return self.win.model.comparison.mode

    def show_comparison(self) -> None:
        """Draw the app's comparison: the overlay on or off, the flicker's beat."""
        c = self.win.model.comparison
        interval = round(1000.0 / c.flicker_hz)
        if c.mode == "flicker":
            if not self.timer.isActive() or self.timer.interval() != interval:
                self.timer.start(interval)
        else:
            self.timer.stop()
            self.left_shown = False
        if c.mode in ("wipe", "flicker"):
            self.update()
        elif self.overlay.visible:
            self.overlay.set_visible(False)
            self.win.right.request_render()

    def divider_x(self) -> float:
        """The divider's place in the right view's render (logical pixels)."""
        return self.win.model.comparison.wipe * self.win.right.interactor.width()

    def update(self) -> None:
        """The left view's last frame over the right view's, as the mode says; one frame of
        the right view."""
        c = self.win.model.comparison
        if c.mode not in ("wipe", "flicker") and not self.held:
            return
        image = self.win.left.frame_pixels()
        w = image.shape[1]
        if self.held:
            self.overlay.show(image, w)
        elif c.mode == "wipe":
            ratio = self.win.right.interactor.devicePixelRatioF()
            self.overlay.show(image, round(self.divider_x() * ratio), divider=True)
        else:
            self.overlay.show(image, w)
            self.overlay.set_visible(self.left_shown)
        self.win.right.request_render()

    def _left_rendered(self) -> None:
        """A new left frame: shown over the right view once it is on screen (read after this
        event, as the views' warning counts are)."""
        if (self.held or self.mode in ("wipe", "flicker")) and not self._due:
            self._due = True
            QtCore.QTimer.singleShot(0, self._update_due)

    def _update_due(self) -> None:
        self._due = False
        self.update()

    def _beat(self) -> None:
        self.left_shown = not self.left_shown
        self.overlay.set_visible(self.left_shown)
        self.win.right.render_now()
        side = "left" if self.left_shown else "right"
        self.win.statusBar().showMessage(f"flicker: the right view shows the {side} view's pixels")

    # ------------------------------------------------------------------
    # Dragging the divider
    def eventFilter(self, obj, event) -> bool:  # noqa: N802 - Qt API
        kind = event.type()
        if kind in (QtCore.QEvent.KeyPress, QtCore.QEvent.KeyRelease):
            return self._hold_key(event)
        if self.mode != "wipe" or obj is not self.win.right.interactor:
            return False
        pos = event.position() if hasattr(event, "position") else None
        if kind == QtCore.QEvent.MouseButtonPress and event.button() == QtCore.Qt.LeftButton:
            if abs(pos.x() - self.divider_x()) <= GRAB_PX:
                self._dragging = True
                return True
        elif kind == QtCore.QEvent.MouseMove and self._dragging:
            width = max(1, self.win.right.interactor.width())
            place = min(max(pos.x() / width, 0.0), 1.0)
            self.win.guard(self.win.model.set_comparison, wipe=place)
            return True
        elif kind == QtCore.QEvent.MouseButtonRelease and self._dragging:
            self._dragging = False
            return True
        elif kind == QtCore.QEvent.MouseMove and not event.buttons():
            near = abs(pos.x() - self.divider_x()) <= GRAB_PX
            shape = QtCore.Qt.SplitHCursor if near else QtCore.Qt.ArrowCursor
            self.win.right.interactor.setCursor(shape)
        return False

    def _hold_key(self, event) -> bool:
        """Space down: the left view's pixels in the right view; up: as the mode says."""
        if event.key() != HOLD_KEY or self.win.right.stack.currentIndex() != 0:
            return False
        if event.isAutoRepeat():
            return True
        self.held = event.type() == QtCore.QEvent.KeyPress
        if self.held:
            self.update()
        else:
            self.show_comparison()
            if self.mode == "views":
                self.overlay.set_visible(False)
        self.win.right.render_now()
        return True

    def close(self) -> None:
        self.timer.stop()
        self.overlay.close()


def attach(win) -> Wipe:
    """The wipe and flicker of the main window ``win``."""
    return Wipe(win)
