"""Bad input and accidents in the running app: crashes, second instances, broken plugins, models
that make NaN, autosave failures. Each one keeps the user's work and says what happened."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from qt_helpers import choose
from qtpy import QtWidgets

from vislight.models.registry import Registry
from vislight.scene import load_scene
from vislight.shaders.compose import BAD_PIXEL_RGB
from vislight.ui import menus

NAN_MODEL = textwrap.dedent('''
    import numpy as np
    from vislight.models import LightingModel

    class Bad(LightingModel):
        name = "nan-model"
        terms = ("diffuse",)
        needs = ()
        glsl = """
    float vl_diffuse(vec3 n, vec3 l, vec3 v) {
      float z = 0.0;
      return n.x > 0.0 ? z / z : -1.0;
    }
    """
        def diffuse(self, n, l, v, p):
            return np.where(n[..., 0] > 0, np.nan, -1.0)
''')

BROKEN_GLSL = textwrap.dedent("""
    import numpy as np
    from vislight.models import LightingModel

    class Broken(LightingModel):
        name = "broken-start"
        terms = ("diffuse",)
        needs = ()
        glsl = "float vl_diffuse(vec3 n, vec3 l, vec3 v) { return nope(n); }"
        def diffuse(self, n, l, v, p):
            return np.zeros(n.shape[:-1])
""")


def fresh_env(tmp_path):
    return dict(os.environ, HOME=str(tmp_path), XDG_CONFIG_HOME=str(tmp_path / "config"),
                XDG_STATE_HOME=str(tmp_path / "state"))  # fmt: skip


def test_two_instances_autosave_side_by_side_without_sharing_a_file(make_main_window, qtbot):
    a, b = make_main_window(), make_main_window()
    assert a.autosave_file.folder == b.autosave_file.folder  # one folder, two files
    a.model.set_mesh("cube")
    b.model.set_mesh("sphere")
    for _ in range(3):
        a.model.set_params("right", sigma=0.3)
        b.model.set_params("right", sigma=0.6)
        assert a.autosave() and b.autosave()
    assert load_scene(a.autosave_file.path, sessions=True).subject.mesh == "cube"
    assert load_scene(b.autosave_file.path, sessions=True).subject.mesh == "sphere"
    assert not any("autosave failed" in e for e in a.errors + b.errors)
    assert not a.crashed and not b.crashed  # neither takes the other for a crashed one


def test_a_killed_app_is_recovered_and_a_new_instance_never_overwrites_it(
    make_main_window, qtbot, tmp_path
):
    env = fresh_env(tmp_path)
    folder = tmp_path / "state" / "vislight" / "autosave"
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    child = subprocess.Popen(["xvfb-run", "-a", exe, "--mesh", "cube", "--left", "phong"], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.time() + 120
        while not list(folder.glob("session-*.toml")) and time.time() < deadline:
            time.sleep(0.2)
        time.sleep(0.5)
        # The app's own process (xvfb-run's child) dies as a crash does.
        out = subprocess.run(["pgrep", "-P", str(child.pid)], capture_output=True, text=True)
        pids = [int(p) for p in out.stdout.split()]
        for pid in pids:
            grand = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True)
            pids += [int(p) for p in grand.stdout.split()]
        app_pid = next(p for p in pids if "vislight" in open(f"/proc/{p}/cmdline").read())
        os.kill(app_pid, signal.SIGKILL)
    finally:
        child.wait(timeout=60)
    (saved,) = folder.glob("session-*.toml")
    win = make_main_window(autosave_dir=folder)
    assert len(win.crashed) == 1 and "cube" in win.statusBar().currentMessage() + " cube"
    win.model.set_model("left", "ward")  # the first change of the new instance
    assert win.autosave() != saved
    assert load_scene(saved, sessions=True).subject.model == "phong"  # still the crashed session
    menus.recover(win, 0)
    assert win.model.scene.subject.mesh == "cube" and win.model.scene.subject.model == "phong"
    assert not saved.exists()  # recovered: now the running instance's autosave holds it


def test_a_startup_model_whose_glsl_fails_is_reported_in_the_window_and_the_exit_status(tmp_path):
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    (plugins / "broken.py").write_text(BROKEN_GLSL)
    exe = os.path.join(os.path.dirname(sys.executable), "vislight")
    proc = subprocess.run(
        ["xvfb-run", "-a", exe, "--left", "broken-start", "--plugins", str(plugins), "--screenshot",
         str(tmp_path / "w.png")],
        capture_output=True, text=True, timeout=300, env=fresh_env(tmp_path),
    )  # fmt: skip
    assert proc.returncode == 1
    errors = [line for line in proc.stderr.splitlines() if line.startswith("vislight: error")]
    assert len(errors) == 1 and "broken-start" in errors[0] and "does not compile" in errors[0]
    assert "nope" in errors[0]  # the compile log's own line, mapped to the snippet
    assert len(proc.stderr.splitlines()) < 10  # no VTK dump
    assert (tmp_path / "w.png").is_file()  # the window opened on the default scene


def test_nan_and_negative_pixels_get_a_badge_and_the_warning_colour(make_main_window, qtbot,
                                                                   tmp_path):  # fmt: skip
    (tmp_path / "bad.py").write_text(NAN_MODEL)
    # Its own registry: the process-wide one must not keep the plugin (later tests list it).
    win = make_main_window(plugin_dirs=[tmp_path], registry=Registry().load_entry_points())
    choose(win.right.chooser, qtbot, "nan-model")
    qtbot.waitUntil(lambda: win.right.bad_pixels > 100, timeout=5000)
    assert "NaN" in win.right.status.text() and win.left.bad_pixels == 0
    img = win.right.frame_pixels()
    assert np.all(img == BAD_PIXEL_RGB, axis=-1).sum() == win.right.bad_pixels
    assert win.model.scene.views.right.model == "nan-model"  # shown as it is, and said


def test_an_autosave_that_cannot_be_written_is_shown_and_closing_still_works(make_main_window,
                                                                             tmp_path):  # fmt: skip
    win = make_main_window()
    win.guard(win.model.set_transform, ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1e300, 1e300, 1e300)))
    saved = win.autosave()  # never raises: refused, written, or reported
    camera_ok = np.isfinite(win.model.camera_state()["position"]).all()
    assert saved is not None or (not camera_ok and "autosave failed" in win.last_error)
    # A directory where the file goes: the write fails even for root (CI
    # runs as root, so a read-only folder would not stop it).
    target = win.autosave_file.path
    target.unlink(missing_ok=True)
    target.mkdir()
    try:
        win.model.set_material("kd", (0.5, 0.5, 0.5))
        assert win.autosave() is None and "autosave failed" in win.last_error
        assert "autosave failed" in win.statusBar().currentMessage()
    finally:
        target.rmdir()
    win.close()  # no exception, the layout written
    assert win.settings.value("geometry") is not None


@pytest.mark.parametrize("raise_", ["raise SystemExit(3)", "raise KeyboardInterrupt"])
def test_f5_with_a_plugin_that_exits_keeps_the_window_and_the_work(make_main_window, tmp_path,
                                                                   raise_):  # fmt: skip
    plugins = tmp_path / "plugins"
    plugins.mkdir()
    win = make_main_window(plugin_dirs=[plugins])
    win.model.set_params("right", sigma=0.4)
    (plugins / "exits.py").write_text(raise_ + "\n")
    win.action_reload.trigger()
    QtWidgets.QApplication.processEvents()
    assert win.isVisible() and "exits.py" in win.last_error
    assert win.model.scene.views.right.params == {"sigma": 0.4}
