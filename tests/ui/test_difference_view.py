"""The difference view as a person sees it: on the left view's pixels (the window's grab, not
the arrays), its overlay beside the object."""

from __future__ import annotations

import numpy as np
from qt_helpers import drag_mouse
from qtpy import QtCore, QtGui, QtWidgets

from vislight.app.difference import heat_map
from vislight.scene.lights import Light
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
    coordinates (from the window's grab), and the mask of what the overlays cover."""
    img = rgb(window_image(win))
    left, _ = region(win, win.left, img)
    right, _ = region(win, win.right, img)
    hh, ww = min(left.shape[0], right.shape[0]), min(left.shape[1], right.shape[1])
    left, right = left[:hh, :ww], right[:hh, :ww]
    area = {}
    for side in ("left", "right"):  # each view's image area (the stack: render or map)
        view = win.views[side]
        at = view.stack.mapTo(view, QtCore.QPoint(0, 0))
        area[side] = np.zeros((hh, ww), bool)
        area[side][at.y() : at.y() + view.stack.height(), at.x() : at.x() + view.stack.width()] = 1
    bg = np.round(np.array(BACKGROUND) * 255).astype(int)
    object_left = (np.abs(left - bg).max(-1) > 8) & area["left"]
    object_right = (np.abs(right - ZERO).max(-1) > 8) & area["right"]
    covered = np.zeros((hh, ww), bool)
    for r in overlay_rects(win):
        covered[r.top() : r.bottom() + 1, r.left() : r.right() + 1] = True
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
