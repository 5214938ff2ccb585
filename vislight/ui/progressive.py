"""The app's progressive accumulation on screen: a timer that renders one more slice of a Monte
Carlo environment while nothing changes, and the sample count in the status bar
(:class:`vislight.app.environment.Progressive` does the work, each slice about
:data:`vislight.app.environment.SLICE_SECONDS` of it, so the event loop turns in between).

Interaction wins: while a camera drag lasts in either view, no slice runs (the drag's frames
come first); accumulation starts again after it. A slice that compiles a shader is announced
by a busy cursor and a status message (:func:`vislight.ui.busy.busy`), as is every frame of
the views that compiles one (:func:`vislight.ui.busy.announce_compiles`)."""

from __future__ import annotations

from qtpy import QtCore, QtWidgets

from vislight.app.environment import Progressive
from vislight.ui.busy import announce_compiles, busy

__all__ = ["ProgressiveDisplay", "attach"]

#: Milliseconds between accumulation slices (the event loop runs in between).
TICK_MS = 1
#: ... and between looks while no view shows a Monte Carlo environment.
IDLE_MS = 200


class ProgressiveDisplay(QtCore.QObject):
    """Drives a :class:`Progressive` for a main window's views."""

    def __init__(self, window) -> None:
        super().__init__(window)
        self.window = window
        self.progressive = Progressive({s: v.scene_view for s, v in window.views.items()})
        self.label = QtWidgets.QLabel("")
        self.label.setObjectName("environment_samples")
        self.label.setToolTip(
            "environment samples per pixel accumulated in each view (Monte Carlo models); "
            "any change starts again"
        )
        window.statusBar().addPermanentWidget(self.label)
        self.timer = QtCore.QTimer(self)
        self.timer.setInterval(TICK_MS)
        self.timer.timeout.connect(self.tick)
        self.timer.start()
        for side, v in window.views.items():
            v.window.AddObserver("StartEvent", lambda *_, s=side: self._before_render(s))
        announce_compiles(window)
        self._busy = None

    def _before_render(self, side: str) -> None:
        """A frame the accumulation did not ask for (the camera moved, the document changed):
        show the live frame until it starts again."""
        if self.progressive.stale(side):
            self.progressive.drop(side)

    def _compiling(self, on: bool) -> None:
        if on:
            self._busy = busy(self.window)
            self._busy.__enter__()
        elif self._busy is not None:
            self._busy.__exit__(None, None, None)
            self._busy = None

    def tick(self) -> None:
        p = self.progressive
        if any(v.dragging for v in self.window.views.values()):
            return  # a camera drag: its frames first, the accumulation after it
        try:
            changed = p.tick(self._compiling)
        except Exception as exc:  # noqa: BLE001 - never let the timer kill the window
            self.timer.stop()
            self.window.report(f"environment accumulation stopped: {exc}", dialog=False)
            p.close()
            return
        for side in changed:
            self.window.views[side].render_now()
        # idle (no Monte Carlo environment on screen): look again now and then only
        self.timer.setInterval(TICK_MS if changed or p.active else IDLE_MS)
        counts = {side: p.samples(side) for side in p.sides}
        if any(counts.values()):
            self.label.setText(
                "environment: " + ", ".join(f"{s} {n} spp" for s, n in counts.items() if n)
            )
        else:
            self.label.setText("")

    def close(self) -> None:
        self.timer.stop()
        self.progressive.close()


def attach(window) -> ProgressiveDisplay:
    """Accumulate in ``window``'s views (see the module docstring)."""
    return ProgressiveDisplay(window)
