"""The ``loop`` row of benchmarks/app.py: the longest turn of the Qt event loop (a 10 ms
``QTimer`` heartbeat on the GUI thread, the longest gap between beats) while each heavy mode
runs in the real window (issue 23's goal: no turn over 100 ms):

``accumulate``
    both views on ``measured`` (gold-metallic-paint) under the *sky* environment, 900 x 560
    window: the gaps once both views have their first samples (the compiles before are the
    ``compile`` mode's), for ``--seconds`` of accumulation;
``compile``
    a model the views have not compiled (``ward``, both views), Mesa's shader disk cache off:
    the longest gap from the change until both views drew it;
``cost``
    the cost study of the document (Lambert, 64 px, reference 16 spp, 3 timed frames) as the
    app's job: the longest gap from its start to its end.
"""

from __future__ import annotations

import time

MODES = ("accumulate", "compile", "cost")


class Heartbeat:
    def __init__(self) -> None:
        from qtpy import QtCore

        self.gaps: list[float] = []
        self._last = None
        self.timer = QtCore.QTimer()
        self.timer.setInterval(10)
        self.timer.timeout.connect(self._beat)

    def _beat(self) -> None:
        now = time.perf_counter()
        if self._last is not None:
            self.gaps.append(now - self._last)
        self._last = now

    def __enter__(self):
        self.timer.start()
        return self

    def __exit__(self, *exc) -> None:
        self.timer.stop()

    @property
    def longest_ms(self) -> float:
        return 1000.0 * max(self.gaps) if self.gaps else float("nan")


def _spin(app, until, timeout: float) -> None:
    t_end = time.time() + timeout
    while not until():
        if time.time() > t_end:
            raise RuntimeError("timed out")
        app.processEvents()
        time.sleep(0.001)


def _window():
    from qtpy import QtWidgets

    from vislight.ui.launch import make_window

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(["vislight"])
    win = make_window()
    win.resize(900, 560)
    win.show()
    _spin(app, lambda: win.shown_once and all(v.render_count for v in win.views.values()), 600)
    return app, win


def child_loop(mode: str, seconds: float) -> dict:
    """One round of ``mode`` in a fresh window: ``{"longest_ms", "beats", ...}``."""
    app, win = _window()
    m = win.model
    out: dict = {"mode": mode}
    if mode == "accumulate":
        from vislight.app.materials import show_measured
        from vislight.scene.environment import Environment

        for side in ("left", "right"):
            show_measured(m, side, "gold-metallic-paint")
        m.set_environment(Environment("sky"))
        p = win.progressive.progressive
        _spin(app, lambda: all(p.samples(s) >= 1 for s in p.sides), 1200)
        with Heartbeat() as beat:
            t_end = time.time() + seconds
            _spin(app, lambda: time.time() > t_end, seconds + 60)
        out["samples"] = {s: p.samples(s) for s in p.sides}
        out["view_size"] = list(win.left.window.GetSize())
    elif mode == "compile":
        before = {s: v.render_count for s, v in win.views.items()}
        with Heartbeat() as beat:
            m.set_model("left", "ward")
            m.set_model("right", "ward")
            _spin(app, lambda: all(v.render_count > before[s] + 1
                                   for s, v in win.views.items()), 600)  # fmt: skip
            for _ in range(20):
                app.processEvents()
                time.sleep(0.01)
    else:
        config = m.cost_config(models=["lambert"], size=64, frames=3, max_spp=16)
        with Heartbeat() as beat:
            job = m.start_cost_study(config)
            _spin(app, lambda: not job.running, 1200)
    out["longest_ms"] = beat.longest_ms
    out["beats"] = len(beat.gaps)
    win.close()
    return out
