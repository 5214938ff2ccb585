"""A view's header on a laptop screen with a side tab open: the frame time is drawn whole, the
badges before it shortened to what fits (a 1366 px window showed "1.4 % clipped 34.1 ms/fram")."""

from __future__ import annotations

import numpy as np
import pytest
from qtpy import QtCore, QtWidgets

from vislight.scene import Light

pytestmark = pytest.mark.gpu


def qimage_rgb(img) -> np.ndarray:
    from qtpy import QtGui

    img = img.convertToFormat(QtGui.QImage.Format_RGB888)
    h, w = img.height(), img.width()
    a = np.frombuffer(img.constBits(), np.uint8, count=img.bytesPerLine() * h)
    return a.reshape(h, img.bytesPerLine())[:, : 3 * w].reshape(h, w, 3).copy()


def drawn_alone(label, text: str) -> np.ndarray:
    """``text`` drawn by a label of ``label``'s font, palette and height, as wide as it needs:
    what a whole frame time looks like."""
    probe = QtWidgets.QLabel(text)
    probe.setFont(label.font())
    probe.setPalette(label.palette())
    probe.setContentsMargins(0, 0, 0, 0)
    probe.setAlignment(QtCore.Qt.AlignLeft | QtCore.Qt.AlignVCenter)
    probe.setTextFormat(QtCore.Qt.RichText)  # as the header draws it
    probe.resize(probe.sizeHint().width() + 4, label.height())
    return qimage_rgb(probe.grab().toImage())


def ink_columns(img: np.ndarray, background) -> np.ndarray:
    """The columns where anything but the background is drawn."""
    return np.flatnonzero(np.any(np.abs(img.astype(int) - background).sum(-1) > 30, axis=0))


def shown_whole(label, text: str) -> tuple[bool, str]:
    """Whether the label's picture ends on ``text`` drawn whole: its last ink as wide as
    ``text`` drawn alone and alike (to within the anti-aliasing of another sub-pixel position;
    a text cut at the right edge ends a glyph or more early, out of step with it)."""
    got = qimage_rgb(label.grab().toImage()).astype(int)
    want = drawn_alone(label, text).astype(int)
    cols = ink_columns(got, got[:, -1].mean(0))
    wcols = ink_columns(want, want[:, -1].mean(0))
    want = want[:, wcols[0] : wcols[-1] + 1]
    if len(cols) == 0:
        return False, "nothing drawn"
    h, w = min(got.shape[0], want.shape[0]), want.shape[1]
    diff = np.inf
    for dx in range(-2, 3):  # the glyphs' sub-pixel positions may differ by a pixel or two
        x = cols[-1] + 1 - w + dx
        if 0 <= x and x + w <= got.shape[1]:
            diff = min(diff, float(np.abs(got[:h, x : x + w] - want[:h]).mean()))
    return diff <= 12.0, f"its last {want.shape[1]} columns differ by {diff:.1f} on average"


def test_the_frame_time_is_whole_with_a_side_tab_open_and_badges_on(make_main_window, qtbot):
    win = make_main_window(size=(1366, 720))
    win.model.set_mesh("sphere")
    win.model.set_lights([Light("directional", direction=(0, 0, 1), intensity=40.0)])
    win.action_brdf.trigger()  # the BRDF plots: a tab beside the scene panel, the views narrower
    qtbot.waitUntil(lambda: win.brdf_panel is not None and win.brdf_panel.draws["polar"] >= 1,
                    timeout=20000)  # fmt: skip
    for view in win.views.values():
        qtbot.waitUntil(lambda v=view: v.clipped > 0.1 and v.median_frame_ms() is not None,
                        timeout=20000)  # fmt: skip
    for _ in range(4):
        qtbot.wait(100)
    for side, view in win.views.items():
        ms = f"{view.median_frame_ms():.1f} ms/frame"
        qtbot.waitUntil(lambda v=view, t=ms: t in v.status.text(), timeout=3000)
        ok, why = shown_whole(view.status, ms)
        assert ok, f"{side}: '{ms}' not drawn whole in the header ({why}): {view.status.text()}"
        # the clipped badge is still there, in as many words as fit
        assert f"{100 * view.clipped:.1f} %" in view.status.text()
