"""Scene files in the app: several objects, transforms, shadows, the session as a scene file."""

from __future__ import annotations

import numpy as np
from qt_helpers import choose, image, others, others_shown
from qtpy import QtCore

from vislight.render.meshes import assets_dir
from vislight.render.offscreen import OffscreenRenderer
from vislight.scene import load_scene, scene_from_toml, scene_to_toml

SCENES = assets_dir() / "scenes"


def counts(win):
    """(compile_count, variant_count) of every shader of both views."""
    return {
        side: [(sh.compile_count, sh.variant_count) for sh in v.scene_view.shaders]
        for side, v in win.views.items()
    }


def test_a_multi_object_scene_with_shadows_shows_what_scene_render_draws(make_main_window):
    win = make_main_window()
    win.open_session(SCENES / "rock-on-plane.toml")
    assert (win.model.scene.subject.name, win.model.scene.subject.mesh) == ("rock", "rock")
    for v in win.views.values():
        assert [o.obj.name for o in others_shown(v)] == ["floor"] and v.scene_view.shadows_rendered
        assert "light0:shadow" in v.effect_names()
        assert (
            "light0:shadow" in others_shown(v)[0].shader.shader.key.effects
        )  # the floor receives it
    panel = win.scene_panel
    assert panel.subject_row.isVisible() and [panel.subject.itemText(i) for i in range(2)] == [
        "rock",
        "floor",
    ]
    assert (
        panel.lights.casts_shadows.isChecked()
        and "casts shadows" in panel.lights.list.item(0).text()
    )
    # The app's view is pixel for pixel what the scene renderer draws (same size, same camera),
    # light markers and all: they are translucent, so they cast no shadow over the scene.
    shot = win.left.screenshot()
    h, w, _ = shot.shape
    with OffscreenRenderer((w, h)) as r:
        r.load(win.model.scene)
        r.view.set_markers(True)
        r.renderer.GetActiveCamera().DeepCopy(win.left.renderer.GetActiveCamera())
        r.renderer.ResetCameraClippingRange()
        off = r.render().rgb8()
        r.view.set_markers(False)
        no_markers = r.render().rgb8()
    assert (np.abs(shot.astype(int) - off).max(-1) > 2).mean() < 0.002
    lit = no_markers.astype(int).sum(-1) > 60
    assert lit.mean() > 0.05  # the spot light reaches the floor and the rock: not all in shadow


def test_switching_shadows_recompiles_only_what_changed_and_returns_to_cached_variants(
    make_main_window, qtbot
):
    win = make_main_window()
    win.open_session(SCENES / "rock-on-plane.toml")
    qtbot.wait(20)
    shadowed = image(win.left)
    before = counts(win)
    box = win.scene_panel.lights.casts_shadows
    qtbot.mouseClick(box, QtCore.Qt.LeftButton, pos=QtCore.QPoint(8, box.height() // 2))
    qtbot.waitUntil(lambda: not win.left.scene_view.shadows_rendered)
    assert [x.casts_shadows for x in win.model.scene.lights] == [
        False
    ] and not win.right.scene_view.shadows_rendered
    after = counts(win)
    for side in (
        after
    ):  # every object's variant changed once (each received the shadow), a new program each
        assert after[side] == [(c + 1, n + 1) for c, n in before[side]]
        assert "shadows" not in win.views[side].effect_names()
    qtbot.wait(20)
    lit = image(win.left)
    # The floor under the rock is lit now; nothing got darker.
    assert ((lit - shadowed).max(-1) > 0.05).mean() > 0.01 and (
        (shadowed - lit).max(-1) > 0.02
    ).mean() < 0.001
    win.model.set_material("kd", (0.5, 0.5, 0.5))  # values: no variant anywhere
    assert counts(win) == after
    qtbot.mouseClick(box, QtCore.Qt.LeftButton, pos=QtCore.QPoint(8, box.height() // 2))
    qtbot.waitUntil(lambda: win.left.scene_view.shadows_rendered)
    back = counts(win)
    for side in back:  # back to the shadowed variants: VTK still has them, no compile
        assert back[side] == [(c, n + 1) for c, n in after[side]]
    assert "light0:shadow" in win.left.effect_names()


def test_shadows_in_a_one_object_scene_are_not_simulated(make_main_window):
    win = make_main_window()
    before = counts(win)
    win.model.set_shadows([True])
    assert counts(win) == before and not win.left.scene_view.shadows_rendered
    assert "second object" in win.statusBar().currentMessage()
    assert [x.casts_shadows for x in win.model.scene.lights] == [
        True
    ]  # kept: it is the scene's setting


def test_transform_subject_and_saving_as_a_scene_file(make_main_window, qtbot, tmp_path):
    win = make_main_window()
    win.open_session(SCENES / "rock-on-plane.toml")
    qtbot.wait(20)
    before_img, before = image(win.left), counts(win)
    win.scene_panel.rotate.spins[1].setValue(80.0)  # the user edits rotate y
    qtbot.waitUntil(lambda: win.model.scene.subject.transform[1] == (0.0, 80.0, 0.0))
    qtbot.wait(20)
    assert counts(win) == before  # placing an object is values only
    assert np.abs(image(win.left) - before_img).max() > 0.05
    choose(win.left.chooser, qtbot, "phong")
    qtbot.waitUntil(lambda: win.left.model.name == "phong")
    path = win.save_session(tmp_path / "mine.toml")
    saved = load_scene(path)
    rock = saved.objects[0]
    assert (rock.name, rock.model, rock.rotate) == ("rock", "phong", (0.0, 80.0, 0.0))
    assert saved.views.object == "rock" and saved.views.right.model == win.right.model.name
    assert [x.casts_shadows for x in saved.lights] == [True]
    assert [o.name for o in saved.objects] == ["rock", "floor"]
    # Compare the models on the floor instead: the views keep their models, the rock keeps the left
    # one.
    choose(win.scene_panel.subject, qtbot, "floor")
    qtbot.waitUntil(lambda: win.model.scene.subject.name == "floor")
    assert win.left.scene_view.mesh.name == "plane" and win.left.model.name == "phong"
    assert [(o.obj.name, o.shader.model.name) for o in others_shown(win.right)] == [
        ("rock", "phong")
    ]
    assert win.scene_panel.rotate.value() == (-90.0, 0.0, 0.0)
    # Reopening the saved file brings the saved state back.
    win.open_session(path)
    assert (
        win.model.scene.subject.name,
        win.model.scene.subject.transform[1],
        win.left.model.name,
    ) == (
        "rock",
        (0.0, 80.0, 0.0),
        "phong",
    )
    assert win.scene_panel.rotate.value() == (0.0, 80.0, 0.0)


def test_a_transformed_scene_with_three_lights_opens(make_main_window):
    win = make_main_window()
    win.open_session(SCENES / "glossy-torus.toml")
    original = load_scene(SCENES / "glossy-torus.toml")
    o = original.objects[0]
    assert win.left.scene_view.subject.obj.transform == o.transform
    assert len(win.model.scene.lights) == 3 and not win.scene_panel.subject_row.isVisible()
    assert image(win.left).max() > 0.3


def test_difference_mode_renders_every_object(make_main_window, qtbot):
    win = make_main_window()
    win.open_session(SCENES / "rock-on-plane.toml")
    win.model.set_model(
        "right", "lambert"
    )  # the rock: Oren-Nayar left, Lambert right; the floor Lambert in both
    win.action_difference.trigger()
    qtbot.waitUntil(lambda: win.difference.diff is not None)
    diff = win.difference.diff
    r = win.difference.renderer.renderers["left"]
    assert [o.obj.name for o in r.objects] == ["rock", "floor"] and r.view.shadows_rendered
    # Which pixels show the rock (in front of the floor here): the rock rendered alone.
    rock_only = win.model.scene.copy()
    rock_only.objects = rock_only.objects[:1]
    rock_only.views = None
    rock_only.lights = [x.with_(casts_shadows=False) for x in rock_only.lights]
    with OffscreenRenderer((diff.shape[1], diff.shape[0])) as fr:
        fr.load(rock_only)
        fr.renderer.GetActiveCamera().DeepCopy(r.renderer.GetActiveCamera())
        fr.renderer.ResetCameraClippingRange()
        rock = fr.render().coverage
    full = r.render()
    floor = full.coverage & ~rock
    assert rock.mean() > 0.02 and diff[rock].max() > 0.05  # the models differ on the rock ...
    lit_floor = floor & (full.linear.max(-1) > 0.05)
    assert (
        lit_floor.mean() > 0.05 and np.percentile(diff[lit_floor], 95) < 1e-5
    )  # ... not on the floor
    win.action_difference.trigger()


def test_adding_a_floor_makes_shadows_possible_and_removing_it_takes_them_away(
    make_main_window, qtbot
):
    win = make_main_window()  # the torus alone
    panel = win.scene_panel
    assert not panel.remove_object.isEnabled()
    menu = panel.add_object.menu()
    action = next(a for a in menu.actions() if a.text() == "plane")
    action.trigger()
    qtbot.waitUntil(lambda: len(others(win)) == 1)
    floor = others(win)[0]
    assert (floor.name, floor.mesh, floor.model) == ("floor", "plane", "lambert")
    lo, _ = win.left.scene_view.bounds
    assert abs(floor.translate[1] - lo[1]) < 0.1  # under the torus
    assert panel.subject_row.isVisible() and panel.remove_object.isEnabled()
    assert [o.obj.name for o in others_shown(win.right)] == ["floor"]
    win.model.set_shadows([True])
    assert win.left.scene_view.shadows_rendered and "light0:shadow" in win.left.effect_names()
    saved = scene_from_toml(scene_to_toml(win.model.current_scene()))
    assert [o.name for o in saved.objects] == ["object", "floor"]
    assert [x.casts_shadows for x in saved.lights] == [True]
    # Compare the models on the floor, then remove it: the torus is alone again, without shadows.
    choose(panel.subject, qtbot, "floor")
    qtbot.waitUntil(lambda: win.model.scene.subject.name == "floor")
    qtbot.mouseClick(panel.remove_object, QtCore.Qt.LeftButton)
    qtbot.waitUntil(lambda: not others(win))
    assert win.model.scene.subject.mesh == "torus" and not win.left.scene_view.shadows_rendered
    assert "shadows" not in win.left.effect_names() and not panel.remove_object.isEnabled()
    win.guard(win.model.add_object, "/nonexistent/mesh.obj")
    assert "mesh.obj" in win.last_error and not others(win)  # nothing added
