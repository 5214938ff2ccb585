"""Start the desktop app (``vislight`` with no command)."""

from __future__ import annotations

import atexit
import os
import shutil
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Sequence
from pathlib import Path

from qtpy import QtWidgets

from vislight.app.autosave import unwritable
from vislight.models import default_registry
from vislight.models.plugins import load_plugins
from vislight.render.meshes import get_mesh
from vislight.scene import Scene, load_scene
from vislight.ui import inputs
from vislight.ui.main_window import QtMainWindow
from vislight.ui.scripting import load_script, run_script
from vislight.ui.shots import save_view_image, save_window_image

__all__ = ["run_app", "make_window", "NoDisplayError"]


class NoDisplayError(RuntimeError):
    """There is no display to open the window on."""


def has_display() -> bool:
    if sys.platform != "linux":
        return True
    if os.environ.get("QT_QPA_PLATFORM", "").startswith(("offscreen", "minimal", "vnc", "eglfs")):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _application():
    app = QtWidgets.QApplication.instance()
    if app is None:
        app = QtWidgets.QApplication(sys.argv[:1])
        app.setApplicationName("vislight")
        app.setOrganizationName("vislight")
    inputs.install(app)  # number boxes commit when editing ends; the wheel, only the focused
    return app


def _matplotlib_folder() -> None:
    """Where matplotlib's config or cache folder cannot be written (HOME a file, read-only),
    give it a temporary one, as matplotlib itself would, but without its two-line message: the
    window says once which of HOME's folders it cannot write."""
    if os.environ.get("MPLCONFIGDIR"):
        return
    home = os.path.expanduser("~")
    config = os.environ.get("XDG_CONFIG_HOME") or os.path.join(home, ".config")
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(home, ".cache")
    if unwritable(Path(config) / "matplotlib") or unwritable(Path(cache) / "matplotlib"):
        folder = tempfile.mkdtemp(prefix="vislight-matplotlib-")
        atexit.register(shutil.rmtree, folder, ignore_errors=True)
        os.environ["MPLCONFIGDIR"] = folder


def make_window(
    left: str | None = None,
    right: str | None = None,
    mesh: str | None = None,
    session: str | None = None,
    plugins: Sequence[str] = (),
    registry=None,
    display: str | None = None,
    **kwargs,
):
    """Create the main window with the command line's choices applied (``display``: the
    views' display transform, else the session's).

    Every choice is validated (models, mesh, session file) before any window
    exists; a bad one raises the user error.
    """
    _matplotlib_folder()
    registry = registry if registry is not None else default_registry()
    plugin_folders = load_plugins(registry, plugins, user=kwargs.pop("user_plugins", True))
    for warning in plugin_folders.warnings:
        print(f"vislight: warning: {warning}", file=sys.stderr)
    scene = (load_scene(session, registry, sessions=True) if session else Scene()).with_views()
    if left:
        scene.subject.model, scene.subject.params = registry.get(left).name, {}
    if right:
        scene.views.right.model, scene.views.right.params = registry.get(right).name, {}
    if display:
        scene.views.display = display
    if mesh:
        get_mesh(mesh)
        scene.subject.mesh = mesh
        scene.camera = {"view": "front", "projection": "perspective"}
    _application()
    win = QtMainWindow(registry, scene=scene, plugin_folders=plugin_folders, **kwargs)
    if session and not win.startup_failed:
        win.model.path = Path(session)
    return win


def settle(app, rounds: int = 8) -> None:
    """Let the window take its size and the views frame themselves (resize events, queued
    renders) before a screenshot."""
    for _ in range(rounds):
        app.processEvents()
        time.sleep(0.02)


def _rerun_under_xvfb(argv: Sequence[str]) -> int:
    cmd = [
        "xvfb-run",
        "-a",
        "-s",
        "-screen 0 1920x1080x24",
        sys.executable,
        "-m",
        "vislight.cli",
        *argv,
    ]
    return subprocess.call(cmd)


def run_app(
    left=None,
    right=None,
    mesh=None,
    session=None,
    screenshot=None,
    plugins=(),
    argv: Sequence[str] | None = None,
    screenshot_views: str | None = None,
    difference: bool = False,
    script: str | None = None,
    script_args: Sequence[str] = (),
    display: str | None = None,
) -> int:
    """Open the window; with ``screenshot`` (the window) and/or ``screenshot_views`` (each view,
    ``PREFIX-left.png`` and ``PREFIX-right.png``) save PNGs and exit.

    With ``script``, run that Python file once the window has drawn
    (:mod:`vislight.ui.scripting`; ``sys.argv`` is ``[script, *script_args]``), then take the
    screenshots, if any, of the window as the script left it and exit with the script's
    status (an error in the script: its traceback on stderr, status 1, no screenshot).

    Without a display, a screenshot or a script runs itself under Xvfb when ``xvfb-run`` is
    installed (a 1920 x 1080 screen); otherwise :class:`NoDisplayError` is raised. A screenshot
    or script run closes without asking about unsaved changes: they would stay in the autosave,
    said on standard error. An autosave folder or settings file that cannot be written (HOME
    read-only, a file where a folder should be) is said once on standard error and in the
    status bar; the window opens all the same.
    """
    shots = screenshot or screenshot_views
    code = None
    if script is not None:
        try:  # before the window opens: a script that cannot run costs no start-up
            code = load_script(script)
        except SyntaxError as exc:
            traceback.print_exception(type(exc), exc, None, file=sys.stderr)
            return 1
    if not has_display():
        if (shots or script) and shutil.which("xvfb-run") and argv is not None:
            return _rerun_under_xvfb(argv)
        hint = (
            " (install xvfb, or run 'make run')"
            if not shutil.which("xvfb-run")
            else " (run it under Xvfb: xvfb-run -a vislight ...)"
        )
        raise NoDisplayError(f"no display to open the window on: DISPLAY is not set{hint}")
    win = make_window(left, right, mesh, session, plugins, display=display)
    app = _application()
    win.show()
    if difference:
        win.action_difference.setChecked(True)
    if not shots and code is None:
        return app.exec()
    settle(app)
    if win.startup_failed:  # the window shows it too; a script sees it here
        print(f"vislight: error: {win.last_error}", file=sys.stderr)
    if code is not None:
        status = run_script(win, code, script, script_args)
        if status != 0:
            win.close()
            return status
    if difference:
        win.refresh_difference()
    if screenshot_views:
        for side in ("left", "right"):
            out = save_view_image(win, side, f"{screenshot_views}-{side}.png")
            print(f"wrote {out}")
    if screenshot:
        out = save_window_image(win, screenshot)
        print(f"wrote {out}")
    failed = win.last_error is not None and win.startup_failed
    win.ask_on_close = False  # nobody to ask: unsaved changes stay in the autosave (said)
    win.close()
    return 1 if failed else 0
