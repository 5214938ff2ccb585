"""The desktop app, driven through its real widgets with qtbot (under Xvfb)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import trimesh
from qt_helpers import choose, image, others_shown
from qt_helpers import drag_mouse as drag
from qtpy import QtCore, QtGui, QtWidgets

from vislight.models import Registry, default_registry
from vislight.scene import load_scene
from vislight.shaders.display import display_encode
from vislight.ui import menus, shots


def camera_moves(view, count_before):
    """How many frames of ``view`` since ``count_before`` showed a new camera state."""
    frames = list(view.frame_cameras)
    new = frames[len(frames) - (view.render_count - count_before) :]
    previous = frames[len(frames) - len(new) - 1]
    states = []
    for m in new:
        if m != (states[-1] if states else previous):
            states.append(m)
    return len(states)


def test_default_window_shows_the_default_comparison(make_main_window, qtbot):
    win = make_main_window()
    assert win.left.model.name == "lambert" and win.right.model.name == "oren-nayar"
    assert win.model.scene.subject.mesh == "torus"
    a, b = image(win.left), image(win.right)
    assert (a.max(axis=2) > 0.05).mean() > 0.1 and (b.max(axis=2) > 0.05).mean() > 0.1
    h, w = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])
    assert np.abs(a[:h, :w] - b[:h, :w]).mean() > 0.02  # two different models
    # The header's frame time (repainted at most every STATUS_EVERY_MS) of a frame that did not
    # compile a shader.
    qtbot.waitUntil(lambda: "ms/frame" in win.left.status.text(), timeout=2000)
    assert win.left.chooser.currentText() == "Lambert"
    assert win.left.median_frame_ms() > 0


def test_slider_changes_pixels_without_recompiling(make_main_window, qtbot):
    win = make_main_window()
    view = win.right
    before = image(view)
    compiles = view.shader.compile_count
    editor = view.params.editors["sigma"]
    editor.slider.setFocus()
    qtbot.keyClick(editor.slider, QtCore.Qt.Key_Home)  # sigma -> 0: Oren-Nayar becomes Lambert
    qtbot.waitUntil(lambda: win.model.scene.view("right").params["sigma"] == 0.0)
    qtbot.wait(50)
    after = image(view)
    assert view.shader.compile_count == compiles
    assert np.abs(after - before).max() > 0.05
    # The reset button brings the default back.
    qtbot.mouseClick(
        view.params.findChild(QtWidgets.QToolButton, "reset_sigma"), QtCore.Qt.LeftButton
    )
    assert win.model.scene.view("right").params["sigma"] == pytest.approx(np.pi / 2)
    qtbot.wait(50)
    assert np.abs(image(view) - before).max() <= 2 / 255
    # With sigma = 0, Oren-Nayar is Lambert.
    win.model.set_params("right", sigma=0.0)
    zero = image(view)
    choose(view.chooser, qtbot, "lambert")
    qtbot.waitUntil(lambda: view.model.name == "lambert")
    assert np.abs(image(view) - zero).max() <= 2 / 255


def test_model_chooser_switches_the_model(make_main_window, qtbot):
    win = make_main_window()
    choose(win.left.chooser, qtbot, "phong")
    qtbot.waitUntil(lambda: win.left.model.name == "phong")
    assert win.model.scene.view("left").model == "phong"
    assert set(win.left.params.editors) == {"shininess"}
    assert win.right.model.name == "oren-nayar"


def test_cameras_stay_linked_on_drag_and_wheel(make_main_window, qtbot):
    win = make_main_window()
    left, right = win.left, win.right
    before = image(right)
    cam_before = right.renderer.GetActiveCamera().GetPosition()
    nl, nr = left.render_count, right.render_count
    w, h = left.interactor.width(), left.interactor.height()
    drag(left.interactor, (w / 2, h / 2), (w / 2 + 80, h / 2 + 10))
    QtWidgets.QApplication.processEvents()
    moves = camera_moves(left, nl)
    assert moves >= 3  # the drag moved the camera several times
    # Exactly one render of the right view per camera move in the left one, showing the same state.
    assert right.render_count - nr == moves
    assert (
        right.frame_cameras[-1] == left.frame_cameras[-1]
        or right.frame_cameras[-1] >= left.frame_cameras[-1]
    )
    assert left.renderer.GetActiveCamera() is right.renderer.GetActiveCamera()
    assert right.renderer.GetActiveCamera().GetPosition() != cam_before
    assert np.abs(image(right) - before).max() > 0.05

    # A wheel event in the right view moves both.
    nl, nr = left.render_count, right.render_count
    dist = right.renderer.GetActiveCamera().GetDistance()
    p = QtCore.QPointF(w / 2, h / 2)
    ev = QtGui.QWheelEvent(
        p,
        right.interactor.mapToGlobal(p),
        QtCore.QPoint(0, 0),
        QtCore.QPoint(0, 120),
        QtCore.Qt.NoButton,
        QtCore.Qt.NoModifier,
        QtCore.Qt.NoScrollPhase,
        False,
    )
    QtWidgets.QApplication.sendEvent(right.interactor, ev)
    QtWidgets.QApplication.processEvents()
    assert left.renderer.GetActiveCamera().GetDistance() < dist
    assert left.render_count - nl == camera_moves(right, nr) >= 1


def test_unlinking(make_main_window, qtbot):
    win = make_main_window()
    left, right = win.left, win.right
    win.action_link.trigger()  # unlink
    assert not win.model.link.linked and not win.model.scene.views.linked
    cam_right = right.renderer.GetActiveCamera().GetPosition()
    nr = right.render_count
    w, h = left.interactor.width(), left.interactor.height()
    drag(left.interactor, (w / 2, h / 2), (w / 2 + 60, h / 2))
    QtWidgets.QApplication.processEvents()
    assert right.renderer.GetActiveCamera().GetPosition() == cam_right
    assert right.render_count == nr
    win.action_link.trigger()  # link again: the right view takes the left camera
    assert win.model.link.linked
    assert (
        right.renderer.GetActiveCamera().GetPosition()
        == left.renderer.GetActiveCamera().GetPosition()
    )


def test_keyboard_navigation(make_main_window, qtbot):
    win = make_main_window()
    cam = win.left.renderer.GetActiveCamera()
    d0 = cam.GetDistance()
    win.left.interactor.setFocus()
    qtbot.keyClick(win.left.interactor, QtCore.Qt.Key_Up)
    assert cam.GetDistance() < d0
    f0 = cam.GetFocalPoint()
    before = image(win.left)
    qtbot.keyClick(
        win.left.interactor, QtCore.Qt.Key_Right
    )  # the scene moves right (as in the thesis)
    assert cam.GetFocalPoint()[0] < f0[0]
    after = image(win.left)
    cols = lambda img: np.nonzero(img.max(axis=(0, 2)) > 0.05)[0].mean()  # noqa: E731
    assert cols(after) > cols(before)
    qtbot.keyClick(win.left.interactor, QtCore.Qt.Key_R)
    assert cam.GetDistance() == pytest.approx(d0)
    assert win.right.renderer.GetActiveCamera().GetDistance() == pytest.approx(d0)


def test_third_party_model_appears_in_both_choosers(make_main_window, qtbot):
    from vislight.models import LightingModel

    reg = default_registry()

    class Rim(LightingModel):
        """Rim light only."""

        name = "rim-test"
        terms = ("diffuse",)
        glsl = (
            "float vl_diffuse(vec3 n, vec3 l, vec3 v) "
            "{ return pow(1.0 - max(dot(n, v), 0.0), 2.0); }"
        )

        def diffuse(self, n, l, v, p):
            return (1 - np.maximum(np.sum(n * v, -1), 0)) ** 2

    reg.register(Rim)
    try:
        win = make_main_window()
        for v in win.views.values():
            assert v.chooser.findData("rim-test") >= 0
        choose(win.right.chooser, qtbot, "rim-test")
        qtbot.waitUntil(lambda: win.right.model.name == "rim-test")
        img = image(win.right)
        assert img.max() > 0.3
    finally:
        reg.unregister("rim-test")


def test_add_and_remove_lights(make_main_window, qtbot):
    win = make_main_window()
    panel = win.scene_panel.lights
    before = image(win.left)
    qtbot.mouseClick(panel.add_button, QtCore.Qt.LeftButton)
    assert len(win.model.scene.lights) == 2
    assert len(win.left.shader.lights) == 2 and len(win.right.shader.lights) == 2
    # Make the new light a red directional light from the right.
    choose(panel.kind, qtbot, "directional")
    panel.color.set_rgb((1.0, 0.0, 0.0), emit=True)
    assert win.model.scene.lights[1].kind == "directional" and win.model.scene.lights[1].color == (
        1.0,
        0.0,
        0.0,
    )
    qtbot.wait(50)
    two = image(win.left)
    assert (two[..., 0] - two[..., 2]).max() > 0.2 and np.abs(two - before).max() > 0.1
    qtbot.mouseClick(panel.remove_button, QtCore.Qt.LeftButton)
    assert len(win.model.scene.lights) == 1 and len(win.right.shader.lights) == 1
    qtbot.wait(50)
    assert np.abs(image(win.left) - before).max() <= 2 / 255


def _drop(win, path):
    mime = QtCore.QMimeData()
    mime.setUrls([QtCore.QUrl.fromLocalFile(str(path))])
    pos = QtCore.QPointF(10, 10)
    enter = QtGui.QDragEnterEvent(
        pos.toPoint(), QtCore.Qt.CopyAction, mime, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier
    )
    QtWidgets.QApplication.sendEvent(win, enter)
    assert enter.isAccepted()
    drop = QtGui.QDropEvent(
        pos, QtCore.Qt.CopyAction, mime, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier
    )
    QtWidgets.QApplication.sendEvent(win, drop)


def test_mesh_files_by_drag_and_drop(make_main_window, qtbot, tmp_path):
    win = make_main_window()
    path = tmp_path / "ball.ply"
    trimesh.creation.icosphere(subdivisions=3, radius=5.0).export(path)
    _drop(win, path)
    assert (
        win.model.scene.subject.mesh == str(path) and win.left.scene_view.mesh.n_triangles == 1280
    )
    assert win.scene_panel.mesh.currentText() == "ball.ply"
    assert (image(win.left).max(axis=2) > 0.05).mean() > 0.2  # framed after the change of size
    # A broken file: a message, and the scene stays as it was.
    bad = tmp_path / "broken.obj"
    bad.write_text("v 1 2\nf 1 2 3 4 5\n")
    _drop(win, bad)
    assert "broken.obj" in win.last_error
    assert win.model.scene.subject.mesh == str(path)
    assert (image(win.right).max(axis=2) > 0.05).mean() > 0.2


def test_broken_glsl_plugin_is_reported_and_the_view_keeps_working(
    make_main_window, qtbot, tmp_path
):
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    (plugins / "broken.py").write_text(
        textwrap.dedent('''
        import numpy as np
        from vislight.models import LightingModel

        class Broken(LightingModel):
            name = "broken-glsl"
            terms = ("diffuse",)
            glsl = """
        float vl_diffuse(vec3 n, vec3 l, vec3 v) {
          return nope(n);
        }
        """
            def diffuse(self, n, l, v, p):
                return np.zeros(n.shape[:-1])
    ''')
    )
    win = make_main_window(plugin_dirs=[plugins])
    try:
        assert win.left.chooser.findData("broken-glsl") >= 0
        before = image(win.left)
        choose(win.left.chooser, qtbot, "broken-glsl")
        qtbot.waitUntil(lambda: win.last_error is not None)
        assert "broken-glsl" in win.last_error and "does not compile" in win.last_error
        assert win.left.model.name == "lambert" and win.model.scene.view("left").model == "lambert"
        assert win.left.chooser.currentData() == "lambert"
        assert np.abs(image(win.left) - before).max() <= 2 / 255
        choose(win.left.chooser, qtbot, "wrap")
        qtbot.waitUntil(lambda: win.left.model.name == "wrap")
    finally:
        default_registry().unregister("broken-glsl")


def test_reload_models_keeps_values(make_main_window, qtbot, tmp_path):
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    src = textwrap.dedent("""
        import numpy as np
        from vislight.models import FloatParam, LightingModel

        class Gain(LightingModel):
            name = "gain-test"
            terms = ("diffuse",)
            params = (FloatParam("gain", 0.5, 0.0, 1.0, 0.01),)
            glsl = (
                "float vl_diffuse(vec3 n, vec3 l, vec3 v) "
                "{ return u_gain * max(dot(n, l), 0.0); }"
            )
            def diffuse(self, n, l, v, p):
                return p["gain"] * np.maximum(np.sum(n * l, -1), 0)
    """)
    (plugins / "gain.py").write_text(src)
    win = make_main_window(plugin_dirs=[plugins])
    try:
        choose(win.right.chooser, qtbot, "gain-test")
        qtbot.waitUntil(lambda: win.right.model.name == "gain-test")
        win.model.set_params("right", gain=0.8)
        first = image(win.right)
        (plugins / "gain.py").write_text(
            src.replace("u_gain * max(dot(n, l), 0.0)", "u_gain * 0.25")
        )
        win.right.interactor.setFocus()
        win.action_reload.trigger()
        assert win.right.model.name == "gain-test"
        assert (
            win.right.shader.params["gain"] == 0.8
            and win.model.scene.view("right").params["gain"] == 0.8
        )
        second = image(win.right)
        assert np.abs(second - first).max() > 0.1
        lit = second[second.max(axis=2) > 0.15]
        flat = np.float32(0.8 * 0.25 * 0.8 + 0.08)  # kd * gain * 0.25 + ka * Ia, linear
        shown = float(display_encode(flat, win.model.display_transform))  # as on screen
        assert np.allclose(lit, shown, atol=3 / 255)
    finally:
        default_registry().unregister("gain-test")


def test_session_round_trip_gives_the_same_images(make_main_window, qtbot, tmp_path):
    win = make_main_window()
    choose(win.left.chooser, qtbot, "blinn-phong")
    qtbot.waitUntil(lambda: win.left.model.name == "blinn-phong")
    win.model.set_params("left", shininess=80.0)
    win.model.set_params("right", sigma=0.3)
    win.model.set_material("kd", (0.9, 0.4, 0.2))
    qtbot.mouseClick(win.scene_panel.lights.add_button, QtCore.Qt.LeftButton)
    win.model.set_mesh("sphere")
    w, h = win.left.interactor.width(), win.left.interactor.height()
    drag(win.left.interactor, (w / 2, h / 2), (w / 2 + 40, h / 2 - 30))
    path = win.save_session(tmp_path / "s.toml")
    images = [image(win.left), image(win.right)]
    text = path.read_text()
    assert 'model = "blinn-phong"' in text and "shininess = 80.0" in text and "[camera]" in text

    fresh = make_main_window()
    fresh.open_session(path)
    assert (
        fresh.model.scene.view("left").model == "blinn-phong"
        and fresh.model.scene.view("right").params["sigma"] == 0.3
    )
    assert len(fresh.model.scene.lights) == 2 and fresh.model.scene.subject.mesh == "sphere"
    for a, b in zip(images, [image(fresh.left), image(fresh.right)]):
        assert a.shape == b.shape
        assert np.abs(a - b).max() <= 2 / 255


def test_a_session_reopens_with_its_display_and_undo_brings_the_widgets_back(
    make_main_window, qtbot, tmp_path
):
    win = make_main_window()
    win.exposure.setValue(-2.0)  # a quarter
    win.action_mark_clipped.trigger()
    assert (win.model.exposure, win.model.mark_clipped) == (0.25, True)
    path = win.save_session(tmp_path / "display.toml")
    images = [image(win.left), image(win.right)]
    fresh = make_main_window()
    fresh.open_session(path)
    assert fresh.exposure.value() == -2.0 and fresh.action_mark_clipped.isChecked()
    for a, b in zip(images, [image(fresh.left), image(fresh.right)]):
        assert np.abs(a - b).max() <= 2 / 255
    fresh.model.set_display(exposure=4.0)
    assert fresh.exposure.value() == 2.0  # the widget follows the document
    fresh.action_undo.trigger()
    assert fresh.exposure.value() == -2.0 and fresh.model.exposure == 0.25


def test_invalid_session_is_reported_and_the_scene_kept(make_main_window, tmp_path):
    win = make_main_window()
    bad = tmp_path / "bad.toml"
    bad.write_text('[vislight]\nversion = 1\n[views.left]\nmodel = "nope"\n[scene]\nmesh = 3\n')
    win.guard(win.open_session, bad)
    assert "views.left.model (line 4)" in win.last_error and "scene.mesh (line 6)" in win.last_error
    assert win.model.scene.view("left").model == "lambert" and win.left.model.name == "lambert"


def test_autosave_and_settings(make_main_window, qtbot, tmp_path):
    win = make_main_window()
    win.model.set_params("right", sigma=0.7)

    def saved_sigma():
        if not win.autosave_file.path.is_file():
            return None
        return load_scene(win.autosave_file.path, sessions=True).view("right").params.get("sigma")

    qtbot.waitUntil(lambda: saved_sigma() == 0.7, timeout=5000)  # the change autosaved
    win.save_session(tmp_path / "a.toml")
    assert menus.recent_files(win)[0].endswith("a.toml")
    assert win.recent_menu.actions()[0].text() == "a.toml"


def test_difference_mode(make_main_window, qtbot):
    win = make_main_window()
    win.action_difference.trigger()
    assert win.difference_mode
    qtbot.waitUntil(lambda: win.difference.diff is not None)
    assert win.difference.max_value > 0.05  # Lambert vs Oren-Nayar differ
    choose(win.right.chooser, qtbot, "lambert")
    qtbot.waitUntil(lambda: win.model.scene.view("right").model == "lambert")
    win.refresh_difference()
    assert win.difference.max_value < 1e-5  # the same model: no difference
    shot = shots.window_image(win)
    assert not shot.isNull()
    win.action_difference.trigger()
    assert not win.difference_mode


def test_screenshot_command_writes_both_views(tmp_path):
    out = tmp_path / "window.png"
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    proc = subprocess.run(
        [
            "xvfb-run",
            "-a",
            "-s",
            "-screen 0 1920x1080x24",
            exe,
            "--left",
            "phong",
            "--right",
            "minnaert",
            "--mesh",
            "sphere",
            "--screenshot",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=180,
        env=dict(
            os.environ,
            VISLIGHT_PLUGINS=str(tmp_path),
            HOME=str(tmp_path),
            XDG_CONFIG_HOME=str(tmp_path),
            XDG_STATE_HOME=str(tmp_path),
        ),  # fmt: skip
    )
    assert proc.returncode == 0, proc.stderr
    assert out.is_file()
    img = QtGui.QImage(str(out))
    assert img.width() >= 800 and img.height() >= 500
    arr = np.array(
        [
            [QtGui.QColor(img.pixel(x, y)).lightness() for x in range(0, img.width(), 4)]
            for y in range(0, img.height(), 4)
        ]
    )
    # The render views are the large black areas (the rest of the window is light Qt chrome):
    # two runs of columns that are mostly black, each with a lit sphere inside.
    view_cols = (arr < 15).mean(axis=0) > 0.15  # chrome columns: only text is that dark
    edges = np.flatnonzero(np.diff(np.r_[0, view_cols.astype(int), 0]))
    runs = [(a, b) for a, b in zip(edges[::2], edges[1::2]) if b - a > 20]
    assert len(runs) == 2, runs
    for a, b in runs:
        block = arr[:, a:b]
        rows = (block < 15).mean(axis=1) > 0.3  # the rows of the render view
        assert rows.sum() > 50
        assert (block[rows] > 60).mean() > 0.05  # a lit sphere, not an empty (black) view


def test_bad_command_line_exits_with_one_line(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    proc = subprocess.run(
        [exe, "--left", "nope", "--screenshot", str(tmp_path / "x.png")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 1
    assert proc.stderr.strip().splitlines() == [
        "vislight: error: unknown model 'nope' (available: "
        # the models a fresh process has (other tests register plugins in this one)
        + ", ".join(Registry().load_entry_points().names())
        + ")"
    ]


def test_export_screenshots(make_main_window, tmp_path):
    win = make_main_window()
    both = shots.export_screenshot(win, "both", tmp_path / "both.png")
    left = shots.export_screenshot(win, "left", tmp_path / "left.png")
    whole = shots.export_screenshot(win, "window", tmp_path / "window.png")
    a, b, w = (QtGui.QImage(str(p)) for p in (left, both, whole))
    assert b.width() >= 2 * a.width() and b.height() == a.height()
    assert w.width() == win.width() and w.height() >= win.height() - 2


def test_effect_indicator_and_recompiling_only_what_changed(make_main_window, qtbot):
    win = make_main_window()
    left, right = win.left, win.right
    assert "light0:point" in left.effect_names() and "specular" not in left.effect_names()
    assert "light0:point" in left.effects.text() and "diffuse" in left.effects.text()
    choose(left.chooser, qtbot, "phong")
    qtbot.waitUntil(lambda: left.model.name == "phong")
    qtbot.wait(20)
    assert {"specular", "view-vector"} <= set(left.effect_names())
    assert "specular" in left.effects.text() and "ks" in left.effects.toolTip()
    before = left.shader.compile_count, right.shader.compile_count
    win.model.set_material(
        "ks", (0.0, 0.0, 0.0)
    )  # no specular reflectance: the term is not simulated
    qtbot.wait(20)
    assert "specular" not in left.effect_names()
    assert left.shader.compile_count == before[0] + 1  # the Phong view recompiled ...
    assert (
        right.shader.compile_count == before[1]
    )  # ... the Oren-Nayar view (no specular term) did not
    win.model.set_material("kd", (0.5, 0.5, 0.5))  # a value change: no recompile anywhere
    assert (left.shader.compile_count, right.shader.compile_count) == (before[0] + 1, before[1])


def test_normal_map_compiles_in_only_while_loaded(make_main_window, qtbot, tmp_path):
    from vislight.render.meshes import assets_dir

    normal = assets_dir() / "rock_normal.png"
    win = make_main_window()
    win.model.set_mesh("rock")
    qtbot.wait(20)
    before = image(win.left)
    counts = win.left.shader.compile_count, win.right.shader.compile_count
    assert "normal-map" not in win.left.effect_names()
    win.model.set_textures("auto", "auto", str(normal))
    qtbot.wait(20)
    assert "normal-map" in win.left.effect_names() and "normal-map" in win.right.effect_names()
    assert (win.left.shader.compile_count, win.right.shader.compile_count) == (
        counts[0] + 1,
        counts[1] + 1,
    )
    assert win.scene_panel.normal_texture.currentText() == "rock_normal.png"
    assert np.abs(image(win.left) - before).max() > 0.03  # the map perturbs the shading (8 % here)
    win.model.set_material("kd", (0.7, 0.7, 0.7))  # values still never recompile
    win.model.set_material("kd", (0.8, 0.8, 0.8))
    assert win.left.shader.compile_count == counts[0] + 1
    path = win.save_session(tmp_path / "n.toml")
    assert load_scene(path, sessions=True).subject.textures["normal"] == str(normal)
    win.model.set_textures("auto", "auto", None)
    qtbot.wait(20)
    assert "normal-map" not in win.left.effect_names()
    assert np.abs(image(win.left) - before).max() <= 2 / 255


def test_opening_a_scene_file(make_main_window, tmp_path):
    from vislight.render.meshes import assets_dir

    win = make_main_window()
    win.open_session(assets_dir() / "scenes" / "thesis-demo.toml")
    assert win.model.scene.subject.mesh == "planet" and win.left.model.name == "blinn-phong"
    assert (
        win.left.shader.params["shininess"] == 40.0 and "diffuse-texture" in win.left.effect_names()
    )
    broken = tmp_path / "broken.toml"
    broken.write_text(
        (assets_dir() / "scenes" / "rock-on-plane.toml")
        .read_text()
        .replace('mesh = "plane"', 'mesh = "nothing.obj"')
    )
    win.guard(win.open_session, broken)
    assert "objects.1.mesh (line" in win.last_error and "nothing.obj" in win.last_error
    assert (
        win.model.scene.subject.mesh == "planet" and others_shown(win.left) == []
    )  # nothing half-loaded
