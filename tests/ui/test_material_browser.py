"""The measured-material browser: filter, lit-sphere thumbnails, either view, cost reference."""

from __future__ import annotations

import numpy as np
import pytest
from qtpy import QtCore

from vislight.app.materials import show_measured, thumbnail
from vislight.models import measured_data
from vislight.models.schema import ParamValueError
from vislight.ui.material_browser import ICON


def _icon_pixels(item) -> np.ndarray:
    """The item's icon as RGBA 0..255, (ICON, ICON, 4)."""
    img = item.icon().pixmap(ICON, ICON).toImage()
    return np.array(
        [[img.pixelColor(x, y).getRgb() for x in range(img.width())] for y in range(img.height())]
    )


def test_filter_thumbnails_views_and_reference(make_main_window, qtbot):
    win = make_main_window()
    win.action_materials.trigger()
    b = win.material_browser
    assert b.isVisible() and b.list.count() == 159
    assert b.count.text() == "159 of 159 materials"
    b.filter.setText("BBALL")
    assert b.visible_names() == [m.name for m in measured_data.materials() if "bball" in m.name]
    b.filter.setText("paper")
    b.source.setCurrentText("rgl")
    names = b.visible_names()
    assert names and all(measured_data.material(n).source == "rgl" and "paper" in n for n in names)
    b.source.setCurrentText("all")
    b.filter.setText("white-diffuse-bball")
    assert b.visible_names() == ["white-diffuse-bball"]
    # What is shown gets its lit-sphere thumbnail first: shaded, not the flat colour disc.
    qtbot.waitUntil(lambda: "white-diffuse-bball" not in b.pending, timeout=60000)
    px = _icon_pixels(b.items["white-diffuse-bball"])
    lit = px[px[..., 3] == 255, :3].astype(float).mean(axis=1)
    assert lit.max() - lit.min() > 60  # key light to shadow
    assert not b.left_button.isEnabled()
    b.select("white-diffuse-bball")
    assert b.left_button.isEnabled()
    before = win.model.scene.view("left").model
    qtbot.mouseClick(b.left_button, QtCore.Qt.LeftButton)
    left = win.model.scene.view("left")
    assert (left.model, left.params["material"]) == ("measured", "white-diffuse-bball")
    assert win.views["left"].params.value("material") == "white-diffuse-bball"
    win.model.undo()  # one step
    assert win.model.scene.view("left").model == before
    b.filter.setText("chrome")
    b.select("chrome")
    qtbot.mouseClick(b.right_button, QtCore.Qt.LeftButton)
    assert win.model.scene.view("right").params["material"] == "chrome"
    qtbot.mouseClick(b.reference_button, QtCore.Qt.LeftButton)
    assert win.cost_panel.preset.currentData() == "merl:chrome"
    assert win.cost_dock.isVisible()


def test_an_unknown_material_is_named_with_the_closest(make_main_window):
    win = make_main_window()
    with pytest.raises(ParamValueError, match="white-diffuse-bball"):
        show_measured(win.model, "left", "white-difuse-bball")
    assert win.model.scene.view("left").model != "measured"


def test_thumbnails_are_the_material_lit():
    gold, white = thumbnail("gold-metallic-paint"), thumbnail("white-diffuse-bball")
    assert gold.shape == (48, 48, 4) and gold[0, 0, 3] == 0 and gold[24, 24, 3] == 255
    g = gold[gold[..., 3] == 255, :3].astype(float).mean(axis=0)
    w = white[white[..., 3] == 255, :3].astype(float).mean(axis=0)
    assert g[0] > 1.3 * g[2]  # gold is warm
    # The white basketball (albedo 0.34, 0.30, 0.20) is brighter and less warm than gold.
    assert w.mean() > g.mean() and w[0] / w[2] < g[0] / g[2]


def test_the_thumbnails_are_drawn_again_through_a_new_display_transform(make_main_window, qtbot):
    win = make_main_window()
    win.action_materials.trigger()
    b = win.material_browser
    b.filter.setText("gold-metallic-paint")
    qtbot.waitUntil(lambda: "gold-metallic-paint" not in b.pending, timeout=60000)
    srgb = _icon_pixels(b.items["gold-metallic-paint"])
    np.testing.assert_array_equal(srgb, thumbnail("gold-metallic-paint", ICON).astype(int))
    win.model.set_display(transform="linear")
    qtbot.waitUntil(lambda: "gold-metallic-paint" not in b.pending, timeout=60000)
    shown = _icon_pixels(b.items["gold-metallic-paint"])
    want = thumbnail("gold-metallic-paint", ICON, "linear").astype(int)
    np.testing.assert_array_equal(shown, want)
    assert np.abs(shown - srgb).max() > 20  # linear is darker in the mid-tones


def test_a_users_merl_table_is_a_material_of_the_browser(user_merl, make_main_window, qtbot):
    win = make_main_window()
    win.action_materials.trigger()
    b = win.material_browser
    assert b.list.count() == 160 and b.sources[user_merl] == "user"
    b.source.setCurrentText("user")
    assert b.visible_names() == [user_merl]
    assert b.count.text() == "1 of 160 materials"
    # its thumbnail: the table's lit sphere, a warm diffuse body and a white highlight
    qtbot.waitUntil(lambda: user_merl not in b.pending, timeout=60000)
    shot = b.list.viewport().grab().toImage()  # what the list shows: that one sphere
    px = np.array(
        [[shot.pixelColor(x, y).getRgb()[:3] for x in range(0, shot.width(), 2)]
         for y in range(0, min(shot.height(), 80), 2)]
    ).astype(float)  # fmt: skip
    sphere = px[px.min(axis=-1) < 200]  # not the white background, not the label's grey text
    sphere = sphere[sphere.max(axis=-1) - sphere.min(axis=-1) > 30]  # coloured: the sphere
    assert len(sphere) > 100
    grey = sphere.mean(axis=-1)
    assert grey.max() - np.median(grey) > 40  # the lobe's highlight over the body
    assert np.median(sphere[:, 0] - sphere[:, 2]) > 40  # warm: kd's red over its blue
    b.select(user_merl)
    qtbot.mouseClick(b.left_button, QtCore.Qt.LeftButton)
    left = win.model.scene.view("left")
    assert (left.model, left.params["material"]) == ("measured", user_merl)
    qtbot.mouseClick(b.reference_button, QtCore.Qt.LeftButton)
    assert win.cost_panel.preset.currentData() == f"user:{user_merl}"
