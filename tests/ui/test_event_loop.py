"""The event loop never waits long (issue 23): an environment accumulation of a costly model
is rendered in slices the event loop turns between, a camera drag stops it until it ends, and
a shader compile (which must hold the GL context) shows a busy cursor and a status message.

The costly model is a plugin (:data:`COSTLY`): a diffuse term whose GLSL loops
:data:`LOOP` times per evaluation, so that a whole frame of 4 samples per pixel takes seconds
on llvmpipe, as a measured material's does, while it compiles in a fraction of a second
(a measured material's variants take ~17 s each cold). It goes the same way through the
accumulation (a Monte Carlo environment: not Lambert's term)."""

from __future__ import annotations

import textwrap
import time

import pytest
from qtpy import QtCore, QtWidgets

from vislight.scene.environment import Environment

pytestmark = pytest.mark.gpu


class Heartbeat:
    """A 10 ms timer on the GUI thread; the gaps between its beats are the event loop's turns."""

    def __init__(self) -> None:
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

    def start(self) -> None:
        self._last = None
        self.timer.start()

    def stop(self) -> float:
        self.timer.stop()
        return max(self.gaps)


#: Iterations of the costly model's loop per evaluation (a 4 spp frame of the test's view: a
#: few seconds here, over the bound of one turn below; a 1 spp pass in slices: about one).
LOOP = 12000

#: A plugin whose diffuse term costs per sample about what a measured material does.
COSTLY = textwrap.dedent(f'''
    import numpy as np
    from vislight.models import LightingModel

    class Costly(LightingModel):
        """Lambert's cosine after a {LOOP}-step loop the compiler cannot drop."""

        name = "costly-diffuse"
        terms = ("diffuse",)
        glsl = """
    float vl_diffuse(vec3 n, vec3 l, vec3 v) {{
      float c = max(dot(n, l), 0.0);
      float x = c;
      for (int i = 0; i < {LOOP}; i++) x = fract(x * 1.618 + 0.1);
      return c + 1e-9 * x;
    }}
    """

        def diffuse(self, n, l, v, p):
            return np.clip((n * l).sum(-1), 0.0, None)
''')


def _costly_under_sky(make_main_window, qtbot, tmp_path):
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    (plugins / "costly.py").write_text(COSTLY)
    win = make_main_window((560, 380), plugin_dirs=[plugins])  # small views: cheap passes
    # the right view shows Lambert's term (its exact irradiance: nothing to accumulate), so
    # the left view's passes run back to back
    win.model.set_model("left", "costly-diffuse")
    win.model.set_model("right", "lambert")
    win.model.set_environment(Environment("sky"))
    p = win.progressive.progressive
    # the compiles (views and accumulation renderers) hold the event loop: past them first
    qtbot.waitUntil(lambda: p.samples("left") >= 1, timeout=400000)
    assert not win.right.scene_view.env_sampled and p.samples("right") == 0
    return win, p


def test_accumulating_a_costly_model_under_sky_keeps_the_event_loop_turning(
    make_main_window, qtbot, tmp_path
):
    win, p = _costly_under_sky(make_main_window, qtbot, tmp_path)
    assert win.left.scene_view.env_sampled  # Monte Carlo, in slices
    beat = Heartbeat()
    beat.start()
    first = p.samples("left")
    # two passes' ends: the beat covers one whole pass (it may start in the middle of one:
    # 17 turns seen where the rest of a pass was short)
    qtbot.waitUntil(lambda: p.samples("left") >= first + 2, timeout=120000)
    longest = beat.stop()
    # main rendered a frame of 4 spp per view in one turn: 23.6 s here on the shared 2 cores
    # (issue 23: 11-16 s for a click). A slice is sized for 40 ms; what is left over it is the
    # view's own frame of the new mean after each pass (0.8-2.4 s of a measured model under
    # that load, docs/performance.md): the bound catches a whole pass in one turn, not the
    # 100 ms goal, which is not met yet
    assert longest < 3.0, f"the event loop waited {longest * 1000:.0f} ms"
    assert len(beat.gaps) > 20
    # a camera drag stops it until it ends, then it starts again
    win.left.set_interactive(True)
    tick_before = p.sides["left"].acc
    qtbot.wait(200)
    assert p.sides["left"].acc is tick_before and win.left.dragging
    win.model.set_view("side")
    win.left.set_interactive(False)
    qtbot.waitUntil(lambda: p.samples("left") >= 1 and p.sides["left"].acc is not tick_before,
                    timeout=120000)  # fmt: skip


def test_a_shader_compile_shows_a_busy_cursor_and_says_so(make_main_window, qtbot):
    win = make_main_window((560, 380))
    seen = []

    def at_render(*_):
        cursor = QtWidgets.QApplication.overrideCursor()
        seen.append((cursor.shape() if cursor is not None else None,
                     win.statusBar().currentMessage()))  # fmt: skip

    win.left.window.AddObserver("StartEvent", at_render)
    win.model.set_model("left", "ward")  # a variant the view has not compiled
    qtbot.waitUntil(lambda: bool(seen), timeout=60000)
    qtbot.wait(50)
    assert seen[0][0] == QtCore.Qt.WaitCursor, seen
    assert "compiling shaders" in seen[0][1]
    assert QtWidgets.QApplication.overrideCursor() is None  # and back once it is done
    # a frame that compiles nothing: no busy cursor
    seen.clear()
    win.model.set_params("left", alpha=0.3)
    qtbot.waitUntil(lambda: bool(seen), timeout=60000)
    assert seen[0][0] is None
