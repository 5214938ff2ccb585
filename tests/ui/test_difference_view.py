"""The difference view as a person sees it: on the left view's pixels (the window's grab, not
the arrays), its overlay beside the object."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from qt_helpers import drag_mouse
from qtpy import QtCore, QtGui, QtWidgets
from test_as_seen import float_renders

from vislight.app.difference import difference_metrics, heat_map
from vislight.scene.lights import Light
from vislight.ui.difference import METRIC_COLUMNS, metric_text
from vislight.ui.shots import window_image

#: The views' background: a colour no grey object pixel has.
BACKGROUND = (0.0, 0.0, 1.0)
#: What the heat map shows where the views agree (the background): the map's 0.
ZERO = heat_map(np.zeros((1, 1)))[0, 0].astype(int)


def rgb(image: QtGui.QImage) -> np.ndarray:
    """A QImage as H x W x 3 int."""
    img = image.convertToFormat(QtGui.QImage.Format_RGB888)
    rows = np.array(img.constBits()).reshape(img.height(), img.bytesPerLine())
    return rows[:, : 3 * img.width()].reshape(img.height(), img.width(), 3).astype(int)


def lit_everywhere_differently(win) -> None:
    """A scene whose two views differ on every pixel of the object: Lambert against full wrap
    (``wrap`` 1), two white directional lights 90 degrees apart (per light the difference is
    ``(1 - n.l) / 2``; both lights' sum is at least 0.29 for every normal), a blue background."""
    m = win.model
    m.set_mesh("sphere")
    m.set_background(BACKGROUND)
    m.set_ambient(0.0)
    m.set_lights([Light(kind="directional", direction=(1.0, 0.0, 1.0)),
                  Light(kind="directional", direction=(-1.0, 0.0, 1.0))])  # fmt: skip
    m.set_model("left", "lambert")
    m.set_model("right", "wrap")
    m.set_params("right", wrap=1.0)


def region(win, widget: QtWidgets.QWidget, img: np.ndarray) -> tuple[np.ndarray, QtCore.QPoint]:
    """The pixels of ``widget`` in the window's image, and its top left in the window."""
    r = img.shape[1] / win.width()
    at = widget.mapTo(win, QtCore.QPoint(0, 0))
    x, y = round(at.x() * r), round(at.y() * r)
    return img[y : y + round(widget.height() * r), x : x + round(widget.width() * r)], at


def dilate(mask: np.ndarray) -> np.ndarray:
    """``mask`` grown by one pixel (8-neighbourhood)."""
    p = np.pad(mask, 1)
    h, w = mask.shape
    return np.any([p[dy : dy + h, dx : dx + w] for dy in range(3) for dx in range(3)], axis=0)


def overlay_rects(win) -> list[QtCore.QRect]:
    """The difference view's overlays (colour bar, controls, readout), in the right view's
    coordinates."""
    d = win.difference
    return [QtCore.QRect(w.mapTo(win.right, QtCore.QPoint(0, 0)), w.size())
            for w in d.overlays() if w.isVisible()]  # fmt: skip


def masks(win) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The object's mask in the left view and in the difference view, each in its view's own
    coordinates (from the window's grab, device pixels), and the mask of what the overlays
    cover."""
    img = rgb(window_image(win))
    k = img.shape[1] / win.width()  # device pixels per logical pixel

    def box(mask: np.ndarray, x: int, y: int, w: int, h: int) -> None:
        mask[round(y * k) : round((y + h) * k), round(x * k) : round((x + w) * k)] = True

    left, _ = region(win, win.left, img)
    right, _ = region(win, win.right, img)
    hh, ww = min(left.shape[0], right.shape[0]), min(left.shape[1], right.shape[1])
    left, right = left[:hh, :ww], right[:hh, :ww]
    area = {}
    for side in ("left", "right"):  # each view's image area (the stack: render or map)
        view = win.views[side]
        at = view.stack.mapTo(view, QtCore.QPoint(0, 0))
        area[side] = np.zeros((hh, ww), bool)
        box(area[side], at.x(), at.y(), view.stack.width(), view.stack.height())
    bg = np.round(np.array(BACKGROUND) * 255).astype(int)
    object_left = (np.abs(left - bg).max(-1) > 8) & area["left"]
    object_right = (np.abs(right - ZERO).max(-1) > 8) & area["right"]
    covered = np.zeros((hh, ww), bool)
    for r in overlay_rects(win):
        box(covered, r.left(), r.top(), r.width(), r.height())
    return object_left, object_right, covered


def current(win) -> bool:
    """Whether the difference is of the left view's size and none is due."""
    w, h = win.left.window.GetSize()
    d = win.difference.diff
    return d is not None and d.shape[:2] == (h, w) and not win._difference_timer.isActive()


def silhouettes(win, qtbot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`masks` once the window has settled (the layout, the views' frames, the
    difference's 30 ms refresh): two grabs 150 ms apart alike."""
    last = None
    for _ in range(20):
        qtbot.wait(150)
        qtbot.waitUntil(lambda: current(win), timeout=5000)
        now = masks(win)
        if last is not None and all(np.array_equal(a, b) for a, b in zip(now, last)):
            return now
        last = now
    raise AssertionError("the window did not settle")


def check_on_the_left_views_pixels(win, qtbot, free: bool = True) -> None:
    """The difference's object within 1 px of the left view's, outside the overlays (which
    leave it free where ``free``: where a corner has room)."""
    left, right, covered = silhouettes(win, qtbot)
    assert left.sum() > 2000, left.sum()  # the object is there
    if free:
        assert not (covered & dilate(left)).any(), f"the overlays cover {(covered & left).sum()} px"
    left &= ~covered
    right &= ~covered
    assert right.sum() > 2000, right.sum()
    outside = right & ~dilate(left)  # the map's object where the left view has none, and ...
    missing = left & ~dilate(right)  # ... the left's object the map does not show
    assert not outside.any() and not missing.any(), (
        f"{outside.sum()} pixels of the difference's object more than 1 px outside the left "
        f"view's, {missing.sum()} of the left view's not in it (left {left.sum()} px, right "
        f"{right.sum()} px)"
    )


def test_the_difference_is_drawn_on_the_left_views_pixels(make_main_window, qtbot):
    win = make_main_window(size=(1366, 740))  # (on a smaller one the object fills the corners)
    lit_everywhere_differently(win)
    win.action_difference.trigger()  # D
    check_on_the_left_views_pixels(win, qtbot)
    w, h = win.left.interactor.width(), win.left.interactor.height()
    drag_mouse(win.left.interactor, (w / 2, h / 2), (w / 2 + 60, h / 2 - 25))  # rotate
    check_on_the_left_views_pixels(win, qtbot)
    win.resize(win.width() - 140, win.height() - 50)  # resize: the object fills the corners
    check_on_the_left_views_pixels(win, qtbot, free=False)
    win.model.set_mesh("torus")  # another mesh
    check_on_the_left_views_pixels(win, qtbot, free=False)
    win.action_overlay.trigger()  # O: the overlays hidden, the whole map shows
    assert not any(w.isVisible() for w in win.difference.overlays())
    left, right, covered = silhouettes(win, qtbot)
    assert not covered.any() and not (right & ~dilate(left)).any()
    assert not (left & ~dilate(right)).any()


def shown_metrics(win) -> dict[str, list[str]]:
    """The overlay's metrics table as text: a row of cells per region."""
    out = {}
    for region, cells in re.findall(r"<th[^>]*>(object|image)</th>(.*?)</tr>",
                                    win.difference.metrics_box.text()):  # fmt: skip
        texts = re.findall(r"<td[^>]*>(.*?)</td>", cells)
        out[region] = " ".join(t.replace("&nbsp;", " ") for t in texts).split()
    return out


def expected_metrics(win) -> dict[str, list[str]]:
    """The metrics of the two views' float renders (through the left view's camera, at its
    size), as the overlay writes them."""
    left, right = float_renders(win)
    cover = win.difference.renderer.coverage
    m = difference_metrics(left, right, cover)
    return {region: " ".join(metric_text(n, getattr(m[region], n))
                             for n, _, _ in METRIC_COLUMNS).split()
            for region in ("object", "image")}  # fmt: skip


def test_the_metrics_are_shown_with_the_difference_and_in_the_probe(make_main_window, qtbot):
    win = make_main_window(size=(1366, 740))
    lit_everywhere_differently(win)
    win.action_difference.trigger()
    silhouettes(win, qtbot)
    before = shown_metrics(win)
    assert before == expected_metrics(win)
    assert win.difference.metrics_box.isVisible()
    assert float(before["object"][0]) > float(before["image"][0]) > 0  # MAE: the object's larger
    win.model.set_params("right", wrap=0.3)  # a new difference: new metrics, never the old ones
    silhouettes(win, qtbot)
    after = shown_metrics(win)
    assert after == expected_metrics(win) and after != before
    # The probe: both values, their difference and the object's metrics.
    win.action_difference.trigger()  # back to the two views: the probe still has them
    win.action_probe.trigger()
    w, h = win.left.interactor.width(), win.left.interactor.height()
    pos = QtCore.QPointF(w * 0.5, h * 0.45)
    where = win.left.interactor.mapToGlobal(pos)
    ev = QtGui.QMouseEvent(QtCore.QEvent.MouseMove, pos, where, QtCore.Qt.NoButton,
                           QtCore.Qt.NoButton, QtCore.Qt.NoModifier)  # fmt: skip
    QtWidgets.QApplication.sendEvent(win.left.interactor, ev)
    qtbot.waitUntil(lambda: "left" in win.statusBar().currentMessage(), timeout=3000)
    text = win.statusBar().currentMessage()
    left = [float(x) for x in text.split("left ")[1].split("|")[0].split()]
    right = [float(x) for x in text.split("right ")[1].split("|")[0].split()]
    diff = [float(x) for x in text.split("|L\u2212R| ")[1].split("|")[0].split()]
    assert diff == pytest.approx([abs(a - b) for a, b in zip(left, right)], abs=2e-3)
    assert max(diff) > 0.01
    assert text.split("object ")[-1].split() == [
        cell for (_, head, _), value in zip(METRIC_COLUMNS, _pairs(after["object"]))
        for cell in (head, *value)
    ]  # fmt: skip


def _pairs(cells: list[str]) -> list[list[str]]:
    """The overlay's cells per metric (PSNR is two: value and dB)."""
    out, i = [], 0
    for name, _, _ in METRIC_COLUMNS:
        n = 2 if name == "psnr" and i + 1 < len(cells) and cells[i + 1] == "dB" else 1
        out.append(cells[i : i + n])
        i += n
    return out


def right_render(win) -> np.ndarray:
    """The right view's render as the window's grab shows it (H x W x 3 int)."""
    img = rgb(window_image(win))
    part, _ = region(win, win.right.interactor, img)
    return part


def settle(win, qtbot) -> None:
    """Wait until the views' sizes hold still (the parameter panels even out after a change)."""
    sizes = None
    for _ in range(30):
        qtbot.wait(200)
        now = (win.left.window.GetSize(), win.right.window.GetSize())
        if now == sizes:
            return
        sizes = now
    raise AssertionError("the views did not settle")


def test_wipe_shows_the_two_views_pixels_either_side_of_its_divider(make_main_window, qtbot):
    win = make_main_window(size=(1366, 740))
    lit_everywhere_differently(win)
    win.model.set_linked(False)
    win.action_wipe.trigger()  # W
    assert win.model.comparison.mode == "wipe" and win.model.scene.views.linked  # one camera
    win.action_wipe.trigger()  # off, for the two views' own pixels
    settle(win, qtbot)
    left = win.left.frame_pixels().astype(int)
    right = right_render(win)
    h, w = min(left.shape[0], right.shape[0]), min(left.shape[1], right.shape[1])
    assert np.abs(left[:h, :w] - right[:h, :w]).max(-1).mean() > 0.05  # they differ
    win.action_wipe.trigger()  # W again
    settle(win, qtbot)

    def check(place: float) -> None:
        shown = right_render(win)
        split = round(place * win.right.interactor.width())
        assert np.array_equal(shown[:h, : split - 1], left[:h, : split - 1])  # the left's
        assert np.array_equal(shown[:h, split + 2 : w], right[:h, split + 2 : w])  # its own
        assert (shown[:h, split] == 255).all()  # the divider

    check(0.5)
    # Drag the divider: the wipe moves, the camera does not.
    cam = win.left.renderer.GetActiveCamera().GetPosition()
    x0 = 0.5 * win.right.interactor.width()
    drag_mouse(win.right.interactor, (x0, 200), (x0 - 80, 210))
    qtbot.wait(300)
    assert win.model.comparison.wipe == pytest.approx((x0 - 80) / win.right.interactor.width())
    assert win.left.renderer.GetActiveCamera().GetPosition() == cam
    check(win.model.comparison.wipe)
    win.action_wipe.trigger()  # off: the right view's own pixels again
    qtbot.wait(300)
    assert np.array_equal(right_render(win)[:h, :w], right[:h, :w])


def test_flicker_alternates_the_two_views(make_main_window, qtbot):
    win = make_main_window(size=(1366, 740))
    lit_everywhere_differently(win)
    settle(win, qtbot)
    right = win.right.frame_pixels().astype(int)
    h, w = right.shape[:2]  # (the right view may be a column narrower than the left)
    left = win.left.frame_pixels().astype(int)[:h, :w]
    win.model.set_comparison(flicker_hz=4.0)
    win.action_flicker.trigger()  # K
    seen = []
    for _ in range(16):  # 1.6 s: about six changes of side
        qtbot.wait(100)
        shown = win.right.frame_pixels().astype(int)[:h, :w]
        if np.array_equal(shown, left):
            seen.append("left")
        elif np.array_equal(shown, right):
            seen.append("right")
        else:
            seen.append("other")
    assert "other" not in seen, seen
    changes = sum(a != b for a, b in zip(seen, seen[1:]))
    assert seen.count("left") >= 3 and seen.count("right") >= 3 and changes >= 3, seen
    win.action_flicker.trigger()
    qtbot.wait(300)
    assert np.array_equal(win.right.frame_pixels().astype(int), right)
    # By hand: while Space is held, the right view shows the left view's pixels.
    for kind in (QtCore.QEvent.KeyPress, QtCore.QEvent.KeyRelease):
        key = QtGui.QKeyEvent(kind, QtCore.Qt.Key_Space, QtCore.Qt.NoModifier, " ")
        QtWidgets.QApplication.sendEvent(win.right.interactor, key)
        shown = win.right.frame_pixels().astype(int)[:h, :w]
        assert np.array_equal(shown, left if kind == QtCore.QEvent.KeyPress else right)


HIDPI = textwrap.dedent("""
    import json, sys, time
    sys.path[:0] = [sys.argv[1], sys.argv[2]]
    from vislight.ui.launch import make_window, _application, settle
    import test_difference_view as t

    class Bot:  # what silhouettes() needs of qtbot, without pytest
        def wait(self, ms):
            end = time.time() + ms / 1000
            while time.time() < end:
                app.processEvents()
                time.sleep(0.005)

        def waitUntil(self, fn, timeout=5000):
            end = time.time() + timeout / 1000
            while not fn():
                assert time.time() < end, "timed out"
                self.wait(10)

    app = _application()
    win = make_window(user_plugins=False)
    win.resize(1000, 600)  # 2000 x 1200 device pixels: the grabs' cost goes with them
    win.show()
    settle(app)
    t.lit_everywhere_differently(win)
    win.action_difference.trigger()
    left, right, covered = t.silhouettes(win, Bot())
    right &= ~covered
    out = {"ratio": win.left.interactor.devicePixelRatioF(), "left": int(left.sum()),
           "outside": int((right & ~t.dilate(left)).sum()),
           "missing": int((left & ~covered & ~t.dilate(right)).sum())}
    win.close()
    print(json.dumps(out))
""")


def test_the_difference_is_on_the_left_views_pixels_at_a_device_pixel_ratio_of_2(tmp_path):
    """At 2 device pixels per logical pixel the map is drawn 1:1 in device pixels (not twice
    as large): its silhouette within 1 device pixel of the left view's."""
    env = dict(os.environ, HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path),
               XDG_STATE_HOME=str(tmp_path), QT_SCALE_FACTOR="2")  # fmt: skip
    here = os.path.dirname(os.path.abspath(__file__))
    proc = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 2732x1536x24", sys.executable, "-c", HIDPI, here,
         os.path.dirname(here)],
        capture_output=True, text=True, timeout=300, env=env,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["ratio"] == 2.0 and out["left"] > 8000, out
    assert out["outside"] == 0 and out["missing"] == 0, out
